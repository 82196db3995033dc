//! The hashed method: the layout's sections uploaded as they are, the eye's proxy rasterised, and
//! `hashed.wgsl` tracing each pixel through the hash.

use crate::camera::Camera;
use crate::gpu::{Gpu, RenderError};
use crate::optics::Optics;
use crate::raw::GlobalsRaw;
use placement::{LensLayout, Section};
use wgpu::util::DeviceExt;

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const INFO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Uint;

/// The hashed method's shader: the shared optics, then the method.
pub const HASHED_WGSL: &str = concat!(include_str!("common.wgsl"), include_str!("hashed.wgsl"));

/// `lens_ids` value of a pixel whose ray entered no lens.
pub const NO_LENS: u32 = u32::MAX;

/// A rendered image, rows top to bottom.
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// sRGB-encoded RGBA8.
    pub rgba: Vec<u8>,
    /// Per pixel: the first lens its camera ray entered, or [`NO_LENS`] (also off the eye).
    pub lens_ids: Vec<u32>,
    /// Per pixel: ray–sphere tests the shader made (0 off the eye).
    pub tests: Vec<u32>,
    /// Wall time from submitting the frame to the GPU going idle.
    pub gpu_seconds: f64,
}

impl Frame {
    pub fn to_image(&self) -> image::RgbaImage {
        image::RgbaImage::from_raw(self.width, self.height, self.rgba.clone())
            .expect("sized to width x height")
    }
}

/// The compiled pipeline; build once, render many layouts and views.
pub struct HashedRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl HashedRenderer {
    pub fn new(gpu: &Gpu) -> HashedRenderer {
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("hashed"),
            source: wgpu::ShaderSource::Wgsl(HASHED_WGSL.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("hashed"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage_entry(1),
                storage_entry(2),
                storage_entry(3),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("hashed"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        // Positions and normals are separate sections of the layout, so separate vertex buffers.
        const POSITION: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
        const NORMAL: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x3];
        let vec3 = |attributes: &'static [wgpu::VertexAttribute]| wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes,
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("hashed"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(vec3(&POSITION)), Some(vec3(&NORMAL))],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(COLOR_FORMAT.into()), Some(INFO_FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        HashedRenderer { pipeline, layout }
    }

    /// Renders `layout` from `camera` into a `width × height` frame. `path` names the layout in errors.
    pub fn render(
        &self,
        gpu: &Gpu,
        layout: &LensLayout,
        path: &str,
        camera: &Camera,
        optics: &Optics,
        width: u32,
        height: u32,
    ) -> Result<Frame, RenderError> {
        let device = &gpu.device;
        let limit = gpu.limits.max_storage_buffer_binding_size as u64;
        for section in [Section::Lenses, Section::HashSlots, Section::HashIds] {
            let size = layout.section_bytes(section).len() as u64;
            if size > limit {
                return Err(RenderError::TooLarge {
                    path: path.into(),
                    section: section.name(),
                    size,
                    limit,
                });
            }
        }
        // Empty sections still need a buffer to bind.
        let buffer = |section: Section, usage: wgpu::BufferUsages| {
            let bytes = layout.section_bytes(section);
            let padded;
            let contents = if bytes.is_empty() {
                padded = [0u8; 16];
                &padded[..]
            } else {
                bytes
            };
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(section.name()),
                contents,
                usage,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        let (lenses, slots, ids) = (
            buffer(Section::Lenses, storage),
            buffer(Section::HashSlots, storage),
            buffer(Section::HashIds, storage),
        );
        let positions = buffer(Section::Positions, wgpu::BufferUsages::VERTEX);
        let normals = buffer(Section::Normals, wgpu::BufferUsages::VERTEX);
        let indices = buffer(Section::Indices, wgpu::BufferUsages::INDEX);
        let globals = globals(layout, camera, optics, width, height);
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("globals"),
            contents: bytemuck::bytes_of(&globals),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("hashed"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: lenses.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: slots.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: ids.as_entire_binding(),
                },
            ],
        });
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let target = |format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = target(
            COLOR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let info = target(
            INFO_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = target(DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT);
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (color_view, info_view, depth_view) = (view(&color), view(&info), view(&depth));
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let [r, g, b] = optics.background.map(f64::from);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("hashed"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &color_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &info_view,
                        depth_slice: None,
                        resolve_target: None,
                        // Integer targets clear to exact values: no lens, no tests.
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: NO_LENS as f64,
                                g: 0.0,
                                b: 0.0,
                                a: 0.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.set_vertex_buffer(0, positions.slice(..));
            pass.set_vertex_buffer(1, normals.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..3 * layout.mesh.indices.len() as u32, 0, 0..1);
        }
        let color_rows = Readback::new(device, &mut encoder, &color, 4, extent);
        let info_rows = Readback::new(device, &mut encoder, &info, 8, extent);
        let start = std::time::Instant::now();
        gpu.queue.submit([encoder.finish()]);
        let rgba = color_rows.read(device)?;
        let gpu_seconds = start.elapsed().as_secs_f64();
        let info: Vec<u32> = bytemuck::pod_collect_to_vec(&info_rows.read(device)?);
        let (lens_ids, tests) = info.chunks_exact(2).map(|p| (p[0], p[1])).unzip();
        Ok(Frame {
            width,
            height,
            rgba,
            lens_ids,
            tests,
            gpu_seconds,
        })
    }
}

/// A texture copied into a mappable buffer (rows padded to wgpu's alignment).
struct Readback {
    buffer: wgpu::Buffer,
    row: u32,
    unpadded: u32,
    height: u32,
}

impl Readback {
    fn new(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        texel: u32,
        extent: wgpu::Extent3d,
    ) -> Readback {
        let unpadded = texel * extent.width;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let row = unpadded.div_ceil(align) * align;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: row as u64 * extent.height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(extent.height),
                },
            },
            extent,
        );
        Readback {
            buffer,
            row,
            unpadded,
            height: extent.height,
        }
    }

    /// Waits for the GPU and returns the rows without their padding.
    fn read(self, device: &wgpu::Device) -> Result<Vec<u8>, RenderError> {
        let gpu_error = |e: &dyn std::fmt::Display| RenderError::Gpu(e.to_string());
        let (tx, rx) = std::sync::mpsc::channel();
        self.buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
        let wait = wgpu::PollType::Wait {
            submission_index: None,
            timeout: None,
        };
        device.poll(wait).map_err(|e| gpu_error(&e))?;
        rx.recv()
            .map_err(|e| gpu_error(&e))?
            .map_err(|e| gpu_error(&e))?;
        let mapped = self
            .buffer
            .slice(..)
            .get_mapped_range()
            .map_err(|e| gpu_error(&e))?;
        let mut out = Vec::with_capacity((self.unpadded * self.height) as usize);
        for y in 0..self.height as usize {
            let at = y * self.row as usize;
            out.extend_from_slice(&mapped[at..at + self.unpadded as usize]);
        }
        Ok(out)
    }
}

/// The uniform block for one view, with the camera relative to the layout origin for f32 precision.
pub fn globals(
    layout: &LensLayout,
    camera: &Camera,
    optics: &Optics,
    width: u32,
    height: u32,
) -> GlobalsRaw {
    let (right, up, forward) = camera.basis();
    let f = |v: glam::DVec3| v.as_vec3().to_array();
    GlobalsRaw {
        eye: f(camera.from - layout.origin),
        tan_half_fov: (0.5 * camera.fov.to_radians()).tan() as f32,
        forward: f(forward),
        aspect: width as f32 / height as f32,
        right: f(right),
        width: width as f32,
        up: f(up),
        height: height as f32,
        pigment: optics.pigment,
        ior: optics.ior as f32,
        environment: optics.environment,
        rhabdom: optics.rhabdom as f32,
        rhabdom_color: optics.rhabdom_color,
        depth: optics.depth_in_radii() as f32,
        max_events: optics.max_events.max(1),
        proxy_offset: layout.lenses.iter().map(|l| l.radius).fold(0.0, f32::max),
        fresnel: optics.fresnel as u32,
        _pad: 0,
        grid: layout.hash.grid,
    }
}
