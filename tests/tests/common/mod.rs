//! What the GPU test files share: one adapter and one compiled hashed pipeline per test binary.

use placement::{bake_mesh, BakeOptions, LensLayout, Mesh};
use renderer::{Gpu, HashedRenderer};
use std::sync::OnceLock;

/// The GPU and the hashed renderer; a test that needs them fails, saying so, where there is no
/// adapter (llvmpipe will do).
pub fn gpu() -> &'static (Gpu, HashedRenderer) {
    static GPU: OnceLock<(Gpu, HashedRenderer)> = OnceLock::new();
    GPU.get_or_init(|| {
        let gpu = Gpu::new().unwrap_or_else(|e| panic!("these tests need a GPU adapter: {e}"));
        let renderer = HashedRenderer::new(&gpu);
        (gpu, renderer)
    })
}

/// `mesh` baked with the default options and `count` lenses.
#[allow(dead_code)] // Not every test binary bakes.
pub fn bake(mesh: &Mesh, count: usize) -> LensLayout {
    bake_mesh(mesh, &BakeOptions::DEFAULT.with_count(count), &mut |_| {})
        .unwrap()
        .layout
}

/// `layout` drawn by the hashed renderer from `camera` with `optics` at `quality`, `size` × `size`.
#[allow(dead_code)] // Not every test binary draws its own layout.
pub fn draw(
    layout: &LensLayout,
    camera: &renderer::Camera,
    optics: &renderer::Optics,
    quality: &renderer::Quality,
    size: u32,
) -> renderer::Frame {
    let (gpu, hashed) = gpu();
    hashed
        .render(gpu, layout, "layout", camera, optics, quality, size, size)
        .unwrap()
}

/// The square frame size pupils are judged at.
#[allow(dead_code)]
pub const PUPIL_SIZE: u32 = 256;

/// The pupil of `layout` from `camera` at [`PUPIL_SIZE`]: the frame, and the same view without
/// rhabdoms to judge its dark lenses against.
#[allow(dead_code)] // Not every test binary judges pupils.
pub fn pupil_in(
    layout: &LensLayout,
    camera: &renderer::Camera,
    optics: &renderer::Optics,
    quality: &renderer::Quality,
) -> renderer::Pupil {
    let (gpu, hashed) = gpu();
    let stats = |optics: &renderer::Optics| {
        let frame = hashed
            .render(
                gpu, layout, "eye", camera, optics, quality, PUPIL_SIZE, PUPIL_SIZE,
            )
            .unwrap();
        renderer::lens_stats(&frame, layout, camera)
    };
    renderer::pupil(
        &stats(optics),
        &stats(&optics.without_rhabdoms()),
        layout,
        camera,
    )
}

/// `scene` drawn by the hashed renderer with the default optics at `quality`, `size` × `size`.
#[allow(dead_code)] // Not every test binary draws a standard scene.
pub fn draw_scene(
    scene: &renderer::StandardScene,
    quality: &renderer::Quality,
    size: u32,
) -> renderer::Frame {
    draw(
        &scene.layout,
        &scene.camera,
        &renderer::Optics::DEFAULT,
        quality,
        size,
    )
}
