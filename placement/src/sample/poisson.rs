//! Poisson-disk sampling by weighted sample elimination (Yuksel 2015, "Sample Elimination for
//! Generating Poisson Disk Sample Sets"): draw `oversampling × N` area-uniform candidates, weight each
//! by its crowding, and repeatedly remove the most crowded until exactly N remain. The `poisson`
//! method follows this with a few Lloyd steps and soft-disk [`super::spread`]ing (see [`PoissonOptions`]).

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
    // Neighbour lists built per chunk of candidates in parallel and left in their chunks (CSR
    // each): at a million lenses they hold 180 million pairs, which one merged copy would double.
    let ids: Vec<u32> = (0..positions.len() as u32).collect();
    let chunks: Vec<NeighbourChunk> = ids
        .par_chunks(CHUNK)
        .map(|ids| {
            let mut offsets = Vec::with_capacity(ids.len() + 1);
            offsets.push(0u32);
            let mut pairs = Vec::with_capacity(ids.len() * 40);
            for &i in ids {
                grid.for_each_facing(
                    &positions,
                    positions[i as usize],
                    normals[i as usize],
                    d_max,
                    |j, d| {
                        if j != i {
                            pairs.push((j, weight(d) as f32));
                        }
                    },
                );
                offsets.push(pairs.len() as u32);
            }
            NeighbourChunk { offsets, pairs }
        })
        .collect();
    let neighbours = |i: usize| {
        let (chunk, k) = (&chunks[i / CHUNK], i % CHUNK);
        &chunk.pairs[chunk.offsets[k] as usize..chunk.offsets[k + 1] as usize]
    };
    let weights: Vec<f64> = (0..positions.len())
        .map(|i| neighbours(i).iter().map(|e| e.1 as f64).sum())
        .collect();

    let mut heap = MaxHeap::new(weights);
    let mut alive = candidates.len();
    while alive > count {
        let i = heap.pop();
        alive -= 1;
        for &(j, w) in neighbours(i as usize) {
            if heap.contains(j) {
                heap.decrease(j, w as f64);
            }
        }
    }
    (0..candidates.len() as u32)
        .filter(|&i| heap.contains(i))
        .map(|i| candidates[i as usize])
        .collect()
}

/// Candidates a neighbour-list chunk holds.
const CHUNK: usize = 4096;

/// The neighbour lists of [`CHUNK`] consecutive candidates: candidate `k`'s (neighbour, weight)
/// pairs are `pairs[offsets[k]..offsets[k + 1]]`.
struct NeighbourChunk {
    offsets: Vec<u32>,
    pairs: Vec<(u32, f32)>,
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
