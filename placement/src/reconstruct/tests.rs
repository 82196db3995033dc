use super::*;
use glam::DVec3;

/// Fibonacci-sphere points within `cap` radians of +z (near-uniform, about hexagonal), with radial axes.
fn cap(count: usize, cap: f64, centre: DVec3) -> (Vec<DVec3>, Vec<DVec3>) {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let total = (2.0 * count as f64 / (1.0 - cap.cos())) as usize;
    let (mut p, mut a) = (Vec::new(), Vec::new());
    for i in 0..total {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / total as f64;
        if z.acos() > cap {
            break;
        }
        let r = (1.0 - z * z).sqrt();
        let d = DVec3::new(
            r * (golden * i as f64).cos(),
            r * (golden * i as f64).sin(),
            z,
        );
        p.push(centre + d);
        a.push(d);
    }
    (p, a)
}

#[test]
fn a_spherical_cap_of_centres_becomes_a_disc_with_every_centre_a_vertex() {
    for angle in [0.5f64, 1.5, 2.5] {
        let (p, a) = cap(1500, angle, DVec3::ZERO);
        let spacing = median_spacing(&p);
        let t = triangulate_eye(&p, &a, spacing, &ReconstructOptions::DEFAULT).unwrap();
        let topo = topology(&p, &t, 0.2);
        assert!(topo.is_disc(), "cap of {angle} rad: {topo:?}");
        assert_eq!(topo.vertices, p.len());
        assert!(topo.max_fold_degrees < 30.0, "{topo:?}");
        // Wound along the axes.
        for tri in &t {
            let [x, y, z] = tri.map(|v| p[v as usize]);
            assert!((y - x).cross(z - x).dot(a[tri[0] as usize]) > 0.0);
        }
    }
}

#[test]
fn a_flat_patch_uses_its_plane_and_a_hole_stays_open() {
    let mut p = Vec::new();
    for i in 0..30 {
        for j in 0..30 {
            let q = DVec3::new(i as f64 + 0.5 * (j % 2) as f64, j as f64 * 0.866, 0.0);
            // A hole of about four spacings in the middle.
            if q.distance(DVec3::new(15.0, 13.0, 0.0)) > 2.0 {
                p.push(q);
            }
        }
    }
    let a = vec![DVec3::Z; p.len()];
    let t = triangulate_eye(&p, &a, median_spacing(&p), &ReconstructOptions::DEFAULT).unwrap();
    let topo = topology(&p, &t, 0.2);
    assert_eq!(topo.boundary_loops, 2, "{topo:?}");
    assert_eq!(topo.euler, 0, "an annulus");
}

#[test]
fn two_caps_split_into_two_eyes_in_file_order() {
    let (mut p, _) = cap(400, 0.8, DVec3::new(-5.0, 0.0, 0.0));
    let (q, _) = cap(300, 0.8, DVec3::new(5.0, 0.0, 0.0));
    // Interleave, as the bumblebee files do.
    let mut all = Vec::new();
    for i in 0..p.len().max(q.len()) {
        all.extend(p.get(i));
        all.extend(q.get(i));
    }
    let eyes = split_eyes(&all, median_spacing(&all), 3.0).unwrap();
    assert_eq!(eyes.len(), 2);
    assert_eq!(eyes[0].len(), p.len());
    assert_eq!(eyes[1].len(), q.len());
    assert!(eyes.iter().all(|e| e.windows(2).all(|w| w[0] < w[1])));
    p.push(p[7]);
    assert_eq!(
        split_eyes(&p, median_spacing(&p), 3.0).unwrap_err(),
        ReconstructError::Duplicate {
            first: 7,
            second: p.len() - 1
        }
    );
}

#[test]
fn degenerate_centres_are_refused_with_the_reason() {
    let o = ReconstructOptions::DEFAULT;
    let line: Vec<DVec3> = (0..10).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
    let axes = vec![DVec3::Z; 10];
    assert_eq!(
        triangulate_eye(&line, &axes, 1.0, &o).unwrap_err(),
        ReconstructError::Collinear
    );
    assert_eq!(
        triangulate_eye(&line[..2], &axes[..2], 1.0, &o).unwrap_err(),
        ReconstructError::TooFew { count: 2 }
    );
    let (mut p, mut a) = cap(500, 0.8, DVec3::ZERO);
    p.push(DVec3::new(0.0, 0.0, 3.0));
    a.push(DVec3::Z);
    let err = triangulate_eye(&p, &a, median_spacing(&p), &o).unwrap_err();
    assert!(
        matches!(err, ReconstructError::Sparse { lens, .. } if lens == p.len() - 1),
        "{err}"
    );
}

#[test]
fn eye_stats_read_the_spacing_and_the_angle_between_neighbouring_axes() {
    let (p, a) = cap(2000, 1.0, DVec3::ZERO);
    let t = triangulate_eye(&p, &a, median_spacing(&p), &ReconstructOptions::DEFAULT).unwrap();
    let s = eye_stats(&p, &a, &t);
    // On the unit sphere with radial axes the angle between neighbouring axes is their distance.
    let ring = s.facet_diameter[1];
    assert!(
        (s.delta_phi_degrees.to_radians() - ring).abs() < 0.05 * ring,
        "{s:?}"
    );
    assert!(s.spacing <= ring && s.spacing > 0.8 * ring, "{s:?}");
    assert!(
        s.facet_diameter[0] <= s.facet_diameter[1] && s.facet_diameter[1] <= s.facet_diameter[2]
    );
}
