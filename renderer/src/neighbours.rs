//! Each lens's neighbours, for the shader's rays that leave a lens: the lenses it can pass into
//! next. Found through the layout's baked hash on upload (geometry only, never UVs), so a ray
//! leaving a lens tests a short fixed list instead of walking the hash, and a SIMD rasteriser runs
//! every lane through the same few iterations.

use crate::frame::NO_LENS;
use glam::{UVec3, Vec3};
use placement::LensLayout;

/// Slots per lens in the list (nearest first; unused slots hold [`NO_LENS`]). A hexagonal eye
/// has 6 neighbours, a Poisson-disk one 5 to 8. `hashed.wgsl` declares the same.
pub const NEIGHBOUR_SLOTS: usize = 8;

/// How far a neighbour's centre may lie from the lens's, in the lens's own spacing: the first ring
/// of a hexagonal lattice (at 1 spacing) and none of the second (at √3). `hashed.wgsl` declares
/// the same.
pub const NEIGHBOUR_REACH: f32 = 1.5;

/// [`NEIGHBOUR_SLOTS`] entries per lens: the other lenses whose centres lie within
/// [`NEIGHBOUR_REACH`] spacings, nearest first (ties by index), padded with [`NO_LENS`]. The
/// candidates are the lenses the hash lists in the cells around the lens (a sphere is listed in
/// every cell it touches, so every centre within reach is found).
pub fn neighbour_lists(layout: &LensLayout) -> Vec<u32> {
    let hash = layout.hash();
    let g = &hash.grid;
    let mut lists = vec![NO_LENS; NEIGHBOUR_SLOTS * layout.lenses().len()];
    if layout.lenses().is_empty() || g.dims.contains(&0) {
        return lists;
    }
    let last = UVec3::from(g.dims) - 1;
    let cell_at = |p: Vec3| {
        ((p - Vec3::from(g.origin)) / g.cell_size)
            .floor()
            .max(Vec3::ZERO)
            .as_uvec3()
            .min(last)
    };
    let mut near: Vec<(f32, u32)> = Vec::new();
    for (i, lens) in layout.lenses().iter().enumerate() {
        let c = Vec3::from(lens.center);
        let reach = NEIGHBOUR_REACH * lens.spacing;
        let (lo, hi) = (
            cell_at(c - Vec3::splat(reach)),
            cell_at(c + Vec3::splat(reach)),
        );
        near.clear();
        for z in lo.z..=hi.z {
            for y in lo.y..=hi.y {
                for x in lo.x..=hi.x {
                    let Some(slot) = hash.slot(hash.key(UVec3::new(x, y, z))) else {
                        continue;
                    };
                    let ids = hash
                        .lens_ids
                        .get(slot.start as usize..(slot.start + slot.count) as usize)
                        .unwrap_or(&[]);
                    for &j in ids {
                        let d = layout
                            .lenses()
                            .get(j as usize)
                            .map_or(f32::INFINITY, |l| Vec3::from(l.center).distance(c));
                        if j as usize != i && d < reach {
                            near.push((d, j));
                        }
                    }
                }
            }
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        near.dedup_by_key(|n| n.1);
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
            .lenses()
            .iter()
            .position(|l| glam::Vec3::from(l.center).length() < 1e-3)
            .expect("the patch has a lens at its centre");
        let list = &lists[NEIGHBOUR_SLOTS * centre..NEIGHBOUR_SLOTS * (centre + 1)];
        let c = glam::Vec3::from(layout.lenses()[centre].center);
        let distances: Vec<f32> = list
            .iter()
            .filter(|&&j| j != NO_LENS)
            .map(|&j| glam::Vec3::from(layout.lenses()[j as usize].center).distance(c))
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

    #[test]
    fn the_lists_found_through_the_hash_are_the_brute_force_ones() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/default.lens");
        let layout = LensLayout::read(&path).unwrap();
        let lists = neighbour_lists(&layout);
        let centre = |i: usize| Vec3::from(layout.lenses()[i].center);
        for (i, lens) in layout.lenses().iter().enumerate() {
            let reach = NEIGHBOUR_REACH * lens.spacing;
            let mut near: Vec<(f32, u32)> = (0..layout.lenses().len())
                .filter(|&j| j != i)
                .map(|j| (centre(j).distance(centre(i)), j as u32))
                .filter(|&(d, _)| d < reach)
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut expected: Vec<u32> = near.iter().take(NEIGHBOUR_SLOTS).map(|n| n.1).collect();
            expected.resize(NEIGHBOUR_SLOTS, NO_LENS);
            assert_eq!(
                &lists[NEIGHBOUR_SLOTS * i..NEIGHBOUR_SLOTS * (i + 1)],
                &expected[..]
            );
        }
    }
}
