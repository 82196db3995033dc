use super::*;
use crate::procedural;
use std::path::Path;

fn binary_stl(header: &[u8], tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b[..header.len()].copy_from_slice(header);
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            for c in v {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

#[test]
fn binary_stl_that_starts_with_solid_is_read_as_binary() {
    let bytes = binary_stl(b"solid but actually binary", &[TRI, TRI]);
    let mesh = load_stl::parse(Path::new("x.stl"), &bytes).unwrap();
    assert_eq!(mesh.indices.len(), 2);
    assert_eq!(mesh.positions[1], DVec3::new(1.0, 0.0, 0.0));
}

#[test]
fn ascii_stl_solids_become_parts() {
    let text = "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid a\n\
                solid b\nfacet normal 0 0 1\nouter loop\nvertex 0 0 1\nvertex 1 0 1\nvertex 0 1 1\nendloop\nendfacet\nendsolid b\n";
    let mesh = load_stl::parse(Path::new("x.stl"), text.as_bytes()).unwrap();
    assert_eq!(mesh.indices.len(), 2);
    assert_eq!(mesh.part_names(), vec!["a", "b"]);
    assert_eq!(
        mesh.select("b").unwrap().positions[0],
        DVec3::new(0.0, 0.0, 1.0)
    );
}

#[test]
fn garbled_stl_is_a_parse_error_naming_the_file() {
    let err = load_stl::parse(Path::new("bad.stl"), b"solid x\nvertex 1 2\n").unwrap_err();
    assert!(
        err.to_string().starts_with("bad.stl: not a valid STL file"),
        "{err}"
    );
    let err = load_stl::parse(Path::new("bad.stl"), &[0xff; 100]).unwrap_err();
    assert!(matches!(err, MeshError::Parse { .. }), "{err}");
}

#[test]
fn obj_round_trip_keeps_parts_and_uvs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("head.obj");
    let head = procedural::insect_head(8, 16);
    head.write(&path).unwrap();
    let loaded = Mesh::load(&path).unwrap();
    assert_eq!(loaded.part_names(), vec!["head", "left_eye", "right_eye"]);
    assert_eq!(loaded.indices.len(), head.indices.len());
    assert!(loaded.uvs.is_some());
    let eye = loaded.select("left_eye").unwrap();
    assert_eq!(
        eye.indices.len(),
        head.select("left_eye").unwrap().indices.len()
    );
}

#[test]
fn glb_round_trip_keeps_named_nodes_in_metres() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("head.glb");
    let head = procedural::insect_head(8, 16);
    head.write(&path).unwrap();
    let loaded = Mesh::load(&path).unwrap();
    assert_eq!(loaded.units, Units::Metre);
    assert_eq!(loaded.part_names(), vec!["head", "left_eye", "right_eye"]);
    let (a, b) = (
        loaded.select("right_eye").unwrap(),
        head.select("right_eye").unwrap(),
    );
    assert_eq!(a.indices, b.indices);
    assert!(a
        .positions
        .iter()
        .zip(&b.positions)
        .all(|(p, q)| p.distance(*q) < 1e-6));
}

#[test]
fn select_of_a_missing_part_lists_the_parts() {
    let err = procedural::insect_head(4, 8).select("antenna").unwrap_err();
    assert_eq!(
        err.to_string(),
        ": no object, group or material named 'antenna' (the mesh has: head, left_eye, right_eye)"
    );
}

#[test]
fn non_finite_vertex_is_rejected() {
    let mut mesh = procedural::hemisphere(1.0, 4, 8);
    mesh.path = "nan.obj".into();
    mesh.positions[3].y = f64::NAN;
    assert_eq!(
        mesh.check().unwrap_err().to_string(),
        "nan.obj: vertex 3 has a non-finite coordinate"
    );
}

#[test]
fn unknown_extension_and_missing_file_are_clear() {
    assert_eq!(
        Mesh::load("eye.ply").unwrap_err().to_string(),
        "eye.ply: unknown mesh format (expected .obj, .gltf, .glb or .stl)"
    );
    let err = Mesh::load("/nonexistent/eye.obj").unwrap_err().to_string();
    assert!(
        err.starts_with("/nonexistent/eye.obj: cannot read"),
        "{err}"
    );
}

#[test]
fn glbs_that_make_the_gltf_crate_panic_are_parse_errors() {
    // Found by fuzzing (fuzz/corpus/mesh_gltf): gltf-json indexes out of bounds validating one,
    // the accessor reader fails an assertion on the other.
    let dir = tempfile::tempdir().unwrap();
    for bytes in [
        &include_bytes!("../../../fuzz/corpus/mesh_gltf/regression-index-out-of-bounds.glb")[..],
        &include_bytes!("../../../fuzz/corpus/mesh_gltf/regression-accessor-stride.glb")[..],
    ] {
        let path = dir.path().join("bad.glb");
        std::fs::write(&path, bytes).unwrap();
        // A parse error where the crate's checks panic; without debug assertions the second
        // reads on to garbage that the mesh checks refuse. Either way: one error naming the file.
        let error = Mesh::load(&path).unwrap_err();
        assert!(
            error.to_string().starts_with(&path.display().to_string()),
            "{error}"
        );
    }
}

#[test]
fn an_obj_that_overflows_tobj_loads_or_fails_cleanly() {
    // Found by fuzzing (fuzz/corpus/mesh_obj): tobj multiplies an index past u32 on it, a panic
    // where overflow is checked.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.obj");
    std::fs::write(
        &path,
        include_bytes!("../../../fuzz/corpus/mesh_obj/regression-index-overflow.obj"),
    )
    .unwrap();
    match Mesh::load(&path) {
        Ok(mesh) => mesh.check().unwrap(),
        Err(e) => assert!(
            e.to_string().starts_with(&path.display().to_string()),
            "{e}"
        ),
    }
}
