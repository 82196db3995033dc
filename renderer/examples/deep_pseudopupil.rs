//! Renders `assets/deep_pseudopupil.png`, the README's microscope figure:
//! - top row, a focus series of the Drosophila eye (the micro-CT `LEye.stl` with Buchner's 699
//!   measured left-eye axes stretched over it; sources in assets/real/drosophila/SOURCE*.md), fly
//!   rhabdomeres lit from inside (antidromic), NA 0.2: from the cornea down to where the axes of
//!   the lenses facing the microscope converge, the deep pseudopupil's place;
//! - bottom row, the default eye focused at its centre of curvature from 25° above and below its
//!   equator, and the fly from its dorsal and ventral halves: the trapezoid mirrored.
//!
//! `cargo run --release -p renderer --example deep_pseudopupil`

use glam::DVec3;
use placement::{bake_mesh, BakeOptions, DirectionMap, LensLayout, Placement, Units};
use renderer::optics::{Light, RhabdomPattern};
use renderer::{sweep::axes_convergence, Camera, Gpu, HashedRenderer, Optics, Quality, ThinLens};
use std::path::Path;

#[path = "shared/drosophila.rs"]
mod shared;

const SIZE: u32 = 200;
const NA: f64 = 0.2;

/// The lenses whose axes lie within `degrees` of `dir`.
fn facing(layout: &LensLayout, dir: DVec3, degrees: f64) -> Vec<u32> {
    (0..layout.lenses().len() as u32)
        .filter(|&i| {
            let axis = glam::Vec3::from(layout.lenses()[i as usize].axis).as_dvec3();
            axis.angle_between(dir) < degrees.to_radians()
        })
        .collect()
}

/// Looking from `dir` at where the facing lenses' axes converge, `distance` away, the view
/// `height` tall there; with the focus `fraction` of the way from the cornea down to that point.
fn microscope(layout: &LensLayout, dir: DVec3, fraction: f64, height: f64) -> (Camera, f64) {
    let dir = dir.normalize();
    let centre = axes_convergence(layout, &facing(layout, dir, 12.0)).expect("axes converge");
    let distance = 6.0 * height;
    let fov = 2.0 * (0.5 * height / distance).atan().to_degrees();
    let pinhole = Camera::toward(centre, dir, distance, fov);
    let cornea = pinhole
        .cornea_distance(layout)
        .expect("the view's centre is on the eye");
    let depth = distance - cornea;
    let lens = ThinLens::from_na(cornea + fraction * depth, NA);
    (pinhole.with_thin_lens(Some(lens)), depth)
}

fn main() -> anyhow::Result<()> {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets");
    let dir = tempfile::tempdir()?;
    let (mesh, left) = shared::left_eye(&assets, dir.path())?;
    let options = BakeOptions {
        units: Some(Units::Metre),
        direction_map: DirectionMap::Stretched,
        // Buchner's frame: +z dorsal.
        equator: Some(DVec3::Z),
        ..BakeOptions::DEFAULT.with_placement(Placement::Directions(left))
    };
    let drosophila = bake_mesh(&mesh, &options, &mut |_| {})?.layout;
    let default = LensLayout::read(&assets.join("default.lens"))?;

    let gpu = Gpu::new()?;
    let renderer = HashedRenderer::new(&gpu);
    let optics = Light::Antidromic.apply(Optics::DEFAULT.with_rhabdom_pattern(RhabdomPattern::Fly));
    let quality = Quality::DEFAULT.with_spp(96);
    let draw = |layout: &LensLayout, camera: &Camera| -> anyhow::Result<image::RgbaImage> {
        let frame = renderer.render(&gpu, layout, "eye", camera, &optics, &quality, SIZE, SIZE)?;
        Ok(frame.to_image())
    };
    let fractions = [0.0, 0.25, 0.5, 0.75, 1.0];
    let mut figure = image::RgbaImage::from_pixel(
        SIZE * fractions.len() as u32,
        2 * SIZE,
        image::Rgba([0, 0, 0, 255]),
    );
    // The fly's mean axis, a little toward dorsal: the lenses facing the microscope all lie in the
    // dorsal half.
    let n = drosophila.lenses().len() as f64;
    let mean = drosophila
        .lenses()
        .iter()
        .map(|l| glam::Vec3::from(l.axis).as_dvec3())
        .sum::<DVec3>()
        / n;
    let tilt = |d: DVec3, up: f64| (d.normalize() + DVec3::Z * up).normalize();
    let fly_size = {
        let lo = drosophila.lenses().iter().fold(DVec3::INFINITY, |a, l| {
            a.min(glam::Vec3::from(l.center).as_dvec3())
        });
        let hi = drosophila
            .lenses()
            .iter()
            .fold(DVec3::NEG_INFINITY, |a, l| {
                a.max(glam::Vec3::from(l.center).as_dvec3())
            });
        (hi - lo).length()
    };
    for (k, &fraction) in fractions.iter().enumerate() {
        let (camera, depth) = microscope(&drosophila, tilt(mean, 0.35), fraction, 0.45 * fly_size);
        println!(
            "drosophila, focus {:.0}% of the way down ({:.1} µm below the cornea)",
            100.0 * fraction,
            1e6 * fraction * depth
        );
        image::imageops::replace(
            &mut figure,
            &draw(&drosophila, &camera)?,
            (k as u32 * SIZE) as i64,
            0,
        );
    }
    let e = 25f64.to_radians();
    let views = [
        (&default, DVec3::new(0.0, e.sin(), e.cos()), 0.8),
        (&default, DVec3::new(0.0, -e.sin(), e.cos()), 0.8),
        (&drosophila, tilt(mean, 0.35), 0.45 * fly_size),
        (&drosophila, tilt(mean, -0.35), 0.45 * fly_size),
    ];
    for (k, (layout, d, height)) in views.iter().enumerate() {
        let (camera, _) = microscope(layout, *d, 1.0, *height);
        let at = (k as u32 * SIZE + if k >= 2 { SIZE } else { 0 }) as i64;
        image::imageops::replace(
            &mut figure,
            &draw(layout, &camera)?,
            at.min((4 * SIZE) as i64),
            SIZE as i64,
        );
    }
    let out = assets.join("deep_pseudopupil.png");
    figure.save(&out)?;
    println!("wrote {} on {}", out.display(), gpu.describe());
    Ok(())
}
