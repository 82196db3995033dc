//! The `bake` command line: what a user sees for good and bad input.

mod common;

use common::{assets, bake, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Bakes `count` lenses on `mesh` into `out`.
fn bake_count(mesh: &Path, out: &Path, count: &str) -> Output {
    bake(&[
        mesh.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--count",
        count,
    ])
}

/// Asserts a one-line `error:` naming `file` and containing `what`, exit code 2, no panic.
fn assert_input_error(out: &Output, file: &str, what: &str) {
    let text = stderr(out);
    let errors: Vec<&str> = text.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit code for bad input; stderr: {text}"
    );
    assert_eq!(errors.len(), 1, "exactly one error line: {text}");
    assert!(
        errors[0].contains(file) && errors[0].contains(what),
        "error should name {file} and say '{what}': {text}"
    );
    assert!(!text.contains("panicked"), "{text}");
}

#[test]
fn bakes_a_layout_with_report_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let (out_path, report, csv) = (
        dir.path().join("eye.lens"),
        dir.path().join("eye.json"),
        dir.path().join("eye.csv"),
    );
    let mesh = assets().join("hemisphere.obj");
    let out = bake(&[
        mesh.to_str().unwrap(),
        "-o",
        out_path.to_str().unwrap(),
        "--count",
        "800",
        "--report",
        report.to_str().unwrap(),
        "--export-csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let layout = placement::LensLayout::read(&out_path).unwrap();
    assert_eq!(layout.lenses().len(), 800);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for key in [
        "lenses", "spacing", "rho", "nn_cv", "coverage", "valence6", "seconds", "method", "seed",
    ] {
        assert!(json.get(key).is_some(), "report key {key}");
    }
    assert_eq!(json["lenses"], 800);
    assert_eq!(json["method"], "hex");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().next(),
        Some("id,x,y,z,nx,ny,nz,r,spacing,ox,oy,oz,mirror")
    );
    assert_eq!(text.lines().count(), 801);
    assert!(stderr(&out).contains("rho"), "a human summary on stderr");
}

#[test]
fn help_explains_the_methods() {
    let out = bake(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for word in [
        "--method",
        "poisson",
        "hex",
        "import",
        "--count",
        "--spacing",
        "--select",
        "--cover",
        "--report",
        "Examples",
    ] {
        assert!(text.contains(word), "--help mentions {word}");
    }
}

#[test]
fn bad_meshes_get_one_line_errors_and_leave_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let cases: Vec<(PathBuf, &str)> = vec![
        (write("empty.obj", b""), "no faces"),
        (
            write("garbled.obj", b"v 1 2 3\nf 1 2 zz\n"),
            "not a valid OBJ",
        ),
        (
            write("nan.obj", b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"),
            "non-finite",
        ),
        (
            write("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
            "zero area",
        ),
        (
            write("garbled.glb", b"glTF\x02\x00\x00\x00garbage"),
            "not a valid glTF",
        ),
        (
            write(
                "short.stl",
                b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n",
            ),
            "not a valid STL",
        ),
        (
            write("inf.obj", b"v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"),
            "non-finite",
        ),
        (
            // Cut off mid-vertex, as a writer that died would leave it.
            write("truncated.obj", &{
                let mut text = dome_obj(&[]);
                let cut = text
                    .windows(3)
                    .enumerate()
                    .filter(|(_, w)| w == b"\nv ")
                    .nth(9)
                    .unwrap()
                    .0;
                text.truncate(cut + 5);
                text
            }),
            "not a valid OBJ",
        ),
        (
            write("truncated.glb", &{
                let glb = std::fs::read(assets().join("insect_head.glb")).unwrap();
                glb[..glb.len() / 2].to_vec()
            }),
            "not a valid glTF",
        ),
        (
            write(
                "dangling.gltf",
                br#"{"asset":{"version":"2.0"},"buffers":[{"uri":"nowhere.bin","byteLength":36}]}"#,
            ),
            "not a valid glTF file: nowhere.bin, which it refers to, cannot be read",
        ),
        (dir.path().join("missing.obj"), "cannot read"),
    ];
    for (mesh, what) in cases {
        let out_path = dir.path().join("out.lens");
        let out = bake_count(&mesh, &out_path, "10");
        assert_input_error(&out, mesh.file_name().unwrap().to_str().unwrap(), what);
        assert!(!out_path.exists(), "no output for {}", mesh.display());
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(
        leftovers.is_empty(),
        "no temporary files left: {leftovers:?}"
    );
}

/// A 6 × 6 quad dome (z up, wound outward) as OBJ text, with `extra` faces (1-based corners)
/// appended; vertex normals are given as `vn` lines when `normals` is set.
fn dome_obj_with(extra: &[[usize; 3]], normals: Option<&str>) -> Vec<u8> {
    let n = 6;
    let mut text = String::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f64 / n as f64 - 0.5, j as f64 / n as f64 - 0.5);
            text += &format!("v {x} {y} {}\n", 0.5 - 0.4 * (x * x + y * y));
            if let Some(vn) = normals {
                text += &format!("vn {vn}\n");
            }
        }
    }
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i + 1;
            faces.push([a, a + 1, a + n + 2]);
            faces.push([a, a + n + 2, a + n + 1]);
        }
    }
    faces.extend_from_slice(extra);
    for f in faces {
        text += &match normals {
            Some(_) => format!("f {0}//{0} {1}//{1} {2}//{2}\n", f[0], f[1], f[2]),
            None => format!("f {} {} {}\n", f[0], f[1], f[2]),
        };
    }
    text.into_bytes()
}

fn dome_obj(extra: &[[usize; 3]]) -> Vec<u8> {
    dome_obj_with(extra, None)
}

#[test]
fn broken_meshes_are_repaired_each_repair_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let inward = String::from_utf8(dome_obj(&[]))
        .unwrap()
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(f) => {
                let c: Vec<&str> = f.split(' ').collect();
                format!("f {} {} {}\n", c[0], c[2], c[1])
            }
            None => format!("{l}\n"),
        })
        .collect::<String>();
    // A fin standing on a diagonal inside the dome: three faces on one edge.
    let mut fin = String::from_utf8(dome_obj(&[[1, 9, 50]])).unwrap();
    fin = fin.replacen("f ", "v 0 -0.5 1\nf ", 1);
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("clean.obj", dome_obj(&[]), ""),
        (
            "zero_area.obj",
            dome_obj(&[[1, 1, 2], [2, 3, 3]]),
            "dropped 2 zero-area face(s)",
        ),
        (
            "duplicate.obj",
            dome_obj(&[[1, 2, 9], [9, 2, 1]]),
            "dropped 2 duplicate face(s)",
        ),
        (
            "inward.obj",
            inward.into_bytes(),
            "wound inward; flipped them",
        ),
        ("fin.obj", fin.into_bytes(), "1 non-manifold edge(s)"),
        (
            "bad_normals.obj",
            dome_obj_with(&[], Some("nan 0 1")),
            "49 invalid normal(s) in the file replaced",
        ),
    ];
    for (name, bytes, warning) in cases {
        let mesh = dir.path().join(name);
        std::fs::write(&mesh, bytes).unwrap();
        let out_path = dir.path().join("out.lens");
        let out = bake_count(&mesh, &out_path, "20");
        let text = stderr(&out);
        assert_eq!(out.status.code(), Some(0), "{name}: {text}");
        let warnings: Vec<&str> = text.lines().filter(|l| l.starts_with("warning:")).collect();
        if warning.is_empty() {
            assert!(warnings.is_empty(), "{name}: no repair needed: {text}");
        } else {
            assert_eq!(warnings.len(), 1, "{name}: one repair: {text}");
            assert!(
                warnings[0].contains(name) && warnings[0].contains(warning),
                "{name}: the warning names the file and says '{warning}': {text}"
            );
        }
        assert!(out_path.exists(), "{name}: baked");
    }
}

#[test]
fn bad_options_get_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("out.lens");
    let out_str = out_path.to_str().unwrap();
    let head = assets().join("insect_head.glb");
    let head = head.to_str().unwrap();
    let hemi = assets().join("hemisphere.obj");
    let hemi = hemi.to_str().unwrap();
    let out = bake(&[head, "-o", out_str, "--select", "antenna"]);
    assert_input_error(
        &out,
        "insect_head.glb",
        "no object, group or material named 'antenna' (the mesh has: head, left_eye, right_eye)",
    );
    assert_input_error(
        &bake(&[hemi, "-o", out_str, "--count", "0"]),
        "hemisphere.obj",
        "at least 1",
    );
    assert_input_error(
        &bake(&[hemi, "-o", out_str, "--count", "1000000000"]),
        "hemisphere.obj",
        "more than the limit",
    );
    assert_input_error(
        &bake(&[hemi, "-o", out_str, "--spacing=-1"]),
        "hemisphere.obj",
        "positive",
    );
    assert_input_error(
        &bake(&[hemi, "-o", out_str, "--radius", "0"]),
        "hemisphere.obj",
        "positive",
    );
    assert_input_error(
        &bake(&[hemi, "-o", "/nonexistent/dir/out.lens"]),
        "/nonexistent/dir/out.lens",
        "does not exist",
    );
    assert_input_error(
        &bake(&[hemi, "-o", dir.path().to_str().unwrap()]),
        dir.path().to_str().unwrap(),
        "is a directory",
    );
    assert!(!out_path.exists());
}

#[test]
fn a_failed_bake_leaves_an_existing_output_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("keep.lens");
    std::fs::write(&out_path, b"precious").unwrap();
    let bad = dir.path().join("bad.obj");
    std::fs::write(&bad, b"v 0 0 0\n").unwrap();
    let out = bake(&[bad.to_str().unwrap(), "-o", out_path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&out_path).unwrap(), b"precious");
}

#[test]
fn select_and_import_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let (first, csv, second) = (
        dir.path().join("a.lens"),
        dir.path().join("a.csv"),
        dir.path().join("b.lens"),
    );
    let head = assets().join("insect_head.glb");
    let out = bake(&[
        head.to_str().unwrap(),
        "--select",
        "left_eye",
        "-o",
        first.to_str().unwrap(),
        "--count",
        "300",
        "--export-csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = bake(&[
        head.to_str().unwrap(),
        "--select",
        "left_eye",
        "-o",
        second.to_str().unwrap(),
        "--method",
        "import",
        "--lenses",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (a, b) = (
        placement::LensLayout::read(&first).unwrap(),
        placement::LensLayout::read(&second).unwrap(),
    );
    assert_eq!(a.lenses().len(), b.lenses().len());
    for i in 0..a.lenses().len() {
        assert!(
            a.world_center(i).distance(b.world_center(i)) < 1e-6,
            "lens {i} lands where it was exported"
        );
        let (x, y) = (
            glam::Vec3::from(a.lenses()[i].axis),
            glam::Vec3::from(b.lenses()[i].axis),
        );
        assert!(x.dot(y) > 0.99999, "lens {i} keeps its axis");
    }
    // The left eye sits at +y on the head: every lens of it must.
    assert!((0..a.lenses().len()).all(|i| a.world_center(i).y > 0.0));
}

#[test]
fn killing_a_bake_at_any_moment_leaves_the_existing_output_whole() {
    // The layout is written to a temporary file and renamed into place: a bake killed mid-way
    // (here with SIGKILL at several moments) leaves the old file byte for byte.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eye.lens");
    let old = b"an existing layout the user cares about".to_vec();
    for delay_ms in [5u64, 50, 200, 600] {
        std::fs::write(&out, &old).unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_bake"))
            .args([
                assets().join("hemisphere.obj").to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--count",
                "20000",
            ])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        // Killed before the rename, the old file; after it (or finished), a whole layout. (Asking
        // whether it had finished before the kill raced: a bake that renamed its layout in
        // between failed CI once.)
        let now = std::fs::read(&out).unwrap();
        assert!(
            now == old || placement::LensLayout::from_bytes(&now, &out).is_ok(),
            "killed after {delay_ms} ms: the output is neither the old file nor a whole layout"
        );
    }
}
