//! The seam comparison figure: the ellipsoid cap (its UVs cut into four islands) rendered by the
//! hashed method and by the UV-grid baseline from the same camera at the same mean lens spacing,
//! the UV seams drawn in green, and each method's seam scores printed: the layout's spacing score
//! and the image's facet-jump score against a control view turned an eighth about the cap's axis
//! (as `tests/tests/seams.rs` takes them).
//!
//! `cargo run --release -p renderer --example seam_figure [-- OUT.png]` (default `assets/seams.png`)

use glam::{DQuat, DVec3, Vec3};
use placement::{bake_mesh, procedural, seam_score, uv_seam_edges, BakeOptions, UvFeatures};
use plotters::prelude::*;
use renderer::{
    image_seam_score, pixels_per_spacing, Camera, Gpu, HashedRenderer, ImageFeatures,
    ImageSeamOptions, Optics, Quality, SeamView, UvGridRenderer,
};

const SIZE: u32 = 420;
const TOP: u32 = 64;

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "assets/seams.png".into());
    let mesh = procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 64, 128);
    let layout = bake_mesh(&mesh, &BakeOptions::DEFAULT.with_count(2500), &mut |_| {})?.layout;
    let camera = Camera::framing(&layout, 30.0);
    let gpu = Gpu::new()?;
    let (optics, quality) = (Optics::DEFAULT, Quality::DEFAULT);
    let (hashed_renderer, uv_renderer) = (HashedRenderer::new(&gpu), UvGridRenderer::new(&gpu));
    let draw = |camera: &Camera| -> anyhow::Result<_> {
        Ok((
            hashed_renderer.render(&gpu, &layout, "cap", camera, &optics, &quality, SIZE, SIZE)?,
            uv_renderer.render(
                &gpu, &layout, "cap", camera, &optics, &quality, None, SIZE, SIZE,
            )?,
        ))
    };
    let (hashed, uv) = draw(&camera)?;
    // The control view: an eighth of a turn about the cap's axis, so that the image band of the
    // seams covers the seam-free diagonals.
    let turn = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4);
    let control = Camera {
        from: camera.at + turn * (camera.from - camera.at),
        up: turn * camera.up,
        ..camera
    };
    let (hashed_control, uv_control) = draw(&control)?;
    let (features, control_features) = (
        ImageFeatures::of(&layout, &camera, SIZE, SIZE),
        ImageFeatures::of(&layout, &control, SIZE, SIZE),
    );
    let image_score = |at_seam, control| {
        let view = SeamView {
            at_seam,
            features: &features,
            control,
            control_features: &control_features,
            spacing: pixels_per_spacing(&layout, &camera, SIZE),
        };
        image_seam_score(&[view], &ImageSeamOptions::DEFAULT)
    };
    let image_scores = [
        image_score(&hashed, &hashed_control),
        image_score(&uv, &uv_control),
    ];
    // The scores, as tests/tests/seams.rs takes them.
    let features = UvFeatures::of(layout.mesh(), layout.origin());
    let a = layout.bake_params().spacing;
    let lenses: Vec<DVec3> = (0..layout.lenses().len())
        .map(|i| layout.world_center(i))
        .collect();
    let scores = [
        seam_score(&lenses, a, &features, 2.0 * a),
        seam_score(
            &renderer::uv_grid_centres(&layout, None),
            a,
            &features,
            2.0 * a,
        ),
    ];

    let (w, h) = (2 * SIZE, SIZE + TOP);
    let mut canvas = vec![255u8; (w * h * 3) as usize];
    for (k, frame) in [&hashed, &uv].into_iter().enumerate() {
        for (i, px) in frame.rgba.chunks_exact(4).enumerate() {
            let (x, y) = (k as u32 * SIZE + i as u32 % SIZE, TOP + i as u32 / SIZE);
            let at = 3 * (y * w + x) as usize;
            canvas[at..at + 3].copy_from_slice(&px[..3]);
        }
    }
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
    )
    .map_err(|_| anyhow::anyhow!("the embedded font does not parse"))?;
    {
        let root = BitMapBackend::with_buffer(&mut canvas, (w, h)).into_drawing_area();
        let m = layout.mesh();
        let world = |i: u32| layout.origin() + Vec3::from(m.positions[i as usize]).as_dvec3();
        let green = RGBColor(60, 230, 60).stroke_width(2);
        for (a_i, b_i) in uv_seam_edges(m) {
            let (pa, pb) = (world(a_i), world(b_i));
            let normal = Vec3::from(m.normals[a_i as usize]).as_dvec3();
            if normal.dot(camera.from - pa) <= 0.0 {
                continue;
            }
            if let (Some(qa), Some(qb)) = (
                camera.project(pa, SIZE, SIZE),
                camera.project(pb, SIZE, SIZE),
            ) {
                for k in 0..2 {
                    let shift = |(x, y): (f64, f64)| {
                        ((x + (k * SIZE) as f64) as i32, (y + TOP as f64) as i32)
                    };
                    root.draw(&PathElement::new(vec![shift(qa), shift(qb)], green))?;
                }
            }
        }
        for (k, (name, s, i)) in [
            ("hashed (lenses from geometry)", scores[0], image_scores[0]),
            ("uv-grid (the paper's baseline)", scores[1], image_scores[1]),
        ]
        .into_iter()
        .enumerate()
        {
            let x = (k as u32 * SIZE + 12) as i32;
            root.draw(&Text::new(name.to_string(), (x, 6), ("sans-serif", 18)))?;
            root.draw(&Text::new(
                format!(
                    "layout spacing near seams {:.3}, away {:.3}: x{:.2}",
                    s.near,
                    s.away,
                    s.ratio()
                ),
                (x, 30),
                ("sans-serif", 13),
            ))?;
            root.draw(&Text::new(
                format!(
                    "image facet jumps at seams {:.3}, control {:.3}: x{:.2}",
                    i.near,
                    i.away,
                    i.ratio()
                ),
                (x, 47),
                ("sans-serif", 13),
            ))?;
        }
        root.present()?;
    }
    let image = image::RgbImage::from_raw(w, h, canvas).expect("sized w x h");
    let mut png = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
    placement::write_atomically(std::path::Path::new(&out), &png)?;
    eprintln!(
        "wrote {out}: layout spacing hashed x{:.2}, uv-grid x{:.2}; image facet jumps hashed x{:.2}, uv-grid x{:.2} (seam over away)",
        scores[0].ratio(),
        scores[1].ratio(),
        image_scores[0].ratio(),
        image_scores[1].ratio()
    );
    Ok(())
}
