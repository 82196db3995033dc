//! `cargo bench -p placement`: 100,000 lenses on a 100,000-triangle hemisphere.
//! Issue #16's targets on a 2-core machine, whole bake: poisson <= 2.5 s (exact count), hex <= 8 s;
//! hash build <= 0.2 s (issue #2). The machine's speed varies with its host's load (up to a fifth
//! of its time stolen in one run): read the figures against one another, from one run. The million-
//! lens check is by hand: `cargo run --release -p placement --example scale -- 1000000 hex`.

use criterion::{criterion_group, criterion_main, Criterion};
use placement::{bake_mesh, procedural, BakeOptions, HashOptions, LensHash, Placement};
use std::time::Duration;

const LENSES: usize = 100_000;

fn benches(c: &mut Criterion) {
    // 224 x 224 quads, less the pole's collapsed triangles: 100,128 triangles.
    let mesh = procedural::hemisphere(1.0, 224, 224);
    let mut group = c.benchmark_group("100k lenses on 100k triangles");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(30));
    for (name, placement) in [("poisson", Placement::Poisson), ("hex", Placement::Hex)] {
        let options = BakeOptions::DEFAULT
            .with_count(LENSES)
            .with_placement(placement);
        group.bench_function(name, |b| {
            b.iter(|| bake_mesh(&mesh, &options, &mut |_| {}).unwrap())
        });
    }
    let layout = bake_mesh(
        &mesh,
        &BakeOptions::DEFAULT
            .with_count(LENSES)
            .with_placement(Placement::Poisson),
        &mut |_| {},
    )
    .unwrap()
    .layout;
    group.bench_function("hash build", |b| {
        b.iter(|| LensHash::build(layout.lenses(), &HashOptions::DEFAULT))
    });
    group.bench_function("hash validate", |b| {
        b.iter(|| layout.hash().validate(layout.lenses()).unwrap())
    });
    group.finish();
}

criterion_group!(placement_benches, benches);
criterion_main!(placement_benches);
