//! `bake --lenses` with and without a mesh: real eyes in, CompoundRay and CSV out, and what a user
//! sees for bad lens files.

mod common;

use common::{assets, bake, stderr};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_bee_eye_exports_back_to_its_own_lines() {
    let dir = tempfile::tempdir().unwrap();
    let source = assets().join("real/bees/BT_77974-real.eye");
    let text = std::fs::read_to_string(&source).unwrap();
    for (eye, sign) in [("left", -1.0), ("right", 1.0)] {
        let (lens, eye_out, report) = (
            dir.path().join(format!("{eye}.lens")),
            dir.path().join(format!("{eye}.eye")),
            dir.path().join(format!("{eye}.json")),
        );
        let out = bake(&[
            "--lenses",
            s(&source),
            "--eye",
            eye,
            "-o",
            s(&lens),
            "--export-eye",
            s(&eye_out),
            "--report",
            s(&report),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        // The eye's own lines of the file, in file order (the bumblebee files interleave the eyes).
        let expected: Vec<&str> = text
            .lines()
            .filter(|l| sign * l.split(' ').next().unwrap().parse::<f64>().unwrap() > 0.0)
            .collect();
        let written = std::fs::read_to_string(&eye_out).unwrap();
        assert_eq!(written.lines().collect::<Vec<_>>(), expected, "{eye}");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        let e = &json["eyes"][0];
        assert_eq!(e["eye"], eye);
        assert_eq!(e["lenses"], 2105);
        assert_eq!(e["surface"]["disc"], true);
        for key in ["spacing", "delta_phi_degrees", "facet_diameter"] {
            assert!(!e[key].is_null(), "report names {key}");
        }
    }
}

#[test]
fn a_placed_eye_exported_to_compound_ray_and_csv_imports_as_the_same_lenses() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let out = bake(&[
        s(&assets().join("hemisphere.obj")),
        "-o",
        s(&p("placed.lens")),
        "--count",
        "600",
        "--units",
        "mm",
        "--export-eye",
        s(&p("placed.eye")),
        "--export-csv",
        s(&p("placed.csv")),
        // Not the default, so that orientations come back only from the file's columns.
        "--equator",
        "1,0,0",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let placed = placement::LensLayout::read(&p("placed.lens")).unwrap();
    // CompoundRay's format exactly: 8 values, single spaces, no header.
    let eye = std::fs::read_to_string(p("placed.eye")).unwrap();
    assert_eq!(eye.lines().count(), 600);
    assert!(eye
        .lines()
        .all(|l| l.split(' ').count() == 8 && !l.contains("  ")));
    let first: Vec<f64> = eye
        .lines()
        .next()
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    // Acceptance d / f with d = 2 × 0.25 spacing and f = 1.518 r; focal offset f.
    let l0 = placed.lenses()[0];
    let f = 1.491 / (2.0 * 0.491) * l0.radius as f64;
    assert!(
        (first[6] - 0.5 * l0.spacing as f64 / f).abs() < 1e-6,
        "{first:?}"
    );
    assert!((first[7] - f).abs() < 1e-6, "{first:?}");
    for (file, extra) in [("placed.eye", None), ("placed.csv", Some("r"))] {
        let back = p(&format!("{file}.lens"));
        let out = bake(&["--lenses", s(&p(file)), "-o", s(&back)]);
        assert!(out.status.success(), "{file}: {}", stderr(&out));
        let back = placement::LensLayout::read(&back).unwrap();
        assert_eq!(back.lenses().len(), 600);
        for i in 0..600 {
            let (a, b) = (placed.world_center(i), back.world_center(i));
            assert!(
                a.distance(b) <= 1e-6 * a.length().max(1.0),
                "{file} lens {i}: {a} {b}"
            );
            let (x, y) = (placed.lenses()[i].axis, back.lenses()[i].axis);
            assert!(
                (0..3).all(|k| (x[k] - y[k]).abs() < 1e-6),
                "{file} lens {i}"
            );
            if extra.is_some() {
                assert_eq!(
                    placed.lenses()[i].radius,
                    back.lenses()[i].radius,
                    "{file} lens {i}"
                );
                // The rhabdomere pattern's orientation comes back from its columns.
                let (o, q) = (placed.orientations()[i], back.orientations()[i]);
                assert!(
                    (0..3).all(|k| (o.x[k] - q.x[k]).abs() < 1e-6) && o.mirror == q.mirror,
                    "{file} lens {i}: {o:?} {q:?}"
                );
            }
        }
    }
}

/// Asserts a one-line `error:` naming `file` (and `line N` where given) and saying `what`, exit
/// code 2, and no layout written.
fn assert_refused(dir: &Path, name: &str, text: &str, line: Option<usize>, what: &str) {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    let out_path = dir.join(format!("{name}.lens"));
    let out = bake(&["--lenses", s(&file), "-o", s(&out_path)]);
    let err = stderr(&out);
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(out.status.code(), Some(2), "{name}: {err}");
    assert_eq!(errors.len(), 1, "{name}: one error line: {err}");
    assert!(errors[0].contains(s(&file)), "{name} names the file: {err}");
    if let Some(line) = line {
        assert!(
            errors[0].contains(&format!("line {line}:")),
            "{name} names line {line}: {err}"
        );
    }
    assert!(errors[0].contains(what), "{name} says '{what}': {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out_path.exists(), "{name}: nothing written");
}

#[test]
fn bad_lens_files_are_refused_naming_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A clean patch to spoil: a 10 × 10 hexagonal lattice on a gentle dome, axes up.
    let patch: Vec<String> = (0..100)
        .map(|k| {
            let (i, j) = ((k % 10) as f64, (k / 10) as f64);
            let (x, y) = (i + 0.5 * (j as i64 % 2) as f64, j * 0.866);
            let z = -0.01 * ((x - 5.0).powi(2) + (y - 4.0).powi(2));
            format!("{x} {y} {z} 0 0 1 0.04 0.2")
        })
        .collect();
    let with = |k: usize, line: &str| {
        let mut p = patch.clone();
        p[k] = line.to_string();
        p.join("\n")
    };
    assert_refused(
        d,
        "columns.eye",
        &with(4, "1 2 3 0 0 1 0.04"),
        Some(5),
        "8 values",
    );
    assert_refused(
        d,
        "nan.eye",
        &with(6, "1 NaN 3 0 0 1 0.04 0.2"),
        Some(7),
        "'NaN' is not a finite number",
    );
    assert_refused(
        d,
        "axis.eye",
        &with(2, "9 9 0 0 0 0 0.04 0.2"),
        Some(3),
        "zero length",
    );
    let oriented = "x,y,z,nx,ny,nz,ox,oy,oz,mirror\n0,0,1,0,0,1,1,0,0,1\n0.1,0,1,0,0,1,1,0,0,0.5\n";
    assert_refused(d, "mirror.csv", oriented, Some(3), "it must be 1 or -1");
    let flat = "x,y,z,nx,ny,nz,ox,oy,oz\n0,0,1,0,0,1,0,0,0\n";
    assert_refused(
        d,
        "orientation.csv",
        flat,
        Some(2),
        "(ox,oy,oz) has zero length",
    );
    let dup = with(50, &patch[10]);
    assert_refused(
        d,
        "duplicate.eye",
        &dup,
        Some(51),
        "the same position as the one on line 11",
    );
    assert_refused(
        d,
        "two.eye",
        &patch[..2].join("\n"),
        None,
        "at least 3 lenses",
    );
    let line: Vec<String> = (0..10).map(|i| format!("{i} 0 0 0 0 1 0.04 0.2")).collect();
    assert_refused(d, "line.eye", &line.join("\n"), None, "collinear");
    assert_refused(
        d,
        "sparse.eye",
        &with(99, "30 30 0 0 0 1 0.04 0.2"),
        None,
        "file holds 2 eyes",
    );
    // The command line names the flag that chooses (the library does not).
    assert_refused(
        d,
        "sparse.eye",
        &with(99, "30 30 0 0 0 1 0.04 0.2"),
        None,
        "(--eye left|right|all)",
    );
    // Within 3 spacings of the patch (the same eye) but 2.5 from its nearest lens.
    let sparse = format!("{}\n-2.5 0 -0.6 0 0 1 0.04 0.2", patch.join("\n"));
    assert_refused(
        d,
        "sparse2.eye",
        &sparse,
        Some(101),
        "too sparse to triangulate",
    );
    assert_refused(
        d,
        "header.csv",
        "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,0,0,0,0\n",
        Some(3),
        "header names 6 columns",
    );
    assert_refused(
        d,
        "noaxis.csv",
        "0,0,0\n1,0,0\n0,1,0\n",
        Some(1),
        "needs every lens's axis",
    );
}
