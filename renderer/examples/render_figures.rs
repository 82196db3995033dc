//! Renders `assets/pseudopupil.png` (the default eye from three directions, the pseudopupil
//! sliding over it as the camera moves), `assets/drosophila.png` (the micro-CT fruit-fly eye
//! baked with its real facet count) and `assets/side_pupils.png` (a flat hex patch seen 0°, 30°
//! and 54° off its axes along a lattice direction, and 54° between two: the side pupil).
//! `cargo run --release -p renderer --example render_figures`

use glam::DVec3;
use renderer::{Camera, Gpu, HashedRenderer, Optics, Quality};
use std::path::Path;

fn main() -> anyhow::Result<()> {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets");
    let layout = placement::LensLayout::read(&assets.join("default.lens"))?;
    let gpu = Gpu::new()?;
    let renderer = HashedRenderer::new(&gpu);
    let size = 360;
    let mut figure = image::RgbaImage::new(3 * size, size);
    for (k, d) in [
        DVec3::new(-1.2, 0.0, 1.0),
        DVec3::new(0.0, 0.25, 1.0),
        DVec3::new(1.1, -0.5, 0.7),
    ]
    .into_iter()
    .enumerate()
    {
        let camera = Camera {
            from: d.normalize() * 5.0,
            at: DVec3::new(0.0, 0.0, 0.3),
            up: DVec3::Z,
            fov: 28.0,
            thin_lens: None,
        };
        let frame = renderer.render(
            &gpu,
            &layout,
            "default.lens",
            &camera,
            &Optics::DEFAULT,
            &Quality::DEFAULT,
            size,
            size,
        )?;
        image::imageops::replace(&mut figure, &frame.to_image(), (k as u32 * size) as i64, 0);
    }
    let out = assets.join("pseudopupil.png");
    figure.save(&out)?;
    println!("wrote {} on {}", out.display(), gpu.describe());

    // The fly's left eye: its outer side (facing +y), 750 lenses as a real Drosophila eye has.
    let mut options = placement::BakeOptions::DEFAULT.with_count(750);
    options.facing = Some((DVec3::Y, 0.0));
    options.units = Some(placement::Units::Metre);
    let fly = placement::bake(
        &assets.join("real/drosophila/LEye.stl"),
        &options,
        &mut |_| {},
    )?
    .layout;
    let camera = Camera::framing(&fly, 30.0);
    let frame = renderer.render(
        &gpu,
        &fly,
        "LEye.stl",
        &camera,
        &Optics::DEFAULT,
        &Quality::DEFAULT,
        2 * size,
        size,
    )?;
    let out = assets.join("drosophila.png");
    frame.to_image().save(&out)?;
    println!("wrote {}", out.display());

    // The side pupil: a white world, so only rhabdoms are dark.
    let patch = placement::procedural::hex_patch(12, 1.0);
    let mut white = Optics::DEFAULT;
    white.background = [1.0; 3];
    white.environment = [1.0; 3];
    let side = 256;
    let mut figure = image::RgbaImage::new(4 * side, side);
    for (k, (theta, azimuth)) in [(0.0f64, 0.0f64), (30.0, 0.0), (54.0, 0.0), (54.0, 30.0)]
        .into_iter()
        .enumerate()
    {
        let (t, a) = (theta.to_radians(), azimuth.to_radians());
        let toward = DVec3::new(t.sin() * a.cos(), t.sin() * a.sin(), t.cos());
        let camera = Camera::toward(DVec3::ZERO, toward, 60.0, 4.0);
        let frame = renderer.render(
            &gpu,
            &patch,
            "hex patch",
            &camera,
            &white,
            &Quality::DEFAULT,
            side,
            side,
        )?;
        image::imageops::replace(&mut figure, &frame.to_image(), (k as u32 * side) as i64, 0);
    }
    let out = assets.join("side_pupils.png");
    figure.save(&out)?;
    println!("wrote {}", out.display());
    Ok(())
}
