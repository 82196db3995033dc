//! Points on a surface with their normals and a grid over them: what every stage that looks at a
//! point's neighbours starts from (growth, relaxation, lens radii, metrics). It sits above the grid
//! (the neighbour queries) and the Voronoi cells (the tangent-plane cells), which know nothing of
//! each other or of it.

use crate::grid::PointGrid;
use crate::surface::{BoundaryIndex, Surface, SurfacePoint};
use crate::voronoi::{tangent_cell, TangentCell};
use glam::DVec3;

/// Points on a surface with their normals and a grid over them for facing queries: what every
/// stage that looks at a point's neighbours starts from.
pub(crate) struct Sites {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub grid: PointGrid,
}

impl Sites {
    /// Distance from site `i` to its nearest facing neighbour, searching out to `reach`.
    pub fn nearest(&self, i: usize, reach: f64) -> Option<f64> {
        self.grid
            .nearest(
                &self.positions,
                self.positions[i],
                Some(self.normals[i]),
                Some(i as u32),
                reach,
            )
            .map(|(_, d)| d)
    }

    /// The tangent-plane Voronoi cell of site `i`, searching from `search` out to four times it.
    pub fn cell(&self, i: usize, boundary: Option<&BoundaryIndex>, search: f64) -> TangentCell {
        tangent_cell(
            i as u32,
            &self.positions,
            self.normals[i],
            &self.grid,
            boundary,
            search,
            4.0 * search,
        )
    }

    pub fn new(surface: &Surface, points: &[SurfacePoint], cell: f64) -> Sites {
        let positions: Vec<DVec3> = points.iter().map(|p| p.position).collect();
        let normals = surface.normals_at(points);
        let grid = PointGrid::new(&positions, cell).with_normals(normals.clone());
        Sites {
            positions,
            normals,
            grid,
        }
    }
}
