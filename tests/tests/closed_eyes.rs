//! A closed eye (a whole UV sphere of lenses; needs an adapter): a camera ray that passes between
//! the front lenses is stopped by the pigment layer, as on a real eye, and never reaches the lenses
//! on the far side. The GPU image matches the exact CPU tracer, whose pigment layer is a real
//! surface.

mod common;

use glam::Vec3;
use placement::{bake_mesh, procedural, BakeOptions};
use renderer::{luminance_error, Camera, CpuRenderer, Optics, Quality, NO_LENS};

const SIZE: u32 = 160;

#[test]
fn a_closed_eye_shows_no_lens_from_its_far_side_and_matches_the_exact_tracer() {
    let layout = bake_mesh(
        &procedural::uv_sphere(1.0, 32, 64),
        &BakeOptions::DEFAULT.with_count(600),
        &mut |_| {},
    )
    .unwrap()
    .layout;
    let camera = Camera::framing(&layout, 30.0);
    let (gpu, hashed) = common::gpu();
    let optics = Optics::DEFAULT;
    let frame = hashed
        .render(
            gpu,
            &layout,
            "uv sphere",
            &camera,
            &optics,
            &Quality::DEFAULT,
            SIZE,
            SIZE,
        )
        .unwrap();
    // Lenses seen only at the silhouette face sideways; the far side's face away.
    let far_side: Vec<u32> = frame
        .lens_ids
        .iter()
        .copied()
        .filter(|&id| id != NO_LENS)
        .filter(|&id| {
            let axis = Vec3::from(layout.lenses[id as usize].axis).as_dvec3();
            let toward = (camera.from - layout.world_center(id as usize)).normalize();
            axis.dot(toward) < -0.3
        })
        .collect();
    assert!(
        far_side.is_empty(),
        "{} pixels show lenses on the far side of the eye",
        far_side.len()
    );
    let exact = CpuRenderer::new(&layout, &optics).render(
        layout.origin,
        &camera,
        &Quality::DEFAULT.with_backend(renderer::Backend::Cpu),
        SIZE,
        SIZE,
    );
    let error = luminance_error(&frame, &exact, optics.background);
    eprintln!(
        "closed eye, balanced against the CPU tracer at 1 spp: mean |error| {:.4}",
        error.mean
    );
    assert!(error.mean < 0.06, "mean luminance error {:.4}", error.mean);
}
