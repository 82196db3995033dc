use super::build::touched_cells;
use super::{HashMode, LensHash, EMPTY_KEY};
use crate::layout::LensRaw;
use glam::{UVec3, Vec3};

/// A way in which a hash fails to describe its lenses.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum HashError {
    #[error("hash grid parameters are invalid: {0}")]
    Grid(String),
    #[error("hash slot {slot} is inconsistent: {detail}")]
    Slot { slot: usize, detail: String },
    #[error("lens {lens} is not listed in cell ({x}, {y}, {z}), which its sphere touches")]
    Missing { lens: usize, x: u32, y: u32, z: u32 },
}

impl LensHash {
    /// Proves the hash finds every sphere from every point inside it: the grid is sane, every slot
    /// points inside the id list at valid lenses, every sparse slot is reachable by probing, the slots
    /// partition the id list, and every lens is listed in every cell its sphere touches.
    pub fn validate(&self, lenses: &[LensRaw]) -> Result<(), HashError> {
        let g = &self.grid;
        let dims = UVec3::from(g.dims);
        if !(g.cell_size.is_finite() && g.cell_size > 0.0 && Vec3::from(g.origin).is_finite()) {
            return Err(HashError::Grid(
                "cell size or origin is not a positive finite number".into(),
            ));
        }
        let total = dims.as_dvec3().element_product();
        if dims.min_element() == 0 || total >= EMPTY_KEY as f64 {
            return Err(HashError::Grid(format!(
                "grid dimensions {:?} are empty or too large",
                g.dims
            )));
        }
        match self.mode() {
            HashMode::Dense if self.slots.len() as f64 != total => {
                return Err(HashError::Grid(format!(
                    "dense table has {} slots for {} cells",
                    self.slots.len(),
                    total
                )));
            }
            HashMode::Sparse
                if !(self.slots.len().is_power_of_two()
                    && g.slot_mask as usize == self.slots.len() - 1) =>
            {
                return Err(HashError::Grid(
                    "sparse table size is not the power of two its mask says".into(),
                ));
            }
            _ => {}
        }
        if g.mode > 1 {
            return Err(HashError::Grid(format!("unknown mode {}", g.mode)));
        }
        let mut covered = 0u64;
        for (k, s) in self.slots.iter().enumerate() {
            let bad = |detail: String| Err(HashError::Slot { slot: k, detail });
            if s.key == EMPTY_KEY {
                if s.count != 0 {
                    return bad("an empty slot has entries".into());
                }
                continue;
            }
            if s.key as f64 >= total {
                return bad(format!("key {} is outside the grid", s.key));
            }
            let end = s.start as u64 + s.count as u64;
            if s.count == 0 || end > self.lens_ids.len() as u64 {
                return bad(format!(
                    "entries {}..{end} are outside the id list of {}",
                    s.start,
                    self.lens_ids.len()
                ));
            }
            if s.count > g.max_cell_count {
                return bad(format!(
                    "{} entries exceed the recorded maximum {}",
                    s.count, g.max_cell_count
                ));
            }
            if let Some(id) = self.lens_ids[s.start as usize..end as usize]
                .iter()
                .find(|&&i| i as usize >= lenses.len())
            {
                return bad(format!(
                    "lens id {id} is out of range (there are {} lenses)",
                    lenses.len()
                ));
            }
            match self.mode() {
                HashMode::Dense if s.key as usize != k => {
                    return bad(format!("dense slot holds key {}", s.key))
                }
                HashMode::Sparse if self.slot(s.key).map(|f| std::ptr::eq(f, s)) != Some(true) => {
                    return bad(format!(
                        "key {} is not reachable by probing (or is duplicated)",
                        s.key
                    ));
                }
                _ => {}
            }
            covered += s.count as u64;
        }
        if covered != self.lens_ids.len() as u64 {
            return Err(HashError::Grid(format!(
                "slots cover {covered} of {} ids",
                self.lens_ids.len()
            )));
        }
        let origin = Vec3::from(g.origin);
        let grid_hi = origin + dims.as_vec3() * g.cell_size;
        for (id, l) in lenses.iter().enumerate() {
            let c = Vec3::from(l.center);
            // A sphere reaching outside the grid would be missed by lookups there.
            let slack = g.cell_size * 1e-3;
            if (c - l.radius).cmplt(origin - slack).any()
                || (c + l.radius).cmpgt(grid_hi + slack).any()
            {
                return Err(HashError::Grid(format!(
                    "lens {id} reaches outside the grid"
                )));
            }
            for cell in touched_cells(c, l.radius, origin, g.cell_size, dims) {
                let listed = self.slot(self.key(cell)).is_some_and(|s| {
                    self.lens_ids[s.start as usize..(s.start + s.count) as usize]
                        .binary_search(&(id as u32))
                        .is_ok()
                });
                if !listed {
                    return Err(HashError::Missing {
                        lens: id,
                        x: cell.x,
                        y: cell.y,
                        z: cell.z,
                    });
                }
            }
        }
        Ok(())
    }
}
