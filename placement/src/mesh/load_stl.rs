//! STL, binary and ASCII. Binary is recognised by its exact size (80-byte header, a triangle count,
//! 50 bytes a triangle), since many binary files also start with "solid".

use super::{Mesh, MeshError};
use glam::DVec3;
use std::path::Path;

pub(super) fn parse(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let mut mesh = Mesh {
        path: path.into(),
        ..Mesh::default()
    };
    let binary_count =
        (bytes.len() >= 84).then(|| u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize);
    if binary_count.is_some_and(|n| 84 + 50 * n as u64 as usize == bytes.len()) {
        let n = binary_count.unwrap_or(0);
        let mut positions = Vec::with_capacity(3 * n);
        for facet in bytes[84..].chunks_exact(50) {
            for corner in 0..3 {
                let at = 12 + 12 * corner;
                let f = |k: usize| {
                    f32::from_le_bytes(facet[at + 4 * k..at + 4 * k + 4].try_into().unwrap()) as f64
                };
                positions.push(DVec3::new(f(0), f(1), f(2)));
            }
        }
        mesh.append(
            positions,
            None,
            None,
            (0..n as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]),
            &[],
        );
        return Ok(mesh);
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        error(
            path,
            "neither a binary STL of consistent size nor ASCII text".into(),
        )
    })?;
    if !text.trim_start().starts_with("solid") {
        return Err(error(
            path,
            "neither a binary STL of consistent size nor ASCII text starting with 'solid'".into(),
        ));
    }
    let mut solid_name = String::new();
    let mut positions: Vec<DVec3> = Vec::new();
    let mut in_facet = 0usize;
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("solid") => solid_name = words.collect::<Vec<_>>().join(" "),
            Some("vertex") => {
                let v: Vec<f64> = words
                    .map(|w| w.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| {
                        error(path, format!("line {}: bad vertex coordinate", line_no + 1))
                    })?;
                if v.len() != 3 {
                    return Err(error(
                        path,
                        format!("line {}: a vertex needs 3 coordinates", line_no + 1),
                    ));
                }
                positions.push(DVec3::new(v[0], v[1], v[2]));
                in_facet += 1;
            }
            Some("endloop") if in_facet != 3 => {
                return Err(error(
                    path,
                    format!("line {}: a facet needs exactly 3 vertices", line_no + 1),
                ));
            }
            Some("endloop") => in_facet = 0,
            Some("endsolid") => {
                let n = positions.len() as u32 / 3;
                mesh.append(
                    std::mem::take(&mut positions),
                    None,
                    None,
                    (0..n).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]),
                    std::slice::from_ref(&solid_name),
                );
            }
            _ => {}
        }
    }
    if !positions.is_empty() {
        return Err(error(
            path,
            "file ends inside a solid (no 'endsolid')".into(),
        ));
    }
    Ok(mesh)
}

fn error(path: &Path, detail: String) -> MeshError {
    MeshError::Parse {
        path: path.into(),
        format: "STL",
        detail,
    }
}
