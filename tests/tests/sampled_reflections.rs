//! `high`'s samples each follow one of the traced reflections, chosen by weight and carrying all of
//! their weight (`Quality::sampled_reflections`): an unbiased estimator of every reflection traced,
//! so with many samples a pixel the two images agree (needs a GPU adapter: llvmpipe does).
//!
//! The scene is the one where a reflection's loss shows most: 133 lenses on the hemisphere, each
//! seeing the eye curve (the light reflected back inside the second lens, left out, darkens it by
//! about 0.013; `large_lens_accuracy.rs`).

use renderer::{luminance_error, standard_scenes, Frame, Optics, Preset, Quality};
mod common;

use common::draw_scene;

const SIZE: u32 = 128;
const LENSES: usize = 133;
/// Enough samples that the one-branch estimator's noise averages out.
const SPP: u32 = 64;

#[test]
fn one_reflection_chosen_by_weight_converges_to_every_reflection_traced() {
    let scene = standard_scenes(LENSES).unwrap().swap_remove(0);
    let draw = |quality: &Quality| -> Frame { draw_scene(&scene, quality, SIZE) };
    let high = Preset::High.quality().with_spp(SPP);
    assert!(high.sampled_reflections, "high samples its reflections");
    // The most reflections that can also be traced one path each.
    let high = Quality {
        traced_reflections: 4,
        ..high
    };
    let every = Quality {
        sampled_reflections: false,
        ..high
    };
    let sampled = draw(&high);
    let traced = draw(&every);
    let background = Optics::DEFAULT.background;
    let e = luminance_error(&sampled, &traced, background);
    eprintln!(
        "sampled against every reflection traced: mean |diff| {:.4}, signed {:+.4}",
        e.mean, e.signed
    );
    // The choice is taken: the images differ (noise), but not on average.
    assert!(
        e.mean > 0.0,
        "the images are identical: no branch was sampled"
    );
    assert!(e.mean <= 0.004, "mean |diff| {:.4} > 0.004", e.mean);
    assert!(e.signed.abs() <= 0.001, "biased by {:+.4}", e.signed);
    // What the bias bound catches: one reflection fewer (the second lens's) is far outside it.
    let fewer = draw(&Quality {
        traced_reflections: 3,
        ..every
    });
    let lost = luminance_error(&fewer, &traced, background);
    eprintln!("without the second lens's reflection: {:+.4}", lost.signed);
    assert!(lost.signed < -0.005, "{:+.4}", lost.signed);
}
