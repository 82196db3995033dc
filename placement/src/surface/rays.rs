//! Rays against a triangle mesh, by an obvhs BVH: the first hit along a ray, and whether a ray
//! leaves the mesh without hitting it. f32 throughout, relative to the mesh's centre (what these
//! queries decide — a lift a hundredth of a lens radius, outside or inside — needs no more).

use glam::{DVec3, Vec3A};
use obvhs::{bvh2::Bvh2, ray::Ray, ray::RayHit, triangle::Triangle, BvhBuildParams};

/// Ray queries over a fixed set of triangles.
pub struct TriangleRays {
    bvh: Bvh2,
    triangles: Vec<Triangle>,
    origin: DVec3,
}

impl TriangleRays {
    /// Builds over the triangles `indices` of `positions`.
    pub fn new(positions: &[DVec3], indices: &[[u32; 3]]) -> TriangleRays {
        let (lo, hi) = positions
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            });
        let origin = if positions.is_empty() {
            DVec3::ZERO
        } else {
            (lo + hi) * 0.5
        };
        let local = |i: u32| (positions[i as usize] - origin).as_vec3a();
        let triangles: Vec<Triangle> = indices
            .iter()
            .map(|&[a, b, c]| Triangle {
                v0: local(a),
                v1: local(b),
                v2: local(c),
            })
            .collect();
        let bvh = if triangles.is_empty() {
            Bvh2::default()
        } else {
            obvhs::bvh2::builder::build_bvh2_from_tris(
                &triangles,
                BvhBuildParams::fast_build(),
                &mut Default::default(),
            )
        };
        TriangleRays {
            bvh,
            triangles,
            origin,
        }
    }

    fn ray(&self, from: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Ray {
        Ray::new(
            (from - self.origin).as_vec3a(),
            Vec3A::from(dir.as_vec3()),
            t_min as f32,
            t_max as f32,
        )
    }

    /// The nearest hit within (`t_min`, `t_max`) along the ray: (distance, triangle).
    pub fn first_hit(&self, from: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Option<(f64, u32)> {
        if self.triangles.is_empty() {
            return None;
        }
        let mut hit = RayHit::none();
        let found =
            self.bvh
                .ray_traverse(self.ray(from, dir, t_min, t_max), &mut hit, |ray, slot| {
                    self.triangles[self.bvh.primitive_indices[slot] as usize].intersect(ray)
                });
        found.then(|| {
            (
                hit.t as f64,
                self.bvh.primitive_indices[hit.primitive_id as usize],
            )
        })
    }

    /// Whether the ray from `from` (beyond `t_min`) leaves without hitting any triangle other
    /// than `skip`.
    pub fn escapes(&self, from: DVec3, dir: DVec3, t_min: f64, skip: Option<u32>) -> bool {
        if self.triangles.is_empty() {
            return true;
        }
        self.bvh
            .ray_traverse_miss(self.ray(from, dir, t_min, f64::INFINITY), |ray, slot| {
                let face = self.bvh.primitive_indices[slot];
                if Some(face) == skip {
                    return f32::INFINITY;
                }
                self.triangles[face as usize].intersect(ray)
            })
    }
}
