//! The exact tracer's sampling: its random choice between Fresnel branches is unbiased, and
//! sampling to a target error meets the target with an honest estimate (the derivation is in
//! `renderer/src/cpu/adaptive.rs`; README, "Speed against accuracy").

use glam::DVec3;
use renderer::{
    luminance, luminance_error, standard_scenes, Camera, CpuRenderer, Frame, Optics, Preset,
    Quality, DEFAULT_TARGET_ERROR,
};
use std::path::Path;

fn mean_luminance(frame: &Frame) -> f64 {
    let lum: Vec<f64> = frame.rgba.chunks_exact(4).map(luminance).collect();
    lum.iter().sum::<f64>() / lum.len() as f64
}

#[test]
fn choosing_one_fresnel_branch_at_random_keeps_the_image_unbiased() {
    // The full Whitted tree (split_weight 0) against one path a sample (every event a random
    // choice): the same image on average. A 4% reflection seen by one sample in 25 makes the paths
    // noisy, so means over 8 x 8 blocks are compared, at 64 samples a pixel.
    let scene = standard_scenes(300).unwrap().swap_remove(0);
    let cpu = CpuRenderer::new(&scene.layout, &Optics::DEFAULT);
    let size = 64;
    let render = |split_weight: f64| {
        let quality = Preset::Exact
            .quality()
            .with_spp(64)
            .with_split_weight(split_weight);
        cpu.render(scene.layout.origin(), &scene.camera, &quality, size, size)
    };
    let (tree, paths) = (render(0.0), render(2.0));
    let blocks = |f: &Frame| -> Vec<f64> {
        let lum: Vec<f64> = f.rgba.chunks_exact(4).map(luminance).collect();
        let n = (size / 8) as usize;
        (0..n * n)
            .map(|b| {
                let (bx, by) = (b % n * 8, b / n * 8);
                (0..64)
                    .map(|k| lum[(by + k / 8) * size as usize + bx + k % 8])
                    .sum::<f64>()
                    / 64.0
            })
            .collect()
    };
    let (a, b) = (blocks(&tree), blocks(&paths));
    let block_error = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64;
    let bias = mean_luminance(&paths) - mean_luminance(&tree);
    eprintln!("paths against the tree: mean {bias:+.5}, 8x8 blocks {block_error:.5}");
    assert!(bias.abs() < 0.002, "{bias}");
    assert!(block_error < 0.006, "{block_error}");
    // And the paths are noisy per pixel: the test would not tell a biased tracer that also
    // split every branch from the tree itself.
    let pixel = luminance_error(&paths, &tree, Optics::DEFAULT.background).mean;
    assert!(pixel > 2.0 * block_error, "{pixel} {block_error}");
}

#[test]
fn the_exact_preset_meets_its_target_error_and_says_how_close_it_is() {
    // The view with lenses about 6 pixels across (3,000 lenses, camera at (0.8, 0.5, 3.8)
    // looking at (0, 0, 0.3)), its central 64 x 64 pixels: the same view at a quarter of the
    // field, so the lenses keep their size in pixels.
    let layout = placement::LensLayout::read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/default.lens"),
    )
    .unwrap();
    let camera = Camera {
        from: DVec3::new(0.8, 0.5, 3.8),
        at: DVec3::new(0.0, 0.0, 0.3),
        up: DVec3::Y,
        fov: 2.0 * (0.25 * (15f64).to_radians().tan()).atan().to_degrees(),
        thin_lens: None,
    };
    let cpu = CpuRenderer::new(&layout, &Optics::DEFAULT);
    let size = 64;
    let render = |quality: &Quality| cpu.render(layout.origin(), &camera, quality, size, size);
    let exact = render(&Preset::Exact.quality());
    let reference = render(&Preset::Exact.quality().with_spp(256));
    let c = exact
        .convergence
        .expect("the exact preset samples to a target");
    let measured = luminance_error(&exact, &reference, Optics::DEFAULT.background).mean;
    eprintln!(
        "target {}: estimated {:.5}, measured against 256 samples {measured:.5}; {:.1} samples a \
         pixel (most {}), {} rounds",
        c.target_error, c.estimated_error, c.mean_spp, c.max_spp, c.rounds
    );
    assert_eq!(c.target_error, DEFAULT_TARGET_ERROR);
    assert!(c.reached && c.estimated_error <= c.target_error);
    assert!(measured <= 0.005, "{measured}");
    let ratio = c.estimated_error / measured;
    assert!(
        (0.5..=2.0).contains(&ratio),
        "estimate / measured = {ratio}"
    );
    // A reference drawn to a fixed count says nothing about convergence.
    assert!(reference.convergence.is_none());
}
