//! Area-weighted random points on the surface.

use super::Surface;
use glam::DVec3;
use rand::RngExt;

/// A point on a face of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    pub position: DVec3,
    pub face: u32,
    /// Barycentric coordinates on `face`.
    pub bary: [f64; 3],
}

impl Surface {
    /// `count` points distributed uniformly by area. Each face first gets the whole number of points
    /// its area is due, the remainder is drawn by area: this keeps candidate density even across
    /// faces without biasing it.
    pub fn sample_uniform(&self, count: usize, rng: &mut impl rand::Rng) -> Vec<SurfacePoint> {
        let per_area = count as f64 / self.total_area;
        let mut faces: Vec<u32> = Vec::with_capacity(count);
        let mut remainder_cdf = Vec::with_capacity(self.areas.len());
        let mut acc = 0.0;
        for (f, &a) in self.areas.iter().enumerate() {
            let due = a * per_area;
            let whole = due.floor() as usize;
            faces.extend(std::iter::repeat_n(f as u32, whole));
            acc += due - whole as f64;
            remainder_cdf.push(acc);
        }
        while faces.len() < count {
            let x = rng.random::<f64>() * acc;
            let f = remainder_cdf
                .partition_point(|&c| c <= x)
                .min(self.areas.len() - 1);
            faces.push(f as u32);
        }
        faces.truncate(count);
        faces
            .into_iter()
            .map(|face| self.random_point_on(face, rng))
            .collect()
    }

    fn random_point_on(&self, face: u32, rng: &mut impl rand::Rng) -> SurfacePoint {
        let (u, v): (f64, f64) = (rng.random(), rng.random());
        let s = u.sqrt();
        let bary = [1.0 - s, s * (1.0 - v), s * v];
        self.point(face, bary)
    }

    /// The point at barycentric `bary` on `face`.
    pub fn point(&self, face: u32, bary: [f64; 3]) -> SurfacePoint {
        let [a, b, c] = self.corners(face as usize);
        SurfacePoint {
            position: a * bary[0] + b * bary[1] + c * bary[2],
            face,
            bary,
        }
    }
}
