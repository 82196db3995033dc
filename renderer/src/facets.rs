//! The hashed method's first pass (`facets.wgsl`): the rasteriser finds each pixel centre's first
//! lens (or the pigment layer between lenses), so the shading pass starts there instead of walking
//! the hash from the camera. Each lens draws two quads, its sphere's outline and its disk of
//! pigment layer; each fragment tests one sphere or disk and writes the hit's exact depth.

use crate::draw::{render_target, Prepass, DEPTH_FORMAT, FACET_FORMAT};
use crate::gpu::Gpu;
use crate::pipeline::{both_faces, nearest_kept};

/// The facet pass's shader: [`crate::COMMON_WGSL`], then the pass.
pub static FACETS_WGSL: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| crate::wgsl::with_common(include_str!("facets.wgsl")));

/// Vertices a lens draws: two quads of two triangles.
const VERTICES_PER_LENS: u32 = 12;

/// The compiled pass.
pub(crate) struct FacetPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

/// One view size's facet targets: each pixel's facet (read by the shading pass), the depth
/// test's target, and each pixel's test count (cleared by [`FacetTargets::clear`] before each
/// frame).
pub(crate) struct FacetTargets {
    pub facets: wgpu::TextureView,
    depth: wgpu::TextureView,
    pub tests: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    lenses: u32,
}

impl FacetTargets {
    pub fn prepass<'a>(&'a self, pass: &'a FacetPass) -> Prepass<'a> {
        Prepass {
            pipeline: &pass.pipeline,
            bind_group: &self.bind_group,
            vertices: VERTICES_PER_LENS,
            instances: self.lenses,
            target: &self.facets,
            depth: &self.depth,
        }
    }

    /// Records the zeroing of the test counts, which the pass adds to.
    pub fn clear(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.tests, 0, None);
    }
}

impl FacetPass {
    pub fn new(gpu: &Gpu) -> FacetPass {
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("facets"),
            source: wgpu::ShaderSource::Wgsl(FACETS_WGSL.as_str().into()),
        });
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let storage = |read_only| wgpu::BufferBindingType::Storage { read_only };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("facets"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, storage(true)),
                wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ..entry(2, storage(false))
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("facets"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("facets"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_facet"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            // A sphere's quad faces the camera; a pigment disk is seen from its front only, which
            // the fragment's plane test decides.
            primitive: both_faces(),
            depth_stencil: nearest_kept(),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_facet"),
                compilation_options: Default::default(),
                targets: &[Some(FACET_FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        FacetPass { pipeline, layout }
    }

    /// Targets for `width × height` frames of `lenses` lenses, with the view's uniforms.
    pub fn targets(
        &self,
        gpu: &Gpu,
        globals: &wgpu::Buffer,
        lenses: &wgpu::Buffer,
        lens_count: u32,
        width: u32,
        height: u32,
    ) -> FacetTargets {
        let texture = |format, usage| render_target(gpu, format, usage, width, height);
        let facets = texture(FACET_FORMAT, wgpu::TextureUsages::TEXTURE_BINDING);
        let depth = texture(DEPTH_FORMAT, wgpu::TextureUsages::empty());
        let tests = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facet tests"),
            size: 4 * width as u64 * height as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facets"),
            layout: &self.layout,
            entries: &[globals, lenses, &tests]
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        });
        FacetTargets {
            facets: gpu.create_view(&facets),
            depth: gpu.create_view(&depth),
            tests,
            bind_group,
            lenses: lens_count,
        }
    }
}
