//! A closed eye (a whole UV sphere of lenses; needs an adapter): a camera ray that passes between
//! the front lenses is stopped by the pigment layer, as on a real eye, and never reaches the lenses
//! on the far side. The GPU image matches the exact CPU tracer, whose pigment layer is a real
//! surface.

mod common;

use glam::{DVec3, Vec3};
use placement::procedural;
use renderer::{luminance_error, Backend, Camera, CpuRenderer, Optics, Quality, NO_LENS};

const SIZE: u32 = 160;

#[test]
fn a_closed_eye_shows_no_lens_from_its_far_side_and_matches_the_exact_tracer() {
    let layout = common::bake(&procedural::uv_sphere(1.0, 32, 64), 600);
    let framed = Camera::framing(&layout, 30.0);
    let (gpu, hashed) = common::gpu();
    let optics = Optics::DEFAULT;
    let cpu = CpuRenderer::new(&layout, &optics);
    for toward in [DVec3::Z, DVec3::X, DVec3::new(0.3, -0.8, 0.5)] {
        let camera = Camera::toward(framed.at, toward, framed.from.distance(framed.at), 30.0);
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
        let far_side = frame
            .lens_ids
            .iter()
            .filter(|&&id| id != NO_LENS)
            .filter(|&&id| {
                let axis = Vec3::from(layout.lenses()[id as usize].axis).as_dvec3();
                let to_camera = (camera.from - layout.world_center(id as usize)).normalize();
                axis.dot(to_camera) < -0.3
            })
            .count();
        assert_eq!(
            far_side, 0,
            "seen from {toward}: pixels showing lenses on the far side"
        );
        let exact = cpu.render(
            layout.origin(),
            &camera,
            &Quality::DEFAULT.with_backend(Backend::Cpu),
            SIZE,
            SIZE,
        );
        let error = luminance_error(&frame, &exact, optics.background);
        eprintln!(
            "closed eye seen from {toward}: balanced against the CPU tracer (1 spp), mean |error| {:.4}",
            error.mean
        );
        assert!(
            error.mean < 0.06,
            "seen from {toward}: mean luminance error {:.4}",
            error.mean
        );
    }
}
