//! The meshes an exported eye is built from: the unit lens sphere, the unit rhabdom disk, and the
//! pigment shell under the lenses.

use crate::grid::PointGrid;
use crate::layout::LensLayout;
use glam::{DVec3, Vec3};
use std::collections::HashMap;

/// A triangle mesh with unit vertex normals.
pub struct Shape {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// The unit sphere as an icosahedron subdivided `subdivisions` times (20·4^s faces), vertices on
/// the sphere, normals radial: a path tracer's smooth-shaded glass ball.
pub fn icosphere(subdivisions: u32) -> Shape {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut points: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .into_iter()
    .map(|p| DVec3::from(p).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, points: &mut Vec<DVec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                points.push((points[a as usize] + points[b as usize]).normalize());
                points.len() as u32 - 1
            })
        };
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                let ab = midpoint(a, b, &mut points);
                let bc = midpoint(b, c, &mut points);
                let ca = midpoint(c, a, &mut points);
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    let positions: Vec<[f32; 3]> = points.iter().map(|p| p.as_vec3().to_array()).collect();
    Shape {
        normals: positions
            .iter()
            .map(|p| Vec3::from(*p).normalize().to_array())
            .collect(),
        positions,
        triangles,
    }
}

/// The unit disk in the xy plane, facing +z, as a fan of `segments` triangles.
pub fn disk(segments: u32) -> Shape {
    let mut positions = vec![[0.0f32; 3]];
    positions.extend((0..segments).map(|k| {
        let a = std::f64::consts::TAU * k as f64 / segments as f64;
        [a.cos() as f32, a.sin() as f32, 0.0]
    }));
    Shape {
        normals: vec![[0.0, 0.0, 1.0]; positions.len()],
        positions,
        triangles: (0..segments)
            .map(|k| [0, 1 + k, 1 + (k + 1) % segments])
            .collect(),
    }
}

/// The pigment depth the shell follows at `p`: the largest of `depths` (each lens's, a length)
/// of the facing lenses within [`SHELL_REACH`] spacings (the nearest lens's where none is that
/// near). The largest, so that the shell never rises above a rhabdom: with spheres the depth
/// scales with the radius, half the nearest neighbour, which varies about 10% lens to lens, and a
/// shell at the mean would cut the rhabdoms of the larger lenses (0.15 radii deep).
fn local_depth(
    layout: &LensLayout,
    depths: &[f64],
    grid: &PointGrid,
    centres: &[DVec3],
    p: DVec3,
    n: DVec3,
    reach: f64,
) -> f64 {
    let Some((nearest, _)) = grid.nearest(centres, p, Some(n), None, reach) else {
        return 0.0;
    };
    let lens = &layout.lenses[nearest as usize];
    let mut depth = depths[nearest as usize];
    grid.for_each_within(centres, p, SHELL_REACH * lens.spacing as f64, |i, _| {
        let lens = &layout.lenses[i as usize];
        if Vec3::from(lens.axis).as_dvec3().dot(n) > 0.0 {
            depth = depth.max(depths[i as usize]);
        }
    });
    depth
}

/// How far from a shell vertex the lenses it follows lie, in lens spacings: past a rhabdom's
/// radius (0.25 spacings) and the mesh's own vertex spacing.
const SHELL_REACH: f64 = 1.0;

/// A search radius that reaches across the whole eye, lenses and mesh, so that every nearest-point
/// query finds its point.
pub fn search_reach(layout: &LensLayout) -> f64 {
    let (lo, hi) = layout
        .lenses
        .iter()
        .map(|l| l.center)
        .chain(layout.mesh.positions.iter().copied())
        .map(|p| Vec3::from(p).as_dvec3())
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
    // The pigment layer lies a few radii inside; reach past it too.
    let radius = layout
        .lenses
        .iter()
        .map(|l| l.radius as f64)
        .fold(0.0, f64::max);
    (hi - lo).length() + 4.0 * radius + f64::MIN_POSITIVE
}

/// Every lens's centre and unit axis (in f64, relative to the layout's origin), and the largest
/// lens spacing: what a grid over the lenses is built from.
pub fn lens_points(layout: &LensLayout) -> (Vec<DVec3>, Vec<DVec3>, f64) {
    let centres = layout
        .lenses
        .iter()
        .map(|l| Vec3::from(l.center).as_dvec3())
        .collect();
    let axes = layout
        .lenses
        .iter()
        .map(|l| Vec3::from(l.axis).as_dvec3().normalize_or(DVec3::Z))
        .collect();
    let spacing = layout
        .lenses
        .iter()
        .map(|l| l.spacing as f64)
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    (centres, axes, spacing)
}

/// The pigment shell: the layout's eye mesh moved inward along its normals to the pigment layer,
/// each vertex by the pigment depth of the lenses near it that face its way (`depths`, a length a
/// lens: [`local_depth`]). Relative to the layout's origin, like the mesh. Lenses are centred on
/// the eye mesh and their pigment planes lie their depth behind their centres, so the shell passes
/// through every rhabdom's foot where axis and normal agree.
pub fn pigment_shell(layout: &LensLayout, depths: &[f64]) -> Shape {
    let (centres, axes, spacing) = lens_points(layout);
    let grid = PointGrid::new(&centres, spacing).with_normals(axes);
    let mesh = &layout.mesh;
    let reach = search_reach(layout);
    let mut positions = Vec::with_capacity(mesh.positions.len());
    let mut normals = Vec::with_capacity(mesh.positions.len());
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        let p = Vec3::from(*p).as_dvec3();
        let n = Vec3::from(*n).as_dvec3().normalize_or(DVec3::Z);
        let depth = local_depth(layout, depths, &grid, &centres, p, n, reach);
        positions.push((p - n * depth).as_vec3().to_array());
        normals.push(n.as_vec3().normalize().to_array());
    }
    Shape {
        positions,
        normals,
        triangles: mesh.indices.clone(),
    }
}
