//! The offscreen render pass and the readback.
//!
//! Each frame starts from the track drawn once ([`super::backdrop`]: a
//! copy of the fixed view's background, a copy of the follow camera's
//! pixels of the whole-track picture, or that picture sampled as one quad
//! by the pack camera). The moving part is then
//! drawn single-sampled on top (its text antialiased by the atlas's
//! coverage), the frame copied into one of two readback buffers with rows
//! padded to `COPY_BYTES_PER_ROW_ALIGNMENT`, and unpadded on the way out
//! into a reused buffer. Two buffers are in flight: while frame N is
//! rendered and copied, frame N−1 is mapped and read.

use super::atlas_layout::ATLAS_SIDE;
use super::backdrop::{Backdrop, Base, CLEAR, Region, SAMPLES, camera_data, extent, texel_at, texture};
use super::gpu::{Gpu, gpu};
use super::mesh::{Mesh, Vertex};
use super::pipeline::Pipelines;
use super::text::Atlas;
use super::view::View;
use crate::error::{InputError, SimError};
use std::sync::mpsc;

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

impl Drop for FrameRenderer {
    /// A renderer dropped with frames in flight (a render stopped by a
    /// signal or an error) waits for the GPU to finish them: work left
    /// running in the driver's threads while the process exits can crash
    /// it there (a stopped render died of SIGSEGV after its message, under
    /// load, instead of exiting 130).
    fn drop(&mut self) {
        let _ = self.gpu.device.poll(wgpu::PollType::wait_indefinitely());
    }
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
        let base = Base::new(
            gpu,
            &pipelines,
            &atlas_group,
            static_mesh,
            backdrop,
            (width, height),
            max,
        );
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

    /// `view` moved by under half a pixel onto the follow camera's track
    /// picture's pixels, so frames can copy them: the view the frame must
    /// be drawn through (any other view as it is).
    pub fn snap(&self, view: View) -> View {
        self.base.snap(view)
    }

    /// Renders one frame (the static mesh, then `dynamic`) seen through
    /// `view` and starts reading it back. Returns the previous frame's
    /// pixels (tight RGBA8 rows, top row first) if one was in flight. With
    /// a fixed view, `view` is that view.
    pub fn submit(&mut self, view: &View, dynamic: &Mesh) -> Result<Option<Vec<u8>>, SimError> {
        self.gpu
            .queue
            .write_buffer(&self.pipelines.camera, 0, bytemuck::cast_slice(&camera_data(view)));
        self.upload(dynamic);
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        self.draw_base(&mut encoder, view);
        self.draw_frame(&mut encoder, dynamic);
        let slot = self.next;
        self.next = 1 - self.next;
        self.read_back(encoder, slot);
        // The other buffer holds the previous frame, if any.
        self.finish(1 - slot)
    }

    /// Puts the frame's vertices in the dynamic buffer, grown to a power of
    /// two when they do not fit.
    fn upload(&mut self, dynamic: &Mesh) {
        let bytes = bytemuck::cast_slice::<Vertex, u8>(&dynamic.vertices);
        let needed = (bytes.len() as u64).max(64);
        if self.dynamic.as_ref().is_none_or(|(_, cap)| *cap < needed) {
            let cap = needed.next_power_of_two();
            let buffer = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame"),
                size: cap,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.dynamic = Some((buffer, cap));
        }
        let (buffer, _) = self.dynamic.as_ref().expect("allocated above");
        if !bytes.is_empty() {
            self.gpu.queue.write_buffer(buffer, 0, bytes);
        }
    }

    /// A render pass into the frame's target, loading it with `load`.
    fn pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        load: wgpu::LoadOp<wgpu::Color>,
    ) -> wgpu::RenderPass<'e> {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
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
        })
    }

    /// The backdrop under the frame: the background copied whole, or the
    /// part of the picture in view (the infield colour where the frame is
    /// off the picture).
    fn draw_base(&self, encoder: &mut wgpu::CommandEncoder, view: &View) {
        let region = self.base.picture_region(view, self.size);
        let copies = matches!(
            self.base,
            Base::Picture {
                copy_scale: Some(_),
                ..
            }
        );
        if copies && !region.is_some_and(|r| r.full) {
            drop(self.pass(encoder, "clear", wgpu::LoadOp::Clear(CLEAR)));
        }
        match (&self.base, region) {
            (Base::Background(background), _) => {
                encoder.copy_texture_to_texture(
                    background.as_image_copy(),
                    self.resolve.as_image_copy(),
                    extent(self.size.0, self.size.1),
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
    }

    /// The frame's pass: a picture drawn as a quad (when not copied), then
    /// the frame's own vertices.
    fn draw_frame(&self, encoder: &mut wgpu::CommandEncoder, dynamic: &Mesh) {
        let load = match self.base {
            Base::Picture { copy_scale: None, .. } => wgpu::LoadOp::Clear(CLEAR),
            _ => wgpu::LoadOp::Load,
        };
        let mut pass = self.pass(encoder, "frame", load);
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
        if let (false, Some((buffer, _))) = (dynamic.vertices.is_empty(), &self.dynamic) {
            let bytes = std::mem::size_of_val(dynamic.vertices.as_slice()) as u64;
            pass.set_bind_group(1, &self.atlas, &[]);
            pass.set_vertex_buffer(0, buffer.slice(..bytes));
            pass.draw(0..dynamic.vertices.len() as u32, 0..1);
        }
    }

    /// Copies the frame into readback buffer `slot`, submits the work and
    /// maps the buffer when the GPU is done.
    fn read_back(&mut self, mut encoder: wgpu::CommandEncoder, slot: usize) {
        let (width, height) = self.size;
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
        self.gpu.queue.submit([encoder.finish()]);
        let (tx, rx) = mpsc::channel();
        self.readbacks[slot]
            .buffer
            .map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
        self.readbacks[slot].done = Some(rx);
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
