//! What each frame starts from: the static mesh (the track) drawn once,
//! 4× multisampled, never per frame. With a fixed view (the overview
//! camera) it is drawn through that view into a background texture each
//! frame copies. With a moving view (follow, pack) it is drawn, tile by
//! tile, into a picture of the whole track (at most [`PICTURE_MAX_SIDE`]
//! px a side): for the follow camera at its own scale, so each frame
//! copies the picture's pixels under the view (the view snapped to whole
//! pixels); for the pack camera, whose scale changes, the picture is one
//! textured quad sampled linearly.

use super::gpu::Gpu;
use super::mesh::Mesh;
use super::pipeline::{FORMAT, Pipelines};
use super::view::View;
use glam::DVec2;
use wgpu::util::DeviceExt;

pub(super) const SAMPLES: u32 = 4;
/// Clear colour: the infield.
pub(super) const CLEAR: wgpu::Color = wgpu::Color {
    r: 0.231,
    g: 0.431,
    b: 0.227,
    a: 1.0,
};

/// Largest side of a moving view's track picture, px (the default track
/// at the follow camera's 32 px/m of a 1280 px frame: about 6,336 × 3,777
/// px, 96 MB of RGBA8).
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
        /// view, which [`super::FrameRenderer::snap`] puts on whole pixels.
        same_scale: bool,
    },
}

/// The part of the track picture a frame copies.
#[derive(Debug, Clone, Copy)]
pub(super) struct Region {
    /// Top-left in the picture, px.
    pub src: (u32, u32),
    /// Top-left in the frame, px.
    pub dst: (u32, u32),
    /// Width and height, px.
    pub size: (u32, u32),
    /// Whether it covers the whole frame.
    pub full: bool,
}

/// What each frame starts from.
pub(super) enum Base {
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

/// Draws the static mesh in `view` into a texture at a pixel origin.
type DrawStatic<'a> = dyn Fn(&View, &wgpu::Texture, (u32, u32)) + 'a;

impl Base {
    /// Draws `static_mesh` as `backdrop` says for frames of `frame` px, on
    /// a device whose textures are at most `max` px a side.
    pub(super) fn new(
        gpu: &Gpu,
        pipelines: &Pipelines,
        atlas_group: &wgpu::BindGroup,
        static_mesh: &Mesh,
        backdrop: &Backdrop,
        (width, height): (u32, u32),
        max: u32,
    ) -> Self {
        let device = &gpu.device;
        let static_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("track"),
            contents: bytemuck::cast_slice(&static_mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let static_count = static_mesh.vertices.len() as u32;
        let draw_static = |view: &View, target: &wgpu::Texture, origin: (u32, u32)| {
            draw_static_mesh(
                gpu,
                pipelines,
                atlas_group,
                &static_vertices,
                static_count,
                view,
                target,
                origin,
            );
        };
        match *backdrop {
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
            } => Self::picture(gpu, pipelines, &draw_static, bounds, px_per_m, same_scale, max),
        }
    }

    /// The whole track within `bounds` (m) drawn once by `draw_static` as
    /// a picture at `px_per_m` (less where that would pass the device's
    /// `max` texture side or [`PICTURE_MAX_SIDE`]), tile by tile, and the
    /// quad that draws it; frames copy it when `same_scale` and it is at
    /// their scale.
    fn picture(
        gpu: &Gpu,
        pipelines: &Pipelines,
        draw_static: &DrawStatic,
        (lo, hi): (DVec2, DVec2),
        px_per_m: f64,
        same_scale: bool,
        max: u32,
    ) -> Self {
        let device = &gpu.device;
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
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::COPY_SRC,
        );
        // The picture's pixels are `1/ppm` m square, row 0 at the top: it
        // covers `size / ppm` m from its top-left corner.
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

    /// `view` moved by under half a pixel so that, when frames copy the
    /// track picture, its pixels land on the frame's: the view the frame
    /// must be drawn through. Any other view is returned as it is.
    pub fn snap(&self, view: View) -> View {
        let Base::Picture {
            top_left,
            copy_scale: Some(ppm),
            ..
        } = self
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
    pub(super) fn picture_region(&self, view: &View, frame: (u32, u32)) -> Option<Region> {
        let Base::Picture {
            top_left,
            copy_scale: Some(ppm),
            size,
            ..
        } = self
        else {
            return None;
        };
        let offset = ((view.top_left() - *top_left) * DVec2::new(*ppm, -*ppm)).round();
        let (ox, oy) = (offset.x as i64, offset.y as i64);
        let (w, h) = (i64::from(frame.0), i64::from(frame.1));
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
}

pub(super) fn camera_data(view: &View) -> [f32; 4] {
    [
        view.centre.x as f32,
        view.centre.y as f32,
        view.half_extent.x as f32,
        view.half_extent.y as f32,
    ]
}

pub(super) fn extent(width: u32, height: u32) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    }
}

pub(super) fn texture(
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

/// Pixel `(x, y)` of `texture`, as a copy's end.
pub(super) fn texel_at(texture: &wgpu::Texture, (x, y): (u32, u32)) -> wgpu::TexelCopyTextureInfo<'_> {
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
