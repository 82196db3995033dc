//! A uniform grid over points for radius queries on the CPU (sampling, relaxation, metrics).
//! The GPU's lens hash is a different structure: see [`crate::LensHash`].

use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Multiplicative hash for packed cell keys; SipHash would dominate the neighbour queries.
#[derive(Default)]
pub(crate) struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    fn write_u64(&mut self, k: u64) {
        let h = (k ^ (k >> 29)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        self.0 = h ^ (h >> 32);
    }
}

pub(crate) type CellMap<V> = HashMap<u64, V, BuildHasherDefault<CellHasher>>;

/// A multiplicative hash for keys of a few integers (vertex ids, cell coordinates), as rustc's
/// FxHash: the mesh stages hash a few million such keys, and SipHash was a quarter of welding.
#[derive(Default)]
pub(crate) struct WordHasher(u64);

impl WordHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

impl Hasher for WordHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(word));
        }
    }
    fn write_u32(&mut self, k: u32) {
        self.add(k as u64);
    }
    fn write_u64(&mut self, k: u64) {
        self.add(k);
    }
    fn write_i64(&mut self, k: i64) {
        self.add(k as u64);
    }
    fn write_usize(&mut self, k: usize) {
        self.add(k as u64);
    }
}

/// A map and a set keyed by a few integers (see [`WordHasher`]); never iterated where the order
/// would show.
pub(crate) type WordMap<K, V> = HashMap<K, V, BuildHasherDefault<WordHasher>>;
pub(crate) type WordSet<K> = std::collections::HashSet<K, BuildHasherDefault<WordHasher>>;

/// Points binned into rows of cubic cells (one row a `(y, z)` cell pair), each row sorted by `x`:
/// a query looks up the rows its box crosses and, by binary search, the stretch of each row within
/// its `x` range, so it touches 9 rows rather than 27 cells and reads no point outside the box in x.
pub struct PointGrid {
    cell: f64,
    origin: DVec3,
    /// Point indices by row, then by `x`.
    order: Vec<u32>,
    /// The `x` of each entry of `order`.
    xs: Vec<f64>,
    rows: CellMap<(u32, u32)>,
    /// Unit normals of the points, when facing queries are wanted.
    normals: Option<Vec<DVec3>>,
}

const KEY_BITS: u32 = 21;
const KEY_MAX: i64 = (1 << KEY_BITS) - 1;

impl PointGrid {
    /// Bins `points` into cells of side `cell` (grown if the points would need more than 2^21 cells a side).
    pub fn new(points: &[DVec3], cell: f64) -> PointGrid {
        let (lo, hi) = points
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            });
        let origin = if points.is_empty() { DVec3::ZERO } else { lo };
        let extent = if points.is_empty() {
            0.0
        } else {
            (hi - lo).max_element()
        };
        let cell = cell
            .max(extent / (KEY_MAX - 2) as f64)
            .max(f64::MIN_POSITIVE);
        let mut grid = PointGrid {
            cell,
            origin,
            order: Vec::new(),
            xs: Vec::new(),
            rows: CellMap::default(),
            normals: None,
        };
        let mut keyed: Vec<(u64, f64, u32)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (grid.row_of(*p), p.x, i as u32))
            .collect();
        // The index breaks ties, so the order is one and the same on any thread count.
        keyed.par_sort_unstable_by(|a, b| {
            a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2))
        });
        let mut start = 0;
        while start < keyed.len() {
            let key = keyed[start].0;
            let end = start + keyed[start..].iter().take_while(|k| k.0 == key).count();
            grid.rows.insert(key, (start as u32, end as u32));
            start = end;
        }
        grid.xs = keyed.iter().map(|k| k.1).collect();
        grid.order = keyed.into_iter().map(|k| k.2).collect();
        grid
    }

    /// The points' indices in the grid's order (by row, then `x`): reordering points by it puts
    /// each query's candidates near each other in memory.
    pub fn cell_order(&self) -> &[u32] {
        &self.order
    }

    /// This grid's points renumbered in its cell order (new point `k` is old point
    /// `cell_order()[k]`): exactly what [`PointGrid::new`] would build on the reordered points,
    /// without binning and sorting them again.
    pub fn into_cell_ordered(mut self) -> PointGrid {
        self.order = (0..self.order.len() as u32).collect();
        self
    }

    /// Gives the points normals, so that facing queries skip points on the far side of a thin
    /// shell: two sheets of a surface closer than the lens spacing face opposite ways.
    pub fn with_normals(mut self, normals: Vec<DVec3>) -> PointGrid {
        self.normals = Some(normals);
        self
    }

    /// Like [`PointGrid::for_each_within`], skipping points whose normal faces away from `normal`.
    pub fn for_each_facing(
        &self,
        points: &[DVec3],
        p: DVec3,
        normal: DVec3,
        radius: f64,
        mut f: impl FnMut(u32, f64),
    ) {
        match &self.normals {
            Some(normals) => self.for_each_within(points, p, radius, |i, d| {
                if normals[i as usize].dot(normal) > 0.0 {
                    f(i, d)
                }
            }),
            None => self.for_each_within(points, p, radius, f),
        }
    }

    /// The cell coordinates of `p`, clamped to the key range. `floor` by casts: without SSE4.1 in
    /// the baseline target it is a libm call, measurably slow in these loops.
    fn coords(&self, p: DVec3) -> [i64; 3] {
        ((p - self.origin) / self.cell).to_array().map(|v| {
            let t = v.clamp(-1.0, KEY_MAX as f64 + 1.0);
            let c = t as i64;
            (c - i64::from((c as f64) > t)).clamp(0, KEY_MAX)
        })
    }

    /// The slab of cells (one cell thick, across `x` and `y`) that `p` lies in: the cell order
    /// runs through the slabs in ascending order, each slab's points together.
    pub fn slab_of(&self, p: DVec3) -> i64 {
        self.coords(p)[2]
    }

    fn row_of(&self, p: DVec3) -> u64 {
        let c = self.coords(p);
        pack_row(c[1], c[2])
    }

    /// Calls `f(index)` for every point in the rows within `radius` of `p` whose `x` lies within
    /// `radius` of `p.x` (a superset of the points within `radius`; the caller tests distance).
    pub fn for_each_candidate(&self, p: DVec3, radius: f64, mut f: impl FnMut(u32)) {
        let lo = self.coords(p - DVec3::splat(radius));
        let hi = self.coords(p + DVec3::splat(radius));
        let (x_lo, x_hi) = (p.x - radius, p.x + radius);
        let mut row = |&(s, e): &(u32, u32)| {
            let xs = &self.xs[s as usize..e as usize];
            let a = xs.partition_point(|&x| x < x_lo);
            let b = a + xs[a..].partition_point(|&x| x <= x_hi);
            self.order[s as usize + a..s as usize + b]
                .iter()
                .for_each(|&i| f(i));
        };
        // A box of more rows than are occupied (points scattered over a huge extent, as hostile
        // input has them) is searched through the occupied rows instead: never more work than
        // the points themselves.
        let span = ((hi[1] - lo[1] + 1) as f64) * ((hi[2] - lo[2] + 1) as f64);
        if span > self.rows.len() as f64 {
            for (&key, range) in &self.rows {
                let (y, z) = unpack_row(key);
                if lo[1] <= y && y <= hi[1] && lo[2] <= z && z <= hi[2] {
                    row(range);
                }
            }
            return;
        }
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                if let Some(range) = self.rows.get(&pack_row(y, z)) {
                    row(range);
                }
            }
        }
    }

    /// Calls `f(index, distance)` for every point of `points` (the slice the grid was built on)
    /// strictly within `radius` of `p`.
    pub fn for_each_within(
        &self,
        points: &[DVec3],
        p: DVec3,
        radius: f64,
        mut f: impl FnMut(u32, f64),
    ) {
        let r2 = radius * radius;
        self.for_each_candidate(p, radius, |i| {
            let d2 = points[i as usize].distance_squared(p);
            if d2 < r2 {
                f(i, d2.sqrt());
            }
        });
    }

    /// The nearest point other than `exclude` (facing `normal`, if given), searching out to `max_radius`.
    pub fn nearest(
        &self,
        points: &[DVec3],
        p: DVec3,
        normal: Option<DVec3>,
        exclude: Option<u32>,
        max_radius: f64,
    ) -> Option<(u32, f64)> {
        let mut radius = self.cell;
        loop {
            let mut best: Option<(u32, f64)> = None;
            let normal = normal.filter(|_| self.normals.is_some());
            let facing = |i: u32| {
                normal.is_none_or(|n| {
                    self.normals
                        .as_ref()
                        .is_none_or(|ns| ns[i as usize].dot(n) > 0.0)
                })
            };
            self.for_each_within(points, p, radius, |i, d| {
                if !facing(i) {
                    return;
                }
                if Some(i) != exclude && best.is_none_or(|(bi, bd)| d < bd || (d == bd && i < bi)) {
                    best = Some((i, d));
                }
            });
            if best.is_some() || radius >= max_radius {
                return best;
            }
            radius = (radius * 2.0).min(max_radius);
        }
    }
}

fn pack_row(y: i64, z: i64) -> u64 {
    y as u64 | (z as u64) << KEY_BITS
}

fn unpack_row(key: u64) -> (i64, i64) {
    let f = |shift: u32| ((key >> shift) & KEY_MAX as u64) as i64;
    (f(0), f(KEY_BITS))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_over_a_huge_extent_are_searched_through_their_cells_only() {
        // Found by fuzzing: collinear points from 1e4 to 1e82 made each query walk millions of
        // empty cells. The answers must stay the brute-force ones.
        let points: Vec<DVec3> = [7.8e24, 7.77e22, 77777.0, 7.78e22, 7.8e82, 1.0]
            .iter()
            .map(|&x| DVec3::new(x, 0.0, 0.0))
            .collect();
        let grid = PointGrid::new(&points, 1.0);
        for (i, p) in points.iter().enumerate() {
            let brute = (0..points.len())
                .filter(|&j| j != i)
                .min_by(|&a, &b| points[a].distance(*p).total_cmp(&points[b].distance(*p)))
                .unwrap();
            let found = grid.nearest(&points, *p, None, Some(i as u32), f64::INFINITY);
            assert_eq!(found.map(|f| f.0), Some(brute as u32), "point {i}");
        }
        let mut within = Vec::new();
        grid.for_each_within(&points, DVec3::ZERO, 1e23, |i, _| within.push(i));
        within.sort();
        assert_eq!(within, [1, 2, 3, 5]);
    }
}
