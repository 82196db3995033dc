//! Soft-disk spreading (see [`crate::PoissonOptions::spread_radius`]): pairs closer than a radius
//! push apart until none is, or for at most some rounds. The last step of both methods.
//!
//! Updates are Jacobi (every push of a round from the same positions), so the result does not
//! depend on the thread count. A round only looks at the points a push could reach: a point that
//! did not move, and that no point which moved came near, has the same neighbours as in the last
//! round, where it had none too close. Late rounds, with a few defect pairs left, cost a few pairs.

use super::hex::OFF_SURFACE;
use crate::grid::PointGrid;
use crate::surface::{ClosestPoint, Surface, SurfacePoint};
use glam::DVec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Each point of a too-close pair moves this fraction of the overlap. A half would exactly resolve
/// an isolated pair, but in a crowded set the pushes of several neighbours partly cancel, and at
/// 0.6 the 100,000-lens hemisphere still had a third of its points pushed every round after 30
/// (rho 0.832); at 0.8 it settles within them (rho 0.859, of 0.86 asked). 1.0 settles too, but
/// overshoots into larger holes (coverage 0.895 against 0.882).
const SPREAD_STEP: f64 = 0.8;

/// Pairs closer than `radius` times the lattice spacing push apart, for at most `iterations`
/// rounds.
pub fn spread(
    surface: &Surface,
    closest: &ClosestPoint,
    mut points: Vec<SurfacePoint>,
    radius: f64,
    iterations: usize,
) -> Vec<SurfacePoint> {
    let target = radius * surface.hex_spacing(points.len());
    // The grid is rebuilt only once points may have left their cells: queries widen by `slack`.
    let slack = 0.25 * target;
    let mut sites: Vec<DVec3> = points.iter().map(|p| p.position).collect();
    let mut normals = surface.normals_at(&points);
    let mut grid: Option<PointGrid> = None;
    let mut drift = 0.0;
    let mut active: Vec<u32> = (0..points.len() as u32).collect();
    for _ in 0..iterations {
        if grid.is_none() || drift > slack {
            grid = Some(PointGrid::new(&sites, target + slack).with_normals(normals.clone()));
            drift = 0.0;
        }
        let grid = grid.as_ref().expect("built above");
        let near = Near::new(grid, &sites, &normals, target, slack);
        let pushes: Vec<(u32, DVec3)> = active
            .par_iter()
            .filter_map(|&i| {
                let p = sites[i as usize];
                let mut push = DVec3::ZERO;
                near.each(i, |j, d| {
                    push += (p - sites[j as usize]) / d * (SPREAD_STEP * (target - d))
                });
                (push != DVec3::ZERO).then_some((i, push))
            })
            .collect();
        if pushes.is_empty() {
            break;
        }
        drift += pushes.iter().map(|p| p.1.length()).fold(0.0, f64::max);
        let moved: Vec<(u32, SurfacePoint)> = pushes
            .par_iter()
            .map(|&(i, push)| {
                let p = points[i as usize];
                let aim = p.position + push;
                let q = closest.query_near(surface, aim, p.face, OFF_SURFACE * target);
                // A push off a fold would land on the far sheet: stay instead.
                (
                    i,
                    if q.position.distance(aim) > OFF_SURFACE * target {
                        p
                    } else {
                        q
                    },
                )
            })
            .collect();
        for &(i, q) in &moved {
            points[i as usize] = q;
            sites[i as usize] = q.position;
            normals[i as usize] = surface.normal_at(q.face as usize, q.bary);
        }
        // Next round: the pushed points and every point now too close to one (marked in
        // parallel: a mark is the same whichever thread sets it).
        let next: Vec<AtomicBool> = (0..points.len()).map(|_| AtomicBool::new(false)).collect();
        let near = Near::new(grid, &sites, &normals, target, slack);
        moved.par_iter().for_each(|&(i, _)| {
            next[i as usize].store(true, Ordering::Relaxed);
            near.each(i, |j, _| next[j as usize].store(true, Ordering::Relaxed));
        });
        active = (0..points.len() as u32)
            .filter(|&i| next[i as usize].load(Ordering::Relaxed))
            .collect();
    }
    points
}

/// The too-close pairs of the current positions, through a grid built on earlier ones.
struct Near<'a> {
    grid: &'a PointGrid,
    sites: &'a [DVec3],
    normals: &'a [DVec3],
    target: f64,
    /// `target` plus the drift since the grid was built.
    reach: f64,
}

impl<'a> Near<'a> {
    fn new(
        grid: &'a PointGrid,
        sites: &'a [DVec3],
        normals: &'a [DVec3],
        target: f64,
        slack: f64,
    ) -> Near<'a> {
        Near {
            grid,
            sites,
            normals,
            target,
            reach: target + slack,
        }
    }

    /// Calls `f(j, distance)` for every point facing `i` and closer to it than the target.
    fn each(&self, i: u32, mut f: impl FnMut(u32, f64)) {
        let p = self.sites[i as usize];
        self.grid.for_each_facing(
            self.sites,
            p,
            self.normals[i as usize],
            self.reach,
            |j, d| {
                if j != i && d > 0.0 && d < self.target {
                    f(j, d)
                }
            },
        );
    }
}
