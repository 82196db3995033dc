//! Near-hexagonal packing: the centroidal Voronoi tessellation of the surface, reached by L-BFGS
//! on the CVT energy (see [`super::cvt`]) from a grown lattice, until the sites' RMS distance to
//! their centroids falls below a tolerance. The CVT is hexagonal wherever the surface allows:
//! pentagon/heptagon defects remain only where curvature forces them (and along the rare grain
//! boundary the start leaves).

use super::cvt::{self, Domain, Minimiser};
use crate::surface::{BoundaryIndex, ClosestPoint, Surface, SurfacePoint};

/// A move whose target lies farther than this fraction of the spacing from the surface is refused.
pub(crate) const OFF_SURFACE: f64 = 0.3;

/// Parameters of the hexagonal relaxation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HexOptions {
    /// Stop once the root-mean-square distance from the lenses to their cells' centroids (the
    /// length of Lloyd's step, a measure of the energy's gradient) falls below this fraction of the
    /// lattice spacing. (The largest distance is no criterion: a few lenses at a gliding 5–7 defect
    /// keep moving long after the lattice has settled.)
    ///
    /// Default value: `0.001`.
    pub tolerance: f64,
    /// Stop after this many iterations regardless.
    ///
    /// Default value: `100`.
    pub max_iterations: usize,
    /// Steps L-BFGS remembers to estimate the energy's curvature. Geogram's CVT uses 7; more
    /// costs memory (two vectors per lens a step) and bought no fewer iterations on the hemisphere.
    ///
    /// Default value: `7`.
    pub history: usize,
    /// No lens moves farther than this many spacings in one step (the whole step is scaled down),
    /// so a quasi-Newton step is tried where the tangent-plane cells still describe the surface.
    ///
    /// Default value: `1.0`.
    pub max_step: f64,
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
    /// Rounds of that spreading at most (it stops early once no pair is too close). At 100,000
    /// lenses on the hemisphere it settles within 30; at 1,000,000 the scars of 5–7 pairs that a
    /// curved lattice needs are compressed over long rows, and spreading frees them slowly (about
    /// 11,000 points still pushing at every round): rho 0.754 after 30 rounds, 0.857 after 150, for
    /// 2.8–3.6 s of a 72–77 s bake in a quick hour (`cargo run --release -p placement --example
    /// scale -- 1000000 hex`).
    ///
    /// Default value: `150`.
    pub spread_iterations: usize,
}

impl HexOptions {
    pub const DEFAULT: HexOptions = HexOptions {
        tolerance: 1e-3,
        max_iterations: 100,
        history: 7,
        max_step: 1.0,
        growth_separation: 0.75,
        spread_radius: 0.86,
        spread_iterations: 150,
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
    /// Energy evaluations: one an iteration, more where a line search backtracked.
    pub evaluations: usize,
    /// Iterations whose quasi-Newton step went uphill and were replaced by Lloyd's step.
    pub restarts: usize,
    /// Root-mean-square distance from the lenses to their centroids at the end, over the spacing.
    pub last_rms: f64,
    pub converged: bool,
}

/// Relaxes `points` toward a centroidal Voronoi tessellation of `surface`.
/// `progress(iteration, rms)` is called after each iteration with the RMS distance of the lenses
/// to their centroids, over the spacing.
pub fn relax_hex(
    surface: &Surface,
    closest: &ClosestPoint,
    boundary: Option<&BoundaryIndex>,
    points: Vec<SurfacePoint>,
    options: &HexOptions,
    progress: &mut dyn FnMut(usize, f64),
) -> (Vec<SurfacePoint>, HexStats) {
    let domain = Domain {
        surface,
        closest,
        boundary,
        spacing: surface.hex_spacing(points.len()),
    };
    let minimiser = Minimiser {
        tolerance: options.tolerance,
        max_iterations: options.max_iterations,
        history: options.history.max(1),
        max_step: options.max_step,
    };
    let (points, ended) = cvt::minimise(&domain, points, &minimiser, progress);
    let stats = HexStats {
        iterations: ended.iterations,
        evaluations: ended.evaluations,
        restarts: ended.restarts,
        last_rms: ended.rms,
        converged: ended.converged,
    };
    (points, stats)
}

/// `iterations` plain Lloyd steps toward the centroidal tessellation: Poisson's settle, which
/// evens a blue-noise set without turning it into a lattice.
pub fn lloyd(
    surface: &Surface,
    closest: &ClosestPoint,
    boundary: Option<&BoundaryIndex>,
    points: Vec<SurfacePoint>,
    iterations: usize,
) -> Vec<SurfacePoint> {
    let domain = Domain {
        surface,
        closest,
        boundary,
        spacing: surface.hex_spacing(points.len()),
    };
    cvt::lloyd_steps(&domain, points, iterations)
}
