//! The spatial hash the shader uses to find the spheres near a point.
//!
//! A uniform grid over the lens bounds with cells of side `2 r_max` (the largest lens diameter, so a
//! sphere overlaps at most eight cells). Each lens is listed in every cell its sphere touches, so the
//! spheres containing a point are all listed in that point's cell. Lens ids are sorted by cell and
//! each occupied cell has a slot `(key, start, count)` into that list. With few cells the slots are
//! *dense* (slot = linear cell index); otherwise *sparse*: an open-addressing table of occupied cells
//! only, at most half full, probed linearly from [`cell_hash`] until the key matches or the slot is
//! empty. Slots store the full linear cell index, so a lookup never guesses. Nothing caps a cell's
//! lens count.
//!
//! Naming: `cell` is integer grid coordinates, `key` the linear index `x + nx (y + ny z)`, `slot` a
//! table entry. Build in `build.rs`, lookups in `query.rs`, checks in `validate.rs`.

mod build;
mod query;
mod validate;

pub use build::HashOptions;
pub use query::cell_hash;
pub use validate::HashError;

use bytemuck::{Pod, Zeroable};

/// Key of an empty slot.
pub const EMPTY_KEY: u32 = u32::MAX;

/// Grid parameters, a uniform buffer on the GPU (mirrored by `GridParams` in WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GridRaw {
    /// Corner of cell (0, 0, 0), relative to the layout origin.
    pub origin: [f32; 3],
    pub cell_size: f32,
    /// Cells along x, y, z.
    pub dims: [u32; 3],
    /// 0 = dense, 1 = sparse.
    pub mode: u32,
    /// Sparse: slot count − 1 (a power of two minus one). Dense: 0.
    pub slot_mask: u32,
    /// Longest probe sequence any occupied cell needs (sparse), so a lookup can be bounded.
    pub max_probe: u32,
    /// Largest number of lenses listed in one cell.
    pub max_cell_count: u32,
    pub _pad: u32,
}

/// One table slot (mirrored by `CellSlot` in WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct CellSlot {
    /// Linear cell index, or [`EMPTY_KEY`].
    pub key: u32,
    /// First entry of this cell in the lens-id list.
    pub start: u32,
    pub count: u32,
}

/// Dense or sparse slot addressing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HashMode {
    Dense = 0,
    Sparse = 1,
}

/// The spatial hash: grid parameters, slots and the lens-id list.
#[derive(Clone, Debug, PartialEq)]
pub struct LensHash {
    pub grid: GridRaw,
    pub slots: Vec<CellSlot>,
    pub lens_ids: Vec<u32>,
}

impl LensHash {
    pub fn mode(&self) -> HashMode {
        if self.grid.mode == 0 {
            HashMode::Dense
        } else {
            HashMode::Sparse
        }
    }
}

#[cfg(test)]
mod tests;
