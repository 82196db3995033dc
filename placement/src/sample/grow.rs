//! A hexagonal lattice grown over the surface from one point, the way a real eye lays its ommatidia
//! row after row behind the morphogenetic furrow. It starts the `hex` relaxation with one large
//! crystal grain, so that Lloyd's iterations only have to settle the defects that the surface's
//! curvature forces (where differently transported rows meet), instead of coarsening the many grain
//! boundaries a random start leaves.

use crate::grid::{CellMap, PointGrid};
use crate::surface::{ClosestPoint, Surface, SurfacePoint};
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use std::collections::VecDeque;

/// A step whose closest surface point lands farther than this fraction of the spacing from where it
/// aimed has walked off the surface's edge.
const OFF_SURFACE: f64 = 0.3;

/// Exactly `count` points: a lattice grown (a new point is rejected when it would come closer than
/// `separation` times the spacing to an existing one; see [`crate::HexOptions::growth_separation`]) at the spacing that yields about `count`, then trimmed
/// from its most crowded places or filled in at its largest holes.
pub fn grow_lattice(surface: &Surface, closest: &ClosestPoint, count: usize, seed: u64, separation: f64) -> Vec<SurfacePoint> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6865_785f_6772_6f77);
    let orientation = rng.random::<f64>() * std::f64::consts::FRAC_PI_3;
    let target = surface.hex_spacing(count);
    // Boundary losses and defects make the first growth miss the count by a few percent; one
    // rescaled regrowth gets within a fraction of a percent.
    let mut spacing = target;
    let mut points = grow(surface, closest, spacing, orientation, separation);
    for _ in 0..2 {
        if points.len() == count || points.is_empty() {
            break;
        }
        spacing *= (points.len() as f64 / count as f64).sqrt();
        points = grow(surface, closest, spacing, orientation, separation);
    }
    adjust_count(surface, points, count, target, &mut rng)
}

fn grow(surface: &Surface, closest: &ClosestPoint, spacing: f64, orientation: f64, separation: f64) -> Vec<SurfacePoint> {
    let centroid = (0..surface.triangles.len()).map(|f| surface.corners(f).iter().sum::<DVec3>() / 3.0 * surface.areas[f]).sum::<DVec3>() / surface.total_area;
    let start = closest.query(surface, centroid, None);
    let n0 = surface.normal_at(start.face as usize, start.bary);
    let t = n0.any_orthonormal_vector();
    let d0 = t * orientation.cos() + n0.cross(t) * orientation.sin();

    let mut points = vec![start];
    let mut directions = vec![d0];
    let mut cells: CellMap<Vec<u32>> = CellMap::default();
    let key = |p: DVec3| {
        let c = (p / spacing).floor().as_i64vec3();
        cell_key(c.x, c.y, c.z)
    };
    cells.entry(key(start.position)).or_default().push(0);
    let mut queue = VecDeque::from([0u32]);
    let separation = separation * spacing;
    while let Some(i) = queue.pop_front() {
        let p = points[i as usize];
        let n = surface.normal_at(p.face as usize, p.bary);
        let d = directions[i as usize];
        let e = n.cross(d);
        for k in 0..6 {
            let angle = k as f64 * std::f64::consts::FRAC_PI_3;
            let aim = p.position + (d * angle.cos() + e * angle.sin()) * spacing;
            let q = closest.query(surface, aim, Some(p.face));
            if q.position.distance(aim) > OFF_SURFACE * spacing {
                continue;
            }
            let c = (q.position / spacing).floor().as_i64vec3();
            let crowded = (-1..=1).any(|dx| {
                (-1..=1).any(|dy| {
                    (-1..=1).any(|dz| {
                        cells.get(&cell_key(c.x + dx, c.y + dy, c.z + dz)).is_some_and(|list| {
                            list.iter().any(|&j| points[j as usize].position.distance(q.position) < separation)
                        })
                    })
                })
            });
            if crowded {
                continue;
            }
            let nq = surface.normal_at(q.face as usize, q.bary);
            // Parallel transport to first order: the row direction, re-flattened into the new tangent plane.
            let dq = (d - nq * d.dot(nq)).normalize_or(d);
            let id = points.len() as u32;
            points.push(q);
            directions.push(dq);
            cells.entry(key(q.position)).or_default().push(id);
            queue.push_back(id);
        }
    }
    points
}

fn cell_key(x: i64, y: i64, z: i64) -> u64 {
    let f = |v: i64| (v as u64) & 0x1f_ffff;
    f(x) | f(y) << 21 | f(z) << 42
}

/// Removes points from the most crowded places, or adds them at the largest holes, until there are
/// exactly `count`.
fn adjust_count(surface: &Surface, mut points: Vec<SurfacePoint>, count: usize, spacing: f64, rng: &mut impl rand::Rng) -> Vec<SurfacePoint> {
    while points.len() > count {
        let sites: Vec<DVec3> = points.iter().map(|p| p.position).collect();
        let grid = PointGrid::new(&sites, spacing);
        let mut crowding: Vec<(f64, u32)> = (0..sites.len() as u32)
            .map(|i| (grid.nearest(&sites, sites[i as usize], Some(i), 4.0 * spacing).map_or(f64::INFINITY, |n| n.1), i))
            .collect();
        crowding.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut remove = vec![false; sites.len()];
        let mut excess = points.len() - count;
        for &(_, i) in &crowding {
            if excess == 0 {
                break;
            }
            // Never both ends of a close pair in one round.
            let mut near_removed = false;
            grid.for_each_within(&sites, sites[i as usize], 1.2 * spacing, |j, _| near_removed |= remove[j as usize]);
            if !near_removed {
                remove[i as usize] = true;
                excess -= 1;
            }
        }
        points = points.into_iter().zip(remove).filter(|(_, r)| !r).map(|(p, _)| p).collect();
    }
    if points.len() < count {
        let candidates = surface.sample_uniform(8 * (count - points.len()).max(64), rng);
        while points.len() < count {
            let sites: Vec<DVec3> = points.iter().map(|p| p.position).collect();
            let grid = PointGrid::new(&sites, spacing);
            let mut holes: Vec<(f64, usize)> = candidates
                .iter()
                .enumerate()
                .map(|(k, c)| (grid.nearest(&sites, c.position, None, 8.0 * spacing).map_or(f64::INFINITY, |n| n.1), k))
                .collect();
            holes.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            let mut added: Vec<DVec3> = Vec::new();
            for &(_, k) in &holes {
                if points.len() == count {
                    break;
                }
                let c = candidates[k];
                if added.iter().all(|q| q.distance(c.position) > 2.0 * spacing) && sites.iter().all(|_| true) {
                    added.push(c.position);
                    points.push(c);
                }
            }
        }
    }
    points
}
