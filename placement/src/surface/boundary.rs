//! Distance to the surface's boundary (its open rim), for interior tests and cell clipping.

use super::Surface;
use crate::grid::PointGrid;
use glam::DVec3;

/// Boundary edges indexed by points sampled along them.
pub struct BoundaryIndex {
    /// (start, end, a point of the adjacent face off the edge) per boundary edge.
    edges: Vec<[DVec3; 3]>,
    samples: Vec<DVec3>,
    sample_edge: Vec<u32>,
    step: f64,
    grid: PointGrid,
}

impl BoundaryIndex {
    /// Indexes the boundary with samples at most `step` apart, for queries of radius about `reach`.
    pub fn new(surface: &Surface, step: f64, reach: f64) -> BoundaryIndex {
        let mut third = crate::grid::WordMap::default();
        for t in &surface.triangles {
            for k in 0..3 {
                third.insert((t[k], t[(k + 1) % 3]), t[(k + 2) % 3]);
            }
        }
        let mut edges = Vec::new();
        let mut samples = Vec::new();
        let mut sample_edge = Vec::new();
        for (e, &[a, b]) in surface.boundary_edges.iter().enumerate() {
            let (pa, pb) = (surface.positions[a as usize], surface.positions[b as usize]);
            let inner = third
                .get(&(a, b))
                .or_else(|| third.get(&(b, a)))
                .map(|&c| surface.positions[c as usize])
                .unwrap_or(pa);
            edges.push([pa, pb, inner]);
            let n = ((pb - pa).length() / step).ceil().max(1.0) as usize;
            for k in 0..=n {
                samples.push(pa.lerp(pb, k as f64 / n as f64));
                sample_edge.push(e as u32);
            }
        }
        let grid = PointGrid::new(&samples, reach.max(step).max(1e-300));
        BoundaryIndex {
            edges,
            samples,
            sample_edge,
            step,
            grid,
        }
    }

    /// Boundary edges that may lie within `radius` of `p`, each once, as (start, end, inner point).
    pub fn edges_near(&self, p: DVec3, radius: f64) -> Vec<[DVec3; 3]> {
        let mut ids: Vec<u32> = Vec::new();
        self.grid
            .for_each_within(&self.samples, p, radius + self.step, |s, _| {
                ids.push(self.sample_edge[s as usize])
            });
        ids.sort_unstable();
        ids.dedup();
        ids.into_iter().map(|e| self.edges[e as usize]).collect()
    }

    /// The points sampled along the edges: [`BoundaryIndex::edges_near`] finds an edge near `p`
    /// only where one of its samples lies within the radius and [`BoundaryIndex::step`] of `p`.
    pub fn samples(&self) -> &[DVec3] {
        &self.samples
    }

    /// The largest distance between consecutive samples of an edge.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Exact distance from `p` to the boundary if it is below `radius`.
    pub fn distance_within(&self, p: DVec3, radius: f64) -> Option<f64> {
        self.edges_near(p, radius)
            .into_iter()
            .map(|[a, b, _]| segment_distance(p, a, b))
            .filter(|&d| d < radius)
            .min_by(f64::total_cmp)
    }
}

fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}
