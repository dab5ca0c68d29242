//! The offscreen render pass and the readback.
//!
//! With a fixed view (the overview camera) the static mesh is drawn once,
//! 4× multisampled and resolved into a background texture; each frame then
//! starts as a copy of it and the moving part is drawn on top
//! single-sampled, so a frame costs a copy and a few thousand small
//! triangles instead of a full 4× MSAA pass over the track. With a moving
//! view (the follow camera) each frame is drawn whole into a 4×
//! multisampled texture resolved into a single-sample RGBA8 texture. Either
//! way the frame is copied into one of two readback buffers with rows
//! padded to `COPY_BYTES_PER_ROW_ALIGNMENT`, and unpadded on the way out
//! into a reused buffer. Two buffers are in flight: while frame N is
//! rendered and copied, frame N−1 is mapped and read.

use super::camera::View;
use super::gpu::{Gpu, gpu};
use super::mesh::{Mesh, Vertex};
use super::pipeline::{FORMAT, Pipelines};
use crate::error::{InputError, SimError};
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

/// Renders frames of one size from one static mesh.
pub struct FrameRenderer {
    gpu: &'static Gpu,
    size: (u32, u32),
    pipelines: Pipelines,
    /// The per-frame 4× MSAA target (moving views).
    msaa: Option<wgpu::TextureView>,
    /// The static mesh drawn once (a fixed view).
    background: Option<wgpu::Texture>,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
    static_vertices: wgpu::Buffer,
    static_count: u32,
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

impl FrameRenderer {
    /// A renderer for `width × height` frames whose every frame starts with
    /// `static_mesh`; `fixed_view`, when every frame is seen through that
    /// one view, lets the static mesh be drawn once.
    pub fn new(width: u32, height: u32, static_mesh: &Mesh, fixed_view: Option<&View>) -> Result<Self, SimError> {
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
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage,
                view_formats: &[],
            })
        };
        let msaa = texture("msaa", SAMPLES, wgpu::TextureUsages::RENDER_ATTACHMENT).create_view(&Default::default());
        let resolve = texture(
            "resolve",
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
        );
        let resolve_view = resolve.create_view(&Default::default());
        let static_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("track"),
            contents: bytemuck::cast_slice(&static_mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let readback = || Readback {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: u64::from(padded_row_bytes(width)) * u64::from(height),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            done: None,
        };
        let mut renderer = Self {
            gpu,
            size: (width, height),
            pipelines,
            msaa: Some(msaa),
            background: None,
            resolve,
            resolve_view,
            static_vertices,
            static_count: static_mesh.vertices.len() as u32,
            dynamic: None,
            readbacks: [readback(), readback()],
            next: 0,
            spare: Vec::new(),
        };
        if let Some(view) = fixed_view {
            let background = texture(
                "background",
                1,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            );
            renderer.draw_background(view, &background);
            // The MSAA target is not needed again.
            renderer.msaa = None;
            renderer.background = Some(background);
        }
        Ok(renderer)
    }

    /// Draws the static mesh through `view` into `target`, 4× MSAA.
    fn draw_background(&self, view: &View, target: &wgpu::Texture) {
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        queue.write_buffer(&self.pipelines.camera, 0, bytemuck::cast_slice(&camera_data(view)));
        let target_view = target.create_view(&Default::default());
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("background"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: self.msaa.as_ref().expect("created with the renderer"),
                    depth_slice: None,
                    resolve_target: Some(&target_view),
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
            pass.set_pipeline(&self.pipelines.msaa);
            pass.set_bind_group(0, &self.pipelines.bind_group, &[]);
            pass.set_vertex_buffer(0, self.static_vertices.slice(..));
            pass.draw(0..self.static_count, 0..1);
        }
        queue.submit([encoder.finish()]);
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
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let mut encoder = device.create_command_encoder(&Default::default());
        if let Some(background) = &self.background {
            encoder.copy_texture_to_texture(background.as_image_copy(), self.resolve.as_image_copy(), extent);
        }
        {
            // A fixed view: onto the background, single-sampled; else the
            // whole frame, 4× MSAA resolved.
            let (target, resolve_target, load, store, pipeline) = match &self.msaa {
                Some(msaa) if self.background.is_none() => (
                    msaa,
                    Some(&self.resolve_view),
                    wgpu::LoadOp::Clear(CLEAR),
                    wgpu::StoreOp::Discard,
                    &self.pipelines.msaa,
                ),
                _ => (
                    &self.resolve_view,
                    None,
                    if self.background.is_some() {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(CLEAR)
                    },
                    wgpu::StoreOp::Store,
                    &self.pipelines.single,
                ),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target,
                    ops: wgpu::Operations { load, store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.pipelines.bind_group, &[]);
            if self.background.is_none() {
                pass.set_vertex_buffer(0, self.static_vertices.slice(..));
                pass.draw(0..self.static_count, 0..1);
            }
            if !dynamic.vertices.is_empty() {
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
            extent,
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
