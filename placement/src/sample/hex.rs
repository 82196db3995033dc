//! Near-hexagonal packing by Lloyd relaxation on the surface: each lens moves to the centroid of its
//! restricted Voronoi cell (see [`crate::voronoi`]) and is projected back onto the surface by a
//! closest-point query, until the lenses' RMS move falls below a tolerance. Starting from a Poisson-disk set,
//! this converges to the centroidal Voronoi tessellation, which is hexagonal wherever the surface
//! allows: pentagon/heptagon defects remain only where curvature forces them (and along the rare
//! grain boundary the start leaves).

use crate::sites::Sites;
use crate::surface::{BoundaryIndex, ClosestPoint, Surface, SurfacePoint};
use rayon::prelude::*;

/// A move whose target lies farther than this fraction of the spacing from the surface is refused.
pub(crate) const OFF_SURFACE: f64 = 0.3;

/// Parameters of the hexagonal relaxation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HexOptions {
    /// Stop once the root-mean-square move of an iteration falls below this fraction of the
    /// lattice spacing. (The largest move is no criterion: a few lenses at a gliding 5–7 defect keep
    /// moving long after the lattice has settled.)
    ///
    /// Default value: `0.001`.
    pub tolerance: f64,
    /// Stop after this many iterations regardless.
    ///
    /// Default value: `100`.
    pub max_iterations: usize,
    /// Over-relaxation factor: each lens moves this multiple of the way to its centroid. Values in
    /// (1, 2) speed Lloyd's slow convergence without changing its fixed point.
    ///
    /// Default value: `1.8`.
    pub over_relaxation: f64,
    /// The lattice grown to start from rejects a point closer than this fraction of the spacing to
    /// an existing one. Curvature compresses a grown lattice; the closer this is to 1, the sooner a
    /// dislocation relieves the strain (more, but smaller, defects).
    ///
    /// Default value: `0.75`.
    pub growth_separation: f64,
    /// After relaxation, pairs closer than this fraction of the spacing push apart (see
    /// [`crate::spread`]): a centroidal tessellation keeps short bonds at its 5–7 defect pairs.
    ///
    /// Default value: `0.86`.
    pub spread_radius: f64,
    /// Rounds of that spreading at most.
    ///
    /// Default value: `30`.
    pub spread_iterations: usize,
}

impl HexOptions {
    pub const DEFAULT: HexOptions = HexOptions {
        tolerance: 1e-3,
        max_iterations: 100,
        over_relaxation: 1.8,
        growth_separation: 0.75,
        spread_radius: 0.86,
        spread_iterations: 30,
    };

    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    pub fn with_max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations;
        self
    }
}

impl Default for HexOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// How a relaxation ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HexStats {
    pub iterations: usize,
    /// Largest move in the last iteration, as a fraction of the lattice spacing.
    pub last_move: f64,
    /// Root-mean-square move in the last iteration, as a fraction of the lattice spacing.
    pub last_rms: f64,
    pub converged: bool,
}

/// Relaxes `points` toward a centroidal Voronoi tessellation of `surface`.
/// `progress(iteration, last_move)` is called after each iteration.
pub fn relax_hex(
    surface: &Surface,
    closest: &ClosestPoint,
    boundary: Option<&BoundaryIndex>,
    mut points: Vec<SurfacePoint>,
    options: &HexOptions,
    progress: &mut dyn FnMut(usize, f64),
) -> (Vec<SurfacePoint>, HexStats) {
    let spacing = surface.hex_spacing(points.len());
    // Neighbours of a near-regular set lie within 1.2 a; the cell search widens itself where not.
    let search = 1.6 * spacing;
    let mut stats = HexStats::default();
    // The over-relaxed step can overshoot while the set is still far from regular; it is only used
    // once moves have become small.
    let calm = 0.05;
    while stats.iterations < options.max_iterations {
        let sites = Sites::new(surface, &points, search);
        let omega = if stats.iterations > 0 && stats.last_move < calm {
            options.over_relaxation
        } else {
            1.0
        };
        let moved: Vec<(SurfacePoint, f64)> = (0..points.len() as u32)
            .into_par_iter()
            .map(|i| {
                let p = points[i as usize];
                let cell = sites.cell(i as usize, boundary, search);
                if !cell.is_closed() {
                    return (p, 0.0);
                }
                let c = cell.centroid() * omega;
                let target = p.position + cell.t1 * c.x + cell.t2 * c.y;
                let q = closest.query(surface, target, Some(p.face));
                if q.position.distance(target) > OFF_SURFACE * spacing {
                    // The tangent plane does not describe the surface here (a fold): stay.
                    return (p, 0.0);
                }
                (q, q.position.distance(p.position))
            })
            .collect();
        stats.last_move = moved.iter().map(|m| m.1).fold(0.0, f64::max) / spacing;
        stats.last_rms = (moved.iter().map(|m| m.1 * m.1).sum::<f64>() / moved.len().max(1) as f64)
            .sqrt()
            / spacing;
        points = moved.into_iter().map(|m| m.0).collect();
        stats.iterations += 1;
        progress(stats.iterations, stats.last_move);
        if stats.last_rms < options.tolerance {
            stats.converged = true;
            break;
        }
    }
    (points, stats)
}
