use super::placements::rhabdom_lift;
use super::*;
use crate::bake::{bake_mesh, BakeOptions};
use crate::mesh::Units;
use crate::procedural::hemisphere;
use crate::surface::TriangleRays;
use glam::{DVec3, Vec3};

pub(super) fn layout(count: usize) -> LensLayout {
    let mesh = hemisphere(1.0, 24, 48);
    bake_mesh(&mesh, &BakeOptions::DEFAULT.with_count(count), &mut |_| {})
        .unwrap()
        .layout
}

/// The JSON chunk and BIN chunk of a `.glb`, after checking its container.
pub(super) fn chunks(glb: &[u8]) -> (Value, &[u8]) {
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(word(4), 2);
    assert_eq!(word(8), glb.len());
    let json_len = word(12);
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let bin_at = 20 + json_len;
    assert_eq!(&glb[bin_at + 4..bin_at + 8], b"BIN\0");
    let bin = &glb[bin_at + 8..bin_at + 8 + word(bin_at)];
    (serde_json::from_slice(&glb[20..bin_at]).unwrap(), bin)
}

/// The floats behind accessor `a`.
pub(super) fn floats<const N: usize>(doc: &Value, bin: &[u8], a: &Value) -> Vec<[f32; N]> {
    let accessor = &doc["accessors"][a.as_u64().unwrap() as usize];
    let view = &doc["bufferViews"][accessor["bufferView"].as_u64().unwrap() as usize];
    assert_eq!(accessor["type"], format!("VEC{N}"));
    let at = view["byteOffset"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    assert_eq!(len, accessor["count"].as_u64().unwrap() as usize * N * 4);
    let flat: Vec<f32> = bytemuck::pod_collect_to_vec(&bin[at..at + len]);
    flat.chunks(N).map(|c| c.try_into().unwrap()).collect()
}

#[test]
fn instances_are_the_lenses_and_their_rhabdoms() {
    let layout = layout(300);
    let glb = gltf_eye(&layout, &GltfOptions::DEFAULT).unwrap();
    let (doc, bin) = chunks(&glb);
    assert_eq!(
        doc["extensionsRequired"],
        json!(["EXT_mesh_gpu_instancing"])
    );
    assert_eq!(doc["scenes"][0]["extras"]["compound_eye"]["lenses"], 300);
    let node = |name: &str| {
        doc["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|n| n["name"] == name)
            .unwrap()
            .clone()
    };
    let lenses = &node("lenses")["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
    let t: Vec<[f32; 3]> = floats(&doc, bin, &lenses["TRANSLATION"]);
    let s: Vec<[f32; 3]> = floats(&doc, bin, &lenses["SCALE"]);
    let rhabdoms = &node("rhabdoms")["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
    let rt: Vec<[f32; 3]> = floats(&doc, bin, &rhabdoms["TRANSLATION"]);
    let rr: Vec<[f32; 4]> = floats(&doc, bin, &rhabdoms["ROTATION"]);
    let rs: Vec<[f32; 3]> = floats(&doc, bin, &rhabdoms["SCALE"]);
    let depth = Ommatidium::DEFAULT.depth_in_radii() as f32;
    let mut worst_lift = 0f32;
    for (i, lens) in layout.lenses.iter().enumerate() {
        assert_eq!(t[i], lens.center);
        assert_eq!(s[i], [lens.radius; 3]);
        let axis = Vec3::from(lens.axis);
        // The disk's +z turned onto the axis, at the foot of the axis (lifted less than 5% of a
        // radius on this smooth hemisphere with axes along its normals: the shell follows the
        // lens radii to within that).
        let q = glam::Quat::from_array(rr[i]);
        assert!((q * Vec3::Z).distance(axis) < 1e-5, "lens {i}");
        let foot = Vec3::from(lens.center) - axis * depth * lens.radius;
        let lift = (Vec3::from(rt[i]) - foot).dot(axis);
        assert!(
            (Vec3::from(rt[i]) - foot - axis * lift).length() < 1e-5,
            "lens {i}"
        );
        worst_lift = worst_lift.max(lift / lens.radius);
        assert!((rs[i][0] - 0.25 * lens.spacing).abs() < 1e-6);
    }
    eprintln!("largest rhabdom lift {worst_lift} radii");
    assert!(
        (0.0..0.05).contains(&worst_lift),
        "a rhabdom lifted {worst_lift} radii"
    );
}

#[test]
fn the_pigment_shell_lies_at_the_pigment_depth_under_every_lens() {
    let layout = layout(200);
    let depth = Ommatidium::DEFAULT.depth_in_radii();
    let depths: Vec<f64> = layout
        .lenses
        .iter()
        .map(|l| depth * l.radius as f64)
        .collect();
    let shell = shapes::pigment_shell(&layout, &depths);
    // The hemisphere has radius 1 around the origin of its mesh; the shell is the sphere of
    // radius 1 − depth × r for the lens radius r nearby.
    let r = layout.lenses.iter().map(|l| l.radius as f64).sum::<f64>() / layout.lenses.len() as f64;
    let origin = -layout.origin.as_vec3();
    for p in &shell.positions {
        let distance = (Vec3::from(*p) - origin).length() as f64;
        assert!(
            (distance - (1.0 - depth * r)).abs() < 0.3 * depth * r,
            "{distance}"
        );
    }
}

#[test]
fn a_skewed_rhabdom_is_lifted_clear_of_the_shell() {
    // Shell: the plane z = 0; the foot on it; the axis 20° from the normal.
    let plane = [
        DVec3::new(-5.0, -5.0, 0.0),
        DVec3::new(5.0, -5.0, 0.0),
        DVec3::new(5.0, 5.0, 0.0),
        DVec3::new(-5.0, 5.0, 0.0),
    ];
    let rays = TriangleRays::new(&plane, &[[0, 1, 2], [0, 2, 3]]);
    let tilt = 20f64.to_radians();
    let axis = DVec3::new(tilt.sin(), 0.0, tilt.cos());
    let (rho, radius, depth) = (0.5, 1.0, 1.5);
    let lift = rhabdom_lift(&rays, DVec3::ZERO, axis, rho, radius, depth);
    // Lowest rim point: rho sin(tilt) below the centre, which the lift raises by lift cos(tilt).
    let lowest = lift * tilt.cos() - rho * tilt.sin();
    // The rim is sampled at 16 points, so the lowest is found to within 1 − cos(π/16) of rho sin.
    assert!(
        lowest >= 0.01 * radius * tilt.cos() - 1e-6,
        "lowest rim point {lowest}"
    );
    assert!(
        lowest < 0.01 * radius + 0.02 * rho * tilt.sin(),
        "lowest rim point {lowest}"
    );
    // Already clear (a disk above the plane facing it): not moved.
    assert_eq!(
        rhabdom_lift(&rays, DVec3::Z, DVec3::Z, rho, radius, depth),
        0.0
    );
}

#[test]
fn plain_nodes_carry_the_same_instances_without_the_extension() {
    let layout = layout(50);
    let options = GltfOptions {
        instancing: Instancing::Nodes,
        ..GltfOptions::DEFAULT
    };
    let (doc, _) = chunks(&gltf_eye(&layout, &options).unwrap());
    assert!(doc.get("extensionsRequired").is_none());
    assert!(!doc["extensionsUsed"].to_string().contains("instancing"));
    let nodes = doc["nodes"].as_array().unwrap();
    let lens_nodes: Vec<&Value> = nodes.iter().filter(|n| n["mesh"] == 0).collect();
    assert_eq!(lens_nodes.len(), 50);
    for (i, lens) in layout.lenses.iter().enumerate() {
        assert_eq!(lens_nodes[i]["name"], format!("lens {i}"));
        let t: [f32; 3] = serde_json::from_value(lens_nodes[i]["translation"].clone()).unwrap();
        assert_eq!(t, lens.center);
    }
    assert_eq!(nodes.iter().filter(|n| n["mesh"] == 2).count(), 50);
}

#[test]
fn the_root_scales_the_layout_unit_to_metres() {
    let mut layout = layout(20);
    layout.units = Units::Millimetre;
    let (doc, _) = chunks(&gltf_eye(&layout, &GltfOptions::DEFAULT).unwrap());
    assert_eq!(doc["nodes"][0]["scale"], json!([1e-3, 1e-3, 1e-3]));
    let o = layout.origin * 1e-3;
    // serde_json's default float parser may miss the last bit of what its writer wrote.
    let t: [f64; 3] = serde_json::from_value(doc["nodes"][0]["translation"].clone()).unwrap();
    for (got, want) in t.iter().zip(o.to_array()) {
        assert!(
            (got - want).abs() <= 1e-15 * want.abs(),
            "{t:?} against {o}"
        );
    }
}

#[test]
fn the_lens_sphere_is_round_and_closed() {
    let sphere = shapes::icosphere(3);
    assert_eq!(sphere.triangles.len(), 1280);
    assert_eq!(sphere.positions.len(), 642);
    for p in &sphere.positions {
        assert!((Vec3::from(*p).length() - 1.0).abs() < 1e-6);
    }
    // Closed and outward: every face's normal points away from the centre.
    for t in &sphere.triangles {
        let [a, b, c] = t.map(|i| Vec3::from(sphere.positions[i as usize]));
        assert!((b - a).cross(c - a).dot(a + b + c) > 0.0);
    }
}

#[test]
fn empty_layouts_are_refused() {
    let mut layout = layout(20);
    layout.mesh.indices.clear();
    assert_eq!(
        gltf_eye(&layout, &GltfOptions::DEFAULT),
        Err(GltfError::NoMesh)
    );
    layout.lenses.clear();
    assert_eq!(
        gltf_eye(&layout, &GltfOptions::DEFAULT),
        Err(GltfError::NoLenses)
    );
}
