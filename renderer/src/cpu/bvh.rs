//! Ray and point queries in f64 over an obvhs [`Bvh2`] of f32 boxes (obvhs's own traversals are f32
//! and know only triangles; the reference tracer needs exact spheres and f64 rays). Boxes are
//! widened by a slack so f32 rounding never prunes a true hit.

use glam::DVec3;
use obvhs::{aabb::Aabb, bvh2::Bvh2, BvhBuildParams};

/// A BVH over primitives known only by their boxes; the caller intersects the primitives.
pub(crate) struct BoxBvh {
    bvh: Bvh2,
    slack: f64,
}

impl BoxBvh {
    /// Builds over `boxes` (min, max), indexed as given.
    pub fn new(boxes: &[(DVec3, DVec3)]) -> BoxBvh {
        let extent = boxes
            .iter()
            .map(|(lo, hi)| lo.abs().max(hi.abs()).max_element())
            .fold(0.0, f64::max);
        let aabbs: Vec<Aabb> = boxes
            .iter()
            .map(|(lo, hi)| Aabb::new(lo.as_vec3a(), hi.as_vec3a()))
            .collect();
        let bvh = if aabbs.is_empty() {
            Bvh2::default()
        } else {
            obvhs::bvh2::builder::build_bvh2(
                &aabbs,
                BvhBuildParams::fast_build(),
                &mut Default::default(),
            )
        };
        BoxBvh {
            bvh,
            slack: 4.0 * f32::EPSILON as f64 * extent.max(f64::MIN_POSITIVE),
        }
    }

    fn bounds(&self, node: u32) -> (DVec3, DVec3) {
        let aabb = self.bvh.nodes[node as usize].aabb();
        let s = DVec3::splat(self.slack);
        (aabb.min.as_dvec3() - s, aabb.max.as_dvec3() + s)
    }

    /// Entry distance of the ray into node `node`'s box, if it enters before `t_max`.
    fn enters(&self, node: u32, origin: DVec3, inv_dir: DVec3, t_max: f64) -> Option<f64> {
        let (lo, hi) = self.bounds(node);
        let t0 = (lo - origin) * inv_dir;
        let t1 = (hi - origin) * inv_dir;
        // NaN (0 * inf, a ray in a slab's plane) must not reject: max/min ignore NaN operands.
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(t_max);
        (near <= far).then_some(near)
    }

    /// The nearest hit along the ray: `hit(primitive)` returns the primitive's hit distance or
    /// `None`; nodes entered beyond the best hit so far are skipped. Returns (distance, primitive).
    pub fn closest(
        &self,
        origin: DVec3,
        dir: DVec3,
        mut t_max: f64,
        mut hit: impl FnMut(u32) -> Option<f64>,
    ) -> Option<(f64, u32)> {
        if self.bvh.nodes.is_empty() {
            return None;
        }
        let inv_dir = dir.recip();
        let mut best = None;
        let mut stack: Vec<(f64, u32)> = Vec::with_capacity(64);
        if let Some(t) = self.enters(0, origin, inv_dir, t_max) {
            stack.push((t, 0));
        }
        while let Some((t_node, node)) = stack.pop() {
            if t_node > t_max {
                continue;
            }
            let n = &self.bvh.nodes[node as usize];
            if n.is_leaf() {
                for slot in n.first_index..n.first_index + n.prim_count {
                    let prim = self.bvh.primitive_indices[slot as usize];
                    if let Some(t) = hit(prim).filter(|&t| t < t_max) {
                        t_max = t;
                        best = Some((t, prim));
                    }
                }
                continue;
            }
            let (l, r) = (n.first_index, n.first_index + 1);
            let tl = self.enters(l, origin, inv_dir, t_max);
            let tr = self.enters(r, origin, inv_dir, t_max);
            // Nearer child on top of the stack.
            match (tl, tr) {
                (Some(a), Some(b)) if a <= b => stack.extend([(b, r), (a, l)]),
                (Some(a), Some(b)) => stack.extend([(a, l), (b, r)]),
                (Some(a), None) => stack.push((a, l)),
                (None, Some(b)) => stack.push((b, r)),
                (None, None) => {}
            }
        }
        best
    }

    /// Calls `f(primitive)` for every primitive whose box contains `p`.
    pub fn containing(&self, p: DVec3, mut f: impl FnMut(u32)) {
        if self.bvh.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0u32];
        while let Some(node) = stack.pop() {
            let (lo, hi) = self.bounds(node);
            if p.cmplt(lo).any() || p.cmpgt(hi).any() {
                continue;
            }
            let n = &self.bvh.nodes[node as usize];
            if n.is_leaf() {
                for slot in n.first_index..n.first_index + n.prim_count {
                    f(self.bvh.primitive_indices[slot as usize]);
                }
            } else {
                stack.extend([n.first_index, n.first_index + 1]);
            }
        }
    }
}
