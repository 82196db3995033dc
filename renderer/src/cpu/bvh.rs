//! Ray and point queries in f64 over an obvhs [`Bvh2`] (obvhs's own traversals are f32 and know
//! only triangles; the reference tracer needs exact spheres and f64 rays). The tree is built from
//! f32 boxes; its node boxes are kept in f64, widened by a slack so f32 rounding never prunes a true
//! hit. Traversal keeps its stack on the stack: the tracer makes millions of queries a second.

use glam::DVec3;
use obvhs::{aabb::Aabb, bvh2::Bvh2, BvhBuildParams};

/// A BVH over primitives known only by their boxes; the caller intersects the primitives.
pub(crate) struct BoxBvh {
    bvh: Bvh2,
    /// Each node's box in f64, slack included.
    bounds: Vec<(DVec3, DVec3)>,
}

/// A traversal stack kept on the call stack, spilling to the heap only past `N` entries (a tree
/// deeper than any this crate builds).
struct Stack<T: Copy, const N: usize> {
    inline: [T; N],
    len: usize,
    spill: Vec<T>,
}

impl<T: Copy, const N: usize> Stack<T, N> {
    fn new(fill: T) -> Self {
        Stack {
            inline: [fill; N],
            len: 0,
            spill: Vec::new(),
        }
    }

    fn push(&mut self, item: T) {
        if self.len < N {
            self.inline[self.len] = item;
            self.len += 1;
        } else {
            self.spill.push(item);
        }
    }

    fn pop(&mut self) -> Option<T> {
        if let Some(item) = self.spill.pop() {
            return Some(item);
        }
        self.len = self.len.checked_sub(1)?;
        Some(self.inline[self.len])
    }
}

/// Entries kept inline: the ordered traversal holds at most the tree's depth plus one.
const STACK: usize = 64;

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
            // A tree of better quality than the fast build's (fewer nodes visited a ray) and small
            // leaves: an exact f64 sphere test costs about what a box test does.
            let params = BvhBuildParams {
                max_prims_per_leaf: 2,
                ..BvhBuildParams::medium_build()
            };
            obvhs::bvh2::builder::build_bvh2(&aabbs, params, &mut Default::default())
        };
        let slack = DVec3::splat(4.0 * f32::EPSILON as f64 * extent.max(f64::MIN_POSITIVE));
        let bounds = bvh
            .nodes
            .iter()
            .map(|n| {
                let aabb = n.aabb();
                (aabb.min.as_dvec3() - slack, aabb.max.as_dvec3() + slack)
            })
            .collect();
        BoxBvh { bvh, bounds }
    }

    /// Entry distance of the ray into node `node`'s box, if it enters before `t_max`.
    fn enters(&self, node: u32, origin: DVec3, inv_dir: DVec3, t_max: f64) -> Option<f64> {
        let (lo, hi) = self.bounds[node as usize];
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
        let mut stack = Stack::<(f64, u32), STACK>::new((0.0, 0));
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
                (Some(a), Some(b)) if a <= b => {
                    stack.push((b, r));
                    stack.push((a, l));
                }
                (Some(a), Some(b)) => {
                    stack.push((a, l));
                    stack.push((b, r));
                }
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
        let mut stack = Stack::<u32, STACK>::new(0);
        stack.push(0);
        while let Some(node) = stack.pop() {
            let (lo, hi) = self.bounds[node as usize];
            if p.cmplt(lo).any() || p.cmpgt(hi).any() {
                continue;
            }
            let n = &self.bvh.nodes[node as usize];
            if n.is_leaf() {
                for slot in n.first_index..n.first_index + n.prim_count {
                    f(self.bvh.primitive_indices[slot as usize]);
                }
            } else {
                stack.push(n.first_index);
                stack.push(n.first_index + 1);
            }
        }
    }
}
