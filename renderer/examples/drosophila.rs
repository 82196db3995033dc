//! Renders `assets/drosophila.png`: the Drosophila micro-CT left eye (`LEye.stl`, NeuroMechFly /
//! FlyGym, Apache-2.0: assets/real/drosophila/SOURCE.md) baked as it comes, its outer side kept by
//! itself: 750 hexagonally packed lenses (left), and Buchner's 699 measured left-eye axes (Straw's
//! digitisation, BSD: SOURCE-buchner71.md) stretched over it (right); both from the eye's mean
//! axis. `cargo run --release -p renderer --example drosophila`

use placement::{bake_mesh, BakeOptions, DirectionMap, Placement, Units};
use renderer::{Camera, Gpu, HashedRenderer, Optics, Quality};
use std::path::Path;

#[path = "shared/drosophila.rs"]
mod shared;

fn main() -> anyhow::Result<()> {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets");
    let dir = tempfile::tempdir()?;
    let (mesh, left) = shared::left_eye(&assets, dir.path())?;
    let base = BakeOptions {
        units: Some(Units::Metre),
        ..BakeOptions::DEFAULT
    };
    let bakes = [
        base.clone().with_count(750),
        BakeOptions {
            direction_map: DirectionMap::Stretched,
            ..base.with_placement(Placement::Directions(left))
        },
    ];
    let gpu = Gpu::new()?;
    let renderer = HashedRenderer::new(&gpu);
    let (w, h) = (360, 360);
    let mut figure = image::RgbaImage::new(2 * w, h);
    for (panel, options) in bakes.iter().enumerate() {
        let layout = bake_mesh(&mesh, options, &mut |_| {})?.layout;
        let camera = Camera::framing(&layout, Camera::DEFAULT_FOV);
        let frame = renderer.render(
            &gpu,
            &layout,
            "LEye.stl",
            &camera,
            &Optics::DEFAULT,
            &Quality::DEFAULT,
            w,
            h,
        )?;
        image::imageops::replace(&mut figure, &frame.to_image(), (panel as u32 * w) as i64, 0);
    }
    let out = assets.join("drosophila.png");
    figure.save(&out)?;
    println!("wrote {} on {}", out.display(), gpu.describe());
    Ok(())
}
