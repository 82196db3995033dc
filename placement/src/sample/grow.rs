//! A hexagonal lattice grown over the surface from one point, the way a real eye lays its ommatidia
//! row after row behind the morphogenetic furrow. It starts the `hex` relaxation with one large
//! crystal grain, so that Lloyd's iterations only have to settle the defects that the surface's
//! curvature forces (where differently transported rows meet), instead of coarsening the many grain
//! boundaries a random start leaves.

use super::hex::OFF_SURFACE;
use crate::grid::CellMap;
use crate::sites::Sites;
use crate::surface::{ClosestPoint, Surface, SurfacePoint};
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use std::collections::VecDeque;

/// Exactly `count` points: a lattice grown (a new point is rejected when it would come closer than
/// `separation` times the spacing to an existing one; see [`crate::HexOptions::growth_separation`]) at the spacing that yields about `count`, then trimmed
/// from its most crowded places or filled in at its largest holes.
pub fn grow_lattice(
    surface: &Surface,
    closest: &ClosestPoint,
    count: usize,
    seed: u64,
    separation: f64,
) -> Vec<SurfacePoint> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6865_785f_6772_6f77);
    let orientation = rng.random::<f64>() * std::f64::consts::FRAC_PI_3;
    let target = surface.hex_spacing(count);
    // Boundary losses and defects make the first growth miss the count by a few percent (8–10%
    // over on the hemisphere); a rescaled regrowth gets within about a percent.
    let mut spacing = target;
    let mut points = grow(surface, closest, spacing, orientation, separation, seed);
    for regrowth in 0..2 {
        let off = points.len().abs_diff(count) as f64 / count as f64;
        if points.is_empty() || off == 0.0 || (regrowth > 0 && off <= REGROWN_WITHIN) {
            break;
        }
        spacing *= (points.len() as f64 / count as f64).sqrt();
        points = grow(surface, closest, spacing, orientation, separation, seed);
    }
    adjust_count(surface, points, count, target, &mut rng)
}

/// A regrowth that lands within this fraction of the count is kept (trimmed or filled in to the
/// count): defects make the count of a lattice grown at nearby spacings scatter by about a
/// percent, so another regrowth lands as often farther as nearer (at 100,000 lenses on the
/// hemisphere the regrowths gave 100,159, then 99,858) and costs a third of the grow stage.
const REGROWN_WITHIN: f64 = 0.005;

/// Grows from the surface point nearest the centroid, then again from every place the growth did
/// not reach (another connected component, or a region behind a narrow neck).
fn grow(
    surface: &Surface,
    closest: &ClosestPoint,
    spacing: f64,
    orientation: f64,
    separation: f64,
    seed: u64,
) -> Vec<SurfacePoint> {
    let centroid = (0..surface.triangles.len())
        .map(|f| surface.corners(f).iter().sum::<DVec3>() / 3.0 * surface.areas[f])
        .sum::<DVec3>()
        / surface.total_area;
    let mut seeds = vec![closest.query(surface, centroid, None)];
    let expected = surface.total_area / (spacing * spacing * 3f64.sqrt() / 2.0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    // One candidate per lattice site finds every uncovered patch wider than the 1.5 a check.
    seeds.extend(surface.sample_uniform(expected.ceil() as usize, &mut rng));
    let mut lattice = Lattice {
        spacing,
        cell: 1.5 * spacing,
        points: Vec::new(),
        directions: Vec::new(),
        normals: Vec::new(),
        cells: CellMap::default(),
    };
    for start in seeds {
        let n0 = surface.normal_at(start.face as usize, start.bary);
        if lattice.any_within(start.position, n0, 0.0, 1.5 * spacing) {
            continue;
        }
        let t = n0.any_orthonormal_vector();
        let d0 = t * orientation.cos() + n0.cross(t) * orientation.sin();
        lattice.grow_from(surface, closest, start, d0, n0, separation * spacing);
    }
    lattice.points
}

/// A lattice being grown, with a hash of its points by cells of side `cell` (1.5 spacings: the
/// widest query, the reseeding check, then touches 27 cells).
struct Lattice {
    spacing: f64,
    cell: f64,
    points: Vec<SurfacePoint>,
    /// Row direction and unit normal at each point.
    directions: Vec<DVec3>,
    normals: Vec<DVec3>,
    cells: CellMap<Vec<u32>>,
}

impl Lattice {
    fn cell(&self, p: DVec3) -> glam::I64Vec3 {
        (p / self.cell).floor().as_i64vec3()
    }

    /// Whether a point whose normal makes more than `facing` (a cosine) with `normal` lies within
    /// `radius` of `p`. Only the cells the ball touches are looked up: for the growth check
    /// (0.75 spacings) at most 8, not 27.
    fn any_within(&self, p: DVec3, normal: DVec3, facing: f64, radius: f64) -> bool {
        let (lo, hi) = (self.cell(p - radius), self.cell(p + radius));
        (lo.x..=hi.x).any(|x| {
            (lo.y..=hi.y).any(|y| {
                (lo.z..=hi.z).any(|z| {
                    self.cells.get(&cell_key(x, y, z)).is_some_and(|list| {
                        list.iter().any(|&j| {
                            self.normals[j as usize].dot(normal) > facing
                                && self.points[j as usize].position.distance(p) < radius
                        })
                    })
                })
            })
        })
    }

    fn push(&mut self, p: SurfacePoint, direction: DVec3, normal: DVec3) -> u32 {
        let id = self.points.len() as u32;
        let c = self.cell(p.position);
        self.cells
            .entry(cell_key(c.x, c.y, c.z))
            .or_default()
            .push(id);
        self.points.push(p);
        self.directions.push(direction);
        self.normals.push(normal);
        id
    }

    /// Breadth-first growth: each point proposes its six lattice neighbours.
    fn grow_from(
        &mut self,
        surface: &Surface,
        closest: &ClosestPoint,
        start: SurfacePoint,
        d0: DVec3,
        n0: DVec3,
        separation: f64,
    ) {
        let spacing = self.spacing;
        let first = self.push(start, d0, n0);
        let mut queue = VecDeque::from([first]);
        while let Some(i) = queue.pop_front() {
            self.grow_step(surface, closest, i, separation, spacing, &mut queue);
        }
    }

    fn grow_step(
        &mut self,
        surface: &Surface,
        closest: &ClosestPoint,
        i: u32,
        separation: f64,
        spacing: f64,
        queue: &mut VecDeque<u32>,
    ) {
        let p = self.points[i as usize];
        let n = self.normals[i as usize];
        let d = self.directions[i as usize];
        let e = n.cross(d);
        // Most of the six aims land on a point grown already, where the rows line up; such a
        // point, within `occupied` of the aim and facing its way, rejects the aim before its
        // closest-point query (most of the growth's cost). The projection moves an aim at most
        // OFF_SURFACE spacings (or is refused), so it would land within the separation of that
        // point and be rejected there too.
        let occupied = (separation - OFF_SURFACE * spacing).min(PRE_REJECT_REACH * spacing);
        for k in 0..6 {
            let angle = k as f64 * std::f64::consts::FRAC_PI_3;
            let aim = p.position + (d * angle.cos() + e * angle.sin()) * spacing;
            if occupied > 0.0 && self.any_within(aim, n, PRE_REJECT_FACING, occupied) {
                continue;
            }
            let q = closest.query_near(surface, aim, p.face, OFF_SURFACE * spacing);
            if q.position.distance(aim) > OFF_SURFACE * spacing {
                continue;
            }
            let nq = surface.normal_at(q.face as usize, q.bary);
            if self.any_within(q.position, nq, 0.0, separation) {
                continue;
            }
            // Parallel transport to first order: the row direction, re-flattened into the new tangent plane.
            let dq = (d - nq * d.dot(nq)).normalize_or(d);
            queue.push_back(self.push(q, dq, nq));
        }
    }
}

/// The early rejection reaches this fraction of the spacing from an aim (an aim that lands on a
/// grown point lands within a few hundredths of it), and trusts a point whose normal lies within
/// 8° of the proposing point's (cosine 0.99) to face the aim's projection too, as the full check
/// asks. With these the growth is the one it was without the early rejection, point for point:
/// the layouts of the bundled meshes and of the NeuroMechFly µCT meshes (`Head.stl`, `LEye.stl`,
/// `REye.stl` at 750, 3,000 and 10,000 lenses) came out byte-identical, where a reach of 0.45 and
/// a cosine of 0.9 changed two of them (the whole head's folds), and the grow stage at 100,000
/// lenses took 0.76–1.03 s instead of 1.81–1.94 s.
const PRE_REJECT_REACH: f64 = 0.25;
const PRE_REJECT_FACING: f64 = 0.99;

fn cell_key(x: i64, y: i64, z: i64) -> u64 {
    let f = |v: i64| (v as u64) & 0x1f_ffff;
    f(x) | f(y) << 21 | f(z) << 42
}

/// Removes points from the most crowded places, or adds them at the largest holes, until there are
/// exactly `count`.
fn adjust_count(
    surface: &Surface,
    mut points: Vec<SurfacePoint>,
    count: usize,
    spacing: f64,
    rng: &mut impl rand::Rng,
) -> Vec<SurfacePoint> {
    while points.len() > count {
        let Sites {
            positions: sites,
            normals,
            grid,
        } = Sites::new(surface, &points, spacing);
        let mut crowding: Vec<(f64, u32)> = (0..sites.len() as u32)
            .map(|i| {
                (
                    grid.nearest(
                        &sites,
                        sites[i as usize],
                        Some(normals[i as usize]),
                        Some(i),
                        4.0 * spacing,
                    )
                    .map_or(f64::INFINITY, |n| n.1),
                    i,
                )
            })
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
            grid.for_each_facing(
                &sites,
                sites[i as usize],
                normals[i as usize],
                1.2 * spacing,
                |j, _| near_removed |= remove[j as usize],
            );
            if !near_removed {
                remove[i as usize] = true;
                excess -= 1;
            }
        }
        points = points
            .into_iter()
            .zip(remove)
            .filter(|(_, r)| !r)
            .map(|(p, _)| p)
            .collect();
    }
    if points.len() < count {
        let candidates = surface.sample_uniform(8 * (count - points.len()).max(64), rng);
        while points.len() < count {
            let Sites {
                positions: sites,
                grid,
                ..
            } = Sites::new(surface, &points, spacing);
            let mut holes: Vec<(f64, usize)> = candidates
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    (
                        grid.nearest(
                            &sites,
                            c.position,
                            Some(surface.normal_at(c.face as usize, c.bary)),
                            None,
                            8.0 * spacing,
                        )
                        .map_or(f64::INFINITY, |n| n.1),
                        k,
                    )
                })
                .collect();
            holes.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            let mut added: Vec<DVec3> = Vec::new();
            for &(_, k) in &holes {
                if points.len() == count {
                    break;
                }
                let c = candidates[k];
                if added.iter().all(|q| q.distance(c.position) > 2.0 * spacing) {
                    added.push(c.position);
                    points.push(c);
                }
            }
        }
    }
    points
}
