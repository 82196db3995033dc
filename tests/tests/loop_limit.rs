//! The driver's loop limit (needs an adapter). llvmpipe ends every loop of a shader invocation
//! once it has run 65,535 loop iterations in all; `high` walking the hash for each of 512 samples
//! a pixel runs past that, and such pixels came out incomplete (darker; at 256 samples on 20,000
//! lenses the eye measured 0.045 too dark). The shader flags them, and a rendered frame draws
//! its samples again in parts until none does (`sample_parts`). Checked against the same view at
//! 128 samples, within the limit: drawn in parts, the image must agree with it to within the
//! noise of 128 samples, where the one pass drawn whole (as the viewer's bands draw) is both
//! flagged and darker. On a GPU without such a limit nothing is flagged and nothing is split.

mod common;

use placement::LensLayout;
use renderer::{
    Camera, EyeRenderer, Frame, Optics, Preset, Quality, UploadedLayout, View, NO_LENS,
};

const SIZE: u32 = 40;
/// Most difference of the eye's mean luminance between 512 samples and 128.
const SAME: f64 = 0.002;

fn eye() -> (LensLayout, Camera) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/default.lens");
    let layout = LensLayout::read(std::path::Path::new(path)).unwrap();
    let camera = Camera::framing(&layout, Camera::DEFAULT_FOV);
    (layout, camera)
}

/// `high` with its samples walking the hash (each a 3D DDA: many loop iterations).
fn walking(spp: u32) -> Quality {
    let mut q = Preset::High.quality().with_spp(spp);
    q.sample_facets = false;
    q
}

/// Mean linear luminance over the pixels whose centre sample met a lens.
fn eye_luminance(frame: &Frame) -> f64 {
    let on: Vec<f64> = frame
        .lens_ids
        .iter()
        .zip(frame.rgba.chunks_exact(4))
        .filter(|(&id, _)| id != NO_LENS)
        .map(|(_, px)| renderer::luminance(px))
        .collect();
    on.iter().sum::<f64>() / on.len() as f64
}

/// Mean |difference| of luminance per pixel over the eye (for the record: the noise).
fn mean_difference(a: &Frame, b: &Frame) -> f64 {
    let on = a.lens_ids.iter().filter(|&&id| id != NO_LENS).count();
    a.rgba
        .chunks_exact(4)
        .zip(b.rgba.chunks_exact(4))
        .zip(&a.lens_ids)
        .filter(|(_, &id)| id != NO_LENS)
        .map(|((p, q), _)| (renderer::luminance(p) - renderer::luminance(q)).abs())
        .sum::<f64>()
        / on as f64
}

#[test]
fn pixels_past_the_loop_limit_are_flagged_and_drawn_again_in_parts() {
    let (gpu, hashed) = common::gpu();
    let (layout, camera) = eye();
    let optics = Optics::DEFAULT;
    let draw = |quality: &Quality| {
        hashed
            .render(gpu, &layout, "eye", &camera, &optics, quality, SIZE, SIZE)
            .unwrap()
    };
    let within = draw(&walking(128));
    assert_eq!(within.loop_limited_pixels, 0, "128 samples run within it");
    let parts = draw(&walking(512));
    assert_eq!(parts.loop_limited_pixels, 0, "every part runs within it");
    let error = eye_luminance(&parts) - eye_luminance(&within);
    println!(
        "512 samples in parts against 128: the eye {error:+.4}, each pixel {:.4}",
        mean_difference(&parts, &within)
    );
    assert!(error.abs() < SAME, "{error:+.4}");
    assert_eq!(parts.lens_ids, within.lens_ids, "the centre sample's lens");

    // The same 512 samples in one pass, as a host (or the viewer's bands) draws them.
    let uploaded = UploadedLayout::new(gpu, &layout, "eye").unwrap();
    let quality = walking(512);
    let view = View {
        camera: &camera,
        optics: &optics,
        quality: &quality,
        width: SIZE,
        height: SIZE,
    };
    let mut renderer = EyeRenderer::new(gpu);
    renderer
        .prepare(gpu, &uploaded, &view, EyeRenderer::TEXTURE_FORMAT)
        .unwrap();
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    renderer
        .encode(&mut encoder, renderer.texture_view().unwrap())
        .unwrap();
    gpu.queue.submit([encoder.finish()]);
    let whole = renderer.read(gpu).unwrap();
    let llvmpipe = gpu.info.name.contains("llvmpipe");
    let darker = eye_luminance(&within) - eye_luminance(&whole);
    println!(
        "{}: one pass flagged {} pixels, {darker:+.4} darker",
        gpu.info.name, whole.loop_limited_pixels
    );
    if llvmpipe {
        assert!(whole.loop_limited_pixels > 0, "llvmpipe's limit is flagged");
        assert!(darker > 2.0 * SAME, "and the image it cut short is darker");
    } else {
        assert_eq!(
            whole.loop_limited_pixels, 0,
            "{} has no loop limit",
            gpu.info.name
        );
    }
}
