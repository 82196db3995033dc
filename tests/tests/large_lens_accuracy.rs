//! `high` where each lens sees the eye curve: 133 lenses on the hemisphere, head-on at 256 x 256
//! (lenses about 24 pixels across), against the exact CPU tracer (needs a GPU adapter: llvmpipe
//! does). There the light reflected back inside the second lens a ray enters matters: left out
//! (`traced_reflections` 3), it darkened the eye by 0.013 of luminance on average (mean |error|
//! 0.0198, on the budget's edge); traced (4), the eye measured 0.0170, signed −0.001.
//!
//! That −0.001 was two errors cancelling: the later lenses' surface reflections, seen as the
//! environment, brightened the limb (+0.002 to +0.006 in its outer rings), while the lens rims
//! everywhere are too dark (−0.005 to −0.009 near the apex, at 4 and 5 alike; not yet explained).
//! `high` now traces every reflection along the camera path (5; `limb_reflections.rs`), which
//! puts the limb too on the dark side: 0.0150, signed −0.008. The bound on the bias is set by
//! that: wide enough for it, tight enough to fail if the second lens's reflection were lost.

use renderer::{
    luminance_error, standard_scenes, CpuRenderer, Frame, LuminanceError, Optics, Preset, Quality,
    StandardScene,
};
mod common;

use common::gpu;
use std::sync::OnceLock;

const SIZE: u32 = 256;
const LENSES: usize = 133;

/// The standard head-on hemisphere with 133 lenses.
fn scene() -> &'static StandardScene {
    static SCENE: OnceLock<StandardScene> = OnceLock::new();
    SCENE.get_or_init(|| standard_scenes(LENSES).unwrap().swap_remove(0))
}

fn exact() -> &'static Frame {
    static EXACT: OnceLock<Frame> = OnceLock::new();
    EXACT.get_or_init(|| {
        let s = scene();
        CpuRenderer::new(&s.layout, &Optics::DEFAULT).render(
            s.layout.origin(),
            &s.camera,
            &Preset::Exact.quality(),
            SIZE,
            SIZE,
        )
    })
}

fn error(quality: &Quality) -> LuminanceError {
    let (gpu, hashed) = gpu();
    let s = scene();
    let frame = hashed
        .render(
            gpu,
            &s.layout,
            s.name,
            &s.camera,
            &Optics::DEFAULT,
            quality,
            SIZE,
            SIZE,
        )
        .unwrap();
    let e = luminance_error(&frame, exact(), Optics::DEFAULT.background);
    eprintln!(
        "traced reflections {}: mean |error| {:.4}, mean signed {:+.4}",
        quality.traced_reflections, e.mean, e.signed
    );
    e
}

#[test]
fn high_holds_its_budget_with_lenses_24_pixels_across_and_the_eye_darkens_little() {
    let high = Preset::High.quality();
    let every = error(&high);
    assert!(every.mean <= 0.02, "mean |error| {:.4} > 0.02", every.mean);
    assert!(every.signed.abs() <= 0.01, "biased by {:+.4}", every.signed);
}

#[test]
fn the_light_reflected_back_inside_the_second_lens_keeps_the_eye_from_darkening() {
    let four = Quality {
        traced_reflections: 4,
        ..Preset::High.quality()
    };
    let traced = error(&four);
    assert!(
        traced.mean <= 0.02,
        "mean |error| {:.4} > 0.02",
        traced.mean
    );
    assert!(
        traced.signed.abs() <= 0.005,
        "biased by {:+.4}",
        traced.signed
    );
    let untraced = error(&Quality {
        traced_reflections: 3,
        ..four
    });
    assert!(
        untraced.signed < traced.signed - 0.008,
        "untraced, the second lens's internal reflection darkens the eye: {:+.4} against {:+.4}",
        untraced.signed,
        traced.signed
    );
}
