//! glTF 2.0 and GLB through the gltf crate: every triangle primitive of every node in the default
//! scene, in world space (node transforms applied).

use super::{without_panics, Mesh, MeshError, Units};
use glam::{DMat4, DVec3};
use std::path::Path;

pub(super) fn load(path: &Path) -> Result<Mesh, MeshError> {
    without_panics(|| read(path)).unwrap_or_else(|detail| Err(malformed(path, detail)))
}

fn malformed(path: &Path, detail: String) -> MeshError {
    MeshError::Parse {
        path: path.into(),
        format: "glTF",
        detail,
    }
}

/// The first buffer or image file that the glTF at `path` refers to and that does not exist.
fn missing_reference(path: &Path) -> Option<String> {
    let document = gltf::Gltf::open(path).ok()?.document;
    let dir = path.parent().unwrap_or(Path::new("."));
    let buffers = document.buffers().filter_map(|b| match b.source() {
        gltf::buffer::Source::Uri(uri) => Some(uri.to_string()),
        gltf::buffer::Source::Bin => None,
    });
    let images = document.images().filter_map(|i| match i.source() {
        gltf::image::Source::Uri { uri, .. } => Some(uri.to_string()),
        gltf::image::Source::View { .. } => None,
    });
    buffers
        .chain(images)
        .filter(|uri| !uri.starts_with("data:"))
        .find(|uri| !dir.join(uri).exists())
}

/// The loader proper; the gltf crate may panic inside it (see [`without_panics`]).
fn read(path: &Path) -> Result<Mesh, MeshError> {
    let (document, buffers, _images) = gltf::import(path).map_err(|e| match e {
        // The file itself reads: a buffer or image it refers to does not.
        gltf::Error::Io(cause) if std::fs::metadata(path).is_ok() => malformed(
            path,
            match missing_reference(path) {
                Some(uri) => format!("{uri}, which it refers to, cannot be read: {cause}"),
                None => format!("a file it refers to cannot be read: {cause}"),
            },
        ),
        gltf::Error::Io(cause) => MeshError::Io {
            path: path.into(),
            cause,
        },
        other => malformed(path, other.to_string()),
    })?;
    let mut mesh = Mesh {
        path: path.into(),
        units: Units::Metre,
        ..Mesh::default()
    };
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next());
    let roots: Vec<gltf::Node> = match scene {
        Some(scene) => scene.nodes().collect(),
        None => document.nodes().collect(),
    };
    let mut stack: Vec<(gltf::Node, DMat4)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, DMat4::IDENTITY))
        .collect();
    while let Some((node, parent)) = stack.pop() {
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = parent * local;
        if let Some(gmesh) = node.mesh() {
            let normal_matrix = world.inverse().transpose();
            for primitive in gmesh
                .primitives()
                .filter(|p| p.mode() == gltf::mesh::Mode::Triangles)
            {
                let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
                let Some(positions) = reader.read_positions() else {
                    continue;
                };
                let positions: Vec<DVec3> = positions
                    .map(|p| world.transform_point3(DVec3::from_array(p.map(f64::from))))
                    .collect();
                let count = positions.len() as u32;
                let normals = reader.read_normals().map(|ns| {
                    ns.map(|n| normal_matrix.transform_vector3(DVec3::from_array(n.map(f64::from))))
                        .collect()
                });
                let uvs = reader.read_tex_coords(0).map(|t| t.into_f32().collect());
                let indices: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..count).collect(),
                };
                if indices.iter().any(|&i| i >= count) || indices.len() % 3 != 0 {
                    return Err(MeshError::Parse {
                        path: path.into(),
                        format: "glTF",
                        detail: format!("mesh '{}' has bad indices", gmesh.name().unwrap_or("")),
                    });
                }
                let mut names: Vec<String> = Vec::new();
                names.extend(node.name().map(String::from));
                names.extend(gmesh.name().map(String::from));
                names.extend(primitive.material().name().map(String::from));
                let tris = indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]);
                mesh.append(positions, normals, uvs, tris, &names);
            }
        }
        // Reversed so that the stack visits children in file order.
        let children: Vec<gltf::Node> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    Ok(mesh)
}
