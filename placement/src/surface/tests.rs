use super::*;
use crate::procedural;
use rand::{RngExt, SeedableRng};

#[test]
fn uv_sphere_welds_seam_and_poles_into_a_closed_surface() {
    let (rings, segments) = (8, 16);
    let s = Surface::new(
        &procedural::uv_sphere(1.0, rings, segments),
        &SurfaceOptions::DEFAULT,
    )
    .unwrap();
    assert_eq!(s.positions.len(), (rings - 1) * segments + 2);
    assert!(
        s.boundary_edges.is_empty(),
        "a welded UV sphere has no boundary"
    );
    assert!(s.render.uvs.is_some(), "the render mesh keeps its UV seams");
    assert!(s.render.positions.len() > s.positions.len());
}

#[test]
fn hemisphere_normals_point_outward_and_rim_is_its_boundary() {
    let s = Surface::new(
        &procedural::hemisphere(1.0, 16, 32),
        &SurfaceOptions::DEFAULT,
    )
    .unwrap();
    assert!(s
        .positions
        .iter()
        .zip(&s.normals)
        .all(|(p, n)| n.dot(p.normalize()) > 0.99));
    assert_eq!(s.boundary_edges.len(), 32);
    assert!(s
        .boundary_edges
        .iter()
        .flatten()
        .all(|&v| s.positions[v as usize].z.abs() < 1e-12));
    let exact = 2.0 * std::f64::consts::PI;
    assert!(
        (s.total_area - exact).abs() / exact < 0.01,
        "area {}",
        s.total_area
    );
}

#[test]
fn inward_winding_is_flipped_and_reported() {
    let mut mesh = procedural::hemisphere(1.0, 8, 16);
    mesh.indices.iter_mut().for_each(|t| t.swap(1, 2));
    let s = Surface::new(&mesh, &SurfaceOptions::DEFAULT).unwrap();
    assert!(s
        .positions
        .iter()
        .zip(&s.normals)
        .all(|(p, n)| n.dot(p.normalize()) > 0.99));
    assert!(s.repairs.iter().any(|r| r.contains("flipped")));
}

#[test]
fn zero_area_faces_are_dropped_and_only_zero_area_is_an_error() {
    let mut mesh = procedural::hemisphere(1.0, 8, 16);
    let n = mesh.indices.len();
    mesh.indices.push([0, 0, 1]);
    let s = Surface::new(&mesh, &SurfaceOptions::DEFAULT).unwrap();
    assert_eq!(s.triangles.len(), n);
    assert!(s.repairs.iter().any(|r| r.contains("dropped 1 zero-area")));
    mesh.indices = vec![[0, 0, 1], [2, 2, 2]];
    mesh.path = "flat.obj".into();
    assert_eq!(
        Surface::new(&mesh, &SurfaceOptions::DEFAULT)
            .unwrap_err()
            .to_string(),
        "flat.obj: all 2 faces have zero area"
    );
}

#[test]
fn invalid_file_normals_fall_back_to_computed_ones() {
    let mut mesh = procedural::hemisphere(1.0, 8, 16);
    let mut normals: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|p| p.normalize_or_zero())
        .collect();
    normals[5] = DVec3::NAN;
    mesh.normals = Some(normals);
    let s = Surface::new(&mesh, &SurfaceOptions::DEFAULT).unwrap();
    assert!(s
        .normals
        .iter()
        .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-9));
    assert!(s.repairs.iter().any(|r| r.contains("1 invalid normal")));
}

/// A point moved a little from its face along its tangent plane, as the relaxation moves lenses:
/// the ring around the face answers most moves that leave it, and every answer is the closest point
/// the BVH finds. (Below a faceted surface, a face's interior foot can be a local nearest point only:
/// the caller's `near` bounds how far that can matter, and relaxation moves stay above the surface.)
#[test]
fn query_near_answers_as_the_full_query_for_small_moves() {
    let s = Surface::new(
        &procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 24, 48),
        &SurfaceOptions::DEFAULT,
    )
    .unwrap();
    let cp = ClosestPoint::new(&s);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let edge = s.corners(0)[0].distance(s.corners(0)[1]);
    let starts = s.sample_uniform(2000, &mut rng);
    let mut left_face = 0;
    for start in starts {
        let step = DVec3::new(
            rng.random::<f64>() - 0.5,
            rng.random::<f64>() - 0.5,
            rng.random::<f64>() - 0.5,
        ) * edge;
        let n = s.normal_at(start.face as usize, start.bary);
        let aim = start.position + step - n * step.dot(n);
        let near = cp.query_near(&s, aim, start.face, 0.3 * edge);
        let full = cp.query(&s, aim, None);
        assert!(
            near.position.distance(full.position) < 1e-12,
            "from face {} to {aim}: {} vs {}",
            start.face,
            near.position,
            full.position
        );
        left_face += usize::from(full.face != start.face);
    }
    assert!(left_face > 200, "only {left_face} moves left their face");
}

#[test]
fn closest_point_matches_brute_force() {
    let s = Surface::new(
        &procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 12, 24),
        &SurfaceOptions::DEFAULT,
    )
    .unwrap();
    let cp = ClosestPoint::new(&s);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for _ in 0..300 {
        let p = DVec3::new(
            rng.random::<f64>() * 3.0 - 1.5,
            rng.random::<f64>() * 3.0 - 1.5,
            rng.random::<f64>() * 2.0 - 0.5,
        );
        let q = cp.query(&s, p, None);
        let brute = (0..s.triangles.len())
            .map(|f| closest::closest_on_triangle(p, s.corners(f)).0.distance(p))
            .fold(f64::INFINITY, f64::min);
        assert!(
            (q.position.distance(p) - brute).abs() < 1e-12,
            "at {p}: {} vs {brute}",
            q.position.distance(p)
        );
    }
}

#[test]
fn uniform_samples_follow_area() {
    // Two faces, one with three times the other's area: their shares of the samples must match.
    let mesh = Mesh {
        positions: vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(3.0, 0.0, 1.0),
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        ],
        indices: vec![[0, 1, 2], [4, 3, 5]],
        ..Mesh::default()
    };
    let s = Surface::new(&mesh, &SurfaceOptions::DEFAULT).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let samples = s.sample_uniform(4001, &mut rng);
    let big = samples.iter().filter(|p| p.face == 1).count();
    assert!((big as f64 / 4001.0 - 0.75).abs() < 0.001, "{big}");
    assert!(samples
        .iter()
        .all(|p| p.bary.iter().all(|&b| (0.0..=1.0).contains(&b))));
}

/// Face centroids of a surface with their outer-side flags.
fn outer_split(mesh: &crate::Mesh) -> Option<(Surface, Vec<(DVec3, bool)>)> {
    let s = Surface::new(mesh, &SurfaceOptions::DEFAULT).unwrap();
    let kept = s.outer_faces(&OuterOptions::DEFAULT)?;
    let faces = (0..s.triangles.len())
        .map(|f| (s.corners(f).iter().sum::<DVec3>() / 3.0, kept[f]))
        .collect();
    Some((s, faces))
}

#[test]
fn a_dome_on_its_base_keeps_the_dome() {
    // A micro-CT eye's shape: a cap of 70° closed by a flat base at z = cos 70°.
    let (_, faces) = outer_split(&procedural::capped_dome(1.0, 70.0, 24, 48)).unwrap();
    let base = 70f64.to_radians().cos() + 1e-9;
    let dome: Vec<bool> = faces
        .iter()
        .filter(|(c, _)| c.z > base + 1e-3)
        .map(|f| f.1)
        .collect();
    let floor: Vec<bool> = faces
        .iter()
        .filter(|(c, _)| c.z <= base)
        .map(|f| f.1)
        .collect();
    assert!(!floor.is_empty() && !dome.is_empty());
    assert_eq!(floor.iter().filter(|k| **k).count(), 0, "base faces kept");
    assert_eq!(
        dome.iter().filter(|k| !**k).count(),
        0,
        "dome faces dropped"
    );
}

#[test]
fn a_thin_bowl_keeps_its_convex_wall() {
    let (r, t) = (1.0, 0.04);
    let (_, faces) = outer_split(&procedural::bowl_shell(r, t, 60.0, 20, 48)).unwrap();
    let outer = faces.iter().filter(|(c, _)| c.length() > r - 0.1 * t);
    let inner = faces.iter().filter(|(c, _)| c.length() < r - 0.9 * t);
    assert_eq!(
        outer.filter(|f| !f.1).count(),
        0,
        "outer wall faces dropped"
    );
    assert_eq!(inner.filter(|f| f.1).count(), 0, "inner wall faces kept");
}

#[test]
fn open_surfaces_and_solids_have_no_side_to_drop() {
    assert!(outer_split(&procedural::hemisphere(1.0, 12, 24)).is_none());
    // A ball is as thick as it is wide: not a shell.
    assert!(outer_split(&procedural::uv_sphere(1.0, 12, 24)).is_none());
}
