//! Seam continuity, from the layouts: the lens spacing near UV seams and poles against the rest of
//! the surface, for the geometry-driven hex layout (the product) and the sphere centres the paper's
//! UV-grid baseline draws, on the same meshes at the same mean spacing (see `placement::seam_score`).

mod common;

use glam::DQuat;
use glam::DVec3;
use placement::{
    bake_mesh, procedural, seam_score, BakeOptions, LensLayout, SeamScore, UvFeatures,
};
use renderer::{
    image_seam_score, pixels_per_spacing, Camera, ImageFeatures, ImageSeamOptions, SeamView,
};

/// Lenses per seam mesh.
const LENSES: usize = 2500;
/// Image size of the image-space seam views: lenses about 16 pixels across.
const IMAGE: u32 = 512;
/// The most a hashed layout's seam score may be over its score away from seams. A seam shows as
/// x2.5-9 (the UV grid's, below); at 2,500 lenses the handful of 5-7 defects a band or a view
/// holds moves the hashed ratio by about 0.3 from bake to bake (x0.71-1.28 measured over the
/// Lloyd and the L-BFGS relaxations of the same meshes), so 1.5 separates the two. Only high is a
/// defect: spacing more even near a seam than away is where the grown lattice started.
const HASHED_RATIO: f64 = 1.5;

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
    let features = UvFeatures::of(layout.mesh(), layout.origin());
    assert!(
        !features.seams.is_empty() || !features.distorted.is_empty(),
        "a seam mesh has UV features"
    );
    let a = layout.bake_params().spacing;
    let band = 2.0 * a;
    let lenses: Vec<DVec3> = (0..layout.lenses().len())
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
        if hashed.ratio() > HASHED_RATIO {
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
    assert_ne!(clean.mesh().uvs, scrambled.mesh().uvs);
    let (gpu, hashed) = common::gpu();
    let camera = Camera::framing(&clean, 30.0);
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

/// The camera `dir` from the layout's lens centroid, as far as [`Camera::framing`] would put it.
fn camera_toward(layout: &LensLayout, dir: DVec3) -> Camera {
    let framed = Camera::framing(layout, 30.0);
    Camera::toward(framed.at, dir, framed.from.distance(framed.at), 30.0)
}

/// `camera` turned by `degrees` about `axis` through the point it looks at.
fn turned(camera: &Camera, axis: DVec3, degrees: f64) -> Camera {
    let q = DQuat::from_axis_angle(axis.normalize(), degrees.to_radians());
    Camera {
        from: camera.at + q * (camera.from - camera.at),
        up: q * camera.up,
        ..*camera
    }
}

/// The views of each seam mesh: one straight at its seam or pole, and its control, turned about
/// the eye to where the surface has no seam.
fn seam_views(name: &str, layout: &LensLayout) -> Vec<(&'static str, Camera, Camera)> {
    let features = UvFeatures::of(layout.mesh(), layout.origin());
    let seam_middle = features
        .seams
        .iter()
        .map(|(a, b)| 0.5 * (*a + *b))
        .sum::<DVec3>()
        / features.seams.len() as f64;
    let centroid = Camera::framing(layout, 30.0).at;
    let at_seam = camera_toward(layout, seam_middle - centroid);
    match name {
        // The longitude seam faces +x; a quarter turn about z puts it on the limb. Seen from the
        // pole, the control looks at the equator a quarter turn away from the seam.
        "uv sphere" => {
            let at_pole = camera_toward(layout, DVec3::Z);
            vec![
                ("longitude seam", at_seam, turned(&at_seam, DVec3::Z, 90.0)),
                ("pole", at_pole, turned(&at_pole, DVec3::X, 90.0)),
            ]
        }
        // Seams along x = 0 and y = 0 meet at the pole: an eighth of a turn puts the image band on
        // the diagonals between them.
        "ellipsoid cap" => vec![("cross of seams", at_seam, turned(&at_seam, DVec3::Z, 45.0))],
        // One seam from the eye's pole to its rim: half a turn about the eye's axis.
        _ => {
            let axis = Camera::framing(layout, 30.0).from - centroid;
            vec![("seam", at_seam, turned(&at_seam, axis, 180.0))]
        }
    }
}

#[test]
fn in_the_image_the_hashed_pattern_has_no_seams_and_the_uv_grid_has_them() {
    let (gpu, hashed) = common::gpu();
    let uv_grid = renderer::UvGridRenderer::new(gpu);
    let options = ImageSeamOptions::DEFAULT;
    let (optics, quality) = (renderer::Optics::DEFAULT, renderer::Quality::DEFAULT);
    let mut failures = Vec::new();
    for (name, layout) in seam_layouts() {
        let views = seam_views(name, &layout);
        let render = |camera: &Camera| {
            let h = hashed
                .render(gpu, &layout, name, camera, &optics, &quality, IMAGE, IMAGE)
                .unwrap();
            let u = uv_grid
                .render(
                    gpu, &layout, name, camera, &optics, &quality, None, IMAGE, IMAGE,
                )
                .unwrap();
            (h, u)
        };
        let frames: Vec<_> = views
            .iter()
            .map(|(_, at, control)| {
                let features = ImageFeatures::of(&layout, at, IMAGE, IMAGE);
                assert!(!features.is_empty(), "{name}: the view shows its seam");
                (
                    render(at),
                    render(control),
                    (features, ImageFeatures::of(&layout, control, IMAGE, IMAGE)),
                    pixels_per_spacing(&layout, at, IMAGE),
                )
            })
            .collect();
        let score = |hashed: bool, which: &[usize]| {
            let pairs: Vec<SeamView> = which
                .iter()
                .map(|&k| {
                    let ((h, u), (hc, uc), (features, control_features), spacing) = &frames[k];
                    let (at_seam, control) = if hashed { (h, hc) } else { (u, uc) };
                    SeamView {
                        at_seam,
                        features,
                        control,
                        control_features,
                        spacing: *spacing,
                    }
                })
                .collect();
            image_seam_score(&pairs, &options)
        };
        for (k, (view, _, _)) in views.iter().enumerate() {
            let (h, u) = (score(true, &[k]), score(false, &[k]));
            eprintln!(
                "{name}, {view}: hashed near {:.3} control {:.3} (x{:.2}, {}/{} facets); uv-grid near {:.3} control {:.3} (x{:.2}, {}/{})",
                h.near, h.away, h.ratio(), h.near_count, h.away_count,
                u.near, u.away, u.ratio(), u.near_count, u.away_count
            );
        }
        let all: Vec<usize> = (0..views.len()).collect();
        let (h, u) = (score(true, &all), score(false, &all));
        eprintln!(
            "{name}: hashed x{:.2}, uv-grid x{:.2}",
            h.ratio(),
            u.ratio()
        );
        if h.ratio() > HASHED_RATIO {
            failures.push(format!(
                "{name}: hashed image seam score x{:.2} its control",
                h.ratio()
            ));
        }
        if u.ratio() < 2.0 {
            failures.push(format!(
                "{name}: uv-grid image seam score only x{:.2} its control",
                u.ratio()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
