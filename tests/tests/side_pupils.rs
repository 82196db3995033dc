//! Side pupils (needs an adapter): on a hexagonal lattice a lens also looks dark when the image of
//! the viewer lands on a *neighbour's* rhabdom, one lattice step away on the pigment layer. The
//! optics (`renderer::theory::side_pupil_angle`, derived in its module docs) puts that at
//! `atan(a / D)` off the lens axis along each of the six lattice directions — 52.8° for touching
//! lenses at focus — and nowhere as strongly between them. These tests would fail if the renderer
//! ignored neighbouring rhabdoms, or put them in the wrong place.

mod common;

use glam::DVec3;
use placement::{procedural, LensLayout};
use renderer::theory::{lattice_dark_fraction, paraxial_side_pupil_angle, side_pupil_angle};
use renderer::{lens_stats, side_pupil, Camera, Optics, Quality, NO_LENS};

/// White background and environment, so that only rhabdoms are dark.
fn white_world() -> Optics {
    let mut o = Optics::DEFAULT;
    o.background = [1.0; 3];
    o.environment = [1.0; 3];
    o
}

/// The pigment layer's depth behind each lens centre, in lens radii, at the default focus.
fn focal_depth(optics: &Optics) -> f64 {
    optics.ior / (2.0 * (optics.ior - 1.0))
}

/// Mean linear luminance of the patch's lens pixels, seen from far away `theta_deg` off the axes
/// toward `azimuth_deg` from the lattice direction +x.
fn patch_brightness(
    layout: &LensLayout,
    theta_deg: f64,
    azimuth_deg: f64,
    quality: &Quality,
) -> f64 {
    let (t, p) = (theta_deg.to_radians(), azimuth_deg.to_radians());
    let toward = DVec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
    let camera = Camera::toward(DVec3::ZERO, toward, 60.0, 4.0);
    let (gpu, hashed) = common::gpu();
    let frame = hashed
        .render(
            gpu,
            layout,
            "hex patch",
            &camera,
            &white_world(),
            quality,
            128,
            128,
        )
        .unwrap();
    let lit: Vec<f64> = frame
        .lens_ids
        .iter()
        .zip(frame.rgba.chunks_exact(4))
        .filter(|(id, _)| **id != NO_LENS)
        .map(|(_, px)| renderer::luminance(px))
        .collect();
    lit.iter().sum::<f64>() / lit.len().max(1) as f64
}

#[test]
fn side_pupils_darken_a_flat_hex_patch_along_its_lattice_at_the_predicted_angle() {
    let optics = white_world();
    let (n, depth) = (optics.ior, focal_depth(&optics));
    // In lens radii: touching lenses are 2 apart, the rhabdom is a quarter spacing.
    let (spacing, rhabdom) = (2.0, 2.0 * optics.rhabdom);
    let principal = renderer::theory::pupil_radius(n, depth, rhabdom, 0.5);
    let predicted = side_pupil_angle(n, depth, rhabdom, spacing, principal + 10f64.to_radians());
    let paraxial = paraxial_side_pupil_angle(depth, spacing, f64::INFINITY);
    let layout = procedural::hex_patch(12, 1.0);
    let sweep: Vec<(f64, f64, f64)> = (30..=70)
        .map(|deg| {
            let theta = deg as f64;
            (
                theta,
                patch_brightness(&layout, theta, 0.0, &Quality::DEFAULT),
                patch_brightness(&layout, theta, 30.0, &Quality::DEFAULT),
            )
        })
        .collect();
    let (darkest, along) = sweep
        .iter()
        .map(|&(theta, along, _)| (theta, along))
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let brightest_before = sweep
        .iter()
        .filter(|s| s.0 < darkest)
        .map(|s| s.1)
        .fold(0.0, f64::max);
    let between = sweep.iter().find(|s| s.0 == darkest).unwrap().2;
    // The control: with only each lens's own rhabdom modelled, there is nothing to see.
    let own_only = patch_brightness(
        &layout,
        darkest,
        0.0,
        &Quality {
            neighbour_rhabdoms: false,
            ..Quality::DEFAULT
        },
    );
    eprintln!(
        "side pupil along the lattice: darkest at {darkest:.0}° (traced optics {:.1}°, paraxial {:.1}°), \
         luminance {along:.3} against {brightest_before:.3} nearer the axis, {between:.3} between lattice directions \
         and {own_only:.3} with own rhabdoms only; \
         traced dark fraction there {:.2} along, {:.2} between",
        predicted.to_degrees(),
        paraxial.to_degrees(),
        lattice_dark_fraction(n, depth, rhabdom, spacing, predicted, 0.0, 64),
        lattice_dark_fraction(n, depth, rhabdom, spacing, predicted, 30f64.to_radians(), 64),
    );
    assert!(
        (darkest - predicted.to_degrees()).abs() <= 4.0,
        "the side pupil is at {darkest}°, the optics puts it at {:.1}°",
        predicted.to_degrees()
    );
    assert!(
        along < 0.9 * brightest_before,
        "no side pupil: {along:.3} at {darkest}° against {brightest_before:.3} nearer the axis"
    );
    assert!(
        along < 0.9 * between,
        "the side pupil is not along the lattice: {along:.3} along, {between:.3} between"
    );
    assert!(
        own_only > 0.95 * brightest_before,
        "without neighbouring rhabdoms the patch still darkens at {darkest}°: {own_only:.3}"
    );
}

#[test]
fn a_hex_eye_seen_head_on_has_a_ring_of_side_pupils_where_lenses_face_a_neighbour() {
    let layout = common::bake(&procedural::hemisphere(1.0, 48, 96), 2000);
    let optics = white_world();
    let camera = Camera {
        from: DVec3::Z * 6.0,
        at: DVec3::ZERO,
        up: DVec3::Y,
        fov: 24.0,
        thin_lens: None,
    };
    let frame = common::draw(&layout, &camera, &optics, &Quality::DEFAULT, 768);
    let ring = side_pupil(
        &lens_stats(&frame, &layout, &camera),
        &layout,
        &camera,
        &optics,
    );
    let spacing = layout.bake_params().spacing;
    let paraxial = paraxial_side_pupil_angle(focal_depth(&optics) * 0.5 * spacing, spacing, 1.0);
    eprintln!(
        "hemisphere head-on, side-pupil ring (paraxial {:.1}°): {ring:?}",
        paraxial.to_degrees()
    );
    let predicted = ring.predicted_angle.expect("lenses judged");
    assert!(
        (predicted - paraxial.to_degrees()).abs() < 2.0,
        "the lenses' own side-pupil angles ({predicted:.1}°) follow the unit sphere's"
    );
    assert!(
        ring.facing_lenses >= 50 && ring.between_lenses >= 20,
        "too few lenses to tell"
    );
    let (facing, between, inner) = (
        ring.facing.unwrap(),
        ring.between.unwrap(),
        ring.inner.unwrap(),
    );
    assert!(
        facing < 0.93 * inner,
        "no side-pupil ring: {facing:.3} against {inner:.3} nearer the pupil"
    );
    assert!(
        facing < 0.96 * between,
        "the ring is not where lenses face a neighbour: {facing:.3} against {between:.3}"
    );
}
