//! Seam continuity, from the layouts: the lens spacing near UV seams and poles against the rest of
//! the surface, for the geometry-driven hex layout (the product) and the sphere centres the paper's
//! UV-grid baseline draws, on the same meshes at the same mean spacing (see `placement::seam_score`).

mod common;

use glam::DVec3;
use placement::{
    bake_mesh, procedural, seam_score, BakeOptions, LensLayout, SeamScore, UvFeatures,
};

/// Lenses per seam mesh.
const LENSES: usize = 2500;

/// The seam meshes, baked: the UV sphere (longitude seam and poles), the ellipsoid cap with its
/// UVs cut into four islands, the insect head's left eye (a cap: its seam and its pole).
fn seam_layouts() -> Vec<(&'static str, LensLayout)> {
    let options = BakeOptions::DEFAULT.with_count(LENSES);
    let bake = |mesh, options: &BakeOptions| bake_mesh(&mesh, options, &mut |_| {}).unwrap().layout;
    vec![
        (
            "uv sphere",
            bake(procedural::uv_sphere(1.0, 48, 96), &options),
        ),
        (
            "ellipsoid cap",
            bake(
                procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 64, 128),
                &options,
            ),
        ),
        (
            "insect head (left eye)",
            bake(
                procedural::insect_head(48, 96),
                &options.clone().with_select(Some("left_eye".into())),
            ),
        ),
    ]
}

/// (hashed, uv-grid) spacing scores of one layout, measured alike.
fn scores(layout: &LensLayout) -> (SeamScore, SeamScore) {
    let features = UvFeatures::of(&layout.mesh, layout.origin);
    assert!(
        !features.seams.is_empty() || !features.distorted.is_empty(),
        "a seam mesh has UV features"
    );
    let a = layout.bake.spacing;
    let band = 2.0 * a;
    let lenses: Vec<DVec3> = (0..layout.lenses.len())
        .map(|i| layout.world_center(i))
        .collect();
    let grid = renderer::uv_grid_centres(layout, None);
    assert!(!grid.is_empty());
    (
        seam_score(&lenses, a, &features, band),
        seam_score(&grid, a, &features, band),
    )
}

#[test]
fn the_hashed_layout_has_no_seams_and_the_uv_grid_has_them() {
    let mut failures = Vec::new();
    for (name, layout) in seam_layouts() {
        let (hashed, uv) = scores(&layout);
        eprintln!(
            "{name}: hashed near {:.3} away {:.3} (x{:.2}, {}/{} lenses); uv-grid near {:.3} away {:.3} (x{:.2}, {}/{} spheres)",
            hashed.near, hashed.away, hashed.ratio(), hashed.near_count, hashed.away_count,
            uv.near, uv.away, uv.ratio(), uv.near_count, uv.away_count
        );
        if !(0.8..=1.2).contains(&hashed.ratio()) {
            failures.push(format!(
                "{name}: hashed seam score x{:.2} its away score",
                hashed.ratio()
            ));
        }
        if uv.ratio() < 2.0 {
            failures.push(format!(
                "{name}: uv-grid seam score only x{:.2} its away score",
                uv.ratio()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn hashed_images_of_scrambled_uvs_equal_those_of_clean_uvs() {
    // The same mesh with every UV replaced by noise: the hashed renderer never reads UVs, so the
    // two images are the same pixels (the UV grid would be noise).
    let mesh = procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 32, 64);
    let mut noisy = mesh.clone();
    for (i, uv) in noisy.uvs.as_mut().unwrap().iter_mut().enumerate() {
        let h = (i as u32).wrapping_mul(2_654_435_761);
        *uv = [
            (h % 1000) as f32 / 1000.0,
            ((h >> 10) % 1000) as f32 / 1000.0,
        ];
    }
    let options = BakeOptions::DEFAULT.with_count(800);
    let bake = |m: &placement::Mesh| bake_mesh(m, &options, &mut |_| {}).unwrap().layout;
    let (clean, scrambled) = (bake(&mesh), bake(&noisy));
    assert_ne!(clean.mesh.uvs, scrambled.mesh.uvs);
    let (gpu, hashed) = common::gpu();
    let camera = renderer::Camera::framing(&clean, 30.0);
    let draw = |layout: &LensLayout| {
        hashed
            .render(
                gpu,
                layout,
                "cap",
                &camera,
                &renderer::Optics::DEFAULT,
                &renderer::Quality::DEFAULT,
                128,
                128,
            )
            .unwrap()
    };
    let (a, b) = (draw(&clean), draw(&scrambled));
    assert_eq!(a.rgba, b.rgba);
    assert_eq!(a.lens_ids, b.lens_ids);
}
