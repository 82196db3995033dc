//! The paper's UV-grid method, kept as a baseline: lens spheres on a grid in UV space (see
//! `uv_grid.wgsl`). It needs the mesh's UVs, and breaks where they do.

use crate::camera::Camera;
use crate::draw::{check_image_size, draw, Draw, Spheres, COLOR_FORMAT};
use crate::frame::Frame;
use crate::gpu::{Gpu, RenderError};
use crate::hashed::{globals, LayoutFrame};
use crate::optics::Optics;
use crate::pipeline::{
    bind_group, buffer, environment_entries, uniform_entry, Environment, Pipelines,
};
use crate::quality::{Quality, Stages};
use crate::raw::UvGridRaw;
use glam::{Vec2, Vec3};
use placement::LensLayout;

/// The UV-grid method's shader: [`crate::COMMON_WGSL`], then the method.
pub static UV_GRID_WGSL: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| crate::wgsl::with_common(include_str!("uv_grid.wgsl")));

/// Planes stepped through per ray.
pub const UV_GRID_STEPS: u32 = 8;

/// Per triangle corner: position, normal, uv, and the triangle's dP/du and dP/dv.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct UvVertex {
    position: [f32; 3],
    normal: [f32; 3],
    uv: [f32; 2],
    tangent_u: [f32; 3],
    tangent_v: [f32; 3],
}

/// dP/du and dP/dv of a triangle, zero where its UVs are degenerate.
fn tangents(p: [Vec3; 3], t: [Vec2; 3]) -> (Vec3, Vec3) {
    let (e1, e2, d1, d2) = (p[1] - p[0], p[2] - p[0], t[1] - t[0], t[2] - t[0]);
    let det = d1.x * d2.y - d2.x * d1.y;
    if det.abs() < 1e-20 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    ((e1 * d2.y - e2 * d1.y) / det, (e2 * d1.x - e1 * d2.x) / det)
}

/// Grid cells along u and v that give the layout's own mean lens spacing: the area-weighted world
/// length of one unit of u (and of v), divided by the spacing.
pub fn default_cells(layout: &LensLayout) -> Option<(u32, u32)> {
    let uvs = layout.mesh().uvs.as_ref()?;
    let (mut area, mut lu, mut lv) = (0.0f64, 0.0f64, 0.0f64);
    for t in &layout.mesh().indices {
        let p = t.map(|i| Vec3::from(layout.mesh().positions[i as usize]));
        let (tu, tv) = tangents(p, t.map(|i| Vec2::from(uvs[i as usize])));
        let a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length() as f64;
        area += a;
        lu += a * tu.length() as f64;
        lv += a * tv.length() as f64;
    }
    let spacing = layout.bake_params().spacing;
    (area > 0.0 && spacing > 0.0).then(|| {
        (
            ((lu / area) / spacing).round().max(1.0) as u32,
            ((lv / area) / spacing).round().max(1.0) as u32,
        )
    })
}

/// The sphere centres (world coordinates) the UV-grid method can draw with `cells` grid cells
/// ([`default_cells`] when `None`): as the shader places them, every grid cell whose centre lies
/// within half a cell of a triangle's UV footprint is mapped to 3D through that triangle's UV axes.
/// Where neighbouring triangles agree (to a quarter of the spacing) it is one sphere; where they
/// do not — across a UV seam — each side draws its own. Empty without UVs.
pub fn uv_grid_centres(layout: &LensLayout, cells: Option<(u32, u32)>) -> Vec<glam::DVec3> {
    let (Some(uvs), Some((nu, nv))) = (&layout.mesh().uvs, cells.or_else(|| default_cells(layout)))
    else {
        return Vec::new();
    };
    let m = layout.mesh();
    let merge = 0.25 * layout.bake_params().spacing;
    let mut by_cell: std::collections::HashMap<(i64, i64), Vec<glam::DVec3>> = Default::default();
    for t in &m.indices {
        let p = t.map(|i| Vec3::from(m.positions[i as usize]));
        let q = t.map(|i| Vec2::from(uvs[i as usize]));
        let (tu, tv) = tangents(p, q);
        if tu == Vec3::ZERO && tv == Vec3::ZERO {
            continue;
        }
        let (lo, hi) = (q[0].min(q[1]).min(q[2]), q[0].max(q[1]).max(q[2]));
        let (i0, i1) = (
            (lo.x * nu as f32 - 1.0).floor() as i64,
            (hi.x * nu as f32).ceil() as i64,
        );
        let (j0, j1) = (
            (lo.y * nv as f32 - 1.0).floor() as i64,
            (hi.y * nv as f32).ceil() as i64,
        );
        for i in i0..=i1 {
            for j in j0..=j1 {
                let c = Vec2::new((i as f32 + 0.5) / nu as f32, (j as f32 + 0.5) / nv as f32);
                let half = Vec2::new(0.5 / nu as f32, 0.5 / nv as f32);
                if (c - lo).cmplt(-half).any() || (c - hi).cmpgt(half).any() {
                    continue;
                }
                let centre = p[0] + tu * (c.x - q[0].x) + tv * (c.y - q[0].y);
                let world = layout.origin() + centre.as_dvec3();
                let list = by_cell.entry((i, j)).or_default();
                if list.iter().all(|w| w.distance(world) > merge) {
                    list.push(world);
                }
            }
        }
    }
    let mut centres: Vec<glam::DVec3> = by_cell.into_values().flatten().collect();
    centres.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).expect("finite"));
    centres
}

/// The baseline's pipelines.
pub struct UvGridRenderer {
    pipelines: Pipelines,
}

impl UvGridRenderer {
    pub fn new(gpu: &Gpu) -> UvGridRenderer {
        const ATTRIBUTES: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x3, 4 => Float32x3];
        let vertices = wgpu::VertexBufferLayout {
            array_stride: size_of::<UvVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &ATTRIBUTES,
        };
        let pipelines = Pipelines::new(
            gpu,
            "uv-grid",
            UV_GRID_WGSL.as_str(),
            &[
                uniform_entry(0),
                uniform_entry(1),
                environment_entries()[0],
                environment_entries()[1],
            ],
            vec![vertices],
        );
        UvGridRenderer { pipelines }
    }

    /// Renders with `cells` grid cells along u and v ([`default_cells`] when `None`).
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &self,
        gpu: &Gpu,
        layout: &LensLayout,
        path: &str,
        camera: &Camera,
        optics: &Optics,
        quality: &Quality,
        cells: Option<(u32, u32)>,
        width: u32,
        height: u32,
    ) -> Result<Frame, RenderError> {
        check_image_size(gpu, width, height)?;
        gpu.scoped(|| {
            let no_uvs = || RenderError::NoUvs { path: path.into() };
            let uvs = layout.mesh().uvs.as_ref().ok_or_else(no_uvs)?;
            let (nu, nv) = cells.or_else(|| default_cells(layout)).ok_or_else(no_uvs)?;
            let m = layout.mesh();
            let vertices: Vec<UvVertex> = m
                .indices
                .iter()
                .flat_map(|t| {
                    let (tu, tv) = tangents(
                        t.map(|i| Vec3::from(m.positions[i as usize])),
                        t.map(|i| Vec2::from(uvs[i as usize])),
                    );
                    t.map(|i| UvVertex {
                        position: m.positions[i as usize],
                        normal: m.normals[i as usize],
                        uv: uvs[i as usize],
                        tangent_u: tu.to_array(),
                        tangent_v: tv.to_array(),
                    })
                })
                .collect();
            let grid = UvGridRaw {
                cells: [nu as f32, nv as f32],
                radius: (0.5 * layout.bake_params().spacing) as f32,
                spacing: layout.bake_params().spacing as f32,
                steps: UV_GRID_STEPS,
                _pad0: 0,
                _pad1: 0,
                _pad2: 0,
            };
            let globals = globals(
                &LayoutFrame::of(layout),
                camera,
                optics,
                quality,
                width,
                height,
            );
            let uniform = buffer(
                gpu,
                "globals",
                bytemuck::bytes_of(&globals),
                wgpu::BufferUsages::UNIFORM,
            );
            let grid_buffer = buffer(
                gpu,
                "uv grid",
                bytemuck::bytes_of(&grid),
                wgpu::BufferUsages::UNIFORM,
            );
            let vertex_buffer = buffer(
                gpu,
                "uv vertices",
                bytemuck::cast_slice(&vertices),
                wgpu::BufferUsages::VERTEX,
            );
            let bind_group = bind_group(
                gpu,
                self.pipelines.bind_group_layout(),
                "uv-grid",
                &[&uniform, &grid_buffer],
                &[],
                &[],
                &[],
                &[],
                &Environment::new(gpu, optics.environment_map.as_ref()),
            );
            let d = Draw {
                pipeline: self.pipelines.get(
                    gpu,
                    &Stages::of(quality, optics, camera),
                    COLOR_FORMAT,
                ),
                bind_group: &bind_group,
                vertex_buffers: vec![&vertex_buffer],
                indices: None,
                count: vertices.len() as u32,
                background: optics.background,
                prepass: None,
                rows: None,
                keep: false,
            };
            draw(gpu, &d, Spheres::GridCells, width, height)
        })
    }
}
