//! The lens-file readers (CSV and CompoundRay `.eye`) and the mesh-free rebuild on arbitrary bytes:
//! lenses or an error, never a panic or a hang. The first byte picks the format.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|bytes: &[u8]| {
    let Some((&pick, text)) = bytes.split_first() else {
        return;
    };
    let path = Path::new(if pick % 2 == 0 { "fuzz.eye" } else { "fuzz.csv" });
    let Ok(lenses) = placement::parse_lenses(path, text) else {
        return;
    };
    assert!(!lenses.is_empty(), "an accepted file has lenses");
    // The rebuild on whatever came in: eyes split, each triangulated or refused.
    let positions: Vec<_> = lenses.iter().map(|l| l.position).collect();
    if positions.len() > 2000 {
        return;
    }
    let spacing = placement::median_spacing(&positions);
    let options = placement::ReconstructOptions::DEFAULT;
    if let Ok(eyes) = placement::split_eyes(&positions, spacing, options.link) {
        for eye in eyes {
            let p: Vec<_> = eye.iter().map(|&i| positions[i]).collect();
            let a: Vec<_> = eye
                .iter()
                .map(|&i| lenses[i].axis.unwrap_or(glam::DVec3::Z))
                .collect();
            if let Ok(t) = placement::triangulate_eye(&p, &a, placement::median_spacing(&p), &options) {
                assert!(t.iter().flatten().all(|&v| (v as usize) < p.len()));
            }
        }
    }
});
