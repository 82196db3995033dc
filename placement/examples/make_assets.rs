//! Regenerates everything in `assets/`: the procedural meshes and the default layout.
//!
//! `cargo run --release -p placement --example make_assets [-- ASSETS_DIR]`

use glam::DVec3;
use placement::{procedural, BakeOptions};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../assets").into()));
    std::fs::create_dir_all(&dir)?;
    let meshes = [
        ("hemisphere.obj", procedural::hemisphere(1.0, 64, 128)),
        ("ellipsoid_cap.obj", procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 64, 128)),
        ("uv_sphere.obj", procedural::uv_sphere(1.0, 48, 96)),
        ("insect_head.glb", procedural::insect_head(48, 96)),
    ];
    for (name, mesh) in &meshes {
        mesh.write(&dir.join(name))?;
        println!("wrote {} ({} triangles)", dir.join(name).display(), mesh.indices.len());
    }
    let baked = placement::bake(&dir.join("hemisphere.obj"), &BakeOptions::DEFAULT.with_count(3000), &mut |_| {})?;
    baked.layout.write(&dir.join("default.lens"))?;
    println!("wrote {} ({})", dir.join("default.lens").display(), baked.report.summary());
    Ok(())
}
