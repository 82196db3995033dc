//! The Rust optics against hand-computed answers (the WGSL copy is held to these by
//! `tests/optics_differential.rs`).

use super::{
    floor_t, fresnel, layer_t, plane_t, reflect, refract, sphere_entry, sphere_exit, LensFrame,
};
use glam::DVec3;

const N: f64 = 1.491;

#[test]
fn snell_matches_hand_computed_angles() {
    // 30° incidence from air into n = 1.491: sin t = 0.5 / 1.491, t = 19.594°.
    let i = 30f64.to_radians();
    let d = DVec3::new(i.sin(), 0.0, -i.cos());
    let t = refract(d, DVec3::Z, 1.0 / N).unwrap();
    let angle = t.x.atan2(-t.z).to_degrees();
    assert!((angle - 19.594).abs() < 1e-3, "{angle}");
    // Normal incidence passes straight through.
    assert!(refract(-DVec3::Z, DVec3::Z, 1.0 / N)
        .unwrap()
        .abs_diff_eq(-DVec3::Z, 1e-15));
}

#[test]
fn total_internal_reflection_starts_at_the_critical_angle() {
    let critical = (1.0 / N).asin();
    let ray = |a: f64| DVec3::new(a.sin(), 0.0, a.cos());
    // From glass to air, the surface normal pointing back into the glass.
    assert!(refract(ray(critical - 1e-6), -DVec3::Z, N).is_some());
    assert!(refract(ray(critical + 1e-6), -DVec3::Z, N).is_none());
    assert_eq!(fresnel((critical + 1e-6).cos(), N, 1.0), 1.0);
    assert!(fresnel((critical - 1e-3).cos(), N, 1.0) < 1.0);
}

#[test]
fn fresnel_at_normal_incidence_is_the_textbook_value() {
    let expected = ((N - 1.0) / (N + 1.0)).powi(2);
    assert!((fresnel(1.0, 1.0, N) - expected).abs() < 1e-15);
    assert!((fresnel(1.0, N, 1.0) - expected).abs() < 1e-15);
    // Grazing incidence reflects everything.
    assert!((fresnel(0.0, 1.0, N) - 1.0).abs() < 1e-12);
}

#[test]
fn tangent_and_grazing_rays_neither_nan_nor_escape_through_the_wall() {
    let (c, r) = (DVec3::ZERO, 1.0);
    // Exactly tangent: enters at the touching point and leaves there at once.
    let o = DVec3::new(1.0, 0.0, 10.0);
    let t = sphere_entry(o, -DVec3::Z, c, r, 0.0).unwrap();
    assert!((t - 10.0).abs() < 1e-12);
    let p = o - DVec3::Z * t;
    let inward = refract(-DVec3::Z, (p - c).normalize(), 1.0 / N).unwrap_or(-DVec3::Z);
    assert!(inward.is_finite());
    let exit = sphere_exit(p, inward, c, r);
    assert!(exit.is_finite() && exit >= 0.0);
    // Grazing: every point of the chord stays inside, and the exit lies on the sphere.
    for k in 1..=6 {
        let b = 1.0 - 10f64.powi(-2 * k);
        let o = DVec3::new(b, 0.0, 10.0);
        let t = sphere_entry(o, -DVec3::Z, c, r, 0.0).unwrap();
        let p = o - DVec3::Z * t;
        let d = refract(-DVec3::Z, p.normalize(), 1.0 / N).unwrap();
        let q = p + d * sphere_exit(p, d, c, r);
        assert!(
            (q.length() - 1.0).abs() < 1e-9,
            "exit off the sphere at b = {b}"
        );
        for s in 1..10 {
            assert!((p + (q - p) * (s as f64 / 10.0)).length() <= 1.0 + 1e-12);
        }
    }
    // A miss by a hair is a miss.
    assert!(sphere_entry(DVec3::new(1.0 + 1e-9, 0.0, 10.0), -DVec3::Z, c, r, 0.0).is_none());
}

#[test]
fn a_far_origin_keeps_the_entry_point_on_the_sphere() {
    let c = DVec3::new(0.3, -0.2, 0.1);
    let o = c + DVec3::new(0.5, 0.0, 1e7);
    let d = (c + DVec3::new(0.5, 0.0, 0.0) - o).normalize();
    let t = sphere_entry(o, d, c, 1.0, 0.0).unwrap();
    // b² − c would lose everything here; the closest-approach form keeps micro-precision.
    assert!(((o + d * t - c).length() - 1.0).abs() < 1e-6);
}

#[test]
fn reflection_is_mirror_symmetric() {
    let d = DVec3::new(1.0, 0.0, -1.0).normalize();
    assert!(reflect(d, DVec3::Z).abs_diff_eq(DVec3::new(1.0, 0.0, 1.0).normalize(), 1e-15));
}

/// A sphere absorbs nothing, and every wall meets the ray inside it at the one angle θt it
/// refracted to (the chords are isosceles), so each wall reflects the same R = F(θt) — against
/// the entry's F(θi), equal by the reciprocity of the Fresnel equations (F(θt) from the glass
/// side is F(θi) from the air). The entry reflects F, the exit transmits (1 − F)(1 − R), the
/// next wall (1 − F) R (1 − R), and the rest, (1 − F) R², is what `multiple` carries: the four
/// add up to all the light, and near grazing entry the rest is most of what entered.
#[test]
fn the_passage_accounts_for_all_the_light_the_twice_reflected_included() {
    use super::through_lens;
    for b in [0.0, 0.3, 0.6, 0.9, 0.99, 0.999] {
        let o = DVec3::new(b, 0.0, 10.0);
        let t = sphere_entry(o, -DVec3::Z, DVec3::ZERO, 1.0, 0.0).unwrap();
        let p = o - DVec3::Z * t;
        let pass = through_lens(DVec3::ZERO, p, -DVec3::Z, N, true);
        let f = fresnel(p.z, 1.0, N);
        assert!((pass.reflected - f).abs() < 1e-12);
        let r = 1.0 - pass.transmitted / (1.0 - f);
        assert!((r - f).abs() < 1e-9, "b = {b}: inner wall {r}, entry {f}");
        assert!((pass.internal - (1.0 - f) * r * (1.0 - r)).abs() < 1e-9);
        assert!((pass.multiple - (1.0 - f) * r * r).abs() < 1e-9);
        let total = pass.reflected + pass.transmitted + pass.internal + pass.multiple;
        assert!((total - 1.0).abs() < 1e-12, "b = {b}: {total}");
        // And it leaves along a direction.
        assert!(pass.multiple_dir.is_normalized());
        if b >= 0.999 {
            assert!(
                pass.multiple > pass.transmitted,
                "grazing: {} of the light is reflected twice or more, {} passes straight",
                pass.multiple,
                pass.transmitted
            );
        }
    }
}

#[test]
fn the_pigment_floor_stops_rays_from_either_side_and_only_within_its_reach() {
    // A lens of radius 1 at the origin looking up z, its layer 2 radii down, spacing 2: the floor
    // is the disk of radius FLOOR_REACH * 2 about (0, 0, -2).
    let lens = LensFrame {
        center: DVec3::ZERO,
        radius: 1.0,
        axis: DVec3::Z,
        spacing: 2.0,
        pattern_x: DVec3::X,
        mirror: 1.0,
    };
    let reach = crate::wgsl::FLOOR_REACH * lens.spacing;
    let down = DVec3::NEG_Z;
    // From above, heading in: the plane and the floor 5 along.
    assert_eq!(
        plane_t(DVec3::new(0.5, 0.0, 3.0), down, &lens, 2.0),
        Some(5.0)
    );
    assert_eq!(
        floor_t(DVec3::new(0.5, 0.0, 3.0), down, &lens, 2.0),
        Some(5.0)
    );
    // From below, heading out (a camera behind an open eye): no plane, which a ray through the
    // lens lands on from its front only, but the floor, since the layer is opaque.
    let below = DVec3::new(0.5, 0.0, -6.0);
    assert_eq!(plane_t(below, DVec3::Z, &lens, 2.0), None);
    assert_eq!(layer_t(below, DVec3::Z, &lens, 2.0), Some(4.0));
    assert_eq!(floor_t(below, DVec3::Z, &lens, 2.0), Some(4.0));
    // Outside the reach, along the plane, or moving away from it: none.
    let wide = DVec3::new(reach * 1.01, 0.0, -6.0);
    assert_eq!(floor_t(wide, DVec3::Z, &lens, 2.0), None);
    assert_eq!(floor_t(below, DVec3::X, &lens, 2.0), None);
    assert_eq!(floor_t(below, down, &lens, 2.0), None);
}
