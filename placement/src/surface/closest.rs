//! Closest point on the surface, by best-first descent of an obvhs BVH (obvhs has ray and AABB
//! traversals but no closest-point query). Boxes are f32 around the surface's centre; distances to
//! triangles are exact in f64.

use super::{Surface, SurfacePoint};
use glam::DVec3;
use obvhs::{bvh2::Bvh2, triangle::Triangle, BvhBuildParams};

/// A closest-point query structure over a surface's faces.
pub struct ClosestPoint {
    bvh: Bvh2,
    origin: DVec3,
    /// Slack on the f32 boxes, so rounding never prunes the true closest face.
    slack: f64,
    /// The faces around each vertex (CSR: vertex `v`'s are `ring[ring_start[v]..ring_start[v + 1]]`),
    /// where [`ClosestPoint::query_near`] looks when a point has left its face.
    ring_start: Vec<u32>,
    ring: Vec<u32>,
}

impl ClosestPoint {
    pub fn new(surface: &Surface) -> ClosestPoint {
        let (lo, hi) = surface.bounds();
        let origin = (lo + hi) * 0.5;
        let to_f32 = |p: DVec3| (p - origin).as_vec3a();
        let tris: Vec<Triangle> = (0..surface.triangles.len())
            .map(|f| {
                let [a, b, c] = surface.corners(f);
                Triangle {
                    v0: to_f32(a),
                    v1: to_f32(b),
                    v2: to_f32(c),
                }
            })
            .collect();
        let bvh = obvhs::bvh2::builder::build_bvh2_from_tris(
            &tris,
            BvhBuildParams::fast_build(),
            &mut Default::default(),
        );
        let slack = 4.0 * f32::EPSILON as f64 * (hi - lo).max_element();
        let mut ring_start = vec![0u32; surface.positions.len() + 1];
        for t in &surface.triangles {
            for &v in t {
                ring_start[v as usize + 1] += 1;
            }
        }
        for v in 0..surface.positions.len() {
            ring_start[v + 1] += ring_start[v];
        }
        let mut ring = vec![0u32; 3 * surface.triangles.len()];
        let mut fill = ring_start.clone();
        for (f, t) in surface.triangles.iter().enumerate() {
            for &v in t {
                ring[fill[v as usize] as usize] = f as u32;
                fill[v as usize] += 1;
            }
        }
        ClosestPoint {
            bvh,
            origin,
            slack,
            ring_start,
            ring,
        }
    }

    /// The surface point under `p`, for a point that moved a little from face `from`: where `p`'s
    /// foot on that face, or else the nearest of its feet on the faces around `from`'s corners, lies
    /// inside its face and within `near` of `p`, that foot (no search); else the closest surface
    /// point. Another sheet of the surface nearer than `near` would be a fold sharper than what the
    /// caller resolves, so the foot is then the closest point it cares about. (A lens moving across
    /// a mesh about as fine as the lenses leaves its face at one step in three: the ring answers
    /// those without the BVH.)
    pub fn query_near(&self, surface: &Surface, p: DVec3, from: u32, near: f64) -> SurfacePoint {
        if (from as usize) < surface.triangles.len() {
            let inside = |bary: &[f64; 3]| bary.iter().all(|&b| b > 0.0);
            let (q, bary) = closest_on_triangle(p, surface.corners(from as usize));
            let d2 = q.distance_squared(p);
            if inside(&bary) && d2 < near * near {
                return surface.point(from, bary);
            }
            let mut best = (d2, from, bary);
            for &v in &surface.triangles[from as usize] {
                let (a, b) = (self.ring_start[v as usize], self.ring_start[v as usize + 1]);
                for &f in &self.ring[a as usize..b as usize] {
                    let (q, bary) = closest_on_triangle(p, surface.corners(f as usize));
                    let d2 = q.distance_squared(p);
                    if d2 < best.0 || (d2 == best.0 && f < best.1) {
                        best = (d2, f, bary);
                    }
                }
            }
            if inside(&best.2) && best.0 < near * near {
                return surface.point(best.1, best.2);
            }
        }
        self.query(surface, p, Some(from))
    }

    /// The closest surface point to `p`. `hint` (a face near `p`, such as the one a point was on
    /// before it moved) only speeds the search up.
    pub fn query(&self, surface: &Surface, p: DVec3, hint: Option<u32>) -> SurfacePoint {
        let mut best = (f64::INFINITY, 0u32, [1.0, 0.0, 0.0]);
        let test = |face: u32, best: &mut (f64, u32, [f64; 3])| {
            let (q, bary) = closest_on_triangle(p, surface.corners(face as usize));
            let d2 = q.distance_squared(p);
            if d2 < best.0 || (d2 == best.0 && face < best.1) {
                *best = (d2, face, bary);
            }
        };
        if let Some(h) = hint.filter(|&h| (h as usize) < surface.triangles.len()) {
            test(h, &mut best);
        }
        let local = p - self.origin;
        let box_d2 = |node: u32| -> f64 {
            let aabb = self.bvh.nodes[node as usize].aabb();
            let lo = aabb.min.as_dvec3() - DVec3::splat(self.slack);
            let hi = aabb.max.as_dvec3() + DVec3::splat(self.slack);
            (lo - local)
                .max(local - hi)
                .max(DVec3::ZERO)
                .length_squared()
        };
        let mut stack: Vec<(f64, u32)> = vec![(box_d2(0), 0)];
        while let Some((d2, node)) = stack.pop() {
            if d2 > best.0 {
                continue;
            }
            let n = &self.bvh.nodes[node as usize];
            if n.is_leaf() {
                for slot in n.first_index..n.first_index + n.prim_count {
                    test(self.bvh.primitive_indices[slot as usize], &mut best);
                }
            } else {
                let (l, r) = (n.first_index, n.first_index + 1);
                let (dl, dr) = (box_d2(l), box_d2(r));
                // Nearer child on top of the stack.
                if dl < dr {
                    stack.push((dr, r));
                    stack.push((dl, l));
                } else {
                    stack.push((dl, l));
                    stack.push((dr, r));
                }
            }
        }
        surface.point(best.1, best.2)
    }
}

/// Closest point on triangle `t` to `p` and its barycentric coordinates (Ericson, Real-Time
/// Collision Detection, 5.1.5).
pub(crate) fn closest_on_triangle(p: DVec3, t: [DVec3; 3]) -> (DVec3, [f64; 3]) {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, [1.0 - v, v, 0.0]);
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, [0.0, 1.0 - w, w]);
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (a + ab * v + ac * w, [1.0 - v - w, v, w])
}
