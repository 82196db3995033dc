//! Work per pixel, which no machine's speed changes (needs an adapter): on the head-on hemisphere
//! (the default eye) with neighbouring spheres followed (`balanced`, one sample a pixel: its
//! outline pixels' further samples walk the hash from the camera as `high`'s do), the camera rays'
//! paths make at most 12 ray–sphere tests per eye pixel on average — the first lens from the facet
//! pass, then the neighbour walks — and the pigment disks between the lenses are tested only where
//! no sphere covers the pixel.

mod common;

use placement::LensLayout;
use renderer::{mean_tests_per_pixel, Camera, Optics, Preset};
use std::path::Path;

#[test]
fn the_head_on_hemisphere_costs_at_most_12_sphere_tests_a_pixel_with_neighbours_followed() {
    let layout =
        LensLayout::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/default.lens"))
            .unwrap();
    let (gpu, hashed) = common::gpu();
    let quality = Preset::Balanced.quality().with_spp(1);
    assert!(
        quality.max_events > 1,
        "balanced follows neighbouring spheres"
    );
    let frame = hashed
        .render(
            gpu,
            &layout,
            "default.lens",
            &Camera::framing(&layout, Camera::DEFAULT_FOV),
            &Optics::DEFAULT,
            &quality,
            512,
            512,
        )
        .unwrap();
    let tests = mean_tests_per_pixel(&frame);
    eprintln!("{tests:?}");
    assert!(tests.walk <= 12.0, "{:.2} walk tests a pixel", tests.walk);
    // The first lens alone, from the facet pass: a few overlapping sphere outlines a pixel.
    assert!(tests.walk >= 1.0);
    // Each pixel lies on the pigment disks (two spacings across) of about 5 lenses, tested and met
    // 5.9 times a pixel when they were drawn with the spheres; drawn after them, with the depth
    // test before their shader, a disk is tested only where the ray passes between the spheres
    // in front of it (0.06 a pixel).
    assert!(tests.disks <= 0.5, "{:.2} disk tests a pixel", tests.disks);
    // The traced internal reflection walks the neighbours too: bounded, not a search.
    assert!(tests.spheres <= 3.0 * tests.walk, "{tests:?}");
}
