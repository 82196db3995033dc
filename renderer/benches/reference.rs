//! Throughput of the exact CPU reference tracer (`cargo bench -p renderer --bench reference`):
//! camera samples per second on the standard hemisphere (1200 lenses): the exact preset's branching
//! (both Fresnel branches while a path carries a tenth of its light, one chosen at random below),
//! the full Fresnel tree, and no Fresnel (one path a sample).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use renderer::{standard_scenes, CpuRenderer, Optics, Preset, STANDARD_LENSES};
use std::time::Duration;

const SIZE: u32 = 128;

fn reference(c: &mut Criterion) {
    let scene = standard_scenes(STANDARD_LENSES).unwrap().swap_remove(0);
    let cpu = CpuRenderer::new(&scene.layout, &Optics::DEFAULT);
    let mut group = c.benchmark_group(format!(
        "CPU reference, hemisphere {}x{} on {} threads",
        SIZE,
        SIZE,
        rayon::current_num_threads()
    ));
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10))
        .throughput(Throughput::Elements((SIZE * SIZE) as u64));
    for (name, quality) in [
        (
            "exact, 1 sample (samples/s)",
            Preset::Exact.quality().with_spp(1),
        ),
        (
            "full Fresnel tree, 1 sample (samples/s)",
            Preset::Exact.quality().with_spp(1).with_split_weight(0.0),
        ),
        (
            "no Fresnel, 1 sample (rays/s)",
            Preset::Exact.quality().with_spp(1).with_fresnel(false),
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| cpu.render(scene.layout.origin(), &scene.camera, &quality, SIZE, SIZE))
        });
    }
    group.finish();
}

criterion_group!(benches, reference);
criterion_main!(benches);
