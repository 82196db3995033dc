//! The hashed method's first pass (`facets.wgsl`): the rasteriser finds each pixel centre's first
//! lens (or the pigment layer between lenses), so the shading pass starts there instead of walking
//! the hash from the camera. Each lens draws two triangles, its sphere's outline (or its facet
//! lens's prism) and, in a second draw after every lens's first, its disk of pigment layer; each
//! fragment tests one sphere or disk.

use crate::draw::{render_target, Prepass, DEPTH_FORMAT, FACET_FORMAT};
use crate::gpu::Gpu;
use crate::pipeline::{both_faces, nearest_kept};
use crate::upload::UploadedLayout;

/// The facet pass's shader: [`crate::COMMON_WGSL`], then the pass.
pub static FACETS_WGSL: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| crate::wgsl::with_common(include_str!("facets.wgsl")));

/// Vertices a lens draws in each of the two draws of a layer: a triangle around its sphere's
/// outline, then one around its disk.
const VERTICES_PER_LENS: u32 = 3;

/// Vertices a facet lens's prism over its facet takes with polygons of up to `k` vertices (two
/// fans of `k − 2` triangles and `k` side quads).
fn facet_lens_vertices(k: u32) -> u32 {
    3 * (4 * k.max(3) - 4)
}

/// The disk tests' target: one 16-bit float a pixel, each disk fragment kept adding 1 by blending
/// (exact to 2048 tests a pixel, then adding nothing).
pub(crate) const DISK_TESTS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

/// The compiled pass: for spheres, for facet lenses, and for the pigment disks of each (a facet
/// lens's layer lies at its back focal plane, a sphere's `depth` radii down: `layer_depth`).
pub(crate) struct FacetPass {
    pipeline: wgpu::RenderPipeline,
    disks: wgpu::RenderPipeline,
    facet_lens: wgpu::RenderPipeline,
    facet_lens_disks: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

/// One view size's facet targets: each pixel's facet at each of its first `layers` samples, a
/// layer a sample (read by the shading pass), the depth test's target (shared by the layers, drawn
/// one after another), and each pixel's test count (cleared by [`FacetTargets::clear`] before
/// each frame).
pub(crate) struct FacetTargets {
    pub facets: wgpu::TextureView,
    /// Each layer's view, drawn into.
    layer_views: Vec<wgpu::TextureView>,
    depth: wgpu::TextureView,
    pub tests: wgpu::Buffer,
    /// Per pixel, the pigment disks' tests over every layer ([`DISK_TESTS_FORMAT`]).
    pub disk_tests: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
    lenses: u32,
    /// The most vertices any lens's facet polygon has.
    facet_vertices: u32,
}

impl FacetTargets {
    /// The pass for spheres into `layers` (within those made), or with `facet_lens` for facet
    /// lenses (into the first).
    pub fn prepass<'a>(
        &'a self,
        pass: &'a FacetPass,
        facet_lens: bool,
        layers: std::ops::Range<u32>,
    ) -> Prepass<'a> {
        let end = layers.end.clamp(1, self.layers());
        let start = layers.start.min(end - 1);
        // Every lens's vertices once a layer (a draw of many vertices each: llvmpipe pays for
        // every instance, and 20,000 lenses drawn as instances took a layer 27 ms at 512 x 512);
        // a facet lens's instance is its lens.
        let all = VERTICES_PER_LENS * self.lenses;
        Prepass {
            draw: if facet_lens {
                (
                    &pass.facet_lens,
                    facet_lens_vertices(self.facet_vertices),
                    self.lenses,
                )
            } else {
                (&pass.pipeline, all, 1)
            },
            disks: (
                if facet_lens {
                    &pass.facet_lens_disks
                } else {
                    &pass.disks
                },
                all,
            ),
            disk_tests: &self.disk_tests,
            bind_group: &self.bind_group,
            first: start,
            targets: &self.layer_views[start as usize..end as usize],
            depth: &self.depth,
        }
    }

    /// The layers made.
    pub fn layers(&self) -> u32 {
        self.layer_views.len() as u32
    }

    /// Records the zeroing of the test counts, which the pass adds to.
    pub fn clear(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.clear_buffer(&self.tests, 0, None);
    }
}

/// What a pipeline of the pass draws.
#[derive(Clone, Copy, PartialEq)]
enum Part {
    Spheres,
    FacetLenses,
    /// The pigment disks, after the spheres or (`facet_lens`) the facet lenses.
    Disks {
        facet_lens: bool,
    },
}

/// A target's value plus the fragment's.
const ADD: wgpu::BlendComponent = wgpu::BlendComponent {
    src_factor: wgpu::BlendFactor::One,
    dst_factor: wgpu::BlendFactor::One,
    operation: wgpu::BlendOperation::Add,
};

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
                entry(10, storage(true)),
                entry(11, storage(true)),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("facets"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let compile = |part: Part| {
            let facet_lens = matches!(part, Part::FacetLenses | Part::Disks { facet_lens: true });
            let constants = [("FACET_LENS", if facet_lens { 1.0 } else { 0.0 })];
            let options = wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            };
            // A sphere's triangle faces the camera; a pigment disk is seen from either side (the
            // layer is opaque: behind an open eye the camera sees its back). A prism is convex
            // and wound outward: its faces toward the camera cover it once (culling the rest
            // took the pass from 175 to 115 ms on the default eye at 1024² on llvmpipe; the
            // image is the same).
            let primitive = if part == Part::FacetLenses {
                wgpu::PrimitiveState {
                    cull_mode: Some(wgpu::Face::Back),
                    ..Default::default()
                }
            } else {
                both_faces()
            };
            let facet = Some(FACET_FORMAT.into());
            let (vertex, fragment, targets) = match part {
                Part::Spheres => ("vs_facet", "fs_facet", vec![facet]),
                Part::FacetLenses => ("vs_facet_lens", "fs_facet", vec![facet]),
                Part::Disks { .. } => (
                    "vs_disk",
                    "fs_disk",
                    vec![
                        facet,
                        Some(wgpu::ColorTargetState {
                            format: DISK_TESTS_FORMAT,
                            blend: Some(wgpu::BlendState {
                                color: ADD,
                                alpha: ADD,
                            }),
                            write_mask: wgpu::ColorWrites::RED,
                        }),
                    ],
                ),
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("facets"),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vertex),
                    compilation_options: options.clone(),
                    buffers: &[],
                },
                primitive,
                depth_stencil: nearest_kept(),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fragment),
                    compilation_options: options,
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        FacetPass {
            pipeline: compile(Part::Spheres),
            disks: compile(Part::Disks { facet_lens: false }),
            facet_lens: compile(Part::FacetLenses),
            facet_lens_disks: compile(Part::Disks { facet_lens: true }),
            layout,
        }
    }

    /// Targets for `width × height` frames of `uploaded`'s lenses with `layers` layers, with the
    /// view's uniforms.
    pub fn targets(
        &self,
        gpu: &Gpu,
        globals: &wgpu::Buffer,
        uploaded: &UploadedLayout,
        width: u32,
        height: u32,
        layers: u32,
    ) -> FacetTargets {
        let layers = layers.max(1);
        let facets = gpu.create_texture(&wgpu::TextureDescriptor {
            label: Some("facets"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FACET_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let view = |dimension, base_array_layer, array_layer_count| {
            gpu.create_view_with(
                &facets,
                &wgpu::TextureViewDescriptor {
                    dimension: Some(dimension),
                    base_array_layer,
                    array_layer_count: Some(array_layer_count),
                    ..Default::default()
                },
            )
        };
        let layer_views = (0..layers)
            .map(|layer| view(wgpu::TextureViewDimension::D2, layer, 1))
            .collect();
        let depth = render_target(
            gpu,
            DEPTH_FORMAT,
            wgpu::TextureUsages::empty(),
            width,
            height,
        );
        let disk_tests = render_target(
            gpu,
            DISK_TESTS_FORMAT,
            wgpu::TextureUsages::TEXTURE_BINDING,
            width,
            height,
        );
        let tests = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facet tests"),
            size: 4 * width as u64 * height as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let u = uploaded;
        let bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facets"),
            layout: &self.layout,
            entries: &[
                (0, globals),
                (1, &u.lenses),
                (2, &tests),
                (10, &u.facet_ranges),
                (11, &u.facet_vertices),
            ]
            .map(|(binding, b)| wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            }),
        });
        FacetTargets {
            facets: view(wgpu::TextureViewDimension::D2Array, 0, layers),
            layer_views,
            depth: gpu.create_view(&depth),
            tests,
            disk_tests: gpu.create_view(&disk_tests),
            bind_group,
            lenses: u.lens_count,
            facet_vertices: u.max_facet_vertices,
        }
    }
}
