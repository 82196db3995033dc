//! The hashed method: the layout's sections uploaded as they are, the eye's proxy rasterised, and
//! `hashed.wgsl` tracing each pixel through the baked hash.

use crate::camera::Camera;
use crate::draw::{check_image_size, draw, Draw, Spheres};
use crate::facets::FacetPass;
use crate::frame::Frame;
use crate::gpu::{Gpu, RenderError};
use crate::neighbours::neighbour_lists;
use crate::optics::Optics;
use crate::pipeline::{
    bind_group, buffer, environment_entries, storage_entry, uniform_entry, Pipelines,
};
use crate::quality::{Quality, Stages};
use crate::raw::GlobalsRaw;
use crate::wgsl::MAX_LENSES;
use placement::{LensLayout, Section};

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
            wgpu::BindGroupLayoutEntry {
                binding: 6,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Uint,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            storage_entry(7),
            environment_entries()[0],
            environment_entries()[1],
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

    /// Renders a layout uploaded once (for many views, as a window draws them).
    pub fn render_uploaded(
        &self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
    ) -> Result<Frame, RenderError> {
        let (v, u) = (view, uploaded);
        // Before any target is made: an image too large is refused as such, not as a GPU error.
        check_image_size(gpu, v.width, v.height)?;
        gpu.scoped(|| {
            let uniform = buffer(
                gpu,
                "globals",
                bytemuck::bytes_of(&globals(
                    &uploaded.frame,
                    v.camera,
                    v.optics,
                    v.quality,
                    v.width,
                    v.height,
                )),
                wgpu::BufferUsages::UNIFORM,
            );
            let facets =
                self.facets
                    .targets(gpu, &uniform, &u.lenses, u.lens_count, v.width, v.height);
            let facet_view = facets.facets.create_view(&Default::default());
            let bind_group = bind_group(
                gpu,
                self.pipelines.bind_group_layout(),
                "hashed",
                &[
                    &uniform,
                    &u.lenses,
                    &u.slots,
                    &u.ids,
                    &facets.tests,
                    &u.neighbours,
                ],
                &[&facet_view],
                &[&u.orientations],
                v.optics,
            );
            let pipeline = self
                .pipelines
                .get(gpu, &Stages::of(v.quality, v.optics, v.camera));
            // A focusing camera's samples spread the eye's image past the proxy's outline (out of
            // focus, each point is a disk): it shades every pixel.
            let screen = v.camera.thin_lens.map(|_| {
                let [a, b, c] = screen_triangle(&uploaded.frame, v.camera, v.width, v.height);
                let bytes: Vec<u8> = [a, b, c, [0.0; 3], [0.0; 3], [0.0; 3]]
                    .iter()
                    .flat_map(|p| bytemuck::cast_slice::<f32, u8>(p).to_vec())
                    .collect();
                let usage = wgpu::BufferUsages::VERTEX;
                (
                    buffer(gpu, "screen positions", &bytes[..36], usage),
                    buffer(gpu, "screen normals", &bytes[36..], usage),
                )
            });
            let (vertex_buffers, indices, count) = match &screen {
                Some((positions, normals)) => (vec![positions, normals], None, 3),
                None => (
                    vec![&u.positions, &u.normals],
                    Some(&u.indices),
                    u.index_count,
                ),
            };
            let d = Draw {
                pipeline,
                bind_group: &bind_group,
                vertex_buffers,
                indices,
                count,
                background: v.optics.background,
                spheres: Spheres::LayoutLenses,
                prepass: Some(facets.prepass(&self.facets)),
            };
            draw(gpu, &d, v.width, v.height)
        })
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

/// A layout's sections in GPU buffers, uploaded once and drawn from many views.
pub struct UploadedLayout {
    lenses: wgpu::Buffer,
    neighbours: wgpu::Buffer,
    orientations: wgpu::Buffer,
    slots: wgpu::Buffer,
    ids: wgpu::Buffer,
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    lens_count: u32,
    frame: LayoutFrame,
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

/// Refuses more lenses than a facet id can name ([`MAX_LENSES`]).
fn check_lens_count(path: &str, count: usize) -> Result<(), RenderError> {
    if count > MAX_LENSES as usize {
        return Err(RenderError::TooManyLenses {
            path: path.into(),
            count,
            limit: MAX_LENSES,
        });
    }
    Ok(())
}

impl UploadedLayout {
    /// Uploads `layout`'s sections as they are; refuses a section larger than one storage binding
    /// may hold (`path` names the layout in the error).
    pub fn new(gpu: &Gpu, layout: &LensLayout, path: &str) -> Result<UploadedLayout, RenderError> {
        check_lens_count(path, layout.lenses().len())?;
        let count = layout.hash().grid.max_cell_count;
        if count > MAX_CELL_LENSES {
            return Err(RenderError::TooDense {
                path: path.into(),
                count,
                limit: MAX_CELL_LENSES,
            });
        }
        let limits = &gpu.limits;
        let storage_limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let checks = [
            (Section::Lenses, "storage binding limit", storage_limit),
            (
                Section::Orientations,
                "storage binding limit",
                storage_limit,
            ),
            (Section::HashSlots, "storage binding limit", storage_limit),
            (Section::HashIds, "storage binding limit", storage_limit),
            (
                Section::Positions,
                "buffer size limit",
                limits.max_buffer_size,
            ),
            (
                Section::Normals,
                "buffer size limit",
                limits.max_buffer_size,
            ),
            (
                Section::Indices,
                "buffer size limit",
                limits.max_buffer_size,
            ),
        ];
        for (section, limit_name, limit) in checks {
            let size = layout.section_bytes(section).len() as u64;
            if size > limit {
                return Err(RenderError::TooLarge {
                    path: path.into(),
                    section: section.name(),
                    size,
                    limit_name,
                    limit,
                });
            }
        }
        let section = |s: Section, usage| buffer(gpu, s.name(), layout.section_bytes(s), usage);
        let storage = wgpu::BufferUsages::STORAGE;
        // As large as the lenses section (8 ids a lens against 8 floats), so within the same limit.
        let neighbours = neighbour_lists(layout);
        Ok(UploadedLayout {
            lenses: section(Section::Lenses, storage),
            orientations: section(Section::Orientations, storage),
            neighbours: buffer(
                gpu,
                "neighbours",
                bytemuck::cast_slice(&neighbours),
                storage,
            ),
            slots: section(Section::HashSlots, storage),
            ids: section(Section::HashIds, storage),
            positions: section(Section::Positions, wgpu::BufferUsages::VERTEX),
            normals: section(Section::Normals, wgpu::BufferUsages::VERTEX),
            indices: section(Section::Indices, wgpu::BufferUsages::INDEX),
            index_count: 3 * layout.mesh().indices.len() as u32,
            lens_count: layout.lenses().len() as u32,
            frame: LayoutFrame::of(layout),
        })
    }
}

/// A triangle covering the whole image just beyond the near end of the view's depth range (as
/// [`globals`] sets it), relative to the layout origin.
fn screen_triangle(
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
        ior: optics.ior as f32,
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
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wgsl::{FLOOR_FACET, NO_LENS};

    #[test]
    fn the_lens_count_limit_is_what_the_facet_ids_can_name() {
        // The last lens id, even marked as a floor facet, is not NO_LENS; one more lens would be.
        let last = MAX_LENSES - 1;
        assert_ne!(last | FLOOR_FACET, NO_LENS);
        assert_eq!(MAX_LENSES | FLOOR_FACET, NO_LENS);
        assert!(check_lens_count("eye.lens", MAX_LENSES as usize).is_ok());
        let refused = check_lens_count("eye.lens", MAX_LENSES as usize + 1).unwrap_err();
        assert!(
            matches!(refused, RenderError::TooManyLenses { count, limit, .. }
                if count == MAX_LENSES as usize + 1 && limit == MAX_LENSES),
            "{refused}"
        );
        assert!(refused.to_string().starts_with("eye.lens: "));
    }
}
