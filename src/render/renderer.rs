//! The offscreen render pass and the readback.
//!
//! Each frame is drawn into a 4× multisampled texture resolved into a
//! single-sample RGBA8 texture (antialiased edges), copied into one of two
//! readback buffers with rows padded to `COPY_BYTES_PER_ROW_ALIGNMENT`, and
//! unpadded on the way out. Two buffers are in flight: while frame N is
//! rendered and copied, frame N−1 is mapped and read.

use super::camera::View;
use super::gpu::{Gpu, gpu};
use super::mesh::{Mesh, Vertex};
use crate::error::{InputError, SimError};
use std::sync::mpsc;
use wgpu::util::DeviceExt;

const SHADER: &str = include_str!("../../shaders/shapes.wgsl");
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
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
    let (row, stride) = (width as usize * 4, padded_row_bytes(width) as usize);
    let mut out = Vec::with_capacity(row * height as usize);
    for y in 0..height as usize {
        out.extend_from_slice(&padded[y * stride..y * stride + row]);
    }
    out
}

struct Readback {
    buffer: wgpu::Buffer,
    done: Option<mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>>,
}

/// Renders frames of one size from one static mesh.
pub struct FrameRenderer {
    gpu: &'static Gpu,
    size: (u32, u32),
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    camera: wgpu::Buffer,
    msaa: wgpu::TextureView,
    resolve: wgpu::Texture,
    resolve_view: wgpu::TextureView,
    static_vertices: wgpu::Buffer,
    static_count: u32,
    dynamic: Option<(wgpu::Buffer, u64)>,
    readbacks: [Readback; 2],
    next: usize,
}

impl FrameRenderer {
    /// A renderer for `width × height` frames whose every frame starts with
    /// `static_mesh`.
    pub fn new(width: u32, height: u32, static_mesh: &Mesh) -> Result<Self, SimError> {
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
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shapes.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let camera = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shapes"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4],
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shapes"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(vertex_layout)],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState {
                count: SAMPLES,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: FORMAT,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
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
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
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
        Ok(Self {
            gpu,
            size: (width, height),
            pipeline,
            bind_group,
            camera,
            msaa,
            resolve,
            resolve_view,
            static_vertices,
            static_count: static_mesh.vertices.len() as u32,
            dynamic: None,
            readbacks: [readback(), readback()],
            next: 0,
        })
    }

    /// The adapter in use, for messages.
    pub fn adapter(&self) -> &str {
        &self.gpu.adapter_info
    }

    /// Renders one frame (the static mesh, then `dynamic`) seen through
    /// `view` and starts reading it back. Returns the previous frame's
    /// pixels (tight RGBA8 rows, top row first) if one was in flight.
    pub fn submit(&mut self, view: &View, dynamic: &Mesh) -> Result<Option<Vec<u8>>, SimError> {
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        let cam = [
            view.centre.x as f32,
            view.centre.y as f32,
            view.half_extent.x as f32,
            view.half_extent.y as f32,
        ];
        queue.write_buffer(&self.camera, 0, bytemuck::cast_slice(&cam));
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
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.msaa,
                    depth_slice: None,
                    resolve_target: Some(&self.resolve_view),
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
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_vertex_buffer(0, self.static_vertices.slice(..));
            pass.draw(0..self.static_count, 0..1);
            if !dynamic.vertices.is_empty() {
                pass.set_vertex_buffer(0, dyn_buffer.slice(..bytes.len() as u64));
                pass.draw(0..dynamic.vertices.len() as u32, 0..1);
            }
        }
        let slot = self.next;
        self.next = 1 - self.next;
        let (width, height) = self.size;
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.resolve,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readbacks[slot].buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row_bytes(width)),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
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
        let pixels = {
            let data = buffer
                .slice(..)
                .get_mapped_range()
                .map_err(|e| SimError::Runtime(format!("GPU readback failed: {e}")))?;
            unpad_rows(&data, self.size.0, self.size.1)
        };
        buffer.unmap();
        Ok(Some(pixels))
    }

    /// The last frame still in flight, if any.
    pub fn flush(&mut self) -> Result<Option<Vec<u8>>, SimError> {
        self.finish(1 - self.next)
    }
}
