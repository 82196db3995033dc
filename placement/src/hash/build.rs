use super::{cell_hash, CellSlot, GridRaw, LensHash, EMPTY_KEY};
use crate::layout::LensRaw;
use glam::{UVec3, Vec3};

/// Parameters of the hash build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HashOptions {
    /// Cell side as a multiple of the largest lens diameter.
    ///
    /// Default value: `1.0`.
    pub cell_scale: f32,
    /// Use dense slots when the grid has at most this many cells per slot a sparse table would need.
    /// Dense slots spare the shader a probe loop in every cell it visits (frames 2.7x faster on
    /// llvmpipe for 20,000 lenses) at up to this many times the sparse table's memory.
    ///
    /// Default value: `8.0`.
    pub dense_ratio: f32,
}

impl HashOptions {
    pub const DEFAULT: HashOptions = HashOptions {
        cell_scale: 1.0,
        dense_ratio: 8.0,
    };

    pub fn with_cell_scale(mut self, cell_scale: f32) -> Self {
        self.cell_scale = cell_scale;
        self
    }

    pub fn with_dense_ratio(mut self, dense_ratio: f32) -> Self {
        self.dense_ratio = dense_ratio;
        self
    }
}

impl Default for HashOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The cells of a grid (corner `origin`, side `cell`, `dims` cells) whose box the sphere touches:
/// where the build lists a lens, and where validation looks for it.
pub(super) fn touched_cells(
    center: Vec3,
    radius: f32,
    origin: Vec3,
    cell: f32,
    dims: UVec3,
) -> impl Iterator<Item = UVec3> {
    let index = |p: Vec3| {
        ((p - origin) / cell)
            .floor()
            .max(Vec3::ZERO)
            .as_uvec3()
            .min(dims - 1)
    };
    let (first, last) = (index(center - radius), index(center + radius));
    (first.z..=last.z)
        .flat_map(move |z| {
            (first.y..=last.y)
                .flat_map(move |y| (first.x..=last.x).map(move |x| UVec3::new(x, y, z)))
        })
        .filter(move |c| {
            let lo = origin + c.as_vec3() * cell;
            sphere_touches_box(center, radius, lo, lo + cell)
        })
}

/// Whether a sphere reaches a cell box: the test the build and validation share, padded by a few
/// ulps so a point that f32 arithmetic puts on the sphere is still found.
pub(super) fn sphere_touches_box(center: Vec3, radius: f32, lo: Vec3, hi: Vec3) -> bool {
    let d = (lo - center).max(center - hi).max(Vec3::ZERO);
    let pad = radius * 1e-5 + center.abs().max_element() * 4.0 * f32::EPSILON;
    d.length_squared() <= (radius + pad) * (radius + pad)
}

impl LensHash {
    /// Builds the hash over `lenses` (positions relative to the layout origin).
    pub fn build(lenses: &[LensRaw], options: &HashOptions) -> LensHash {
        let r_max = lenses.iter().map(|l| l.radius).fold(0.0f32, f32::max);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for l in lenses {
            let c = Vec3::from(l.center);
            lo = lo.min(c - l.radius);
            hi = hi.max(c + l.radius);
        }
        if lenses.is_empty() {
            (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
        }
        let extent = (hi - lo).max(Vec3::splat(f32::MIN_POSITIVE));
        let mut cell = (2.0 * r_max * options.cell_scale)
            .max(extent.max_element() * 1e-6)
            .max(f32::MIN_POSITIVE);
        // Keep the linear key within u32 (and one value free for EMPTY_KEY).
        let dims_for = |cell: f32| (extent / cell).floor().as_uvec3() + 1;
        while dims_for(cell).as_dvec3().element_product() >= (EMPTY_KEY - 1) as f64 {
            cell *= 1.25;
        }
        let dims = dims_for(cell);
        let key_of = |c: [u32; 3]| c[0] + dims.x * (c[1] + dims.y * c[2]);

        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(lenses.len() * 8);
        for (id, l) in lenses.iter().enumerate() {
            let c = Vec3::from(l.center);
            for cell in touched_cells(c, l.radius, lo, cell, dims) {
                pairs.push((key_of(cell.to_array()), id as u32));
            }
        }
        pairs.sort_unstable();
        let lens_ids: Vec<u32> = pairs.iter().map(|p| p.1).collect();
        let mut occupied: Vec<CellSlot> = Vec::new();
        for (k, &(key, _)) in pairs.iter().enumerate() {
            match occupied.last_mut() {
                Some(s) if s.key == key => s.count += 1,
                _ => occupied.push(CellSlot {
                    key,
                    start: k as u32,
                    count: 1,
                }),
            }
        }
        let max_cell_count = occupied.iter().map(|s| s.count).max().unwrap_or(0);
        let total_cells = dims.as_dvec3().element_product();
        let sparse_slots = (2 * occupied.len()).max(16).next_power_of_two();
        let mut grid = GridRaw {
            origin: lo.to_array(),
            cell_size: cell,
            dims: dims.to_array(),
            max_cell_count,
            ..GridRaw::default()
        };
        let empty = CellSlot {
            key: EMPTY_KEY,
            start: 0,
            count: 0,
        };
        let slots = if total_cells <= options.dense_ratio as f64 * sparse_slots as f64 {
            let mut slots = vec![empty; total_cells as usize];
            for s in occupied {
                slots[s.key as usize] = s;
            }
            slots
        } else {
            grid.mode = 1;
            grid.slot_mask = sparse_slots as u32 - 1;
            let mut slots = vec![empty; sparse_slots];
            for s in occupied {
                let mut at = cell_hash(s.key) & grid.slot_mask;
                let mut probe = 0;
                while slots[at as usize].key != EMPTY_KEY {
                    at = (at + 1) & grid.slot_mask;
                    probe += 1;
                }
                grid.max_probe = grid.max_probe.max(probe);
                slots[at as usize] = s;
            }
            slots
        };
        LensHash {
            grid,
            slots,
            lens_ids,
        }
    }
}
