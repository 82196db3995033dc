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
//!
//! A scan is rough at its triangles' scale, and its normals are not the eye's: there
//! [`place_stretched`] lays the map's field over the eye's through a smooth fitted eye instead.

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

/// Azimuth bins of [`place_stretched`]'s rim angles.
const RIM_BINS: usize = 36;

/// The largest angle from `axis` of `dirs` in each azimuth bin around it (about `u`, `v`), empty
/// bins filled from their nearest filled neighbours, then averaged over three bins.
fn rim_angles(
    dirs: impl Iterator<Item = DVec3>,
    axis: DVec3,
    u: DVec3,
    v: DVec3,
) -> Option<[f64; RIM_BINS]> {
    let mut rim = [f64::NAN; RIM_BINS];
    for d in dirs {
        let (theta, bin) = polar(d, axis, u, v);
        let slot = &mut rim[bin.floor() as usize % RIM_BINS];
        *slot = if slot.is_nan() {
            theta
        } else {
            slot.max(theta)
        };
    }
    if rim.iter().all(|r| r.is_nan()) {
        return None;
    }
    let filled = rim;
    for (i, r) in rim.iter_mut().enumerate().filter(|(_, r)| r.is_nan()) {
        *r = (1..RIM_BINS)
            .find_map(|k| {
                let (a, b) = (
                    filled[(i + k) % RIM_BINS],
                    filled[(i + RIM_BINS - k) % RIM_BINS],
                );
                (!a.is_nan() || !b.is_nan()).then(|| {
                    if a.is_nan() {
                        b
                    } else if b.is_nan() {
                        a
                    } else {
                        a.min(b)
                    }
                })
            })
            .expect("a filled bin");
    }
    Some(std::array::from_fn(|i| {
        (rim[(i + RIM_BINS - 1) % RIM_BINS] + rim[i] + rim[(i + 1) % RIM_BINS]) / 3.0
    }))
}

/// Angle of `d` from `axis`, and its azimuth about it in bins (0 to `RIM_BINS`).
fn polar(d: DVec3, axis: DVec3, u: DVec3, v: DVec3) -> (f64, f64) {
    let theta = d.dot(axis).clamp(-1.0, 1.0).acos();
    let phi = d.dot(v).atan2(d.dot(u)).rem_euclid(std::f64::consts::TAU);
    (theta, phi / std::f64::consts::TAU * RIM_BINS as f64)
}

/// The rim angle at fractional azimuth bin `bin`, interpolated between bin centres.
fn rim_at(rim: &[f64; RIM_BINS], bin: f64) -> f64 {
    let x = bin - 0.5;
    let i = x.floor().rem_euclid(RIM_BINS as f64) as usize;
    let f = x - x.floor();
    rim[i] * (1.0 - f) + rim[(i + 1) % RIM_BINS] * f
}

/// Where each direction lands when the map's field of view is stretched over the eye's, rim to
/// rim: for scans, whose own normals are rough at their triangles' scale (they send many
/// directions to one bump) and, where the axes diverge faster than the cornea curves (a fly's rim),
/// do not reach every axis at all.
///
/// 1. The eye's smooth normal field: an ellipsoid `(p − c)ᵀ M (p − c) = 1` fitted to the surface
///    (`fit::fit_ellipsoid`) gives every point `p` the direction `g(p) = M (p − c) / |…|`,
///    the normal of the ellipsoid where the ray from `c` through `p` meets it: smooth and one to
///    one over the eye.
/// 2. Both fields in polar angles about the directions' mean axis `a`: the directions reach
///    `θ_d(φ)` from it at azimuth `φ`, the eye's points `θ_e(φ)` (its rim), each the largest in
///    10° bins, averaged over three.
/// 3. Direction `(θ, φ)` goes where `g` is `(θ s(φ), φ)`, `s(φ) = min(1, (θ_e(φ) − δ/2) / θ_d(φ))`
///    (`δ` the median angle between neighbouring directions, so the outermost lenses sit half a
///    spacing inside the rim): the ray from `c` along that ellipsoid direction, to where it meets
///    the surface. Where the eye reaches a direction (`s = 1`) this is where the smooth normal
///    equals it; the axes themselves are the directions, as given.
///
/// Per direction: the point, and the angle (degrees) between the direction and the surface's own
/// normal there. `None` when no ellipsoid fits the surface or a ray misses it (a surface that is
/// not star-shaped about the ellipsoid's centre).
pub fn place_stretched(
    surface: &Surface,
    directions: &[DVec3],
) -> Option<Vec<(SurfacePoint, f64)>> {
    let eye = crate::fit::fit_ellipsoid(&surface.positions)?;
    let g = |p: DVec3| (eye.m * (p - eye.centre)).normalize_or_zero();
    let axis = directions
        .iter()
        .map(|d| d.normalize_or_zero())
        .sum::<DVec3>()
        .try_normalize()?;
    let (u, v) = axis.any_orthonormal_pair();
    let field = rim_angles(directions.iter().map(|d| d.normalize_or_zero()), axis, u, v)?;
    let rim = rim_angles(surface.positions.iter().map(|&p| g(p)), axis, u, v)?;
    // The median angle to the nearest other direction, through a grid over the unit vectors (the
    // chord c between two of them spans the angle 2 asin(c / 2)).
    let spacing = {
        let unit: Vec<DVec3> = directions.iter().map(|d| d.normalize_or_zero()).collect();
        let grid = crate::grid::PointGrid::new(&unit, (4.0 / unit.len().max(1) as f64).sqrt());
        let mut nearest: Vec<f64> = (0..unit.len())
            .into_par_iter()
            .filter_map(|i| grid.nearest(&unit, unit[i], None, Some(i as u32), 2.0))
            .map(|(_, chord)| 2.0 * (0.5 * chord).min(1.0).asin())
            .collect();
        nearest.sort_by(f64::total_cmp);
        nearest.get(nearest.len() / 2).copied().unwrap_or(0.0)
    };
    let rays = crate::surface::TriangleRays::new(&surface.positions, &surface.triangles);
    let reach = 4.0 * surface.diagonal() + eye.centre.distance(surface.positions[0]);
    directions
        .par_iter()
        .map(|&d| {
            let d = d.normalize_or_zero();
            let (theta, bin) = polar(d, axis, u, v);
            let s = ((rim_at(&rim, bin) - 0.5 * spacing) / rim_at(&field, bin).max(1e-12)).min(1.0);
            let phi = bin / RIM_BINS as f64 * std::f64::consts::TAU;
            let ray = |t: f64| {
                let target = axis * t.cos() + (u * phi.cos() + v * phi.sin()) * t.sin();
                let toward = (eye.point_facing(target) - eye.centre).normalize();
                rays.first_hit(eye.centre, toward, 0.0, reach)
                    .map(|(hit, face)| (eye.centre + toward * hit, face))
            };
            // The binned rim can overshoot the true one between bins: draw in until on the eye.
            let (position, face) = (0..50).find_map(|k| ray(theta * s * 0.99f64.powi(k)))?;
            let bary = barycentric(surface.corners(face as usize), position);
            let normal = surface.normal_at(face as usize, bary);
            let angle = normal.dot(d).clamp(-1.0, 1.0).acos().to_degrees();
            Some((
                SurfacePoint {
                    position,
                    face,
                    bary,
                },
                angle,
            ))
        })
        .collect()
}

/// Barycentric coordinates of `p` (in the triangle's plane) on triangle `[a, b, c]`, clamped onto it.
fn barycentric([a, b, c]: [DVec3; 3], p: DVec3) -> [f64; 3] {
    let (e0, e1, e2) = (b - a, c - a, p - a);
    let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (d20, d21) = (e2.dot(e0), e2.dot(e1));
    let det = (d00 * d11 - d01 * d01).max(f64::MIN_POSITIVE);
    let v = ((d11 * d20 - d01 * d21) / det).max(0.0);
    let w = ((d00 * d21 - d01 * d20) / det).max(0.0);
    let sum = (1.0 - v - w).max(0.0) + v + w;
    [(1.0 - v - w).max(0.0) / sum, v / sum, w / sum]
}
