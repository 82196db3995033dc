//! The facet pass's layers (`Quality::sample_facets`, needs an adapter): every camera sample of
//! `high` takes its first lens from a layer the rasteriser drew at the sample's position, instead
//! of walking the baked hash to it. The walk is the independent answer: with the layers the image
//! must be the walk's, on an open and a closed eye from several directions, up to the pigment
//! gaps, where the walk takes the lens its ray passes nearest as the floor and the layers the
//! pigment disk the ray meets (the two differ only in which disk of one pigment colour is seen).
//! A layer drawn a quarter pixel off its sample would move the image far more. On a GPU whose
//! texture arrays hold fewer layers than the samples, the samples past them walk, and the image is
//! the same again.

mod common;

use glam::DVec3;
use placement::{procedural, LensLayout};
use renderer::{
    luminance_error, Camera, Frame, Gpu, HashedRenderer, Optics, Preset, Quality, Stages,
};

const SIZE: u32 = 128;
/// Most mean |difference| of luminance between the layers' image and the walk's.
const SAME: f64 = 0.002;

fn draw(layout: &LensLayout, camera: &Camera, quality: &Quality) -> Frame {
    let (gpu, hashed) = common::gpu();
    draw_on(gpu, hashed, layout, camera, quality)
}

fn draw_on(
    gpu: &Gpu,
    hashed: &HashedRenderer,
    layout: &LensLayout,
    camera: &Camera,
    quality: &Quality,
) -> Frame {
    hashed
        .render(
            gpu,
            layout,
            "eye",
            camera,
            &Optics::DEFAULT,
            quality,
            SIZE,
            SIZE,
        )
        .unwrap()
}

/// `camera` turned so that its image moves a quarter pixel sideways.
fn quarter_pixel_over(camera: &Camera) -> Camera {
    let (right, _, forward) = camera.basis();
    let distance = camera.from.distance(camera.at);
    let pixel = 2.0 * (0.5 * camera.fov.to_radians()).tan() / SIZE as f64;
    let at = camera.from + (forward + right * (0.25 * pixel)) * distance;
    Camera { at, ..*camera }
}

fn assert_layers_match_the_walk(layout: &LensLayout, name: &str, toward: DVec3) {
    let framed = Camera::framing(layout, 30.0);
    let camera = Camera::toward(framed.at, toward, framed.from.distance(framed.at), 30.0);
    let layers = Preset::High.quality();
    assert!(
        layers.sample_facets,
        "high takes its samples' first lenses from the facet pass"
    );
    let walk = Quality {
        sample_facets: false,
        ..layers
    };
    let background = Optics::DEFAULT.background;
    let (with_layers, walked) = (draw(layout, &camera, &layers), draw(layout, &camera, &walk));
    let e = luminance_error(&with_layers, &walked, background);
    let moved = luminance_error(
        &draw(layout, &quarter_pixel_over(&camera), &walk),
        &walked,
        background,
    );
    eprintln!(
        "{name} toward {toward:?}: layers against the walk {:.4} (signed {:+.4}); a quarter pixel over {:.4}",
        e.mean, e.signed, moved.mean
    );
    assert!(
        e.mean <= SAME,
        "{name} toward {toward:?}: mean |diff| {:.4} > {SAME}",
        e.mean
    );
    assert!(
        moved.mean > 5.0 * SAME,
        "{name}: a quarter pixel moves the image only {:.4}",
        moved.mean
    );
}

#[test]
fn every_samples_first_lens_from_the_facet_layers_is_the_walks_on_an_open_eye() {
    let layout = common::bake(&procedural::hemisphere(1.0, 24, 48), 1500);
    for toward in [
        DVec3::Z,
        DVec3::new(0.6, 0.0, 0.8),
        DVec3::new(-0.2, 0.9, 0.4),
    ] {
        assert_layers_match_the_walk(&layout, "hemisphere", toward);
    }
}

#[test]
fn every_samples_first_lens_from_the_facet_layers_is_the_walks_on_a_closed_eye() {
    let layout = common::bake(&procedural::uv_sphere(1.0, 32, 64), 1500);
    for toward in [DVec3::Z, DVec3::new(0.3, -0.8, 0.5)] {
        assert_layers_match_the_walk(&layout, "uv sphere", toward);
    }
}

#[test]
fn past_the_layers_a_smaller_gpu_holds_the_samples_walk_to_the_same_image() {
    const LAYERS: u32 = 4;
    let layout = common::bake(&procedural::hemisphere(1.0, 24, 48), 1500);
    let framed = Camera::framing(&layout, 30.0);
    let camera = Camera::toward(
        framed.at,
        DVec3::new(0.6, 0.0, 0.8),
        framed.from.distance(framed.at),
        30.0,
    );
    let high = Preset::High.quality();
    let small = Gpu::from_instance_with_limits(
        &wgpu::Instance::new(Gpu::instance_descriptor()),
        None,
        |limits| limits.max_texture_array_layers = LAYERS,
    )
    .unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let stages = Stages::of(&high, &Optics::DEFAULT, &camera).fitted(LAYERS, SIZE, SIZE);
    assert_eq!(
        (stages.spp, stages.facet_layers),
        (16, LAYERS),
        "12 samples walk"
    );
    let mixed = draw_on(
        &small,
        &HashedRenderer::new(&small),
        &layout,
        &camera,
        &high,
    );
    let layered = draw(&layout, &camera, &high);
    let e = luminance_error(&mixed, &layered, Optics::DEFAULT.background);
    eprintln!(
        "4 layers and 12 walks against 16 layers: {:.4} (signed {:+.4})",
        e.mean, e.signed
    );
    assert!(e.mean <= SAME, "mean |diff| {:.4} > {SAME}", e.mean);
}
