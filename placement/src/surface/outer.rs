//! The outer side of a closed eye mesh. A micro-CT segmentation of an eye is a closed solid: the
//! convex cornea in front and, behind it, the wall that sits against the head. Baked whole, lenses
//! land on both, and the back ones look into the head. Rays against the mesh's BVH tell the walls
//! apart:
//!
//! 1. A sphere fitted to the vertices curves around the eye's centre of curvature `C`, behind it.
//! 2. A face is on the outer side when its outward normal points away from `C` and a ray along
//!    it leaves the mesh (it is seen from outside): the cornea faces out, the wall behind it faces
//!    back toward `C`, into the head.
//! 3. Cleaned: the largest connected patch of outer faces, with the patches it encloses that are
//!    smaller than [`OuterOptions::max_pocket`] of its area put back (rim faces, where the two walls
//!    meet and the test is a toss-up, and dents), and whatever is then not joined to it dropped.
//!
//! Only a shell has walls to tell apart: a solid whose median wall-to-wall distance (a ray from
//! each face into the solid, to the wall opposite) exceeds
//! [`OuterOptions::max_thickness`] sphere radii (a head, a ball) is left whole, as is an open
//! surface (a cornea on its own has only an outer side).

use super::{Surface, TriangleRays};
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// How [`Surface::outer_faces`] looks for the outer side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OuterOptions {
    /// Viewing directions a face is tried from. Default value: `64`.
    pub directions: usize,
    /// Half-angle of the cone of viewing directions around the way the eye looks, in degrees.
    /// Default value: `60`.
    pub cone_degrees: f64,
    /// A face counts as seen from a direction at least this far above its plane, in degrees, so
    /// that a wall seen edge-on (the eye's base, from the side) is not. Default value: `10`.
    pub grazing_degrees: f64,
    /// The thickest solid, as its median wall-to-wall distance over the fitted sphere's radius,
    /// that counts as a shell. Default value: `1.0` (the Drosophila `LEye.stl` measures 0.37; a
    /// ball 2).
    pub max_thickness: f64,
    /// Largest patch of inner faces inside the outer side that is put back, as a fraction of the
    /// outer side's area. Default value: `0.02`.
    pub max_pocket: f64,
}

impl OuterOptions {
    pub const DEFAULT: OuterOptions = OuterOptions {
        directions: 64,
        cone_degrees: 60.0,
        grazing_degrees: 30.0,
        max_thickness: 1.0,
        max_pocket: 0.02,
    };
}

impl Default for OuterOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Directions spread evenly (a Fibonacci spiral in the cap's area) over the spherical cap within
/// `half_angle` of `axis`.
fn cap_directions(axis: DVec3, half_angle: f64, count: usize) -> Vec<DVec3> {
    let (u, v) = axis.any_orthonormal_pair();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let lowest = half_angle.cos();
    (0..count)
        .map(|i| {
            let z = 1.0 - (1.0 - lowest) * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            (u * (r * phi.cos()) + v * (r * phi.sin()) + axis * z).normalize()
        })
        .collect()
}

/// Faces grouped into patches connected across edges, among those `member` selects.
fn patches(triangles: &[[u32; 3]], member: &[bool]) -> Vec<Vec<usize>> {
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (f, t) in triangles.iter().enumerate().filter(|(f, _)| member[*f]) {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let mut seen = vec![false; triangles.len()];
    let mut out = Vec::new();
    for start in 0..triangles.len() {
        if !member[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut patch = vec![start];
        let mut next = 0;
        while next < patch.len() {
            let t = triangles[patch[next]];
            next += 1;
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                for &g in &by_edge[&(a.min(b), a.max(b))] {
                    if !seen[g] {
                        seen[g] = true;
                        patch.push(g);
                    }
                }
            }
        }
        out.push(patch);
    }
    out
}

impl Surface {
    /// Which faces make the outer side of a closed surface (see the module docs), or `None` when
    /// the surface is open or has no side to tell.
    pub fn outer_faces(&self, options: &OuterOptions) -> Option<Vec<bool>> {
        if !self.boundary_edges.is_empty() || self.triangles.is_empty() {
            return None;
        }
        let centroid = self
            .triangles
            .iter()
            .zip(&self.areas)
            .map(|(t, a)| t.iter().map(|&v| self.positions[v as usize]).sum::<DVec3>() * (a / 3.0))
            .sum::<DVec3>()
            / self.total_area.max(f64::MIN_POSITIVE);
        let local: Vec<DVec3> = self.positions.iter().map(|p| *p - centroid).collect();
        let (centre, radius) = crate::fit::fit_sphere(&local)?;
        let rays = TriangleRays::new(&local, &self.triangles);
        // The way the eye looks: the mean normal of the faces that face away from the centre.
        let face = |f: usize| {
            let [a, b, c] = self.triangles[f].map(|v| local[v as usize]);
            ((b - a).cross(c - a).normalize_or_zero(), (a + b + c) / 3.0)
        };
        let eye = (0..self.triangles.len())
            .map(|f| (face(f), self.areas[f]))
            .filter(|((n, p), _)| n.dot(*p - centre) > 0.0)
            .map(|((n, _), a)| n * a)
            .sum::<DVec3>()
            .try_normalize()?;
        let directions = cap_directions(eye, options.cone_degrees.to_radians(), options.directions);
        let least = options.grazing_degrees.to_radians().sin();
        let lift = 1e-7 * self.diagonal();
        // Per face: (outer, wall-to-wall distance); no distance where the inward ray leaves (a
        // mesh that is not watertight there).
        let walls: Vec<(bool, Option<f64>)> = (0..self.triangles.len())
            .into_par_iter()
            .map(|f| {
                let (n, from) = face(f);
                let away = directions
                    .iter()
                    .filter(|d| d.dot(n) >= least)
                    .any(|&d| rays.escapes(from + n * lift, d, 0.0, Some(f as u32)));
                let thickness = rays.first_hit(from - n * lift, -n, 0.0, f64::INFINITY);
                (away, thickness.map(|(t, _)| t))
            })
            .collect();
        let mut thickness: Vec<f64> = walls.iter().filter_map(|w| w.1).collect();
        if thickness.is_empty() {
            return None;
        }
        thickness.sort_by(f64::total_cmp);
        if thickness[thickness.len() / 2] > options.max_thickness * radius {
            return None;
        }
        let seen: Vec<bool> = walls.iter().map(|w| w.0).collect();
        let area = |patch: &[usize]| patch.iter().map(|&f| self.areas[f]).sum::<f64>();
        let side = patches(&self.triangles, &seen)
            .into_iter()
            .max_by(|a, b| area(a).total_cmp(&area(b)))?;
        let mut outer = vec![false; self.triangles.len()];
        for &f in &side {
            outer[f] = true;
        }
        let side_area = area(&side);
        let rest: Vec<bool> = outer.iter().map(|o| !o).collect();
        for pocket in patches(&self.triangles, &rest) {
            if area(&pocket) < options.max_pocket * side_area {
                for f in pocket {
                    outer[f] = true;
                }
            }
        }
        // A pocket put back away from the side (a speck on the back wall) is not part of it.
        let side = patches(&self.triangles, &outer)
            .into_iter()
            .max_by(|a, b| area(a).total_cmp(&area(b)))?;
        let mut kept = vec![false; self.triangles.len()];
        for f in side {
            kept[f] = true;
        }
        Some(kept)
    }
}
