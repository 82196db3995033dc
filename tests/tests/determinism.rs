//! Same inputs and seed give a byte-identical file; another seed gives another layout with the same
//! statistics.

use placement::{bake_mesh, procedural, BakeOptions, Placement};

#[test]
fn same_seed_same_bytes_other_seed_same_statistics() {
    let mesh = procedural::hemisphere(1.0, 32, 64);
    for placement in [Placement::Poisson, Placement::Hex] {
        let options = BakeOptions::DEFAULT
            .with_count(3000)
            .with_placement(placement.clone());
        let a = bake_mesh(&mesh, &options.clone().with_seed(7), &mut |_| {}).unwrap();
        let again = bake_mesh(&mesh, &options.clone().with_seed(7), &mut |_| {}).unwrap();
        let other = bake_mesh(&mesh, &options.clone().with_seed(8), &mut |_| {}).unwrap();
        assert_eq!(
            a.layout.to_bytes(),
            again.layout.to_bytes(),
            "{placement:?}: same seed, same bytes"
        );
        assert_ne!(
            a.layout.lenses(),
            other.layout.lenses(),
            "{placement:?}: another seed, another layout"
        );
        let (p, q) = (a.report.packing, other.report.packing);
        assert!(
            (p.rho - q.rho).abs() < 0.06,
            "{placement:?} rho {} vs {}",
            p.rho,
            q.rho
        );
        assert!(
            (p.coverage - q.coverage).abs() < 0.08,
            "{placement:?} coverage {} vs {}",
            p.coverage,
            q.coverage
        );
        assert!(
            (p.nn_cv - q.nn_cv).abs() < 0.02,
            "{placement:?} nn_cv {} vs {}",
            p.nn_cv,
            q.nn_cv
        );
        assert!(
            (p.valence6 - q.valence6).abs() < 0.06,
            "{placement:?} valence6 {} vs {}",
            p.valence6,
            q.valence6
        );
    }
}
