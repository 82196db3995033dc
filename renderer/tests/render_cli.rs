//! The `render` command line.

use std::path::Path;
use std::process::{Command, Output};

fn render(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_render"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("render runs")
}

fn default_layout() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/default.lens")
        .display()
        .to_string()
}

#[test]
fn renders_the_default_eye_to_a_png_of_the_asked_size() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eye.png");
    let run = render(&[
        &default_layout(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "96x64",
    ]);
    assert!(
        run.status.success(),
        "needs a GPU adapter (llvmpipe will do): {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (96, 64));
}

#[test]
fn bad_layouts_and_options_get_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.lens");
    std::fs::write(&bad, b"CEYELENS\x01\x00\x00\x00garbage").unwrap();
    let out = dir.path().join("x.png");
    for (args, what) in [
        (
            vec![bad.to_str().unwrap(), "-o", out.to_str().unwrap()],
            "bad.lens",
        ),
        (
            vec!["/nonexistent.lens", "-o", out.to_str().unwrap()],
            "/nonexistent.lens",
        ),
    ] {
        let run = render(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        let errors: Vec<&str> = stderr
            .lines()
            .filter(|l| l.starts_with("error:") && !l.contains("XDG_RUNTIME_DIR"))
            .collect();
        assert_eq!(run.status.code(), Some(2), "{stderr}");
        assert_eq!(errors.len(), 1, "{stderr}");
        assert!(errors[0].contains(what), "{stderr}");
        assert!(!out.exists());
    }
    let run = render(&[
        &default_layout(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "0",
    ]);
    assert_eq!(run.status.code(), Some(2), "clap rejects a zero size");
    let run = render(&[
        &default_layout(),
        "-o",
        out.to_str().unwrap(),
        "--pigment",
        "2,0,0",
    ]);
    assert_eq!(run.status.code(), Some(2), "colours must lie in [0, 1]");
}
