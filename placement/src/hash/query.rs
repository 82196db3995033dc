use super::{CellSlot, HashMode, LensHash, EMPTY_KEY};
use crate::layout::LensRaw;
use glam::{UVec3, Vec3};

/// The slot hash of a linear cell key (murmur3's 32-bit finaliser; WGSL computes the same).
pub fn cell_hash(key: u32) -> u32 {
    let mut h = key;
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

impl LensHash {
    /// Grid coordinates of the cell holding `p`, or `None` outside the grid.
    pub fn cell_of(&self, p: Vec3) -> Option<UVec3> {
        let g = (p - Vec3::from(self.grid.origin)) / self.grid.cell_size;
        let dims = UVec3::from(self.grid.dims);
        (g.cmpge(Vec3::ZERO).all() && g.cmplt(dims.as_vec3()).all())
            .then(|| g.as_uvec3().min(dims - 1))
    }

    pub fn key(&self, cell: UVec3) -> u32 {
        cell.x + self.grid.dims[0] * (cell.y + self.grid.dims[1] * cell.z)
    }

    /// The slot of `key`, if the cell is occupied.
    pub fn slot(&self, key: u32) -> Option<&CellSlot> {
        match self.mode() {
            HashMode::Dense => self.slots.get(key as usize).filter(|s| s.key == key),
            HashMode::Sparse => {
                let mask = self.grid.slot_mask;
                let mut at = cell_hash(key) & mask;
                for _ in 0..=self.grid.max_probe {
                    let s = self.slots.get(at as usize)?;
                    if s.key == key {
                        return Some(s);
                    }
                    if s.key == EMPTY_KEY {
                        return None;
                    }
                    at = (at + 1) & mask;
                }
                None
            }
        }
    }

    /// Lens ids listed in the cell holding `p`.
    pub fn candidates(&self, p: Vec3) -> &[u32] {
        self.cell_of(p)
            .and_then(|c| self.slot(self.key(c)))
            .and_then(|s| {
                self.lens_ids
                    .get(s.start as usize..(s.start + s.count) as usize)
            })
            .unwrap_or(&[])
    }

    /// Ids of the lenses whose sphere contains `p`, ascending.
    pub fn spheres_containing(&self, lenses: &[LensRaw], p: Vec3) -> Vec<u32> {
        let mut found: Vec<u32> = self
            .candidates(p)
            .iter()
            .copied()
            .filter(|&i| {
                lenses.get(i as usize).is_some_and(|l| {
                    Vec3::from(l.center).distance_squared(p) <= l.radius * l.radius
                })
            })
            .collect();
        found.sort_unstable();
        found
    }
}
