//! Procedural test surfaces: the meshes in `assets/` and the benchmarks' inputs are made here.
//!
//! Every shape is a parametric grid with UVs from its parameters, so each has the UV layout its
//! name promises (seams, poles, islands); the grid is triangulated quad by quad and triangles that
//! collapse at a pole are left out.

use crate::mesh::{Mesh, Part};
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A grid of `nu × nv` quads over `(u, v)` in [0, 1]², mapped by `f`; UVs are `uv(u, v)`.
fn parametric(nu: usize, nv: usize, f: impl Fn(f64, f64) -> DVec3, uv: impl Fn(f64, f64) -> [f32; 2]) -> Mesh {
    let mut mesh = Mesh::default();
    let row = nu + 1;
    let mut uvs = Vec::new();
    for j in 0..=nv {
        for i in 0..=nu {
            let (u, v) = (i as f64 / nu as f64, j as f64 / nv as f64);
            mesh.positions.push(f(u, v));
            uvs.push(uv(u, v));
        }
    }
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (j * row + i, j * row + i + 1, (j + 1) * row + i + 1, (j + 1) * row + i);
            for tri in [[a, b, c], [a, c, d]] {
                let [p, q, r] = tri.map(|k| mesh.positions[k]);
                if p != q && q != r && p != r {
                    mesh.indices.push(tri.map(|k| k as u32));
                }
            }
        }
    }
    mesh.uvs = Some(uvs);
    mesh
}

fn sphere_point(radii: DVec3, polar: f64, azimuth: f64) -> DVec3 {
    DVec3::new(polar.sin() * azimuth.cos(), polar.sin() * azimuth.sin(), polar.cos()) * radii
}

/// The upper half of a sphere (pole on +z, open rim at z = 0), UVs by longitude and latitude with a
/// seam at azimuth 0.
pub fn hemisphere(radius: f64, rings: usize, segments: usize) -> Mesh {
    let mut m = parametric(segments, rings, |u, v| sphere_point(DVec3::splat(radius), v * FRAC_PI_2, u * TAU), |u, v| [u as f32, v as f32]);
    m.parts.push(Part { name: "hemisphere".into(), faces: 0..m.indices.len() });
    m
}

/// A closed UV sphere: longitude seam at azimuth 0 and a singular vertex fan at each pole.
pub fn uv_sphere(radius: f64, rings: usize, segments: usize) -> Mesh {
    let mut m = parametric(segments, rings, |u, v| sphere_point(DVec3::splat(radius), v * PI, u * TAU), |u, v| [u as f32, 1.0 - v as f32]);
    m.parts.push(Part { name: "uv_sphere".into(), faces: 0..m.indices.len() });
    m
}

/// The z ≥ 0 half of an ellipsoid with semi-axes `radii`, its UVs cut into four islands (one per
/// quadrant of azimuth, packed side by side in a 2 × 2 atlas), so seams run along x = 0 and y = 0.
pub fn ellipsoid_cap(radii: DVec3, rings: usize, segments: usize) -> Mesh {
    let quadrant = segments.div_ceil(4).max(1);
    let mut mesh = Mesh::default();
    for q in 0..4 {
        let island = parametric(
            quadrant,
            rings,
            |u, v| sphere_point(radii, v * FRAC_PI_2, (q as f64 + u) * FRAC_PI_2),
            |u, v| [((q % 2) as f64 * 0.5 + 0.02 + 0.46 * u) as f32, ((q / 2) as f64 * 0.5 + 0.02 + 0.46 * v) as f32],
        );
        mesh.append(island.positions, None, island.uvs, island.indices, &[]);
    }
    mesh.parts.push(Part { name: "ellipsoid_cap".into(), faces: 0..mesh.indices.len() });
    mesh
}

/// A stylised insect head: an ellipsoidal head capsule (`head`) and two bulging eye caps
/// (`left_eye`, `right_eye`) on its sides, as separate parts. +x is forward, +z up.
pub fn insect_head(rings: usize, segments: usize) -> Mesh {
    let head_radii = DVec3::new(1.0, 0.8, 0.7);
    let head = parametric(segments, rings, |u, v| sphere_point(head_radii, v * PI, u * TAU), |u, v| [u as f32, 1.0 - v as f32]);
    let mut mesh = Mesh::default();
    mesh.append(head.positions, None, head.uvs, head.indices, &["head".to_string()]);
    // Each eye is a cap of an ellipsoid (up to 70° from its axis), centred so that it bulges out of
    // the capsule's side a little forward of centre.
    let eye_radii = DVec3::new(0.45, 0.55, 0.3);
    let cap = 70f64.to_radians();
    for (name, side) in [("left_eye", 1.0), ("right_eye", -1.0)] {
        let centre = DVec3::new(0.25, side * 0.62, 0.1);
        let eye = parametric(
            segments / 2,
            rings / 2,
            |u, v| {
                // Local cap around +z, then turned so that +z points along ±y.
                let p = sphere_point(DVec3::new(eye_radii.x, eye_radii.y, eye_radii.z), v * cap, u * TAU);
                centre + DVec3::new(p.x, side * p.z, -side * p.y)
            },
            |u, v| [u as f32, v as f32],
        );
        let mut indices = eye.indices;
        if side < 0.0 {
            // The mirror turn reverses the winding; keep faces facing outward.
            indices.iter_mut().for_each(|t| t.swap(1, 2));
        }
        mesh.append(eye.positions, None, eye.uvs, indices, &[name.to_string()]);
    }
    mesh
}
