//! `high` at the limb, where a camera ray crosses lens after lens (needs a GPU adapter: llvmpipe
//! does). There each later lens reflects part of the light at its surface. Taken to see the
//! environment, as `traced_reflections` 4 takes it, that light brightens the limb; traced, as
//! `high` traces every reflection along the camera path (`traced_reflections` 5, one a sample
//! chosen by weight), the limb agrees with the exact tracer.
//!
//! The head-on hemisphere with 2,133 lenses at 256² (lenses about 6 pixels across) against the
//! exact CPU tracer. The limb is every pixel whose first lens's axis lies more than 60° from the
//! direction to the camera (`renderer::LIMB_VIEW_ANGLE`). Measured: the limb +0.014 too bright at
//! 4 (the whole eye +0.0045), −0.003 at 5 (the whole eye −0.001).

use renderer::{limb_error, standard_scenes, CpuRenderer, Optics, Preset, Quality};
mod common;

use common::draw_scene;

const SIZE: u32 = 256;
const LENSES: usize = 2_133;

#[test]
fn tracing_the_later_lenses_reflections_keeps_the_limb_from_brightening() {
    let scene = standard_scenes(LENSES).unwrap().swap_remove(0);
    let exact = CpuRenderer::new(&scene.layout, &Optics::DEFAULT).render(
        scene.layout.origin(),
        &scene.camera,
        &Preset::Exact.quality(),
        SIZE,
        SIZE,
    );
    let limb = |quality: &Quality| {
        limb_error(
            &draw_scene(&scene, quality, SIZE),
            &exact,
            &scene.layout,
            &scene.camera,
            Optics::DEFAULT.background,
        )
    };
    let high = Preset::High.quality();
    assert_eq!(high.traced_reflections, 5, "high traces every reflection");
    let traced = limb(&high);
    let (every, pixels) = (traced.signed, traced.pixels);
    let first_two = limb(&Quality {
        traced_reflections: 4,
        ..high
    })
    .signed;
    eprintln!(
        "limb ({pixels} pixels) signed error: every reflection traced {every:+.4}, \
         the later lenses' surface reflections seeing the environment {first_two:+.4}"
    );
    assert!(pixels > 2_000, "only {pixels} limb pixels");
    assert!(every.abs() <= 0.007, "the limb is off by {every:+.4}");
    assert!(
        first_two > every + 0.01,
        "untraced, the later lenses' surface reflections should brighten the limb: \
         {first_two:+.4} against {every:+.4}"
    );
}
