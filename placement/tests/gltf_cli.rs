//! `bake --export-gltf`: the exported eyes pass the Khronos glTF-Validator with no errors, in both
//! instancing modes, placed and imported, and a refused export writes nothing.

mod common;

use common::{assets, bake, stderr};
use std::path::Path;
use std::process::Command;

/// Runs the pinned Khronos validator (`tools/gltf-validator`) on `files`: one JSON report a file.
fn validate(files: &[&Path]) -> Vec<serde_json::Value> {
    let tool = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tools/gltf-validator");
    assert!(
        tool.join("node_modules/gltf-validator").is_dir(),
        "the Khronos glTF-Validator is not installed: run `npm ci --prefix tools/gltf-validator` \
         (.ci/run does; it needs Node.js and npm)"
    );
    let out = Command::new("node")
        .arg(tool.join("validate.mjs"))
        .args(files)
        .output()
        .expect("node runs (install Node.js; .ci/run does)");
    let reports: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON report a line"))
        .collect();
    assert_eq!(
        reports.len(),
        files.len(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    reports
}

#[test]
fn exported_eyes_pass_the_khronos_validator() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    let hemisphere = assets().join("hemisphere.obj");
    let bee = assets().join("real/bees/AM_60185-real.eye");
    let runs: [(&[&str], &str); 5] = [
        (
            &[hemisphere.to_str().unwrap(), "--count", "800"],
            "placed.glb",
        ),
        (
            &[
                hemisphere.to_str().unwrap(),
                "--count",
                "300",
                "--gltf-instances",
                "nodes",
            ],
            "nodes.glb",
        ),
        (
            &["--lenses", bee.to_str().unwrap(), "--eye", "left"],
            "bee.glb",
        ),
        // Facet lenses: one mesh of lenses and one of cones, the rhabdoms instanced or not.
        (
            &[
                hemisphere.to_str().unwrap(),
                "--count",
                "300",
                "--gltf-facet-lens",
                "drosophila",
            ],
            "facets.glb",
        ),
        (
            &[
                "--lenses",
                bee.to_str().unwrap(),
                "--eye",
                "left",
                "--gltf-facet-lens",
                "apis",
                "--gltf-instances",
                "nodes",
            ],
            "bee_facets.glb",
        ),
    ];
    for (args, glb) in runs {
        let layout = d(&glb.replace(".glb", ".lens"));
        let mut all = args.to_vec();
        let (out_path, glb_path) = (layout.to_str().unwrap().to_owned(), d(glb));
        all.extend(["-o", &out_path, "--export-gltf", glb_path.to_str().unwrap()]);
        let out = bake(&all);
        assert!(out.status.success(), "{glb}: {}", stderr(&out));
    }
    let files = [
        "placed.glb",
        "nodes.glb",
        "bee.glb",
        "facets.glb",
        "bee_facets.glb",
    ]
    .map(d);
    let reports = validate(&files.iter().map(|p| p.as_path()).collect::<Vec<_>>());
    for report in &reports {
        assert_eq!(report["errors"], 0, "{report}");
        assert_eq!(report["warnings"], 0, "{report}");
    }
    // The validator cannot check EXT_mesh_gpu_instancing (an info says so, and that the instance
    // accessors only it reads look unused; the unit tests check them): every other info is one
    // of those. The plain-node file it validates whole, with nothing to say.
    for report in [&reports[0], &reports[2]] {
        for info in report["info_messages"].as_array().unwrap() {
            let info = info.as_str().unwrap();
            assert!(
                info == "UNSUPPORTED_EXTENSION /extensionsUsed/3"
                    || info.starts_with("UNUSED_OBJECT /accessors/"),
                "{report}"
            );
        }
        assert_eq!(report["infos"], 6, "{report}");
    }
    // With facet lenses only the rhabdoms are instanced: the extension and their three accessors.
    for info in reports[3]["info_messages"].as_array().unwrap() {
        let info = info.as_str().unwrap();
        assert!(
            info == "UNSUPPORTED_EXTENSION /extensionsUsed/3"
                || info.starts_with("UNUSED_OBJECT /accessors/"),
            "{}",
            reports[3]
        );
    }
    assert_eq!(reports[3]["infos"], 4, "{}", reports[3]);
    for plain in [&reports[1], &reports[4]] {
        assert_eq!(plain["infos"], 0, "{plain}");
        assert_eq!(plain["hints"], 0, "{plain}");
    }
    let used = |i: usize| reports[i]["extensions"].to_string();
    assert!(
        used(0).contains("EXT_mesh_gpu_instancing"),
        "{}",
        reports[0]
    );
    assert!(
        !used(1).contains("EXT_mesh_gpu_instancing"),
        "{}",
        reports[1]
    );
    for ext in [
        "KHR_materials_transmission",
        "KHR_materials_ior",
        "KHR_materials_volume",
    ] {
        assert!(used(2).contains(ext), "{}", reports[2]);
    }
}

#[test]
fn an_export_that_cannot_be_written_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let layout = dir.path().join("eye.lens");
    let glb = dir.path().join("missing/eye.glb");
    let out = bake(&[
        assets().join("hemisphere.obj").to_str().unwrap(),
        "--count",
        "100",
        "-o",
        layout.to_str().unwrap(),
        "--export-gltf",
        glb.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let message = stderr(&out);
    assert!(
        message.contains("eye.glb") && message.lines().count() == 1,
        "{message}"
    );
    assert!(!layout.exists());
}
