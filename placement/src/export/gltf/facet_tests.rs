//! The facet-lens export's solids (closed, holding the model's glass, cones to their floor and
//! apart) and the document that carries them.

use super::tests::{chunks, floats, layout};
use super::*;
use crate::surface::TriangleRays;
use glam::{DVec2, DVec3, Vec3};

/// Two meshes as one (a cone's glass top and its pigment walls and floor).
fn joined(a: &shapes::Shape, b: &shapes::Shape) -> shapes::Shape {
    let offset = a.positions.len() as u32;
    shapes::Shape {
        positions: [a.positions.clone(), b.positions.clone()].concat(),
        normals: [a.normals.clone(), b.normals.clone()].concat(),
        triangles: (a.triangles.iter().copied())
            .chain(b.triangles.iter().map(|t| t.map(|i| i + offset)))
            .collect(),
    }
}

/// The volume a closed triangle mesh encloses, by the divergence theorem about `origin`: the same
/// about any origin only when the mesh is closed, and positive when it faces outward.
fn enclosed_volume(shape: &shapes::Shape, origin: DVec3) -> f64 {
    shape
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| Vec3::from(shape.positions[i as usize]).as_dvec3() - origin);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

#[test]
fn facet_lenses_are_closed_solids_holding_the_models_glass() {
    let layout = layout(200);
    let model = FacetLens::DROSOPHILA;
    let solids = facet_solids(&layout, &model, 4);
    // The glass between the two surfaces over each facet, integrated on a fine polar grid (the
    // polygon is star-shaped about its centre).
    let facets = layout.facets();
    let expected: f64 = (0..layout.lenses.len())
        .map(|i| {
            let lens = &layout.lenses[i];
            let s = model.scaled(lens.spacing as f64, facets.ranges[i].reach as f64);
            let (r1, r2, t) = (s.outer_radius, s.inner_radius, s.thickness);
            let thick = |rho: f64| {
                let outer = -(r1 - (r1 * r1 - rho * rho).sqrt());
                let inner = if rho < r2 {
                    -t + r2 - (r2 * r2 - rho * rho).sqrt()
                } else {
                    outer
                };
                (outer - inner).max(0.0)
            };
            let poly: Vec<DVec2> = facets
                .polygon(i)
                .iter()
                .map(|p| DVec2::from(p.map(f64::from)))
                .collect();
            // Distance from the centre to the polygon's edge along direction `u`.
            let edge = |u: DVec2| {
                (0..poly.len())
                    .filter_map(|k| {
                        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                        let e = b - a;
                        let den = u.perp_dot(e);
                        let s = a.perp_dot(e) / den;
                        let w = a.perp_dot(u) / den;
                        (den.abs() > 1e-12 && s > 0.0 && (-1e-9..=1.0 + 1e-9).contains(&w))
                            .then_some(s)
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            let (angles, radii) = (720, 200);
            let mut v = 0.0;
            for a in 0..angles {
                let phi = std::f64::consts::TAU * (a as f64 + 0.5) / angles as f64;
                let reach = edge(DVec2::new(phi.cos(), phi.sin()));
                for r in 0..radii {
                    let rho = reach * (r as f64 + 0.5) / radii as f64;
                    v += thick(rho)
                        * rho
                        * (reach / radii as f64)
                        * (std::f64::consts::TAU / angles as f64);
                }
            }
            v
        })
        .sum();
    let at_origin = enclosed_volume(&solids.lenses, DVec3::ZERO);
    let elsewhere = enclosed_volume(&solids.lenses, DVec3::new(3.0, -2.0, 5.0));
    assert!(
        ((at_origin - elsewhere) / at_origin).abs() < 1e-4,
        "not closed: {at_origin} about the origin, {elsewhere} about another point"
    );
    // Flat triangles cut inside the curved surfaces: a little less glass than the model's,
    // converging as 1 / rings² (measured 97.5% at 4 rings, 99.4% at 8, 99.9% at 16).
    let short = |rings: u32| {
        1.0 - enclosed_volume(&facet_solids(&layout, &model, rings).lenses, DVec3::ZERO) / expected
    };
    let (at_4, at_16) = (1.0 - at_origin / expected, short(16));
    eprintln!("facet lens glass short of the model's by {at_4:.4} at 4 rings, {at_16:.5} at 16");
    assert!(
        (0.0..0.03).contains(&at_4) && at_16 > 0.0 && (at_4 / at_16 - 16.0).abs() < 2.0,
        "glass short by {at_4} at 4 rings and {at_16} at 16"
    );
    assert!(solids.thickness > 0.0 && solids.cone_depth > solids.thickness);
}

#[test]
fn cones_are_closed_and_reach_past_the_back_focal_plane() {
    let layout = layout(200);
    let model = FacetLens::DROSOPHILA;
    let solids = facet_solids(&layout, &model, 4);
    let cones = joined(&solids.cones, &solids.cone_walls);
    let at_origin = enclosed_volume(&cones, DVec3::ZERO);
    let elsewhere = enclosed_volume(&cones, DVec3::new(3.0, -2.0, 5.0));
    assert!(at_origin > 0.0, "cones face inward: {at_origin}");
    assert!(
        ((at_origin - elsewhere) / at_origin).abs() < 1e-4,
        "not closed: {at_origin} against {elsewhere}"
    );
    // Each cone's deepest points lie CONE_BELOW spacings past its lens's back focal plane, and
    // its top a film of air under the lens: lens by lens, each alone (its walls then follow its
    // own axis).
    for i in (0..layout.lenses.len()).step_by(17) {
        let mut alone = layout.clone();
        alone.lenses = vec![layout.lenses[i]];
        alone.facets.ranges = vec![layout.facets().ranges[i]];
        let solids = facet_solids(&alone, &model, 4);
        let cone = joined(&solids.cones, &solids.cone_walls);
        let lens = &layout.lenses[i];
        let (centre, axis) = (
            Vec3::from(lens.center).as_dvec3(),
            Vec3::from(lens.axis).as_dvec3(),
        );
        let s = model.scaled(lens.spacing as f64, layout.facets().ranges[i].reach as f64);
        let depths: Vec<f64> = cone
            .positions
            .iter()
            .map(|p| -(Vec3::from(*p).as_dvec3() - centre).dot(axis))
            .collect();
        let deepest = depths.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let shallowest = depths.iter().copied().fold(f64::INFINITY, f64::min);
        let spacing = lens.spacing as f64;
        let floor = s.rhabdom_depth + facet_solids::CONE_BELOW * spacing;
        assert!(
            (deepest - floor).abs() < 1e-5 * floor,
            "lens {i}'s cone reaches {deepest} behind its centre, not {floor}"
        );
        // The shallowest point is at a facet corner, where the lens has no thickness: the gap
        // under the outer surface there, which lies below the apex.
        assert!(
            shallowest > facet_solids::CONE_GAP * spacing * 0.99 && shallowest < s.thickness,
            "lens {i}'s cone starts {shallowest} behind its centre"
        );
    }
}

#[test]
fn facet_lens_exports_hold_lens_and_cone_glass_and_rhabdoms_at_the_focal_plane() {
    let layout = layout(300);
    let model = FacetLens::DROSOPHILA;
    for instancing in [Instancing::Gpu, Instancing::Nodes] {
        let options = GltfOptions {
            facet_lens: Some(model),
            instancing,
            ..GltfOptions::DEFAULT
        };
        let glb = gltf_eye(&layout, &options).unwrap();
        let (doc, bin) = chunks(&glb);
        let extras = &doc["scenes"][0]["extras"]["compound_eye"];
        assert_eq!(extras["lens_model"], "facet");
        assert_eq!(extras["facet_lens"]["name"], "drosophila");
        let with_facets = (layout.facets().ranges.iter())
            .filter(|r| r.count >= 3)
            .count();
        assert_eq!(extras["facet_lens"]["lenses"], with_facets);
        let material = |name: &str| {
            doc["materials"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["name"] == name)
                .unwrap_or_else(|| panic!("no material {name}"))
                .clone()
        };
        assert_eq!(
            material("facet lens glass")["extensions"]["KHR_materials_ior"]["ior"],
            1.45
        );
        assert_eq!(
            material("crystalline cone")["extensions"]["KHR_materials_ior"]["ior"],
            1.34
        );
        let names: Vec<&str> = doc["meshes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["name"].as_str().unwrap())
            .collect();
        assert!(names.contains(&"facet lenses") && names.contains(&"crystalline cones"));
        assert!(!names.contains(&"lens sphere"), "{names:?}");
        // The rhabdoms at each lens's back focal plane (lifted clear of the shell a little).
        let nodes = doc["nodes"].as_array().unwrap();
        let translations: Vec<[f32; 3]> = match instancing {
            Instancing::Gpu => {
                let node = nodes.iter().find(|n| n["name"] == "rhabdoms").unwrap();
                let attributes = &node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
                floats(&doc, bin, &attributes["TRANSLATION"])
            }
            Instancing::Nodes => (0..layout.lenses.len())
                .map(|i| {
                    let node = nodes
                        .iter()
                        .find(|n| n["name"] == format!("rhabdom {i}"))
                        .unwrap();
                    let t = node["translation"].as_array().unwrap();
                    [0, 1, 2].map(|k| t[k].as_f64().unwrap() as f32)
                })
                .collect(),
        };
        assert_eq!(translations.len(), layout.lenses.len());
        for (i, (lens, t)) in layout.lenses.iter().zip(&translations).enumerate() {
            let s = model.scaled(lens.spacing as f64, layout.facets().ranges[i].reach as f64);
            let axis = Vec3::from(lens.axis).as_dvec3();
            let behind = (Vec3::from(lens.center).as_dvec3() - Vec3::from(*t).as_dvec3()).dot(axis);
            assert!(
                behind <= s.rhabdom_depth + 1e-6
                    && behind > s.rhabdom_depth - 0.05 * lens.radius as f64,
                "rhabdom {i} {behind} behind its lens, its focal plane {}",
                s.rhabdom_depth
            );
        }
    }
}

#[test]
fn a_facet_lens_export_needs_facets() {
    let mut layout = layout(20);
    layout.facets = Default::default();
    let options = GltfOptions {
        facet_lens: Some(FacetLens::DROSOPHILA),
        ..GltfOptions::DEFAULT
    };
    assert_eq!(gltf_eye(&layout, &options), Err(GltfError::NoFacets));
}

/// How many of the closed, outward-facing meshes of `rays` contain `p`: the exits minus the
/// entries along a ray from it.
fn containing(rays: &TriangleRays, points: &[DVec3], triangles: &[[u32; 3]], p: DVec3) -> i32 {
    let dir = DVec3::new(0.3, 0.5, 0.81).normalize();
    let (mut t, mut winding) = (0.0, 0);
    // Stepped past each hit by more than f32 resolves (the rays are f32).
    for _ in 0..10_000 {
        let Some((hit, k)) = rays.first_hit(p, dir, t, f64::INFINITY) else {
            return winding;
        };
        let [a, b, c] = triangles[k as usize].map(|i| points[i as usize]);
        winding += if (b - a).cross(c - a).dot(dir) > 0.0 {
            1
        } else {
            -1
        };
        t = hit + 1e-5;
    }
    panic!("a ray from {p} crossed 10,000 triangles")
}

/// Of points down each lens's column and out toward its neighbours' (`depths`, in spacings
/// behind the centre), how many lie in one of `shape`'s solids and how many in two or more.
fn overlaps(layout: &LensLayout, shape: &shapes::Shape, depths: (f64, f64)) -> (usize, usize) {
    let points: Vec<DVec3> = shape
        .positions
        .iter()
        .map(|p| Vec3::from(*p).as_dvec3())
        .collect();
    let rays = TriangleRays::new(&points, &shape.triangles);
    let (mut inside, mut overlapping) = (0, 0);
    for (i, lens) in layout.lenses.iter().enumerate() {
        let (centre, axis) = (
            Vec3::from(lens.center).as_dvec3(),
            Vec3::from(lens.axis).as_dvec3(),
        );
        let (u, v) = axis.any_orthonormal_pair();
        let spacing = lens.spacing as f64;
        for k in 0..24 {
            let a = std::f64::consts::TAU * (k as f64 * 0.618 + i as f64 * 0.1);
            let lateral = spacing * (0.3 + 0.4 * ((k * 7 % 24) as f64 / 24.0));
            let depth = spacing * (depths.0 + (depths.1 - depths.0) * ((k * 5 % 24) as f64 / 24.0));
            let p = centre - axis * depth + (u * a.cos() + v * a.sin()) * lateral;
            match containing(&rays, &points, &shape.triangles, p) {
                0 => {}
                1 => inside += 1,
                _ => overlapping += 1,
            }
        }
    }
    (inside, overlapping)
}

#[test]
fn neighbouring_cones_do_not_overlap_and_lenses_barely() {
    // Each facet lies in its own lens's tangent plane, so neighbouring facets cross a little in
    // space: glass overlapping glass refracts wrongly in a path tracer, a film of air between
    // near-parallel walls changes no direction. Measured on 800 lenses: cones 2 points of 15,466
    // in two (1,384 with walls not pulled in, 12,708 along each lens's own axis on 3,000 lenses
    // against 2,618 steered); lenses, bounded by their facets as the renderers bound them, 70 of
    // 9,298, slivers at the shared edges.
    let layout = layout(800);
    let solids = facet_solids(&layout, &FacetLens::DROSOPHILA, 4);
    let cones = joined(&solids.cones, &solids.cone_walls);
    let (inside, overlapping) = overlaps(&layout, &cones, (0.8, 2.3));
    eprintln!("cones: {inside} points in one, {overlapping} in two or more");
    assert!(
        inside > 10_000 && overlapping * 1000 <= inside,
        "cones: {overlapping} points in two or more, against {inside} in one"
    );
    let (inside, overlapping) = overlaps(&layout, &solids.lenses, (0.02, 0.32));
    eprintln!("lenses: {inside} points in one, {overlapping} in two or more");
    assert!(
        inside > 5_000 && overlapping * 100 <= inside,
        "lenses: {overlapping} points in two or more, against {inside} in one"
    );
}
