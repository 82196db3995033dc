//! Poisson-disk sampling by weighted sample elimination (Yuksel 2015, "Sample Elimination for
//! Generating Poisson Disk Sample Sets"): draw `oversampling × N` area-uniform candidates, weight each
//! by its crowding, and repeatedly remove the most crowded until exactly N remain. Many candidates
//! are eliminated in tiles, slabs of space each with its share of N, in parallel, each seeing its
//! neighbours' candidates near its border (see [`TILE`]). The `poisson` method follows this with a
//! few Lloyd steps and soft-disk [`super::spread`]ing (see [`PoissonOptions`]).

use crate::grid::PointGrid;
use crate::surface::{Surface, SurfacePoint};
use glam::DVec3;
use rand::SeedableRng;
use rayon::prelude::*;

/// Parameters of weighted sample elimination; defaults are the paper's for a 2-D domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoissonOptions {
    /// Candidates drawn per output point.
    ///
    /// Default value: `5.0`.
    pub oversampling: f64,
    /// Exponent of the weight function `(1 - d / d_max)^alpha`.
    ///
    /// Default value: `8.0`.
    pub alpha: f64,
    /// Weight limiting: distances below `2 r_min`, `r_min = r_max (1 - (N/M)^gamma) beta`, count as `2 r_min`.
    ///
    /// Default value: `0.65`.
    pub beta: f64,
    /// See `beta`.
    ///
    /// Default value: `1.5`.
    pub gamma: f64,
    /// Soft-disk spreading after elimination: pairs closer than this fraction of the lattice spacing
    /// `a` push each other apart (each by a fraction of the overlap), and points are projected back onto the
    /// surface. Elimination alone leaves a random disk packing whose minimum distance is capped near
    /// 0.70 a (random sequential packings jam at 0.78 a); spreading lifts the minimum to this value
    /// and closes the largest holes, yet the set stays an irregular (jammed, not crystalline)
    /// Poisson-disk set.
    ///
    /// Default value: `0.86`.
    pub spread_radius: f64,
    /// Iterations of spreading at most (it stops early once no pair is closer than `spread_radius`).
    ///
    /// Default value: `30`.
    pub spread_iterations: usize,
    /// Lloyd steps between elimination and spreading: they move points into the largest holes
    /// (which spreading alone does not fill). Too many would make the set crystalline.
    ///
    /// Default value: `3`.
    pub lloyd_iterations: usize,
}

impl PoissonOptions {
    pub const DEFAULT: PoissonOptions = PoissonOptions {
        oversampling: 5.0,
        alpha: 8.0,
        beta: 0.65,
        gamma: 1.5,
        spread_radius: 0.86,
        spread_iterations: 30,
        lloyd_iterations: 3,
    };

    pub fn with_oversampling(mut self, oversampling: f64) -> Self {
        self.oversampling = oversampling;
        self
    }

    pub fn with_spread_iterations(mut self, iterations: usize) -> Self {
        self.spread_iterations = iterations;
        self
    }

    pub fn with_lloyd_iterations(mut self, iterations: usize) -> Self {
        self.lloyd_iterations = iterations;
        self
    }

    /// Plain weighted sample elimination, with no Lloyd steps or spreading afterwards.
    pub fn elimination_only(self) -> Self {
        self.with_lloyd_iterations(0).with_spread_iterations(0)
    }
}

impl Default for PoissonOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Exactly `count` points by weighted sample elimination on `surface`, deterministic for `seed`.
pub fn eliminate(
    surface: &Surface,
    count: usize,
    seed: u64,
    options: &PoissonOptions,
) -> Vec<SurfacePoint> {
    eliminate_in_tiles(surface, count, seed, options, TILE)
}

/// [`eliminate`] in tiles of at least `tile` candidates.
fn eliminate_in_tiles(
    surface: &Surface,
    count: usize,
    seed: u64,
    options: &PoissonOptions,
    tile: usize,
) -> Vec<SurfacePoint> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let candidates_wanted =
        ((count as f64 * options.oversampling.max(1.0)).ceil() as usize).max(count);
    let candidates = surface.sample_uniform(candidates_wanted, &mut rng);
    if candidates.len() <= count {
        return candidates;
    }
    // r_max: the disk radius of the densest (hexagonal) packing of N points on area A, in 2-D.
    let r_max = (surface.total_area / (2.0 * 3f64.sqrt() * count as f64)).sqrt();
    let d_max = 2.0 * r_max;
    // Candidates in cell order: each query's neighbours, and their heap entries, then lie near
    // each other in memory (twice as fast at 500,000 candidates as the faces' order).
    let positions: Vec<DVec3> = candidates.iter().map(|c| c.position).collect();
    let grid = PointGrid::new(&positions, d_max);
    let candidates: Vec<SurfacePoint> = grid
        .cell_order()
        .iter()
        .map(|&i| candidates[i as usize])
        .collect();
    let positions: Vec<DVec3> = candidates.iter().map(|c| c.position).collect();
    let ratio = count as f64 / candidates.len() as f64;
    let r_min = r_max * (1.0 - ratio.powf(options.gamma)) * options.beta;
    // The paper's alpha is 8: an integer power is several times cheaper than powf.
    let integral_alpha = (options.alpha.fract() == 0.0 && options.alpha.abs() < 64.0)
        .then_some(options.alpha as i32);
    let weight = |d: f64| {
        let x = 1.0 - d.max(2.0 * r_min) / d_max;
        integral_alpha.map_or_else(|| x.powf(options.alpha), |k| x.powi(k))
    };

    let normals = surface.normals_at(&candidates);
    let grid = grid.into_cell_ordered().with_normals(normals.clone());
    let tiles = Tile::split(&grid, &positions, count, tile);
    let eliminate = |tile: &Tile, fixed: Option<&[bool]>| {
        tile.eliminate(&grid, &positions, &normals, d_max, &weight, fixed)
    };
    // Every other tile first, then the rest around their survivors.
    let first: Vec<Vec<u32>> = tiles
        .par_iter()
        .step_by(2)
        .map(|t| eliminate(t, None))
        .collect();
    let mut kept = vec![false; candidates.len()];
    for &i in first.iter().flatten() {
        kept[i as usize] = true;
    }
    let second: Vec<Vec<u32>> = tiles
        .par_iter()
        .skip(1)
        .step_by(2)
        .map(|t| eliminate(t, Some(&kept)))
        .collect();
    for &i in second.iter().flatten() {
        kept[i as usize] = true;
    }
    (0..candidates.len())
        .filter(|&i| kept[i])
        .map(|i| candidates[i])
        .collect()
}

/// Candidates a tile owns at least (about 26,000 lenses' worth at the default oversampling).
/// Tiles are eliminated on their own, in parallel, each heap in cache: one global heap over a
/// million lenses' candidates measured 11 s, nearly all of it cache misses at each decrease.
/// Fewer candidates are one tile: the plain global elimination, and the layouts it gave before.
const TILE: usize = 131_072;

/// Slabs of the grid's cells (each one neighbourhood radius thick) on each side of a tile of the
/// first round whose candidates take part in its elimination without being its to keep: its
/// candidates near the border see the crowding they would see in one global elimination.
const GHOST_SLABS: i64 = 2;

/// A run of whole slabs of the grid (the candidates' cell order is slab by slab): the candidates
/// `owned` are this tile's to keep or remove, `quota` of them survive.
///
/// Tiles are eliminated in two rounds. Every other tile first, with its neighbours' candidates in
/// `range` as ghosts, removed as crowding demands but not kept; then the tiles between, around the
/// first round's survivors, which stay put and crowd the candidates near them. Two neighbouring
/// tiles eliminated each on its own would each keep points at their border, ignorant of the
/// other's: pairs far closer than the rest (rho 0.16 against 0.70).
struct Tile {
    owned: std::ops::Range<usize>,
    range: std::ops::Range<usize>,
    quota: usize,
}

impl Tile {
    /// Tiles of at least `tile` candidates each (one, where there are fewer), whose quotas add
    /// up to `count` in proportion to their candidates (largest remainders take the rest).
    fn split(grid: &PointGrid, positions: &[DVec3], count: usize, tile: usize) -> Vec<Tile> {
        let slab: Vec<i64> = positions.iter().map(|p| grid.slab_of(*p)).collect();
        // Where each slab starts.
        let starts: Vec<usize> = (0..slab.len())
            .filter(|&i| i == 0 || slab[i] != slab[i - 1])
            .collect();
        let mut owned = Vec::new();
        let mut from = 0;
        for &s in starts.iter().skip(1) {
            if s - from >= tile && slab.len() - s >= tile {
                owned.push(from..s);
                from = s;
            }
        }
        owned.push(from..slab.len());
        let m = slab.len() as u128;
        let share = |r: &std::ops::Range<usize>| count as u128 * r.len() as u128;
        let mut quotas: Vec<usize> = owned.iter().map(|r| (share(r) / m) as usize).collect();
        let mut by_remainder: Vec<usize> = (0..owned.len()).collect();
        by_remainder.sort_by_key(|&t| (std::cmp::Reverse(share(&owned[t]) % m), t));
        let left = count - quotas.iter().sum::<usize>();
        for &t in by_remainder.iter().take(left) {
            quotas[t] += 1;
        }
        // The slab index ascends through the order: a tile's ghosts are the contiguous runs
        // of slabs next to it.
        let first = |z: i64| slab.partition_point(|&s| s < z);
        owned
            .into_iter()
            .zip(quotas)
            .map(|(owned, quota)| {
                let range = first(slab[owned.start] - GHOST_SLABS)
                    ..first(slab[owned.end - 1] + GHOST_SLABS + 1);
                Tile {
                    owned,
                    range,
                    quota,
                }
            })
            .collect()
    }

    /// Eliminates the most crowded of the tile's candidates until `quota` of its own are left;
    /// returns those, in order. In the first round (`fixed` None) every candidate in `range` may
    /// go; in the second only the owned, crowded too by the `fixed` survivors of the first.
    fn eliminate(
        &self,
        grid: &PointGrid,
        positions: &[DVec3],
        normals: &[DVec3],
        d_max: f64,
        weight: &(impl Fn(f64) -> f64 + Sync),
        fixed: Option<&[bool]>,
    ) -> Vec<u32> {
        let pool = match fixed {
            Some(_) => self.owned.clone(),
            None => self.range.clone(),
        };
        let base = pool.start as u32;
        let in_pool = |j: u32| j.wrapping_sub(base) < pool.len() as u32;
        let is_fixed = |j: u32| fixed.is_some_and(|f| f[j as usize]);
        // Neighbour lists within the pool, built per chunk of candidates in parallel and left in
        // their chunks (CSR each), and the crowding of the fixed survivors near each.
        let ids: Vec<u32> = pool.clone().map(|i| i as u32).collect();
        let chunks: Vec<NeighbourChunk> = ids
            .par_chunks(CHUNK)
            .map(|ids| {
                let mut offsets = Vec::with_capacity(ids.len() + 1);
                offsets.push(0u32);
                let mut pairs = Vec::with_capacity(ids.len() * 40);
                let mut crowding = Vec::with_capacity(ids.len());
                for &i in ids {
                    let mut by_fixed = 0.0;
                    grid.for_each_facing(
                        positions,
                        positions[i as usize],
                        normals[i as usize],
                        d_max,
                        |j, d| {
                            if j != i && in_pool(j) {
                                pairs.push((j - base, weight(d) as f32));
                            } else if is_fixed(j) {
                                by_fixed += weight(d) as f32 as f64;
                            }
                        },
                    );
                    offsets.push(pairs.len() as u32);
                    crowding.push(by_fixed);
                }
                NeighbourChunk {
                    offsets,
                    pairs,
                    crowding,
                }
            })
            .collect();
        let neighbours = |k: usize| {
            let (chunk, k) = (&chunks[k / CHUNK], k % CHUNK);
            &chunk.pairs[chunk.offsets[k] as usize..chunk.offsets[k + 1] as usize]
        };
        let weights: Vec<f64> = (0..ids.len())
            .map(|k| {
                let within = neighbours(k).iter().map(|e| e.1 as f64).sum::<f64>();
                within + chunks[k / CHUNK].crowding[k % CHUNK]
            })
            .collect();
        let own = (self.owned.start - pool.start) as u32..(self.owned.end - pool.start) as u32;
        let mut heap = MaxHeap::new(weights);
        let mut alive = own.len();
        while alive > self.quota {
            let k = heap.pop();
            alive -= usize::from(own.contains(&k));
            for &(j, w) in neighbours(k as usize) {
                if heap.contains(j) {
                    heap.decrease(j, w as f64);
                }
            }
        }
        own.filter(|&k| heap.contains(k))
            .map(|k| k + base)
            .collect()
    }
}

/// Candidates a neighbour-list chunk holds.
const CHUNK: usize = 4096;

/// The neighbour lists of [`CHUNK`] consecutive candidates: candidate `k`'s (neighbour, weight)
/// pairs are `pairs[offsets[k]..offsets[k + 1]]`.
struct NeighbourChunk {
    offsets: Vec<u32>,
    pairs: Vec<(u32, f32)>,
    /// Candidate `k`'s crowding by the fixed survivors of the first round.
    crowding: Vec<f64>,
}

/// A binary max-heap over item weights with decrease-key; ties break toward the lower index so that
/// elimination order never depends on anything but the inputs. Entries carry their weights, so a
/// sift compares without a second, scattered load.
struct MaxHeap {
    heap: Vec<(f64, u32)>,
    slot: Vec<u32>,
}

const REMOVED: u32 = u32::MAX;

fn above(a: (f64, u32), b: (f64, u32)) -> bool {
    a.0 > b.0 || (a.0 == b.0 && a.1 < b.1)
}

impl MaxHeap {
    fn new(weights: Vec<f64>) -> MaxHeap {
        let n = weights.len();
        let mut h = MaxHeap {
            heap: weights.into_iter().zip(0..n as u32).collect(),
            slot: (0..n as u32).collect(),
        };
        for k in (0..n / 2).rev() {
            h.sift_down(k);
        }
        h
    }

    fn contains(&self, i: u32) -> bool {
        self.slot[i as usize] != REMOVED
    }

    fn pop(&mut self) -> u32 {
        let top = self.heap[0].1;
        let last = self.heap.pop().expect("pop from an empty heap");
        self.slot[top as usize] = REMOVED;
        if !self.heap.is_empty() {
            self.heap[0] = last;
            self.slot[last.1 as usize] = 0;
            self.sift_down(0);
        }
        top
    }

    fn decrease(&mut self, i: u32, by: f64) {
        let k = self.slot[i as usize] as usize;
        self.heap[k].0 -= by;
        self.sift_down(k);
    }

    fn sift_down(&mut self, mut k: usize) {
        let n = self.heap.len();
        let item = self.heap[k];
        loop {
            let (l, r) = (2 * k + 1, 2 * k + 2);
            if l >= n {
                break;
            }
            let child = if r < n && above(self.heap[r], self.heap[l]) {
                r
            } else {
                l
            };
            if !above(self.heap[child], item) {
                break;
            }
            self.heap[k] = self.heap[child];
            self.slot[self.heap[k].1 as usize] = k as u32;
            k = child;
        }
        self.heap[k] = item;
        self.slot[item.1 as usize] = k as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{BoundaryIndex, SurfaceOptions};
    use crate::{measure_packing, procedural};

    #[test]
    fn tiles_eliminate_as_one_global_elimination_does() {
        let surface = Surface::new(
            &procedural::hemisphere(1.0, 48, 96),
            &SurfaceOptions::DEFAULT,
        )
        .unwrap();
        let (count, options) = (6000, PoissonOptions::DEFAULT);
        let one = eliminate_in_tiles(&surface, count, 1, &options, usize::MAX);
        assert_eq!(one, eliminate(&surface, count, 1, &options), "one tile");
        // 30,000 candidates in tiles of at least 4,096: about seven.
        let tiled = eliminate_in_tiles(&surface, count, 1, &options, 4096);
        assert_eq!(tiled.len(), count);
        assert_ne!(tiled, one);
        assert_eq!(
            tiled,
            eliminate_in_tiles(&surface, count, 1, &options, 4096)
        );
        let spacing = surface.hex_spacing(count);
        let rim = BoundaryIndex::new(&surface, 0.25 * spacing, 2.5 * spacing);
        let (a, b) = (
            measure_packing(&surface, Some(&rim), &one),
            measure_packing(&surface, Some(&rim), &tiled),
        );
        // Without the ghosts each side of a border keeps its own candidates near it: close pairs
        // across the border and uneven spacing (with none, rho 0.65 against 0.70 and nn_cv 0.085
        // against 0.074).
        assert!(b.rho > 0.95 * a.rho, "rho {} against {}", b.rho, a.rho);
        assert!(
            b.nn_cv < 1.05 * a.nn_cv,
            "nn_cv {} against {}",
            b.nn_cv,
            a.nn_cv
        );
        assert!(
            b.coverage < 1.05 * a.coverage,
            "coverage {} against {}",
            b.coverage,
            a.coverage
        );
    }
}
