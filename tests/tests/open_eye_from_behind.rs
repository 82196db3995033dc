//! An open eye seen from behind (needs an adapter): the pigment layer is opaque from both sides,
//! so the camera sees its back, with the rhabdoms' ends on it, and no lens through it; past the
//! layer's edge, only the lenses that stand out beyond it. The exact CPU tracer's layer is a real
//! surface, met from either side; every preset matches it about as well as from the front.
//!
//! The hemisphere with 1,500 lenses at 160², from below its rim and from straight behind, against
//! the converged exact image. Measured before the layer had a back (the lenses behind it showing
//! through, on 1,896 and 10,801 pixels where the exact tracer's ray meets the layer first):
//! spheres `fast` 0.184 and 0.384, `balanced` 0.150 and 0.343, `high` 0.122 and 0.326; facet
//! lenses 0.09–0.21 (their eye's back was the background). Now, with no lens shown behind the
//! layer: spheres `fast` 0.078 and 0.060, `balanced` 0.041 and 0.048, `high` 0.018 and 0.016
//! (from the mirror views above the rim `fast` measures 0.083, `balanced` 0.037 and `high`
//! 0.014–0.017, whence the budgets); facet lenses `fast` 0.030 and 0.025, `balanced` 0.021 and
//! 0.026, `high` 0.018 and 0.023. (`balanced`'s one sample off the lens outlines aliases the
//! rhabdoms' ends, which lie inside the disks the outlines follow.)

mod common;

use glam::DVec3;
use placement::{procedural, FacetLens};
use renderer::{luminance_error, Camera, CpuRenderer, Optics, Preset, NO_LENS};

const SIZE: u32 = 160;

#[test]
fn an_open_eye_seen_from_behind_shows_its_pigment_layer_and_matches_the_exact_tracer() {
    let layout = common::bake(&procedural::hemisphere(1.0, 24, 48), 1500);
    let framed = Camera::framing(&layout, 30.0);
    let distance = framed.from.distance(framed.at);
    let mut failures = Vec::new();
    let facet_lenses = Optics::DEFAULT.with_facet_lens(FacetLens::DROSOPHILA);
    for (model, optics, budgets) in [
        ("spheres", Optics::DEFAULT, [0.09, 0.05, 0.02]),
        ("facet lenses", facet_lenses, [0.04, 0.035, 0.03]),
    ] {
        let cpu = CpuRenderer::new(&layout, &optics);
        for (view, toward) in [
            ("below the rim", DVec3::new(-0.2, 0.9, -0.3)),
            ("behind", DVec3::new(0.1, 0.3, -1.0)),
        ] {
            let camera = Camera::toward(framed.at, toward, distance, 30.0);
            let quality = Preset::Exact.quality();
            let exact = cpu.render(layout.origin(), &camera, &quality, SIZE, SIZE);
            for (preset, budget) in [Preset::Fast, Preset::Balanced, Preset::High]
                .into_iter()
                .zip(budgets)
            {
                let name = preset.name();
                let frame = common::draw(&layout, &camera, &optics, &preset.quality(), SIZE);
                // Where the exact tracer's ray meets the layer first, a lens shown lies behind
                // it (up to one pixel in a thousand: rays within rounding of the layer's edge).
                let through = frame
                    .lens_ids
                    .iter()
                    .zip(&exact.lens_ids)
                    .filter(|&(&id, &first)| id != NO_LENS && first == NO_LENS)
                    .count();
                let error = luminance_error(&frame, &exact, optics.background);
                eprintln!(
                    "{model}, {view}, {name}: mean |error| {:.4} (signed {:+.4}), \
                     {through} pixels on lenses behind the layer",
                    error.mean, error.signed
                );
                if through * 1000 > error.pixels || error.mean > budget {
                    failures.push(format!(
                        "{model}, {view}, {name}: {through} of {} pixels on lenses behind the \
                         layer, mean luminance error {:.4} (budget {budget})",
                        error.pixels, error.mean
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}
