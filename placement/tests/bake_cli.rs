//! The `bake` command line: what a user sees for good and bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets")
}

fn bake(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bake"))
        .args(args)
        .output()
        .expect("the bake binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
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
    assert_eq!(layout.lenses.len(), 800);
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
    assert_eq!(text.lines().next(), Some("id,x,y,z,nx,ny,nz,r"));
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
        (dir.path().join("missing.obj"), "cannot read"),
    ];
    for (mesh, what) in cases {
        let out_path = dir.path().join("out.lens");
        let out = bake(&[
            mesh.to_str().unwrap(),
            "-o",
            out_path.to_str().unwrap(),
            "--count",
            "10",
        ]);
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
    assert_eq!(a.lenses.len(), b.lenses.len());
    for i in 0..a.lenses.len() {
        assert!(
            a.world_center(i).distance(b.world_center(i)) < 1e-6,
            "lens {i} lands where it was exported"
        );
        let (x, y) = (
            glam::Vec3::from(a.lenses[i].axis),
            glam::Vec3::from(b.lenses[i].axis),
        );
        assert!(x.dot(y) > 0.99999, "lens {i} keeps its axis");
    }
    // The left eye sits at +y on the head: every lens of it must.
    assert!((0..a.lenses.len()).all(|i| a.world_center(i).y > 0.0));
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
        let finished = child.try_wait().unwrap().is_some();
        let _ = child.kill();
        let _ = child.wait();
        let now = std::fs::read(&out).unwrap();
        assert!(
            now == old || (finished && placement::LensLayout::from_bytes(&now, &out).is_ok()),
            "killed after {delay_ms} ms: the output is neither the old file nor a whole layout"
        );
    }
}
