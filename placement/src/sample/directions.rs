//! Directions-only eye maps (Buchner's Drosophila axes): one lens per measured optical axis, placed
//! where the surface's normal equals that direction — the inverse of the surface's Gauss map.
//!
//! The surface's normal field is its interpolated smooth normals, so on a face with corner
//! normals `n_a, n_b, n_c` the normal at barycentric `(u, v, w)` points along `u n_a + v n_b + w n_c`.
//! Direction `d` is reached on that face where `[n_a n_b n_c] (u, v, w)ᵀ = s d` with `u, v, w ≥ 0`:
//! one 3 × 3 solve a face. For a convex eye this has one solution; on a closed shell or a noisy
//! scan several faces may reach `d`, and the lens goes to the outermost (largest `d · p`), the side
//! that faces that way. A direction no face reaches goes to the vertex whose normal is nearest it,
//! and that angle is reported: the caller refuses directions the mesh's normals do not cover.

use crate::surface::{Surface, SurfacePoint};
use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// Where each direction lands, and the angle (degrees) between the surface normal there and the
/// direction: 0 where the surface reaches it.
pub fn place_by_directions(surface: &Surface, directions: &[DVec3]) -> Vec<(SurfacePoint, f64)> {
    directions
        .par_iter()
        .map(|&d| {
            let d = d.normalize_or_zero();
            let mut best: Option<(f64, SurfacePoint)> = None;
            for (f, t) in surface.triangles.iter().enumerate() {
                let [na, nb, nc] = t.map(|v| surface.normals[v as usize]);
                if na.dot(d).max(nb.dot(d)).max(nc.dot(d)) <= 0.0 {
                    continue;
                }
                let m = DMat3::from_cols(na, nb, nc);
                if m.determinant().abs() < 1e-15 {
                    continue;
                }
                let x = m.inverse() * d;
                let sum = x.x + x.y + x.z;
                if x.min_element() < 0.0 || sum <= 0.0 {
                    continue;
                }
                let bary = [x.x / sum, x.y / sum, x.z / sum];
                let [a, b, c] = surface.corners(f);
                let position = a * bary[0] + b * bary[1] + c * bary[2];
                let support = d.dot(position);
                if best.is_none_or(|(s, _)| support > s) {
                    best = Some((
                        support,
                        SurfacePoint {
                            position,
                            face: f as u32,
                            bary,
                        },
                    ));
                }
            }
            match best {
                Some((_, p)) => (p, 0.0),
                None => nearest_normal(surface, d),
            }
        })
        .collect()
}

/// The vertex whose normal is nearest `d`, and that angle in degrees.
fn nearest_normal(surface: &Surface, d: DVec3) -> (SurfacePoint, f64) {
    let mut best = (f64::NEG_INFINITY, 0usize, 0usize);
    for (f, t) in surface.triangles.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            let c = surface.normals[v as usize].dot(d);
            if c > best.0 {
                best = (c, f, k);
            }
        }
    }
    let (cos, f, k) = best;
    let mut bary = [0.0; 3];
    bary[k] = 1.0;
    let point = SurfacePoint {
        position: surface.corners(f)[k],
        face: f as u32,
        bary,
    };
    (point, cos.clamp(-1.0, 1.0).acos().to_degrees())
}
