//! OBJ through tobj: triangulated, one vertex per position/uv/normal triple.

use super::{without_panics, Mesh, MeshError};
use glam::DVec3;
use std::path::Path;

pub(super) fn load(path: &Path) -> Result<Mesh, MeshError> {
    without_panics(|| read(path)).unwrap_or_else(|detail| {
        Err(MeshError::Parse {
            path: path.into(),
            format: "OBJ",
            detail,
        })
    })
}

/// The loader proper; tobj may panic inside it (see [`without_panics`]).
fn read(path: &Path) -> Result<Mesh, MeshError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials are only needed for their names; a missing .mtl must not fail the load.
    let (models, materials) = tobj::load_obj(path, &options).map_err(|e| match e {
        tobj::LoadError::OpenFileFailed | tobj::LoadError::ReadError => MeshError::Io {
            path: path.into(),
            cause: std::fs::File::open(path)
                .err()
                .unwrap_or_else(|| std::io::Error::other(e.to_string())),
        },
        other => MeshError::Parse {
            path: path.into(),
            format: "OBJ",
            detail: other.to_string(),
        },
    })?;
    let material_names: Vec<String> = materials
        .map(|m| m.into_iter().map(|m| m.name).collect())
        .unwrap_or_default();
    let mut mesh = Mesh {
        path: path.into(),
        ..Mesh::default()
    };
    for model in models {
        let m = &model.mesh;
        let positions: Vec<DVec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .collect();
        let count = positions.len();
        let normals = (m.normals.len() == 3 * count).then(|| {
            m.normals
                .chunks_exact(3)
                .map(|n| DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64))
                .collect()
        });
        let uvs = (m.texcoords.len() == 2 * count)
            .then(|| m.texcoords.chunks_exact(2).map(|t| [t[0], t[1]]).collect());
        let mut names = vec![model.name.clone()];
        if let Some(name) = m.material_id.and_then(|id| material_names.get(id)) {
            names.push(name.clone());
        }
        let tris = m.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]);
        mesh.append(positions, normals, uvs, tris, &names);
    }
    Ok(mesh)
}
