//! Lenses: a centre on the surface, an outward optical axis, a radius and the local spacing.

use crate::sites::SiteCells;
use crate::surface::{BoundaryIndex, Surface, SurfacePoint};
use glam::DVec3;
use rayon::prelude::*;

/// One lens in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lens {
    pub center: DVec3,
    /// Unit outward optical axis.
    pub axis: DVec3,
    pub radius: f64,
    /// Local lens spacing: mean distance to the lens's Voronoi neighbours.
    pub spacing: f64,
}

/// How lens radii are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum RadiusMode {
    /// Half the distance to the nearest neighbour, so neighbouring spheres touch (an imported radius
    /// wins where the file gives one).
    #[default]
    HalfNearest,
    /// One radius for every lens.
    Fixed(f64),
    /// Each lens grows to reach the farthest point of its Voronoi cell, so every surface point lies
    /// under a sphere ("spheres arranged without intervals").
    Cover,
}

impl RadiusMode {
    pub fn code(self) -> u32 {
        match self {
            RadiusMode::HalfNearest => 0,
            RadiusMode::Fixed(_) => 1,
            RadiusMode::Cover => 2,
        }
    }
}

/// Builds lenses at `points`. `axes` and `radii` override the surface normal and the radius mode
/// per lens where given (imported data).
pub fn build_lenses(
    surface: &Surface,
    boundary: Option<&BoundaryIndex>,
    points: &[SurfacePoint],
    axes: Option<&[Option<DVec3>]>,
    radii: Option<&[Option<f64>]>,
    mode: RadiusMode,
) -> Vec<Lens> {
    lenses_of(
        &SiteCells::new(surface, boundary, points),
        points,
        axes,
        radii,
        mode,
    )
}

/// [`build_lenses`] from the sites' cells, found already.
pub(crate) fn lenses_of(
    cells: &SiteCells,
    points: &[SurfacePoint],
    axes: Option<&[Option<DVec3>]>,
    radii: Option<&[Option<f64>]>,
    mode: RadiusMode,
) -> Vec<Lens> {
    let (sites, spacing) = (&cells.sites, cells.spacing);
    (0..points.len())
        .into_par_iter()
        .map(|i| {
            let p = points[i];
            let normal = sites.normals[i];
            let axis = axes.and_then(|a| a[i]).unwrap_or(normal);
            let cell = &cells.cells[i];
            let nearest = cells.nearest[i];
            let neighbour_distances: Vec<f64> = cell
                .neighbours()
                .map(|j| sites.positions[j as usize].distance(p.position))
                .collect();
            let local = if neighbour_distances.is_empty() {
                nearest.unwrap_or(spacing)
            } else {
                neighbour_distances.iter().sum::<f64>() / neighbour_distances.len() as f64
            };
            let radius = match mode {
                RadiusMode::Fixed(r) => r,
                // An open cell (at a fold) has no farthest point to reach; its nearest neighbour is the gap.
                RadiusMode::Cover if cell.is_closed() => cell.radius() * (1.0 + 1e-9),
                RadiusMode::Cover => nearest.unwrap_or(spacing),
                RadiusMode::HalfNearest => radii
                    .and_then(|r| r[i])
                    .unwrap_or(0.5 * nearest.unwrap_or(spacing)),
            };
            Lens {
                center: p.position,
                axis,
                radius,
                spacing: local,
            }
        })
        .collect()
}
