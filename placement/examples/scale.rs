//! Bakes a large lens count on a procedural hemisphere and prints each stage's time, the packing
//! metrics and how the relaxation ended: the hand-run check of placement at scale (issue #16).
//!
//! `cargo run --release -p placement --example scale -- [COUNT] [poisson|hex] [QUADS] [OUT.lens]`
//!
//! COUNT defaults to 100,000, QUADS (the hemisphere's rings and segments) to 224, which gives the
//! 100,128-triangle mesh of `cargo bench -p placement`. Run it under `/usr/bin/time -v` for peak memory.

use anyhow::Context;
use placement::{bake_mesh, procedural, BakeOptions, Placement, Section};
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let count: usize = args.first().map_or(Ok(100_000), |s| s.parse())?;
    let placement = match args.get(1).map_or("hex", |s| s.as_str()) {
        "poisson" => Placement::Poisson,
        "hex" => Placement::Hex,
        other => anyhow::bail!("unknown placement {other:?} (poisson or hex)"),
    };
    let quads: usize = args.get(2).map_or(Ok(224), |s| s.parse())?;
    let mesh = procedural::hemisphere(1.0, quads, quads);
    let options = BakeOptions::DEFAULT
        .with_count(count)
        .with_placement(placement);
    let start = Instant::now();
    let baked = bake_mesh(&mesh, &options, &mut |_| {})?;
    let total = start.elapsed().as_secs_f64();
    let r = &baked.report;
    println!(
        "{count} lenses ({}) on {} triangles: {total:.2} s",
        r.method,
        mesh.indices.len()
    );
    for (stage, s) in &r.seconds {
        println!("  {stage:>10} {s:7.3} s");
    }
    let p = &r.packing;
    println!(
        "  rho {:.3}  nn_cv {:.4}  coverage {:.3}  valence6 {:.4}  (5: {:.4}, 7: {:.4})",
        p.rho, p.nn_cv, p.coverage, p.valence6, p.valence5, p.valence7
    );
    if let Some(h) = r.hex {
        println!(
            "  relaxation: {} iterations, {} evaluations, {} restarts, rms {:.2e}, converged {}",
            h.iterations, h.evaluations, h.restarts, h.last_rms, h.converged
        );
    }
    // The largest sections, against the 128 MiB storage binding every wgpu adapter offers.
    for section in [
        Section::Lenses,
        Section::Orientations,
        Section::HashSlots,
        Section::HashIds,
    ] {
        let mib = baked.layout.section_bytes(section).len() as f64 / (1u64 << 20) as f64;
        println!("  {:>12} {mib:7.1} MiB", section.name());
    }
    if let Some(out) = args.get(3) {
        let start = Instant::now();
        baked
            .layout
            .write(std::path::Path::new(out))
            .with_context(|| out.clone())?;
        println!(
            "  written to {out} in {:.2} s",
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
