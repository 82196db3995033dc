use super::*;
use crate::layout::LensRaw;
use glam::Vec3;
use proptest::prelude::*;

fn lens(c: [f32; 3], r: f32) -> LensRaw {
    LensRaw {
        center: c,
        radius: r,
        axis: [0.0, 0.0, 1.0],
        spacing: 2.0 * r,
    }
}

fn brute_force(lenses: &[LensRaw], p: Vec3) -> Vec<u32> {
    (0..lenses.len() as u32)
        .filter(|&i| {
            Vec3::from(lenses[i as usize].center).distance_squared(p)
                <= lenses[i as usize].radius.powi(2)
        })
        .collect()
}

fn layouts() -> impl Strategy<Value = (Vec<LensRaw>, Vec<[f32; 3]>)> {
    let lens = (prop::array::uniform3(-10.0f32..10.0), 0.01f32..2.0).prop_map(|(c, r)| lens(c, r));
    (
        prop::collection::vec(lens, 1..120),
        prop::collection::vec(prop::array::uniform3(-12.0f32..12.0), 1..60),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn hash_finds_exactly_what_brute_force_finds((lenses, queries) in layouts(), dense in any::<bool>()) {
        // Dense for every grid when asked, sparse for every grid otherwise.
        let options = HashOptions::DEFAULT.with_dense_ratio(if dense { f32::INFINITY } else { 0.0 });
        let hash = LensHash::build(&lenses, &options);
        prop_assert_eq!(hash.mode(), if dense { HashMode::Dense } else { HashMode::Sparse });
        prop_assert_eq!(hash.validate(&lenses), Ok(()));
        // Query at random points and at points just inside each sphere.
        let inside = lenses.iter().map(|l| (Vec3::from(l.center) + Vec3::new(0.577, -0.577, 0.577) * l.radius * 0.999).to_array());
        for q in queries.iter().copied().chain(inside) {
            let p = Vec3::from(q);
            prop_assert_eq!(hash.spheres_containing(&lenses, p), brute_force(&lenses, p), "at {:?}", p);
        }
    }
}

#[test]
fn small_grids_are_dense_and_large_sparse_grids_are_tables_of_occupied_cells() {
    let cluster: Vec<LensRaw> = (0..8)
        .map(|i| lens([i as f32 * 0.2, 0.0, 0.0], 0.1))
        .collect();
    assert_eq!(
        LensHash::build(&cluster, &HashOptions::DEFAULT).mode(),
        HashMode::Dense
    );
    // Two clusters far apart: almost every cell of the box between them is empty.
    let mut apart = cluster.clone();
    apart.extend((0..8).map(|i| lens([1000.0 + i as f32 * 0.2, 500.0, 300.0], 0.1)));
    let hash = LensHash::build(&apart, &HashOptions::DEFAULT);
    assert_eq!(hash.mode(), HashMode::Sparse);
    assert!(
        hash.slots.len() <= 64,
        "only occupied cells are stored: {} slots",
        hash.slots.len()
    );
    assert!(hash
        .slots
        .iter()
        .filter(|s| s.key != EMPTY_KEY)
        .all(|s| hash.slot(s.key) == Some(s)));
    assert_eq!(hash.validate(&apart), Ok(()));
}

#[test]
fn a_crowded_cell_has_no_capacity_limit() {
    let pile: Vec<LensRaw> = (0..500)
        .map(|i| lens([0.0, 0.0, i as f32 * 1e-4], 1.0))
        .collect();
    let hash = LensHash::build(&pile, &HashOptions::DEFAULT);
    assert_eq!(hash.validate(&pile), Ok(()));
    assert_eq!(
        hash.spheres_containing(&pile, Vec3::new(0.0, 0.0, 0.02))
            .len(),
        500
    );
    assert_eq!(hash.grid.max_cell_count, 500);
}

#[test]
fn validate_catches_a_missing_lens_and_a_bad_slot() {
    let lenses: Vec<LensRaw> = (0..30)
        .map(|i| lens([(i % 6) as f32, (i / 6) as f32, 0.0], 0.6))
        .collect();
    for options in [
        HashOptions::DEFAULT.with_dense_ratio(f32::INFINITY),
        HashOptions::DEFAULT.with_dense_ratio(0.0),
    ] {
        let hash = LensHash::build(&lenses, &options);
        let mut missing = hash.clone();
        let slot = missing.slots.iter_mut().find(|s| s.count > 1).unwrap();
        slot.count -= 1;
        let err = missing.validate(&lenses).unwrap_err();
        assert!(
            matches!(err, HashError::Missing { .. } | HashError::Grid(_)),
            "{err}"
        );
        let mut out_of_range = hash.clone();
        out_of_range.lens_ids[0] = 999;
        assert!(matches!(
            out_of_range.validate(&lenses),
            Err(HashError::Slot { .. })
        ));
        let mut wrong_key = hash.clone();
        let slot = wrong_key
            .slots
            .iter_mut()
            .find(|s| s.key != EMPTY_KEY)
            .unwrap();
        slot.key = slot.key.wrapping_add(1);
        assert!(wrong_key.validate(&lenses).is_err());
    }
}

#[test]
fn cell_hash_is_murmur3_fmix32() {
    // Reference values of murmur3's finaliser, which the WGSL side computes too.
    assert_eq!(cell_hash(0), 0);
    assert_eq!(cell_hash(1), 0x514e_28b7);
    assert_eq!(cell_hash(0xffff_ffff), 0x81f1_6f39);
}
