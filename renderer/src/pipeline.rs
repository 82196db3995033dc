//! The pipeline shape every method shares: its bind-group layout entries, the environment texture,
//! buffers, and a method's pipelines compiled once for each set of stages.

use crate::draw::{DEPTH_FORMAT, INFO_FORMAT};
use crate::gpu::Gpu;
use crate::quality::Stages;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

pub(crate) fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

pub(crate) fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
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

/// A texture the fragment shader reads.
pub(crate) fn texture_entry(
    binding: u32,
    sample_type: wgpu::TextureSampleType,
    view_dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension,
            multisampled: false,
        },
        count: None,
    }
}

/// Bind group layout entries of the environment map (bindings 8 and 9 in every method).
pub(crate) fn environment_entries() -> [wgpu::BindGroupLayoutEntry; 2] {
    [
        texture_entry(
            8,
            wgpu::TextureSampleType::Float { filterable: true },
            wgpu::TextureViewDimension::D2,
        ),
        wgpu::BindGroupLayoutEntry {
            binding: 9,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
    ]
}

/// The environment map on the GPU: its texture view and sampler, and the image they hold (the
/// optics' map, or one white texel), so that a renderer keeping its bind group knows when the
/// optics name another map.
pub(crate) struct Environment {
    view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    map: Option<Arc<image::RgbaImage>>,
}

impl Environment {
    /// Uploads `map` (sRGB, so samples are linear), or one white texel.
    pub fn new(gpu: &Gpu, map: Option<&Arc<image::RgbaImage>>) -> Environment {
        let white = image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4]));
        let img = map.map_or(&white, |m| m.as_ref());
        let texture = gpu.create_texture_with_data(
            &wgpu::TextureDescriptor {
                label: Some("environment"),
                size: wgpu::Extent3d {
                    width: img.width(),
                    height: img.height(),
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8UnormSrgb,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            img.as_raw(),
        );
        let sampler = gpu.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("environment"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Environment {
            view: gpu.create_view(&texture),
            sampler,
            map: map.cloned(),
        }
    }

    /// Whether this is `map` (the same image, not only equal pixels).
    pub fn holds(&self, map: Option<&Arc<image::RgbaImage>>) -> bool {
        match (&self.map, map) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        }
    }
}

/// A bind group of `buffers` at bindings 0, 1, ..., then `textures` at the next bindings, then
/// `more` buffers after them, the environment map at 8 and 9, as every method's layout has them,
/// `after` buffers from binding 10 on and the `last` textures after those.
#[allow(clippy::too_many_arguments)]
pub(crate) fn bind_group(
    gpu: &Gpu,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    buffers: &[&wgpu::Buffer],
    textures: &[&wgpu::TextureView],
    more: &[&wgpu::Buffer],
    after: &[&wgpu::Buffer],
    last: &[&wgpu::TextureView],
    environment: &Environment,
) -> wgpu::BindGroup {
    let mut entries: Vec<wgpu::BindGroupEntry<'_>> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    entries.extend(
        textures
            .iter()
            .enumerate()
            .map(|(i, view)| wgpu::BindGroupEntry {
                binding: (buffers.len() + i) as u32,
                resource: wgpu::BindingResource::TextureView(view),
            }),
    );
    entries.extend(more.iter().enumerate().map(|(i, b)| wgpu::BindGroupEntry {
        binding: (buffers.len() + textures.len() + i) as u32,
        resource: b.as_entire_binding(),
    }));
    entries.push(wgpu::BindGroupEntry {
        binding: 8,
        resource: wgpu::BindingResource::TextureView(&environment.view),
    });
    entries.push(wgpu::BindGroupEntry {
        binding: 9,
        resource: wgpu::BindingResource::Sampler(&environment.sampler),
    });
    entries.extend(after.iter().enumerate().map(|(i, b)| wgpu::BindGroupEntry {
        binding: 10 + i as u32,
        resource: b.as_entire_binding(),
    }));
    entries.extend(
        last.iter()
            .enumerate()
            .map(|(i, view)| wgpu::BindGroupEntry {
                binding: 10 + (after.len() + i) as u32,
                resource: wgpu::BindingResource::TextureView(view),
            }),
    );
    gpu.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// A buffer holding `bytes` (16 zero bytes when empty: an empty buffer cannot be bound).
pub(crate) fn buffer(
    gpu: &Gpu,
    label: &str,
    bytes: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    // Written through the queue, not mapped at creation: on a lost device that is an error the
    // render's scope catches, where a mapping would panic.
    let mut contents = if bytes.is_empty() {
        vec![0u8; 16]
    } else {
        bytes.to_vec()
    };
    contents.resize(
        contents
            .len()
            .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT as usize),
        0,
    );
    let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: contents.len() as u64,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    gpu.queue.write_buffer(&buffer, 0, &contents);
    buffer
}

/// Triangles drawn whichever way they face.
pub(crate) fn both_faces() -> wgpu::PrimitiveState {
    wgpu::PrimitiveState {
        cull_mode: None,
        ..Default::default()
    }
}

/// A depth test that keeps the nearest fragment.
pub(crate) fn nearest_kept() -> Option<wgpu::DepthStencilState> {
    Some(wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(true),
        // Reversed depth (`project` in common.wgsl): the nearer is the greater.
        depth_compare: Some(wgpu::CompareFunction::Greater),
        stencil: Default::default(),
        bias: Default::default(),
    })
}

/// A method's pipelines: one shader drawing triangles from its vertex buffers into the colour and
/// info targets, with one bind group layout, compiled once for each set of [`Stages`] and colour
/// target format it is drawn with (a preset changed in the viewer compiles once; a host's
/// swapchain may be BGRA). The entry points are `vs_main` and `fs_main`.
pub(crate) struct Pipelines {
    label: &'static str,
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    bind_group_layout: wgpu::BindGroupLayout,
    vertex_buffers: Vec<wgpu::VertexBufferLayout<'static>>,
    compiled: Mutex<HashMap<(Stages, wgpu::TextureFormat), wgpu::RenderPipeline>>,
}

impl Pipelines {
    pub fn new(
        gpu: &Gpu,
        label: &'static str,
        source: &'static str,
        entries: &[wgpu::BindGroupLayoutEntry],
        vertex_buffers: Vec<wgpu::VertexBufferLayout<'static>>,
    ) -> Pipelines {
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries,
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        Pipelines {
            label,
            shader,
            layout,
            bind_group_layout,
            vertex_buffers,
            compiled: Mutex::default(),
        }
    }

    pub fn bind_group_layout(&self) -> &wgpu::BindGroupLayout {
        &self.bind_group_layout
    }

    /// The pipeline compiled for `stages`, drawing colour into `format` (compiled now if it was
    /// not yet).
    pub fn get(
        &self,
        gpu: &Gpu,
        stages: &Stages,
        format: wgpu::TextureFormat,
    ) -> wgpu::RenderPipeline {
        let mut compiled = self.compiled.lock().unwrap_or_else(|e| e.into_inner());
        compiled
            .entry((*stages, format))
            .or_insert_with(|| self.compile(gpu, stages, format))
            .clone()
    }

    fn compile(
        &self,
        gpu: &Gpu,
        stages: &Stages,
        format: wgpu::TextureFormat,
    ) -> wgpu::RenderPipeline {
        let constants = stages.constants();
        let options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let buffers: Vec<Option<wgpu::VertexBufferLayout<'_>>> =
            self.vertex_buffers.iter().cloned().map(Some).collect();
        gpu.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(self.label),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module: &self.shader,
                    entry_point: Some("vs_main"),
                    compilation_options: options.clone(),
                    buffers: &buffers,
                },
                // The proxy may be seen from inside or behind: every fragment traces its own ray.
                primitive: both_faces(),
                depth_stencil: nearest_kept(),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &self.shader,
                    entry_point: Some("fs_main"),
                    compilation_options: options,
                    targets: &[Some(format.into()), Some(INFO_FORMAT.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}
