//! Each lens's neighbours, for the shader's rays that leave a lens: the lenses it can pass into
//! next, and the pigment planes it can land on. Derived from the layout's lens centres on upload
//! (geometry only, never UVs), so a ray leaving a lens tests a short fixed list instead of walking
//! the hash, and a SIMD rasteriser runs every lane through the same few iterations.

use crate::frame::NO_LENS;
use glam::DVec3;
use placement::{LensLayout, PointGrid};

/// Slots per lens in the list (nearest first; unused slots hold [`NO_LENS`]). A hexagonal eye
/// has 6 neighbours, a Poisson-disk one 5 to 8.
pub const NEIGHBOUR_SLOTS: usize = 8;

/// How far a neighbour's centre may lie from the lens's, in the lens's own spacing: the first ring
/// of a hexagonal lattice (at 1 spacing) and none of the second (at √3).
pub const NEIGHBOUR_REACH: f64 = 1.5;

/// [`NEIGHBOUR_SLOTS`] entries per lens: the other lenses within [`NEIGHBOUR_REACH`] spacings,
/// nearest first (ties by index), padded with [`NO_LENS`].
pub fn neighbour_lists(layout: &LensLayout) -> Vec<u32> {
    let centres: Vec<DVec3> = layout
        .lenses
        .iter()
        .map(|l| DVec3::from(l.center.map(f64::from)))
        .collect();
    let spacing = layout.lenses.iter().map(|l| l.spacing as f64);
    let cell = spacing.fold(0.0, f64::max) * NEIGHBOUR_REACH;
    let mut lists = vec![NO_LENS; NEIGHBOUR_SLOTS * centres.len()];
    if centres.is_empty() || cell.is_nan() || cell <= 0.0 {
        return lists;
    }
    let grid = PointGrid::new(&centres, cell);
    let mut near: Vec<(f64, u32)> = Vec::new();
    for (i, lens) in layout.lenses.iter().enumerate() {
        near.clear();
        let reach = NEIGHBOUR_REACH * lens.spacing as f64;
        grid.for_each_within(&centres, centres[i], reach, |j, d| {
            if j as usize != i {
                near.push((d, j));
            }
        });
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (slot, &(_, j)) in near.iter().take(NEIGHBOUR_SLOTS).enumerate() {
            lists[NEIGHBOUR_SLOTS * i + slot] = j;
        }
    }
    lists
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hexagonal_lens_lists_its_six_neighbours_nearest_first() {
        let layout = placement::procedural::hex_patch(4, 1.0);
        let lists = neighbour_lists(&layout);
        let centre = layout
            .lenses
            .iter()
            .position(|l| glam::Vec3::from(l.center).length() < 1e-3)
            .expect("the patch has a lens at its centre");
        let list = &lists[NEIGHBOUR_SLOTS * centre..NEIGHBOUR_SLOTS * (centre + 1)];
        let c = glam::Vec3::from(layout.lenses[centre].center);
        let distances: Vec<f32> = list
            .iter()
            .filter(|&&j| j != NO_LENS)
            .map(|&j| glam::Vec3::from(layout.lenses[j as usize].center).distance(c))
            .collect();
        assert_eq!(distances.len(), 6, "{list:?}");
        assert!(
            distances.iter().all(|d| (d - 1.0).abs() < 1e-3),
            "{distances:?}"
        );
        assert_eq!(&list[6..], &[NO_LENS; 2]);
    }

    #[test]
    fn an_edge_lens_lists_only_the_neighbours_it_has() {
        let layout = placement::procedural::hex_patch(4, 1.0);
        let lists = neighbour_lists(&layout);
        let counts: Vec<usize> = lists
            .chunks(NEIGHBOUR_SLOTS)
            .map(|l| l.iter().filter(|&&j| j != NO_LENS).count())
            .collect();
        assert_eq!(counts.iter().max(), Some(&6));
        assert!(counts.iter().any(|&n| n < 6), "the rim has fewer");
    }
}
