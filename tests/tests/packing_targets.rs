//! The packing figures issue #2 asks for, on the standard eyes at 20,000 lenses.

use glam::DVec3;
use placement::{bake_mesh, procedural, BakeOptions, Mesh, Packing, Placement};

fn packing(mesh: &Mesh, placement: Placement) -> Packing {
    let options = BakeOptions::DEFAULT
        .with_count(20_000)
        .with_placement(placement);
    let baked = bake_mesh(mesh, &options, &mut |_| {}).unwrap();
    assert_eq!(
        baked.layout.lenses().len(),
        20_000,
        "exactly the count asked"
    );
    baked.report.packing
}

/// `slack` loosens every bound (the ellipsoid cap may be within 0.03 of the hemisphere's).
fn check_poisson(p: Packing, slack: f64) {
    assert!(p.rho >= 0.78 - slack, "poisson rho {}", p.rho);
    assert!(
        p.coverage <= 0.90 + slack,
        "poisson coverage {}",
        p.coverage
    );
}

fn check_hex(p: Packing, slack: f64) {
    assert!(p.rho >= 0.85 - slack, "hex rho {}", p.rho);
    assert!(p.valence6 >= 0.95 - slack, "hex valence6 {}", p.valence6);
    assert!(p.nn_cv <= 0.05 + slack, "hex nn_cv {}", p.nn_cv);
    assert!(p.coverage <= 0.70 + slack, "hex coverage {}", p.coverage);
}

#[test]
fn hemisphere_poisson_meets_its_targets() {
    let p = packing(&procedural::hemisphere(1.0, 64, 128), Placement::Poisson);
    check_poisson(p, 0.0);
    assert!(
        p.valence6 < 0.7,
        "Poisson-disk stays irregular, not a lattice: valence6 {}",
        p.valence6
    );
}

#[test]
fn hemisphere_hex_meets_its_targets() {
    check_hex(
        packing(&procedural::hemisphere(1.0, 64, 128), Placement::Hex),
        0.0,
    );
}

#[test]
fn ellipsoid_cap_is_within_003_of_the_hemisphere_targets() {
    let cap = procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 64, 128);
    check_poisson(packing(&cap, Placement::Poisson), 0.03);
    check_hex(packing(&cap, Placement::Hex), 0.03);
}
