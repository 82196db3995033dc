//! Writes the fuzz targets' seed corpus (`fuzz/corpus/TARGET/`): a small valid input of each kind,
//! and a few broken ones, so that libFuzzer starts from the formats' structure.
//!
//! `cargo run --release -p placement --example fuzz_seeds [-- FUZZ_DIR]` (default `fuzz`)

use placement::{bake_mesh, procedural, BakeOptions};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let root =
        PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "fuzz".into())).join("corpus");
    let write = |target: &str, name: &str, bytes: &[u8]| -> anyhow::Result<()> {
        let dir = root.join(target);
        std::fs::create_dir_all(&dir)?;
        std::fs::write(dir.join(name), bytes)?;
        Ok(())
    };
    let mesh = procedural::hemisphere(1.0, 3, 6);
    let layout = bake_mesh(&mesh, &BakeOptions::DEFAULT.with_count(10), &mut |_| {})?.layout;
    let bytes = layout.to_bytes();
    write("layout", "small.lens", &bytes)?;
    write("layout", "truncated.lens", &bytes[..bytes.len() / 2])?;
    write("mesh_obj", "hemisphere.obj", mesh.to_obj().as_bytes())?;
    write(
        "mesh_obj",
        "quad.obj",
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n",
    )?;
    write("mesh_gltf", "hemisphere.glb", &mesh.to_glb())?;
    write(
        "mesh_stl",
        "triangle.stl",
        b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    )?;
    let mut binary = vec![0u8; 80];
    binary.extend(1u32.to_le_bytes());
    for v in [
        0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
    ] {
        binary.extend(v.to_le_bytes());
    }
    binary.extend([0u8; 2]);
    write("mesh_stl", "triangle_binary.stl", &binary)?;
    eprintln!("wrote the seed corpus under {}", root.display());
    Ok(())
}
