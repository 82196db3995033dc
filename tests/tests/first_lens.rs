//! The hashed method's facet pass (needs an adapter): the rasteriser, not a walk through the hash,
//! finds each pixel centre's first lens. Checked against a brute-force f64 answer over every lens:
//! the first sphere the pixel's ray enters, unless it first crosses the pigment layer near a
//! lens's axis (between lenses, on a closed eye before reaching the far side, or from behind an
//! open eye).

mod common;

use glam::DVec3;
use placement::{procedural, LensLayout};
use renderer::optics::{self, LensFrame};
use renderer::{Camera, Optics, Quality, NO_LENS};

const SIZE: u32 = 128;

/// The first lens each pixel centre's ray enters, or NO_LENS where the pigment layer (or nothing)
/// comes first, and how many rays met the eye (a lens or the layer): every lens's sphere and
/// pigment disk tested, in f64, with the Rust optics.
fn brute_force_first_lenses(layout: &LensLayout, camera: &Camera, depth: f64) -> (Vec<u32>, usize) {
    let rays = camera.pixel_rays(layout.origin(), SIZE, SIZE);
    let lenses: Vec<LensFrame> = (0..layout.lenses().len())
        .map(|i| LensFrame::of(layout, i))
        .collect();
    let mut ids = Vec::with_capacity((SIZE * SIZE) as usize);
    let mut on_eye = 0;
    for py in 0..SIZE {
        for px in 0..SIZE {
            let dir = rays.dir(px as f64 + 0.5, py as f64 + 0.5);
            let (mut best, mut best_t) = (NO_LENS, f64::INFINITY);
            for (i, lens) in lenses.iter().enumerate() {
                let entry = optics::sphere_entry(rays.eye(), dir, lens.center, lens.radius, 0.0);
                if let Some(t) = entry.filter(|&t| t < best_t) {
                    (best, best_t) = (i as u32, t);
                }
                if let Some(t) =
                    optics::floor_t(rays.eye(), dir, lens, depth).filter(|&t| t < best_t)
                {
                    (best, best_t) = (NO_LENS, t);
                }
            }
            ids.push(best);
            on_eye += usize::from(best_t < f64::INFINITY);
        }
    }
    (ids, on_eye)
}

fn assert_first_lenses_match(layout: &LensLayout, name: &str, camera: &Camera) {
    let (gpu, hashed) = common::gpu();
    let optics = Optics::DEFAULT;
    let frame = hashed
        .render(
            gpu,
            layout,
            name,
            camera,
            &optics,
            &Quality::DEFAULT,
            SIZE,
            SIZE,
        )
        .unwrap();
    let (expected, on_eye) = brute_force_first_lenses(layout, camera, optics.depth_in_radii());
    let differing = frame
        .lens_ids
        .iter()
        .zip(&expected)
        .filter(|(a, b)| a != b)
        .count();
    // Only rays within rounding of two surfaces' crossing may disagree.
    assert!(
        on_eye > 2000 && differing * 1000 <= on_eye,
        "{name} from {:?}: {differing} of {on_eye} pixels on the eye have another first lens",
        camera.from
    );
}

/// The hemisphere with 1,500 lenses seen from each direction of `views`, at its distance (the
/// framing distance where `None`).
fn assert_hemisphere_views(views: &[(DVec3, Option<f64>)]) {
    let layout = common::bake(&procedural::hemisphere(1.0, 24, 48), 1500);
    let framed = Camera::framing(&layout, 30.0);
    for &(toward, distance) in views {
        let distance = distance.unwrap_or(framed.from.distance(framed.at));
        let camera = Camera::toward(framed.at, toward, distance, 30.0);
        assert_first_lenses_match(&layout, "hemisphere", &camera);
    }
}

#[test]
fn the_facet_pass_finds_each_pixels_first_lens_on_an_open_eye() {
    assert_hemisphere_views(&[
        (DVec3::Z, None),
        (DVec3::new(0.6, 0.0, 0.8), None),
        (DVec3::new(-0.2, 0.9, 0.4), None),
    ]);
}

#[test]
fn the_facet_pass_finds_each_pixels_first_lens_close_up() {
    // Closer than the eye's bounding sphere's diameter, the depth range's near plane lies at a
    // small fraction of the distance: with depth not reversed, it resolved a tenth of the eye's
    // radius here, and the pass chose between spheres and pigment disks at random.
    assert_hemisphere_views(&[
        (DVec3::new(1.0, 0.0, 0.17), Some(3.0)),
        (DVec3::new(0.6, 0.0, 0.8), Some(2.2)),
    ]);
}

#[test]
fn the_facet_pass_stops_at_the_back_of_an_open_eyes_pigment_layer() {
    // From behind and below the rim the camera sees the layer's back, and past it the lenses only
    // where they stand out beyond the layer's edge (the layer was seen from its front only, and
    // the lenses behind it showed through: 7,046 of the first view's 8,323 pixels wrong).
    assert_hemisphere_views(&[
        (DVec3::new(0.1, 0.3, -1.0), None),
        (DVec3::new(-0.2, 0.9, -0.3), None),
    ]);
}

#[test]
fn the_facet_pass_stops_at_the_pigment_layer_of_a_closed_eye() {
    let layout = common::bake(&procedural::uv_sphere(1.0, 32, 64), 1500);
    let framed = Camera::framing(&layout, 30.0);
    let distance = framed.from.distance(framed.at);
    for toward in [DVec3::Z, DVec3::new(0.3, -0.8, 0.5)] {
        let camera = Camera::toward(framed.at, toward, distance, 30.0);
        assert_first_lenses_match(&layout, "uv sphere", &camera);
    }
}
