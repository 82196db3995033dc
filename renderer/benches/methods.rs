//! `cargo bench -p renderer`: frame time of the hashed method against the UV-grid baseline, same
//! eye, view and size (the hemisphere, 20,000 lenses, 512x512), on whatever adapter wgpu picks.

use criterion::{criterion_group, criterion_main, Criterion};
use placement::{bake_mesh, procedural, BakeOptions};
use renderer::{Camera, Gpu, HashedRenderer, Optics, Quality, UvGridRenderer};
use std::time::Duration;

fn methods(c: &mut Criterion) {
    let gpu =
        Gpu::new().unwrap_or_else(|e| panic!("the renderer benchmark needs a GPU adapter: {e}"));
    let layout = bake_mesh(
        &procedural::hemisphere(1.0, 64, 128),
        &BakeOptions::DEFAULT.with_count(20_000),
        &mut |_| {},
    )
    .unwrap()
    .layout;
    let camera = Camera::framing(&layout, Camera::DEFAULT_FOV);
    let (hashed, uv_grid) = (HashedRenderer::new(&gpu), UvGridRenderer::new(&gpu));
    let mut group = c.benchmark_group(format!("20k lenses 512x512 on {}", gpu.describe()));
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10));
    group.bench_function("hashed", |b| {
        b.iter(|| {
            hashed
                .render(
                    &gpu,
                    &layout,
                    "bench",
                    &camera,
                    &Optics::DEFAULT,
                    &Quality::DEFAULT,
                    512,
                    512,
                )
                .unwrap()
        })
    });
    group.bench_function("uv-grid", |b| {
        b.iter(|| {
            uv_grid
                .render(
                    &gpu,
                    &layout,
                    "bench",
                    &camera,
                    &Optics::DEFAULT,
                    &Quality::DEFAULT,
                    None,
                    512,
                    512,
                )
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(renderer_benches, methods);
criterion_main!(renderer_benches);
