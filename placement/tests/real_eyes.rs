//! Real eyes as the field records them: the eight bee `.eye` files (Taylor's µCT scans converted
//! by CompoundRay, CC BY 4.0; see assets/real/bees/SOURCE.md), baked with no mesh.

use placement::{bake_points, read_lenses, BakeOptions, EyeChoice, Units};
use std::path::PathBuf;

fn bee(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../assets/real/bees/{name}-real.eye"))
}

/// Lenses per eye, from the table in assets/real/bees/SOURCE.md.
const BEES: [(&str, usize); 8] = [
    ("AM_60185", 3187),
    ("AM_60186", 3250),
    ("BT_77966", 4300),
    ("BT_77967", 4827),
    ("BT_77970", 2873),
    ("BT_77971", 3239),
    ("BT_77973", 1889),
    ("BT_77974", 2105),
];

fn options(eye: EyeChoice) -> BakeOptions {
    BakeOptions {
        eye,
        ..BakeOptions::DEFAULT
    }
}

#[test]
fn every_bee_file_splits_into_two_eyes_that_each_bake_onto_a_disc_without_folds() {
    for (name, per_eye) in BEES {
        let path = bee(name);
        let read = read_lenses(&path).unwrap();
        assert_eq!(read.len(), 2 * per_eye, "{name}");
        for eye in [EyeChoice::Left, EyeChoice::Right] {
            let baked = bake_points(&path, &options(eye), &mut |_| {}).unwrap();
            let layout = &baked.layout;
            assert_eq!(layout.lenses().len(), per_eye, "{name} {eye:?}");
            assert_eq!(layout.units(), Units::Millimetre);
            let [report] = &baked.report.eyes[..] else {
                panic!("one eye reported: {:?}", baked.report.eyes)
            };
            assert_eq!(report.name, eye.name());
            let t = report.topology.unwrap();
            assert!(t.is_disc(), "{name} {eye:?}: {t:?}");
            assert_eq!(t.vertices, per_eye, "every lens centre is on the surface");
            // Neighbouring faces within 30°, but for one kink of 34° between two well-shaped faces on
            // BT_77967 (both eyes, mirrored): the depth noise of its centres, which no diagonal smooths.
            let limit = if name == "BT_77967" { 35.0 } else { 30.0 };
            assert!(t.max_fold_degrees < limit, "{name} {eye:?}: {t:?}");
            // Left is the eye at smaller x (CompoundRay's frame: +x is the animal's right).
            let mean_x = (0..layout.lenses().len())
                .map(|i| layout.world_center(i).x)
                .sum::<f64>()
                / per_eye as f64;
            assert_eq!(mean_x < 0.0, eye == EyeChoice::Left, "{name} {eye:?}");
            // The centres and axes are the file's, as given (f32 in the layout).
            for (i, l) in baked.imported.iter().enumerate() {
                let c = layout.world_center(i);
                assert!(c.distance(l.position) < 1e-6, "{name} lens {i}");
                let a = glam::Vec3::from(layout.lenses()[i].axis).as_dvec3();
                assert!(a.distance(l.axis.unwrap()) < 1e-6, "{name} lens {i}");
            }
            // Bees: facets about 25 µm apart, Δφ 1.3–1.9° (SOURCE.md's nearest-neighbour figures).
            let s = report.stats;
            assert!((0.024..0.027).contains(&s.spacing), "{name}: {s:?}");
            assert!((1.0..2.5).contains(&s.delta_phi_degrees), "{name}: {s:?}");
        }
    }
}

#[test]
fn a_file_of_two_eyes_asks_which_and_all_keeps_both_in_file_order() {
    let path = bee("BT_77973");
    let err = bake_points(&path, &BakeOptions::DEFAULT, &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            err,
            placement::BakeError::WhichEye {
                eyes: 2,
                wanted: EyeChoice::Only,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("holds 2 eyes"), "{err}");
    let baked = bake_points(&path, &options(EyeChoice::All), &mut |_| {}).unwrap();
    assert_eq!(baked.layout.lenses().len(), 2 * 1889);
    assert_eq!(baked.report.eyes.len(), 2);
    // The bumblebee files interleave their eyes; the layout keeps the file's order.
    let read = read_lenses(&path).unwrap();
    for (i, l) in read.iter().enumerate() {
        assert!(baked.layout.world_center(i).distance(l.position) < 1e-6);
    }
    for e in &baked.report.eyes {
        assert!(e.topology.unwrap().is_disc(), "{e:?}");
    }
}

/// Unit directions within `cap` radians of +z (a Fibonacci spiral: near-uniform).
fn directions(count: usize, cap: f64) -> Vec<glam::DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|i| {
            let z = 1.0 - (1.0 - cap.cos()) * (i as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            glam::DVec3::new(
                r * (golden * i as f64).cos(),
                r * (golden * i as f64).sin(),
                z,
            )
        })
        .collect()
}

fn directions_file(dir: &tempfile::TempDir, dirs: &[glam::DVec3]) -> PathBuf {
    let path = dir.path().join("axes.csv");
    let text: String = dirs
        .iter()
        .map(|d| format!("{},{},{}\n", d.x, d.y, d.z))
        .collect();
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn directions_land_where_the_normal_equals_them_and_uncovered_ones_are_refused() {
    let mesh = placement::procedural::hemisphere(1.0, 48, 96);
    let dir = tempfile::tempdir().unwrap();
    let dirs = directions(400, 1.2);
    let options = BakeOptions::DEFAULT.with_placement(placement::Placement::Directions(
        directions_file(&dir, &dirs),
    ));
    let baked = placement::bake_mesh(&mesh, &options, &mut |_| {}).unwrap();
    assert_eq!(baked.report.direction_max_degrees, Some(0.0));
    assert_eq!(baked.report.method, "directions");
    for (i, d) in dirs.iter().enumerate() {
        // On the unit sphere the point whose normal is d is d (to the mesh's faceting).
        let c = baked.layout.world_center(i);
        assert!(c.distance(*d) < 2e-3, "lens {i}: {c} for {d}");
        let a = glam::Vec3::from(baked.layout.lenses()[i].axis).as_dvec3();
        assert!(a.distance(*d) < 1e-6, "the axis is the direction");
    }
    let mut down = dirs.clone();
    down.push(-glam::DVec3::Z);
    down.push(glam::DVec3::new(0.0, 0.6, -0.8));
    let options = BakeOptions::DEFAULT.with_placement(placement::Placement::Directions(
        directions_file(&dir, &down),
    ));
    let err = placement::bake_mesh(&mesh, &options, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("2 of 402 directions are not covered") && err.contains("line 401"),
        "{err}"
    );
}

/// The Drosophila micro-CT eye (`LEye.stl`, a closed dome on its base) baked as it comes: the
/// outer side is kept by itself, so no lens looks into the head (the base faces −y, toward the
/// head's centre), while a bake of the whole mesh puts a share of its lenses there.
#[test]
fn a_micro_ct_eye_keeps_its_outer_side_by_itself() {
    let mesh = placement::Mesh::load(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/real/drosophila/LEye.stl"),
    )
    .unwrap();
    let options = BakeOptions {
        units: Some(Units::Metre),
        ..BakeOptions::DEFAULT.with_count(500)
    };
    let baked = placement::bake_mesh(&mesh, &options, &mut |_| {}).unwrap();
    let outer = baked
        .report
        .outer_side
        .expect("a closed mesh's outer side kept");
    assert!(outer.kept < outer.faces);
    assert!((0.5..0.65).contains(&outer.area_kept), "{outer:?}");
    assert!(baked
        .report
        .warnings()
        .iter()
        .any(|r| r.contains("kept its outer side")));
    assert_eq!(
        baked.report.packing.open_cells, 0,
        "no lens at the rim's fold"
    );
    let backward = |layout: &placement::LensLayout| {
        layout.lenses().iter().filter(|l| l.axis[1] < -0.8).count()
    };
    assert_eq!(backward(&baked.layout), 0);

    let whole = BakeOptions {
        outer_side: None,
        ..options
    };
    let baked = placement::bake_mesh(&mesh, &whole, &mut |_| {}).unwrap();
    assert!(baked.report.outer_side.is_none());
    assert!(backward(&baked.layout) > 50, "{}", backward(&baked.layout));
}

/// A map whose field of view is wider than the eye's normals reach: exact placement refuses it;
/// stretched placement lays it over the eye rim to rim, keeping the directions' order outward and
/// their axes as given, where the eye reaches a direction just where the normal equals it.
#[test]
fn a_map_wider_than_the_eye_is_stretched_over_it_rim_to_rim() {
    // A 50° dome on its base (closed: its outer side is kept), and directions out to 80°.
    let mesh = placement::procedural::capped_dome(1.0, 50.0, 40, 96);
    let dir = tempfile::tempdir().unwrap();
    let dirs = directions(300, 80f64.to_radians());
    let exact = BakeOptions::DEFAULT.with_placement(placement::Placement::Directions(
        directions_file(&dir, &dirs),
    ));
    let err = placement::bake_mesh(&mesh, &exact, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("directions are not covered"), "{err}");
    let stretched = BakeOptions {
        direction_map: placement::DirectionMap::Stretched,
        ..exact
    };
    let baked = placement::bake_mesh(&mesh, &stretched, &mut |_| {}).unwrap();
    let polar = |p: glam::DVec3| p.normalize().z.clamp(-1.0, 1.0).acos().to_degrees();
    let mut order: Vec<(f64, f64)> = Vec::new();
    for (i, d) in dirs.iter().enumerate() {
        let c = baked.layout.world_center(i);
        assert!(
            (c.length() - 1.0).abs() < 2e-3,
            "lens {i} off the dome: {c}"
        );
        assert!(polar(c) < 50.0, "lens {i} beyond the rim: {}°", polar(c));
        let a = glam::Vec3::from(baked.layout.lenses()[i].axis).as_dvec3();
        assert!(a.distance(*d) < 1e-6, "the axis is the direction");
        order.push((polar(*d), polar(c)));
    }
    // Outward order kept: the lens's angle grows with its direction's, 80° going to the rim; the
    // rim is read in 10° bins of azimuth, so neighbours in different bins may trade places by less
    // than half the lens spacing (here 4.5°).
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let worst = order
        .windows(2)
        .map(|w| w[0].1 - w[1].1)
        .fold(f64::MIN, f64::max);
    assert!(
        worst < 2.0,
        "order broken by {worst}°: {:?}",
        &order[order.len() - 10..]
    );
    let outermost = order.last().unwrap().1;
    assert!(
        (44.0..50.0).contains(&outermost),
        "outermost lens at {outermost}°"
    );
    assert!(
        baked.report.packing.nn_cv < 0.2,
        "{}",
        baked.report.packing.nn_cv
    );

    // Within the eye's reach nothing is stretched: on the hemisphere, each lens sits where the
    // normal is its direction.
    let hemisphere = placement::procedural::hemisphere(1.0, 48, 96);
    let inside = directions(200, 1.0);
    let options = BakeOptions {
        direction_map: placement::DirectionMap::Stretched,
        ..BakeOptions::DEFAULT.with_placement(placement::Placement::Directions(directions_file(
            &dir, &inside,
        )))
    };
    let baked = placement::bake_mesh(&hemisphere, &options, &mut |_| {}).unwrap();
    for (i, d) in inside.iter().enumerate() {
        let c = baked.layout.world_center(i);
        assert!(c.distance(*d) < 2e-3, "lens {i}: {c} for {d}");
    }
}

/// Buchner's Drosophila axes (left eye) on the Drosophila micro-CT eye: stretched, every axis
/// gets a lens on the eye's outer side, spread as the map is (no pile-ups).
#[test]
fn buchners_axes_land_on_the_micro_ct_eye() {
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/real/drosophila");
    let text = std::fs::read_to_string(assets.join("receptor_directions_buchner71.csv")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let left = dir.path().join("left.csv");
    std::fs::write(&left, text.lines().take(699).collect::<Vec<_>>().join("\n")).unwrap();
    let mesh = placement::Mesh::load(assets.join("LEye.stl")).unwrap();
    let options = BakeOptions {
        units: Some(Units::Metre),
        direction_map: placement::DirectionMap::Stretched,
        ..BakeOptions::DEFAULT.with_placement(placement::Placement::Directions(left))
    };
    let baked = placement::bake_mesh(&mesh, &options, &mut |_| {}).unwrap();
    let p = &baked.report.packing;
    assert_eq!(p.lenses, 699);
    assert!(p.nn_cv < 0.3 && p.coverage > 0.9, "{p:?}");
    assert!(baked.layout.lenses().iter().all(|l| l.axis[1] > -0.8));
    let median = baked.report.direction_median_degrees.unwrap();
    assert!(
        median < 20.0,
        "axes {median}° from the scan's normals at the median"
    );
}
