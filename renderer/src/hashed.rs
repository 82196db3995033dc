//! The hashed method: the layout's sections uploaded as they are, the eye's proxy rasterised, and
//! `hashed.wgsl` tracing each pixel through the baked hash.

use crate::camera::Camera;
use crate::draw::{check_image_size, COLOR_FORMAT};
use crate::eye_renderer::Bound;
use crate::facets::FacetPass;
use crate::frame::Frame;
use crate::gpu::{Gpu, RenderError};
use crate::optics::Optics;
use crate::pipeline::{
    environment_entries, storage_entry, texture_entry, uniform_entry, Pipelines,
};
use crate::quality::Quality;
use crate::raw::GlobalsRaw;
use crate::upload::UploadedLayout;
use placement::LensLayout;

/// The hashed method's shader: [`crate::COMMON_WGSL`], then the method.
pub static HASHED_WGSL: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| crate::wgsl::with_common(include_str!("hashed.wgsl")));

/// The most lenses one hash cell may list: each ray tests every lens of every cell it walks, so a
/// layout with lenses piled on one spot would stall the GPU (a real one resets the device).
/// Baked layouts list at most a few dozen.
pub const MAX_CELL_LENSES: u32 = 1024;

/// The method's pipelines; build once, render many layouts and views.
pub struct HashedRenderer {
    facets: FacetPass,
    pipelines: Pipelines,
}

impl HashedRenderer {
    pub fn new(gpu: &Gpu) -> HashedRenderer {
        // Positions and normals are separate sections of the layout, so separate vertex buffers.
        const POSITION: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x3];
        const NORMAL: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![1 => Float32x3];
        let vec3 = |attributes: &'static [wgpu::VertexAttribute]| wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes,
        };
        let entries = [
            uniform_entry(0),
            storage_entry(1),
            storage_entry(2),
            storage_entry(3),
            storage_entry(4),
            storage_entry(5),
            texture_entry(
                6,
                wgpu::TextureSampleType::Uint,
                wgpu::TextureViewDimension::D2Array,
            ),
            storage_entry(7),
            environment_entries()[0],
            environment_entries()[1],
            storage_entry(10),
            storage_entry(11),
            // The facet pass's disk tests.
            texture_entry(
                12,
                wgpu::TextureSampleType::Float { filterable: false },
                wgpu::TextureViewDimension::D2,
            ),
        ];
        HashedRenderer {
            facets: FacetPass::new(gpu),
            pipelines: Pipelines::new(
                gpu,
                "hashed",
                HASHED_WGSL.as_str(),
                &entries,
                vec![vec3(&POSITION), vec3(&NORMAL)],
            ),
        }
    }

    /// Renders `layout` from `camera` into a `width × height` frame. `path` names the layout in errors.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &self,
        gpu: &Gpu,
        layout: &LensLayout,
        path: &str,
        camera: &Camera,
        optics: &Optics,
        quality: &Quality,
        width: u32,
        height: u32,
    ) -> Result<Frame, RenderError> {
        let uploaded = gpu.scoped(|| UploadedLayout::new(gpu, layout, path))?;
        let view = View {
            camera,
            optics,
            quality,
            width,
            height,
        };
        self.render_uploaded(gpu, &uploaded, &view)
    }

    /// Renders a layout uploaded once (for many views), into targets made for this frame: for a
    /// frame now and then. A window or benchmark drawing frame after frame keeps an
    /// [`crate::EyeRenderer`], which makes its targets once.
    pub fn render_uploaded(
        &self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
    ) -> Result<Frame, RenderError> {
        // Before any target is made: an image too large is refused as such, not as a GPU error.
        check_image_size(gpu, view.width, view.height)?;
        gpu.scoped(|| {
            let mut bound = Bound::new(gpu, self, uploaded, view);
            bound.prepare(gpu, self, view, COLOR_FORMAT);
            bound.render(gpu, self)
        })
    }

    pub(crate) fn facet_pass(&self) -> &FacetPass {
        &self.facets
    }

    pub(crate) fn pipelines(&self) -> &Pipelines {
        &self.pipelines
    }
}

/// One view of a layout: camera, optics, quality and image size.
pub struct View<'a> {
    pub camera: &'a Camera,
    pub optics: &'a Optics,
    pub quality: &'a Quality,
    pub width: u32,
    pub height: u32,
}

/// What the uniforms need from a layout: where it sits and its hash grid, not its sections.
#[derive(Clone, Copy, Debug)]
pub struct LayoutFrame {
    pub origin: glam::DVec3,
    pub grid: placement::GridRaw,
    pub max_radius: f32,
}

impl LayoutFrame {
    pub fn of(layout: &LensLayout) -> LayoutFrame {
        LayoutFrame {
            origin: layout.origin(),
            grid: layout.hash().grid,
            max_radius: layout.lenses().iter().map(|l| l.radius).fold(0.0, f32::max),
        }
    }
}

/// A triangle covering the whole image just beyond the near end of the view's depth range (as
/// [`globals`] sets it), relative to the layout origin.
pub(crate) fn screen_triangle(
    layout: &LayoutFrame,
    camera: &Camera,
    width: u32,
    height: u32,
) -> [[f32; 3]; 3] {
    let g = globals(
        layout,
        camera,
        &Optics::DEFAULT,
        &Quality::DEFAULT,
        width,
        height,
    );
    let (right, up, forward) = camera.basis();
    let z = g.near as f64 * (1.0 + 1e-3);
    let (x, y) = (
        z * g.tan_half_fov as f64 * g.aspect as f64,
        z * g.tan_half_fov as f64,
    );
    let eye = camera.from - layout.origin;
    [(-1.0, -1.0), (3.0, -1.0), (-1.0, 3.0)].map(|(u, v)| {
        (eye + forward * z + right * (u * x) + up * (v * y))
            .as_vec3()
            .to_array()
    })
}

/// The uniform block for one view, with the camera relative to the layout origin for f32 precision.
pub fn globals(
    layout: &LayoutFrame,
    camera: &Camera,
    optics: &Optics,
    quality: &Quality,
    width: u32,
    height: u32,
) -> GlobalsRaw {
    let (right, up, forward) = camera.basis();
    let f = |v: glam::DVec3| v.as_vec3().to_array();
    // The depth range: the eye's bounding sphere (the grid's, which holds every lens and the
    // proxy) seen from the camera, with room either side.
    let g = &layout.grid;
    let half = glam::DVec3::from(g.dims.map(f64::from)) * (0.5 * g.cell_size as f64);
    let centre = layout.origin + glam::Vec3::from(g.origin).as_dvec3() + half;
    let (distance, radius) = (camera.from.distance(centre), 2.0 * half.length());
    let near = (0.5 * (distance - radius)).max(1e-4 * g.cell_size as f64);
    let far = 2.0 * (distance + radius);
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
        ior: optics.lens.facet().map_or(optics.ior, |l| l.ior) as f32,
        environment: optics.environment,
        rhabdom: optics.rhabdom as f32,
        rhabdom_color: optics.rhabdom_color,
        depth: optics.depth_in_radii() as f32,
        proxy_offset: layout.max_radius,
        facet_pixels: quality.facet_pixels,
        near: near as f32,
        far: far as f32,
        background: optics.background,
        aperture: camera.thin_lens.map_or(0.0, |l| l.radius) as f32,
        grid: layout.grid,
        focus: camera.thin_lens.map_or(0.0, |l| l.focus) as f32,
        sample_pass: crate::SamplePass::All.to_raw(),
        spp: quality.spp.max(1),
        sample_from: 0,
        sample_to: u32::MAX,
        ..facet_globals(optics)
    }
}

/// The facet lens's uniforms, in lens spacings (zeros for spheres).
fn facet_globals(optics: &Optics) -> GlobalsRaw {
    let Some(lens) = optics.lens.facet() else {
        return GlobalsRaw::default();
    };
    let d = lens.diameter;
    GlobalsRaw {
        facet_r1: (lens.r1 / d) as f32,
        facet_r2: (lens.r2 / d) as f32,
        facet_thickness: (lens.thickness / d) as f32,
        cone_ior: lens.cone_ior as f32,
        facet_depth: (lens.rhabdom_depth() / d) as f32,
        ..Default::default()
    }
}
