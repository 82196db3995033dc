//! `cargo bench -p renderer --bench methods`: frame time of the hashed method against the UV-grid
//! baseline, same eye, view and size (the hemisphere, 20,000 lenses, 512x512), on whatever adapter
//! wgpu picks, at two presets: `fast` models what the baseline models (the first sphere, its own
//! pigment plane), `balanced` (the default) adds neighbouring lenses, crosstalk and a traced
//! reflection, which the baseline does not have. Each frame is drawn and read back.

use criterion::{criterion_group, criterion_main, Criterion};
use placement::{bake_mesh, procedural, BakeOptions};
use renderer::{Camera, Gpu, HashedRenderer, Optics, Preset, UploadedLayout, UvGridRenderer, View};
use std::time::Duration;

const SIZE: u32 = 512;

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
    let uploaded = UploadedLayout::new(&gpu, &layout, "bench").unwrap();
    let mut group = c.benchmark_group(format!("20k lenses 512x512 on {}", gpu.describe()));
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    for preset in [Preset::Fast, Preset::Balanced] {
        let quality = preset.quality();
        let view = View {
            camera: &camera,
            optics: &Optics::DEFAULT,
            quality: &quality,
            width: SIZE,
            height: SIZE,
        };
        group.bench_function(format!("hashed {}", preset.name()), |b| {
            b.iter(|| hashed.render_uploaded(&gpu, &uploaded, &view).unwrap())
        });
        group.bench_function(format!("uv-grid {}", preset.name()), |b| {
            b.iter(|| {
                uv_grid
                    .render(
                        &gpu,
                        &layout,
                        "bench",
                        &camera,
                        &Optics::DEFAULT,
                        &quality,
                        None,
                        SIZE,
                        SIZE,
                    )
                    .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(renderer_benches, methods);
criterion_main!(renderer_benches);
