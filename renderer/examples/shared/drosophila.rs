//! What the Drosophila figures share: the micro-CT left eye (`LEye.stl`, NeuroMechFly / FlyGym,
//! Apache-2.0) and Buchner's 699 measured left-eye axes (Straw's digitisation, BSD), both in
//! `assets/real/drosophila` with their SOURCE files.

use placement::Mesh;
use std::path::{Path, PathBuf};

/// The left eye's mesh, and a file in `dir` holding its axes (the map's first 699 rows), for
/// `Placement::Directions`.
pub fn left_eye(assets: &Path, dir: &Path) -> anyhow::Result<(Mesh, PathBuf)> {
    let fly = assets.join("real/drosophila");
    let mesh = Mesh::load(fly.join("LEye.stl"))?;
    let axes = std::fs::read_to_string(fly.join("receptor_directions_buchner71.csv"))?;
    let left = dir.join("left.csv");
    std::fs::write(&left, axes.lines().take(699).collect::<Vec<_>>().join("\n"))?;
    Ok((mesh, left))
}
