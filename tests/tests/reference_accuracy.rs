//! The GPU presets against the exact CPU tracer on the standard hemisphere, head-on, at 256 x 256
//! with lenses about 16 pixels across (needs a GPU adapter: llvmpipe does). Each preset's error
//! budget — mean absolute error of linear luminance over the eye, and the Jaccard index of the
//! pupil's dark lenses — is asserted, and so is every shortcut's effect.

use glam::DVec3;
use renderer::{
    jaccard, lens_stats, luminance_error, pupil, standard_scenes, Camera, CpuRenderer, Frame,
    Optics, Preset, Pupil, Quality, StandardScene,
};
mod common;

use common::gpu;
use std::sync::OnceLock;

const SIZE: u32 = 256;
/// Lenses on the hemisphere: about 16 pixels each across at SIZE.
const LENSES: usize = 300;

fn scene() -> &'static StandardScene {
    static SCENE: OnceLock<StandardScene> = OnceLock::new();
    SCENE.get_or_init(|| standard_scenes(LENSES).unwrap().swap_remove(0))
}

fn render(camera: &Camera, optics: &Optics, quality: &Quality) -> Frame {
    let (gpu, hashed) = gpu();
    let s = scene();
    let frame = hashed
        .render(gpu, &s.layout, s.name, camera, optics, quality, SIZE, SIZE)
        .unwrap();
    assert_eq!(frame.non_finite_pixels, 0);
    frame
}

/// The exact image, and the same view without rhabdoms (what the pupil is judged against).
fn exact_pair() -> &'static (Frame, Frame) {
    static EXACT: OnceLock<(Frame, Frame)> = OnceLock::new();
    EXACT.get_or_init(|| {
        let s = scene();
        let cpu = CpuRenderer::new(&s.layout, &Optics::DEFAULT);
        let trace = |cpu: &CpuRenderer| {
            cpu.render(
                s.layout.origin(),
                &s.camera,
                &Preset::Exact.quality(),
                SIZE,
                SIZE,
            )
        };
        (trace(&cpu), trace(&cpu.without_rhabdoms()))
    })
}

fn exact() -> &'static Frame {
    &exact_pair().0
}

/// The pupil of a frame, judged against its view without rhabdoms.
fn pupil_of(frame: &Frame, off_rhabdom: &Frame, camera: &Camera) -> Pupil {
    let s = scene();
    pupil(
        &lens_stats(frame, &s.layout, camera),
        &lens_stats(off_rhabdom, &s.layout, camera),
        &s.layout,
        camera,
    )
}

fn exact_dark() -> Vec<u32> {
    let (frame, off) = exact_pair();
    pupil_of(frame, off, &scene().camera).dark_lenses
}

/// (mean error, pupil Jaccard) of a preset against the exact image.
fn measure(preset: Preset) -> (f64, f64) {
    let s = scene();
    let frame = render(&s.camera, &Optics::DEFAULT, &preset.quality());
    let off = render(
        &s.camera,
        &Optics::DEFAULT.without_rhabdoms(),
        &preset.quality(),
    );
    let error = luminance_error(&frame, exact(), Optics::DEFAULT.background);
    let j = jaccard(
        &pupil_of(&frame, &off, &s.camera).dark_lenses,
        &exact_dark(),
    );
    eprintln!(
        "{}: mean |error| {:.4}, p99 {:.4}, pupil Jaccard {j:.3}",
        preset.name(),
        error.mean,
        error.p99
    );
    (error.mean, j)
}

#[test]
fn the_exact_image_shows_a_pupil_facing_the_camera() {
    let s = scene();
    let (frame, off) = exact_pair();
    let p = pupil_of(frame, off, &s.camera);
    assert!(
        p.dark_lenses.len() >= 3,
        "{} dark lenses",
        p.dark_lenses.len()
    );
    let delta_phi = s.layout.bake_params().spacing.to_degrees();
    assert!(p.angle_to_camera.unwrap() < delta_phi);
}

#[test]
fn high_is_within_its_error_budget() {
    let (mean, j) = measure(Preset::High);
    assert!(mean <= 0.02, "high: mean |error| {mean:.4} > 0.02");
    assert!(j >= 0.9, "high: pupil Jaccard {j:.3} < 0.9");
}

#[test]
fn balanced_is_within_its_error_budget() {
    let (mean, j) = measure(Preset::Balanced);
    assert!(mean <= 0.04, "balanced: mean |error| {mean:.4} > 0.04");
    assert!(j >= 0.85, "balanced: pupil Jaccard {j:.3} < 0.85");
}

#[test]
fn presets_order_by_accuracy() {
    // fast has no budget; it is measured, and must still be the least accurate.
    let (fast, _) = measure(Preset::Fast);
    let (balanced, _) = measure(Preset::Balanced);
    let (high, _) = measure(Preset::High);
    assert!(
        high < balanced && balanced < fast,
        "{high} {balanced} {fast}"
    );
}

/// Mean luminance difference a preset's shortcuts make, from `camera` with `optics`.
fn shortcut_effect(camera: &Camera, optics: &Optics, preset: Preset) -> f64 {
    let on = render(camera, optics, &preset.quality());
    let off = render(camera, optics, &preset.quality().with_shortcuts(false));
    let effect = luminance_error(&on, &off, optics.background).mean;
    eprintln!(
        "{} shortcuts change the mean luminance by {effect:.5}",
        preset.name()
    );
    effect
}

#[test]
fn no_reflection_lookups_in_a_black_environment_change_nothing() {
    let mut optics = Optics::DEFAULT;
    optics.environment = [0.0; 3];
    let effect = shortcut_effect(&scene().camera, &optics, Preset::Balanced);
    assert!(effect <= 0.04, "{effect}");
}

#[test]
fn skipping_the_neighbour_walk_stays_within_the_budget() {
    for preset in [Preset::Balanced, Preset::High] {
        let budget = if preset == Preset::High { 0.02 } else { 0.04 };
        let effect = shortcut_effect(&scene().camera, &Optics::DEFAULT, preset);
        assert!(effect <= budget, "{}: {effect}", preset.name());
    }
}

#[test]
fn no_supersampling_of_large_facets_stays_within_the_budget() {
    // Close enough that each lens spans about 50 pixels.
    let s = scene();
    let at = s.layout.world_center(0);
    let axis = DVec3::from(s.layout.lenses()[0].axis.map(f64::from));
    let camera = Camera {
        from: at + axis * 0.8,
        at,
        up: DVec3::Y,
        fov: 30.0,
        thin_lens: None,
    };
    let effect = shortcut_effect(&camera, &Optics::DEFAULT, Preset::High);
    assert!(effect <= 0.02, "{effect}");
}
