//! Centroidal Voronoi tessellation of the surface: the CVT energy and its two minimisers.
//!
//! The energy of sites `x_i` is `F = Σ_i ∫_{V_i} |y − x_i|² dA` over their restricted Voronoi cells
//! `V_i` (each taken in its site's tangent plane, see [`crate::voronoi`]); its gradient is
//! `∂F/∂x_i = 2 m_i (x_i − c_i)`, with `m_i` the cell's area and `c_i` its centroid (Du, Faber and
//! Gunzburger 1999). Lloyd's step `x_i ← c_i` is the gradient step preconditioned by `1/(2 m_i)`:
//! it removes an error one lens wide at once, but a density gradient across the eye only by
//! diffusion, in a number of steps that grows with the lens count (at 100,000 lenses 100 steps
//! left the lattice compressed by 15% in places). [`minimise`] is L-BFGS on `F` with that
//! preconditioner (Liu et al. 2009, "On centroidal Voronoi tessellation — energy smoothness and
//! fast computation", as geogram does): its last few steps estimate the curvature along such
//! long modes and move them together. A step leaves the surface and comes back by a closest-point
//! query, so the iteration is projected L-BFGS; its line search and restart keep every accepted
//! step a descent.

use super::hex::OFF_SURFACE;
use crate::sites::{Listed, NeighbourLists};
use crate::surface::{BoundaryIndex, ClosestPoint, Surface, SurfacePoint};
use crate::voronoi::{tangent_cell, Neighbours};
use glam::DVec3;
use rayon::prelude::*;
use std::collections::VecDeque;

/// A moved point whose foot on its old face lies inside that face and within this many spacings
/// of it stays on that face without a closest-point search: most late steps are a thousandth of
/// a spacing.
const NEAR: f64 = 0.05;

/// How much farther than the cell search the neighbour lists reach, in spacings: they last until
/// a fiftieth of the sites have moved half this far (at 100,000 lenses they were rebuilt 14 times
/// in 59 evaluations; 0.3 and 0.6 measured no faster).
const SKIN: f64 = 0.4;

/// Everything the cells of one set of sites say: the energy and, per site, its gradient and
/// inverse preconditioner.
struct Evaluation {
    energy: f64,
    /// `∂F/∂x_i`, in the site's tangent plane.
    gradient: Vec<DVec3>,
    /// `1 / (2 m_i)`, or 0 where the cell is not closed (such a site stays put).
    inverse_mass: Vec<f64>,
}

impl Evaluation {
    /// `near_boundary(i)`: whether the boundary may clip site `i`'s cell (the others are not
    /// looked up in it).
    fn new(
        positions: &[DVec3],
        normals: &[DVec3],
        near: &dyn Neighbours,
        boundary: Option<&BoundaryIndex>,
        near_boundary: impl Fn(usize) -> bool + Sync,
        search: f64,
    ) -> Evaluation {
        let per_site: Vec<(f64, DVec3, f64)> = (0..positions.len())
            .into_par_iter()
            .map(|i| {
                let cell = tangent_cell(
                    i as u32,
                    positions,
                    normals[i],
                    near,
                    boundary.filter(|_| near_boundary(i)),
                    search,
                    MAX_SEARCH * search,
                );
                if !cell.is_closed() {
                    return (0.0, DVec3::ZERO, 0.0);
                }
                let m = cell.moments();
                if m.area <= 0.0 {
                    return (0.0, DVec3::ZERO, 0.0);
                }
                let to_centroid = cell.t1 * m.centroid.x + cell.t2 * m.centroid.y;
                (m.energy, -2.0 * m.area * to_centroid, 0.5 / m.area)
            })
            .collect();
        // Summed in order, so the result does not depend on the thread count.
        Evaluation {
            energy: per_site.iter().map(|e| e.0).sum(),
            gradient: per_site.iter().map(|e| e.1).collect(),
            inverse_mass: per_site.iter().map(|e| e.2).collect(),
        }
    }

    /// Lloyd's step for site `i`: the way to its centroid.
    fn lloyd(&self, i: usize) -> DVec3 {
        -self.gradient[i] * self.inverse_mass[i]
    }

    /// Root-mean-square distance from the sites to their centroids: the stationarity measure.
    fn rms_lloyd(&self) -> f64 {
        let n = self.gradient.len().max(1) as f64;
        ((0..self.gradient.len())
            .map(|i| self.lloyd(i).length_squared())
            .sum::<f64>()
            / n)
            .sqrt()
    }
}

/// The cell search widens itself to this many times its first radius where a cell is not closed.
const MAX_SEARCH: f64 = 4.0;

/// The neighbour lists of a relaxation's sites, and which of the sites (where they were when the
/// lists were built) lie near enough to the boundary that it may clip their cells: most do not,
/// and need not look it up at every evaluation.
struct Lists {
    neighbours: NeighbourLists,
    near_boundary: Vec<bool>,
}

impl Lists {
    fn new(
        positions: &[DVec3],
        boundary: Option<&BoundaryIndex>,
        search: f64,
        spacing: f64,
    ) -> Lists {
        let skin = SKIN * spacing;
        let neighbours = NeighbourLists::new(positions, search, skin);
        let mut near_boundary = vec![false; positions.len()];
        if let Some(boundary) = boundary {
            // A cell search reaches `MAX_SEARCH` times its first radius at most and looks up the
            // boundary samples within that and one sample step (`BoundaryIndex::edges_near`); a
            // site that is no mover has moved at most half the skin. Marked from the samples'
            // side: they are far fewer than the sites.
            let reach = MAX_SEARCH * search + boundary.step() + 0.5 * skin;
            let marked: Vec<u32> = boundary
                .samples()
                .par_iter()
                .flat_map_iter(|&s| {
                    let mut near = Vec::new();
                    neighbours.for_each_built_within(s, reach, |i| near.push(i));
                    near
                })
                .collect();
            for i in marked {
                near_boundary[i as usize] = true;
            }
        }
        Lists {
            neighbours,
            near_boundary,
        }
    }
}

/// What one relaxation is given: the surface, its closest-point query and boundary, and the
/// lattice spacing that scales every distance.
pub(crate) struct Domain<'a> {
    pub surface: &'a Surface,
    pub closest: &'a ClosestPoint,
    pub boundary: Option<&'a BoundaryIndex>,
    pub spacing: f64,
}

impl Domain<'_> {
    /// Neighbours of a near-regular set lie within 1.2 a; the cell search widens itself where not.
    fn search(&self) -> f64 {
        1.6 * self.spacing
    }

    /// The cells of `points`, their neighbours read from `lists` (rebuilt first where the sites
    /// have moved too far from where they were built, or there are none yet).
    fn evaluate(&self, points: &[SurfacePoint], lists: &mut Option<Lists>) -> Evaluation {
        let positions: Vec<DVec3> = points.par_iter().map(|p| p.position).collect();
        let normals = self.surface.normals_at(points);
        let search = self.search();
        let movers = match lists.as_ref().and_then(|l| l.neighbours.movers(&positions)) {
            Some(movers) => movers,
            None => {
                *lists = Some(Lists::new(&positions, self.boundary, search, self.spacing));
                Vec::new()
            }
        };
        let lists = lists.as_ref().expect("built above");
        let near = Listed::new(&lists.neighbours, &positions, &normals, movers);
        // A mover may have come near the boundary since the lists were built.
        Evaluation::new(
            &positions,
            &normals,
            &near,
            self.boundary,
            |i| lists.near_boundary[i] || near.is_mover(i),
            search,
        )
    }

    /// Moves each point by `step(i)` and back onto the surface (see [`NEAR`]); a target farther than
    /// [`OFF_SURFACE`] spacings from it (the tangent plane does not describe the surface there: a
    /// fold) leaves its point where it was.
    fn moved(
        &self,
        points: &[SurfacePoint],
        step: impl Fn(usize) -> DVec3 + Sync,
    ) -> Vec<SurfacePoint> {
        points
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let d = step(i);
                if d == DVec3::ZERO {
                    return *p;
                }
                let target = p.position + d;
                let q = self
                    .closest
                    .query_near(self.surface, target, p.face, NEAR * self.spacing);
                if q.position.distance(target) > OFF_SURFACE * self.spacing {
                    *p
                } else {
                    q
                }
            })
            .collect()
    }
}

/// `iterations` plain Lloyd steps: Poisson's settle, which must stop short of a lattice.
pub(crate) fn lloyd_steps(
    domain: &Domain,
    mut points: Vec<SurfacePoint>,
    iterations: usize,
) -> Vec<SurfacePoint> {
    let mut lists = None;
    for _ in 0..iterations {
        let e = domain.evaluate(&points, &mut lists);
        points = domain.moved(&points, |i| e.lloyd(i));
    }
    points
}

/// How L-BFGS is run; see [`crate::HexOptions`] for each.
pub(crate) struct Minimiser {
    pub tolerance: f64,
    pub max_iterations: usize,
    pub history: usize,
    pub max_step: f64,
}

/// How a minimisation ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Ended {
    pub iterations: usize,
    /// Energy evaluations (one an iteration, more where the line search backtracked).
    pub evaluations: usize,
    /// Iterations whose quasi-Newton step failed and fell back to Lloyd's.
    pub restarts: usize,
    /// RMS distance of the sites to their centroids at the end, over the spacing.
    pub rms: f64,
    pub converged: bool,
}

/// Armijo's sufficient-decrease constant (the usual 1e-4: accept nearly any decrease).
const ARMIJO: f64 = 1e-4;
/// Halvings of a quasi-Newton step before it is given up for Lloyd's.
const BACKTRACKS: usize = 3;

/// L-BFGS on the CVT energy from `points` until the RMS distance of the sites to their centroids
/// falls below `tolerance` spacings. `progress(iteration, rms)` is called after each iteration.
pub(crate) fn minimise(
    domain: &Domain,
    mut points: Vec<SurfacePoint>,
    options: &Minimiser,
    progress: &mut dyn FnMut(usize, f64),
) -> (Vec<SurfacePoint>, Ended) {
    let a = domain.spacing;
    let mut ended = Ended::default();
    let mut lists = None;
    let mut current = domain.evaluate(&points, &mut lists);
    ended.evaluations = 1;
    // (s, y, 1 / s·y) of the last steps, newest last.
    let mut history: VecDeque<(Vec<DVec3>, Vec<DVec3>, f64)> = VecDeque::new();
    loop {
        ended.rms = current.rms_lloyd() / a;
        if ended.rms < options.tolerance {
            ended.converged = true;
            break;
        }
        if ended.iterations >= options.max_iterations {
            break;
        }
        let g = &current.gradient;
        let mut accepted = None;
        if !history.is_empty() {
            let d = direction(&history, g, &current.inverse_mass);
            let slope = dot(g, &d);
            if slope < 0.0 {
                let longest = d.iter().map(|v| v.length()).fold(0.0, f64::max);
                let mut alpha = (options.max_step * a / longest.max(1e-300)).min(1.0);
                for _ in 0..=BACKTRACKS {
                    let trial = domain.moved(&points, |i| d[i] * alpha);
                    let e = domain.evaluate(&trial, &mut lists);
                    ended.evaluations += 1;
                    if e.energy <= current.energy + ARMIJO * alpha * slope {
                        accepted = Some((trial, e));
                        break;
                    }
                    alpha *= 0.5;
                }
            }
        }
        let (next, e) = accepted.unwrap_or_else(|| {
            // No history yet, or its step went uphill: Lloyd's step, which always descends, and
            // the curvature estimate starts again from it.
            if !history.is_empty() {
                ended.restarts += 1;
                history.clear();
            }
            let next = domain.moved(&points, |i| current.lloyd(i));
            let e = domain.evaluate(&next, &mut lists);
            ended.evaluations += 1;
            (next, e)
        });
        let s: Vec<DVec3> = next
            .par_iter()
            .zip(&points)
            .map(|(q, p)| q.position - p.position)
            .collect();
        let y: Vec<DVec3> = e.gradient.par_iter().zip(g).map(|(a, b)| *a - *b).collect();
        let sy = dot(&s, &y);
        // Only a pair with positive curvature keeps the inverse-Hessian estimate positive definite.
        if sy > 1e-300 {
            if history.len() == options.history {
                history.pop_front();
            }
            history.push_back((s, y, 1.0 / sy));
        }
        points = next;
        current = e;
        ended.iterations += 1;
        progress(ended.iterations, current.rms_lloyd() / a);
    }
    (points, ended)
}

/// The two-loop recursion: `−H g` for the inverse Hessian that the history and the scaled Lloyd
/// preconditioner `γ / (2 m_i)` describe (Nocedal and Wright, algorithm 7.4).
fn direction(
    history: &VecDeque<(Vec<DVec3>, Vec<DVec3>, f64)>,
    g: &[DVec3],
    inverse_mass: &[f64],
) -> Vec<DVec3> {
    let mut q = g.to_vec();
    let mut alphas = Vec::with_capacity(history.len());
    for (s, y, rho) in history.iter().rev() {
        let alpha = rho * dot(s, &q);
        axpy(&mut q, -alpha, y);
        alphas.push(alpha);
    }
    let (s, y, _) = history.back().expect("called with a history");
    let dy: Vec<DVec3> = y
        .par_iter()
        .zip(inverse_mass)
        .map(|(v, h)| *v * *h)
        .collect();
    let gamma = dot(s, y) / dot(y, &dy).max(1e-300);
    let mut r: Vec<DVec3> = q
        .par_iter()
        .zip(inverse_mass)
        .map(|(v, h)| *v * (gamma * h))
        .collect();
    for ((s, y, rho), alpha) in history.iter().zip(alphas.iter().rev()) {
        let beta = rho * dot(y, &r);
        axpy(&mut r, alpha - beta, s);
    }
    // Sites with an open cell stay where they are.
    r.par_iter_mut().zip(inverse_mass).for_each(|(v, h)| {
        if *h == 0.0 {
            *v = DVec3::ZERO;
        } else {
            *v = -*v;
        }
    });
    r
}

fn dot(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.iter().zip(b).map(|(u, v)| u.dot(*v)).sum()
}

/// In parallel: each element on its own, the same on any thread count. (The dot products stay
/// serial, their sums in one order.)
fn axpy(y: &mut [DVec3], alpha: f64, x: &[DVec3]) {
    y.par_iter_mut().zip(x).for_each(|(v, u)| *v += *u * alpha);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;
    use crate::sample::{eliminate, PoissonOptions};
    use crate::surface::SurfaceOptions;
    use crate::{procedural, Surface};

    /// `count` Poisson points on `mesh`, with what a [`Domain`] over them borrows.
    struct Setup {
        surface: Surface,
        closest: ClosestPoint,
        boundary: BoundaryIndex,
        points: Vec<SurfacePoint>,
        spacing: f64,
    }

    impl Setup {
        fn new(mesh: &Mesh, count: usize) -> Setup {
            let surface = Surface::new(mesh, &SurfaceOptions::DEFAULT).unwrap();
            let closest = ClosestPoint::new(&surface);
            let points = eliminate(&surface, count, 1, &PoissonOptions::DEFAULT);
            let spacing = surface.hex_spacing(points.len());
            let boundary = BoundaryIndex::new(&surface, 0.25 * spacing, 2.5 * spacing);
            Setup {
                surface,
                closest,
                boundary,
                points,
                spacing,
            }
        }

        fn domain(&self) -> Domain<'_> {
            Domain {
                surface: &self.surface,
                closest: &self.closest,
                boundary: Some(&self.boundary),
                spacing: self.spacing,
            }
        }
    }

    #[test]
    fn gradient_is_the_derivative_of_the_energy() {
        // A flat square, where the tangent-plane cells are the exact Voronoi cells.
        let mesh = crate::procedural::rectangle(1.0, 1.0);
        let setup = Setup::new(&mesh, 400);
        let (points, a, domain) = (&setup.points, setup.spacing, setup.domain());
        let g = domain.evaluate(points, &mut None).gradient;
        // Sites inside and at the boundary, whose cells the square clips.
        for target in [DVec3::new(0.5, 0.5, 0.0), DVec3::new(0.5, 0.0, 0.0)] {
            let i = (0..points.len())
                .min_by(|&i, &j| {
                    let d = |k: usize| points[k].position.distance(target);
                    d(i).total_cmp(&d(j))
                })
                .unwrap();
            assert!(g[i].length() > 0.0);
            let h = 1e-6 * a;
            for axis in [DVec3::X, DVec3::Y] {
                let energy = |offset: f64| {
                    let mut moved = points.clone();
                    moved[i].position += axis * offset;
                    domain.evaluate(&moved, &mut None).energy
                };
                let numeric = (energy(h) - energy(-h)) / (2.0 * h);
                assert!(
                    (numeric - g[i].dot(axis)).abs() < 1e-4 * g[i].length(),
                    "site {i} along {axis}: finite difference {numeric:e}, gradient {:e}",
                    g[i].dot(axis)
                );
            }
        }
    }

    #[test]
    fn every_site_the_boundary_may_clip_is_marked() {
        let mesh = crate::procedural::rectangle(1.0, 1.0);
        let setup = Setup::new(&mesh, 2000);
        let (a, domain) = (setup.spacing, setup.domain());
        let built: Vec<DVec3> = setup.points.iter().map(|p| p.position).collect();
        let lists = Lists::new(&built, domain.boundary, domain.search(), a);
        // Sites that have moved up to just under half the skin (in the plane), toward the rim.
        let reach = MAX_SEARCH * domain.search();
        for (i, p) in built.iter().enumerate() {
            let toward = (*p - DVec3::new(0.5, 0.5, 0.0)).normalize_or_zero();
            let moved = *p + toward * 0.49 * SKIN * a;
            let clips = !setup.boundary.edges_near(moved, reach).is_empty();
            assert!(!clips || lists.near_boundary[i], "site {i} at {p}");
        }
        assert!(
            lists.near_boundary.iter().any(|near| !near),
            "the middle of the square is far from its rim"
        );
    }

    #[test]
    fn lbfgs_converges_where_lloyd_at_the_same_cost_has_not() {
        let setup = Setup::new(&procedural::hemisphere(1.0, 48, 96), 10_000);
        let (points, a, domain) = (setup.points.clone(), setup.spacing, setup.domain());
        let options = Minimiser {
            tolerance: 1e-3,
            max_iterations: 200,
            history: 7,
            max_step: 1.0,
        };
        let (relaxed, ended) = minimise(&domain, points.clone(), &options, &mut |_, _| {});
        assert!(ended.converged, "{ended:?}");
        let e = domain.evaluate(&relaxed, &mut None);
        assert!(
            e.rms_lloyd() / a < 1e-3,
            "the reported stop is the real one"
        );
        let lloyd = lloyd_steps(&domain, points, ended.evaluations);
        let l = domain.evaluate(&lloyd, &mut None);
        assert!(
            l.rms_lloyd() / a > 2.0 * options.tolerance,
            "{} Lloyd steps are {:.1e} a from their centroids",
            ended.evaluations,
            l.rms_lloyd() / a
        );
        assert!(
            e.energy < l.energy,
            "L-BFGS {:e}, Lloyd {:e}",
            e.energy,
            l.energy
        );
    }
}
