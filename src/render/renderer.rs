//! The offscreen render pass and the readback.
//!
//! The static mesh (the track) is drawn once, 4× multisampled, never per
//! frame. With a fixed view (the overview camera) it is drawn through that
//! view into a background texture; each frame starts as a copy of it.
//! With a moving view (follow, pack) it is drawn, tile by tile, into a
//! picture of the whole track (at most [`PICTURE_MAX_SIDE`] px a side):
//! for the follow camera at its own scale, so each frame starts as a copy
//! of the picture's pixels under the view (the view snapped to whole
//! pixels); for the pack camera, whose scale changes, as one textured quad
//! sampled linearly. Either way the moving part is then
//! drawn single-sampled on top (its text antialiased by the atlas's
//! coverage), the frame copied into one of two readback buffers with rows
//! padded to `COPY_BYTES_PER_ROW_ALIGNMENT`, and unpadded on the way out
//! into a reused buffer. Two buffers are in flight: while frame N is
//! rendered and copied, frame N−1 is mapped and read.

use super::camera::View;
use super::gpu::{Gpu, gpu};
use super::mesh::{Mesh, Vertex};
use super::pipeline::{FORMAT, Pipelines};
use super::text::{ATLAS_SIDE, Atlas};
use crate::error::{InputError, SimError};
use glam::DVec2;
use std::sync::mpsc;
use wgpu::util::DeviceExt;

const SAMPLES: u32 = 4;
/// Clear colour: the infield.
const CLEAR: wgpu::Color = wgpu::Color {
    r: 0.231,
    g: 0.431,
    b: 0.227,
    a: 1.0,
};

/// Bytes per padded row for `width` RGBA8 pixels.
pub fn padded_row_bytes(width: u32) -> u32 {
    let unpadded = width * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
}

/// Copies the rows of a padded readback into a tight RGBA8 image.
pub fn unpad_rows(padded: &[u8], width: u32, height: u32) -> Vec<u8> {
    let mut out = Vec::new();
    unpad_into(padded, width, height, &mut out);
    out
}

/// [`unpad_rows`] into `out` (cleared first, its allocation reused); one
/// copy when the rows need no padding (a width a multiple of 64 px).
fn unpad_into(padded: &[u8], width: u32, height: u32, out: &mut Vec<u8>) {
    let (row, stride) = (width as usize * 4, padded_row_bytes(width) as usize);
    out.clear();
    if row == stride {
        out.extend_from_slice(&padded[..row * height as usize]);
        return;
    }
    out.reserve(row * height as usize);
    for y in 0..height as usize {
        out.extend_from_slice(&padded[y * stride..y * stride + row]);
    }
}

struct Readback {
    buffer: wgpu::Buffer,
    done: Option<mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>>,
}

/// Largest side of a moving view's track picture, px (the default track
/// at the follow camera's 21.3 px/m of a 1280 px frame: 4,224 × 2,518 px,
/// 43 MB of RGBA8).
pub const PICTURE_MAX_SIDE: u32 = 8192;
/// Side of the tiles the track picture is drawn in, px (the 4× MSAA tile
/// target is 4 MB).
const TILE: u32 = 512;

/// How the static mesh is seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Backdrop {
    /// Every frame through this one view.
    Fixed(View),
    /// Views that move over the world rectangle `bounds` (min, max
    /// corners, m), drawn from a picture of it at `px_per_m` pixels per
    /// metre.
    Moving {
        /// The rectangle the picture covers, m.
        bounds: (DVec2, DVec2),
        /// The picture's scale, px/m.
        px_per_m: f64,
        /// Whether every view has exactly that scale (the follow camera):
        /// a frame then starts as a copy of the picture's pixels under the
        /// view, which [`FrameRenderer::snap`] puts on whole pixels.
        same_scale: bool,
    },
}

/// The part of the track picture a frame copies.
#[derive(Debug, Clone, Copy)]
struct Region {
    /// Top-left in the picture, px.
    src: (u32, u32),
    /// Top-left in the frame, px.
    dst: (u32, u32),
    /// Width and height, px.
    size: (u32, u32),
    /// Whether it covers the whole frame.
    full: bool,
}

/// What each frame starts from.
enum Base {
    /// A copy of this texture.
    Background(wgpu::Texture),
    /// The track picture: as one textured quad (6 vertices) sampling it,
    /// or copied when the view's scale is the picture's.
    Picture {
        quad: wgpu::Buffer,
        bind_group: wgpu::BindGroup,
        texture: wgpu::Texture,
        /// Top-left corner of the picture, m.
        top_left: DVec2,
        /// Its scale, px/m, when frames copy it.
        copy_scale: Option<f64>,
        /// Its size, px.
        size: (u32, u32),
    },
}

/// Renders frames of one size from one static mesh.
pub struct FrameRenderer {
    gpu: &'static Gpu,
    size: (u32, u32),
    pipelines: Pipelines,
    base: Base,
    /// The text atlas, bound while the moving part is drawn.
    atlas: wgpu::BindGroup,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
    dynamic: Option<(wgpu::Buffer, u64)>,
    readbacks: [Readback; 2],
    next: usize,
    /// Frame buffers given back ([`FrameRenderer::recycle`]), reused.
    spare: Vec<Vec<u8>>,
}

fn camera_data(view: &View) -> [f32; 4] {
    [
        view.centre.x as f32,
        view.centre.y as f32,
        view.half_extent.x as f32,
        view.half_extent.y as f32,
    ]
}

fn extent(width: u32, height: u32) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    }
}

fn texture(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    samples: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: extent(size.0, size.1),
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage,
        view_formats: &[],
    })
}

impl FrameRenderer {
    /// A renderer for `width × height` frames whose every frame starts with
    /// `static_mesh` seen as `backdrop` says, its text from `atlas`.
    pub fn new(
        width: u32,
        height: u32,
        static_mesh: &Mesh,
        backdrop: &Backdrop,
        atlas: &Atlas,
    ) -> Result<Self, SimError> {
        let gpu = gpu()?;
        let device = &gpu.device;
        let max = device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(InputError::field(
                "command line",
                "--size",
                format!("{width}x{height} cannot be rendered"),
                format!("1..={max} pixels each way"),
            )
            .into());
        }
        let pipelines = Pipelines::new(device, SAMPLES);
        let atlas_texture = texture(
            device,
            "text atlas",
            (ATLAS_SIDE, ATLAS_SIDE),
            1,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        gpu.queue.write_texture(
            atlas_texture.as_image_copy(),
            &atlas.pixels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(ATLAS_SIDE * 4),
                rows_per_image: Some(ATLAS_SIDE),
            },
            extent(ATLAS_SIDE, ATLAS_SIDE),
        );
        let atlas_group = pipelines.picture(device, &atlas_texture);
        let resolve = texture(
            device,
            "resolve",
            (width, height),
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
        );
        let resolve_view = resolve.create_view(&Default::default());
        let static_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("track"),
            contents: bytemuck::cast_slice(&static_mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let static_count = static_mesh.vertices.len() as u32;
        let draw_static = |view: &View, target: &wgpu::Texture, origin: (u32, u32)| {
            draw_static_mesh(
                gpu,
                &pipelines,
                &atlas_group,
                &static_vertices,
                static_count,
                view,
                target,
                origin,
            );
        };
        let base = match *backdrop {
            Backdrop::Fixed(view) => {
                let background = texture(
                    device,
                    "background",
                    (width, height),
                    1,
                    wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::COPY_SRC
                        | wgpu::TextureUsages::COPY_DST,
                );
                draw_static(&view, &background, (0, 0));
                Base::Background(background)
            }
            Backdrop::Moving {
                bounds,
                px_per_m,
                same_scale,
            } => {
                let (lo, hi) = bounds;
                let span = hi - lo;
                let side = PICTURE_MAX_SIDE.min(max);
                let fits = span.x.max(span.y) * px_per_m <= f64::from(side);
                let ppm = if fits {
                    px_per_m
                } else {
                    f64::from(side) / span.x.max(span.y)
                };
                let size = (
                    ((span.x * ppm).ceil() as u32).clamp(1, side),
                    ((span.y * ppm).ceil() as u32).clamp(1, side),
                );
                let picture = texture(
                    device,
                    "track picture",
                    size,
                    1,
                    wgpu::TextureUsages::TEXTURE_BINDING
                        | wgpu::TextureUsages::COPY_DST
                        | wgpu::TextureUsages::COPY_SRC,
                );
                // The picture's pixels are `1/ppm` m square, row 0 at the
                // top: it covers `size / ppm` m from its top-left corner.
                let top_left = DVec2::new(lo.x, hi.y);
                for j in (0..size.1).step_by(TILE as usize) {
                    for i in (0..size.0).step_by(TILE as usize) {
                        let (w, h) = (TILE.min(size.0 - i), TILE.min(size.1 - j));
                        let corner = top_left + DVec2::new(f64::from(i), -f64::from(j)) / ppm;
                        let half = 0.5 * DVec2::new(f64::from(w), f64::from(h)) / ppm;
                        let view = View {
                            centre: corner + DVec2::new(half.x, -half.y),
                            half_extent: half,
                            pixels: (w, h),
                        };
                        draw_static(&view, &picture, (i, j));
                    }
                }
                let far = top_left + DVec2::new(f64::from(size.0), -f64::from(size.1)) / ppm;
                let mut quad = Mesh::default();
                quad.textured_rect(
                    DVec2::new(top_left.x, far.y),
                    DVec2::new(far.x, top_left.y),
                    [0.0, 0.0],
                    [1.0, 1.0],
                    [1.0; 4],
                );
                Base::Picture {
                    quad: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("track picture quad"),
                        contents: bytemuck::cast_slice(&quad.vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    bind_group: pipelines.picture(device, &picture),
                    texture: picture,
                    top_left,
                    copy_scale: (same_scale && fits).then_some(ppm),
                    size,
                }
            }
        };
        let readback = || Readback {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: u64::from(padded_row_bytes(width)) * u64::from(height),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            done: None,
        };
        Ok(Self {
            gpu,
            size: (width, height),
            pipelines,
            base,
            atlas: atlas_group,
            resolve,
            resolve_view,
            dynamic: None,
            readbacks: [readback(), readback()],
            next: 0,
            spare: Vec::new(),
        })
    }

    /// Gives back a frame buffer returned by [`FrameRenderer::submit`] once
    /// it is written, so later frames reuse its allocation.
    pub fn recycle(&mut self, buffer: Vec<u8>) {
        if self.spare.len() < 4 {
            self.spare.push(buffer);
        }
    }

    /// The adapter in use, for messages.
    pub fn adapter(&self) -> &str {
        &self.gpu.adapter_info
    }

    /// `view` moved by under half a pixel so that, when frames copy the
    /// track picture, its pixels land on the frame's: the view the frame
    /// must be drawn through. Any other view is returned as it is.
    pub fn snap(&self, view: View) -> View {
        let Base::Picture {
            top_left,
            copy_scale: Some(ppm),
            ..
        } = &self.base
        else {
            return view;
        };
        let offset = ((view.top_left() - *top_left) * DVec2::new(*ppm, -*ppm)).round();
        let corner = *top_left + DVec2::new(offset.x, -offset.y) / *ppm;
        View {
            centre: corner + DVec2::new(view.half_extent.x, -view.half_extent.y),
            ..view
        }
    }

    /// The picture's pixels under a snapped `view`, clipped to the
    /// picture; `None` when the view is off it.
    fn picture_region(&self, view: &View) -> Option<Region> {
        let Base::Picture {
            top_left,
            copy_scale: Some(ppm),
            size,
            ..
        } = &self.base
        else {
            return None;
        };
        let offset = ((view.top_left() - *top_left) * DVec2::new(*ppm, -*ppm)).round();
        let (ox, oy) = (offset.x as i64, offset.y as i64);
        let (w, h) = (i64::from(self.size.0), i64::from(self.size.1));
        let (x0, y0) = (ox.max(0), oy.max(0));
        let (x1, y1) = ((ox + w).min(i64::from(size.0)), (oy + h).min(i64::from(size.1)));
        if x1 <= x0 || y1 <= y0 {
            return None;
        }
        Some(Region {
            src: (x0 as u32, y0 as u32),
            dst: ((x0 - ox) as u32, (y0 - oy) as u32),
            size: ((x1 - x0) as u32, (y1 - y0) as u32),
            full: x1 - x0 == w && y1 - y0 == h,
        })
    }

    /// Renders one frame (the static mesh, then `dynamic`) seen through
    /// `view` and starts reading it back. Returns the previous frame's
    /// pixels (tight RGBA8 rows, top row first) if one was in flight. With
    /// a fixed view, `view` is that view.
    pub fn submit(&mut self, view: &View, dynamic: &Mesh) -> Result<Option<Vec<u8>>, SimError> {
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        queue.write_buffer(&self.pipelines.camera, 0, bytemuck::cast_slice(&camera_data(view)));
        let bytes = bytemuck::cast_slice::<Vertex, u8>(&dynamic.vertices);
        let needed = (bytes.len() as u64).max(64);
        if self.dynamic.as_ref().is_none_or(|(_, cap)| *cap < needed) {
            let cap = needed.next_power_of_two();
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame"),
                size: cap,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.dynamic = Some((buffer, cap));
        }
        let (dyn_buffer, _) = self.dynamic.as_ref().expect("allocated above");
        if !bytes.is_empty() {
            queue.write_buffer(dyn_buffer, 0, bytes);
        }
        let (width, height) = self.size;
        let mut encoder = device.create_command_encoder(&Default::default());
        let region = self.picture_region(view);
        let copies = matches!(
            self.base,
            Base::Picture {
                copy_scale: Some(_),
                ..
            }
        );
        if copies && !region.is_some_and(|r| r.full) {
            // Part of the frame is off the picture: the infield colour there.
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("clear"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.resolve_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(CLEAR),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        }
        match (&self.base, region) {
            (Base::Background(background), _) => {
                encoder.copy_texture_to_texture(
                    background.as_image_copy(),
                    self.resolve.as_image_copy(),
                    extent(width, height),
                );
            }
            (Base::Picture { texture, .. }, Some(Region { src, dst, size, .. })) => {
                encoder.copy_texture_to_texture(
                    texel_at(texture, src),
                    texel_at(&self.resolve, dst),
                    extent(size.0, size.1),
                );
            }
            _ => {}
        }
        {
            let load = match self.base {
                Base::Picture { copy_scale: None, .. } => wgpu::LoadOp::Clear(CLEAR),
                _ => wgpu::LoadOp::Load,
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.resolve_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipelines.single);
            pass.set_bind_group(0, &self.pipelines.bind_group, &[]);
            if let Base::Picture {
                quad,
                bind_group,
                copy_scale: None,
                ..
            } = &self.base
            {
                pass.set_bind_group(1, bind_group, &[]);
                pass.set_vertex_buffer(0, quad.slice(..));
                pass.draw(0..6, 0..1);
            }
            if !dynamic.vertices.is_empty() {
                pass.set_bind_group(1, &self.atlas, &[]);
                pass.set_vertex_buffer(0, dyn_buffer.slice(..bytes.len() as u64));
                pass.draw(0..dynamic.vertices.len() as u32, 0..1);
            }
        }
        let slot = self.next;
        self.next = 1 - self.next;
        encoder.copy_texture_to_buffer(
            self.resolve.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readbacks[slot].buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row_bytes(width)),
                    rows_per_image: Some(height),
                },
            },
            extent(width, height),
        );
        queue.submit([encoder.finish()]);
        let (tx, rx) = mpsc::channel();
        self.readbacks[slot]
            .buffer
            .map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
        self.readbacks[slot].done = Some(rx);
        // The other buffer holds the previous frame, if any.
        self.finish(1 - slot)
    }

    /// Waits for the readback in `slot` and returns its pixels.
    fn finish(&mut self, slot: usize) -> Result<Option<Vec<u8>>, SimError> {
        let Some(rx) = self.readbacks[slot].done.take() else {
            return Ok(None);
        };
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| SimError::Runtime(format!("GPU readback failed: {e}")))?;
        rx.recv()
            .map_err(|_| SimError::Runtime("GPU readback was dropped".into()))?
            .map_err(|e| SimError::Runtime(format!("GPU readback failed: {e}")))?;
        let buffer = &self.readbacks[slot].buffer;
        let mut pixels = self.spare.pop().unwrap_or_default();
        {
            let data = buffer
                .slice(..)
                .get_mapped_range()
                .map_err(|e| SimError::Runtime(format!("GPU readback failed: {e}")))?;
            unpad_into(&data, self.size.0, self.size.1, &mut pixels);
        }
        buffer.unmap();
        Ok(Some(pixels))
    }

    /// The last frame still in flight, if any.
    pub fn flush(&mut self) -> Result<Option<Vec<u8>>, SimError> {
        self.finish(1 - self.next)
    }
}

/// Pixel `(x, y)` of `texture`, as a copy's end.
fn texel_at(texture: &wgpu::Texture, (x, y): (u32, u32)) -> wgpu::TexelCopyTextureInfo<'_> {
    wgpu::TexelCopyTextureInfo {
        texture,
        mip_level: 0,
        origin: wgpu::Origin3d { x, y, z: 0 },
        aspect: wgpu::TextureAspect::All,
    }
}

/// Draws the static mesh through `view` (whose `pixels` is the target
/// region's size) 4× multisampled, and copies the resolved pixels into
/// `target` at pixel `origin`.
#[allow(clippy::too_many_arguments)]
fn draw_static_mesh(
    gpu: &Gpu,
    pipelines: &Pipelines,
    atlas: &wgpu::BindGroup,
    vertices: &wgpu::Buffer,
    count: u32,
    view: &View,
    target: &wgpu::Texture,
    origin: (u32, u32),
) {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let size = view.pixels;
    let msaa = texture(device, "msaa", size, SAMPLES, wgpu::TextureUsages::RENDER_ATTACHMENT);
    let resolved = texture(
        device,
        "resolved",
        size,
        1,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let (msaa_view, resolved_view) = (
        msaa.create_view(&Default::default()),
        resolved.create_view(&Default::default()),
    );
    // Written before this submission's commands run.
    queue.write_buffer(&pipelines.camera, 0, bytemuck::cast_slice(&camera_data(view)));
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("track"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &msaa_view,
                depth_slice: None,
                resolve_target: Some(&resolved_view),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(CLEAR),
                    store: wgpu::StoreOp::Discard,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipelines.msaa);
        pass.set_bind_group(0, &pipelines.bind_group, &[]);
        pass.set_bind_group(1, atlas, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.draw(0..count, 0..1);
    }
    encoder.copy_texture_to_texture(
        resolved.as_image_copy(),
        texel_at(target, origin),
        extent(size.0, size.1),
    );
    queue.submit([encoder.finish()]);
}
