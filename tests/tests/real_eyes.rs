//! Real data: the micro-CT Drosophila eye (NeuroMechFly, Apache-2.0; see assets/real/drosophila).

use glam::DVec3;
use placement::{bake, BakeOptions, Units};
use std::path::Path;

#[test]
fn drosophila_eye_bakes_with_its_real_facet_count_and_spacing() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/real/drosophila/LEye.stl");
    let mut options = BakeOptions::DEFAULT.with_count(750);
    options.facing = Some((DVec3::Y, 0.0));
    options.units = Some(Units::Metre);
    let baked = bake(&path, &options, &mut |_| {}).unwrap();
    let p = baked.report.packing;
    assert_eq!(baked.layout.lenses().len(), 750);
    assert_eq!(baked.layout.units(), Units::Metre);
    // Drosophila facets are about 16 µm across; 750 of them on this eye's outer side come out near that.
    assert!(
        (12e-6..25e-6).contains(&p.spacing),
        "spacing {} m",
        p.spacing
    );
    assert!(p.rho > 0.8 && p.valence6 > 0.85, "{p:?}");
    // The eye is 0.5 mm across, far from the origin in its units: positions are stored relative to the
    // layout origin, so f32 keeps sub-micrometre precision.
    let worst = (0..baked.layout.lenses().len())
        .map(|i| {
            baked.layout.world_center(i).distance(
                baked.layout.origin()
                    + glam::Vec3::from(baked.layout.lenses()[i].center).as_dvec3(),
            )
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-12);
    assert!(
        baked
            .layout
            .lenses()
            .iter()
            .all(|l| l.radius > 5e-6 && l.radius < 15e-6),
        "radii are half the facet spacing"
    );
}
