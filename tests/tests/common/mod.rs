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
