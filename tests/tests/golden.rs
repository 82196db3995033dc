//! Golden images of the default eye for both methods, compared with a mean tolerance (software and
//! hardware rasterisers round differently). Regenerate after an intended change with
//! `UPDATE_GOLDEN=1 cargo test --release -p compound-eye-tests --test golden`.

use glam::DVec3;
use placement::LensLayout;
use renderer::{Camera, Frame, Gpu, HashedRenderer, Optics, Quality, UvGridRenderer};
use std::path::{Path, PathBuf};

const SIZE: u32 = 160;
/// Mean absolute difference per channel, in sRGB levels (0-255).
const TOLERANCE: f64 = 2.0;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

fn camera() -> Camera {
    Camera {
        from: DVec3::new(1.5, -2.5, 3.5),
        at: DVec3::new(0.0, 0.0, 0.3),
        up: DVec3::Z,
        fov: 32.0,
        thin_lens: None,
    }
}

fn check(name: &str, frame: &Frame) {
    let path = assets().join("golden").join(format!("{name}.png"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        frame.to_image().save(&path).unwrap();
        return;
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e}; run with UPDATE_GOLDEN=1 to create it",
                path.display()
            )
        })
        .to_rgba8();
    assert_eq!(golden.dimensions(), (frame.width, frame.height));
    let diff: f64 = golden
        .as_raw()
        .iter()
        .zip(&frame.rgba)
        .map(|(a, b)| (*a as f64 - *b as f64).abs())
        .sum::<f64>()
        / frame.rgba.len() as f64;
    assert!(
        diff <= TOLERANCE,
        "{name}: mean difference {diff:.2} from {} exceeds {TOLERANCE}",
        path.display()
    );
}

#[test]
fn default_eye_matches_its_golden_images_for_both_methods() {
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("golden images need a GPU adapter: {e}"));
    let layout = LensLayout::read(&assets().join("default.lens")).unwrap();
    let hashed = HashedRenderer::new(&gpu)
        .render(
            &gpu,
            &layout,
            "default.lens",
            &camera(),
            &Optics::DEFAULT,
            &Quality::DEFAULT,
            SIZE,
            SIZE,
        )
        .unwrap();
    check("hashed", &hashed);
    let uv = UvGridRenderer::new(&gpu)
        .render(
            &gpu,
            &layout,
            "default.lens",
            &camera(),
            &Optics::DEFAULT,
            &Quality::DEFAULT,
            None,
            SIZE,
            SIZE,
        )
        .unwrap();
    check("uv-grid", &uv);
    // The two methods agree on the optics but not on where the lenses are.
    let differ = hashed
        .rgba
        .iter()
        .zip(&uv.rgba)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differ > hashed.rgba.len() / 20,
        "the methods place lenses differently"
    );
}
