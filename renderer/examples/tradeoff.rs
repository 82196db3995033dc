//! The measured speed–accuracy trade: every preset on every standard scene, timed and compared with
//! the exact CPU image. Writes `tradeoff.csv` and `tradeoff.png` (error against frame time).
//!
//! `cargo run --release -p renderer --example tradeoff [-- OUT_DIR [SIZE]]` (default `assets`, 512:
//! lenses about 16 pixels across; the exact images take about 8 minutes on 2 cores)
//!
//! Then the trade's resolution axis, `tradeoff_sizes.csv`: the head-on hemisphere at 256² with as
//! many lenses as make them about 6, 12 and 24 pixels across, every preset against the exact image
//! (`-- OUT_DIR SIZE sizes` runs only this part, a few minutes).
//!
//! `-- OUT_DIR SIZE dense` runs only the dense end, `tradeoff_dense.csv`: the hemisphere with 20,000
//! lenses at 512² (about 3.6 pixels a lens), `balanced` and `high` against the exact image, over
//! the whole eye and its limb (`renderer::limb_error`), with `high` as it was before two changes:
//! the later lenses' reflections untraced (`traced_reflections` 4), and its samples off the pixel
//! centre walking the hash to their first lens (before the facet pass drew them); timed
//! alternately in one run.

use placement::{bake_mesh, procedural, BakeOptions};
use plotters::prelude::*;
use renderer::{
    jaccard, lens_stats, limb_error, luminance_error, pupil, standard_scenes, Backend, Camera,
    CpuRenderer, Frame, Gpu, HashedRenderer, Optics, Preset, Quality, StandardScene,
    STANDARD_LENSES,
};
use std::path::PathBuf;

/// GPU frames timed per preset and scene, after one warm-up frame.
const FRAMES: usize = 7;

struct Row {
    scene: &'static str,
    preset: Preset,
    frame_ms: f64,
    mean: f64,
    p99: f64,
    jaccard: f64,
    dark: usize,
    tests: f64,
    walk_tests: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The pupil's dark lenses in `frame`, judged against `off_rhabdom`, its own preset's view without
/// rhabdoms.
fn dark_lenses(frame: &Frame, off_rhabdom: &Frame, scene: &StandardScene) -> Vec<u32> {
    pupil(
        &lens_stats(frame, &scene.layout, &scene.camera),
        &lens_stats(off_rhabdom, &scene.layout, &scene.camera),
        &scene.layout,
        &scene.camera,
    )
    .dark_lenses
}

/// The exact CPU image of `scene` and its pupil's dark lenses.
fn exact_reference(scene: &StandardScene, size: u32) -> (Frame, Vec<u32>) {
    let optics = Optics::DEFAULT;
    let exact_quality = Preset::Exact.quality();
    let cpu = CpuRenderer::new(&scene.layout, &optics);
    let draw = |cpu: &CpuRenderer| {
        cpu.render(
            scene.layout.origin(),
            &scene.camera,
            &exact_quality,
            size,
            size,
        )
    };
    let exact = draw(&cpu);
    let dark = dark_lenses(&exact, &draw(&cpu.without_rhabdoms()), scene);
    (exact, dark)
}

/// `scene` drawn by the GPU at `size`².
fn draw_gpu(
    gpu: &Gpu,
    hashed: &HashedRenderer,
    scene: &StandardScene,
    quality: &Quality,
    optics: &Optics,
    size: u32,
) -> anyhow::Result<Frame> {
    Ok(hashed.render(
        gpu,
        &scene.layout,
        scene.name,
        &scene.camera,
        optics,
        quality,
        size,
        size,
    )?)
}

fn measure(
    gpu: &Gpu,
    hashed: &HashedRenderer,
    scene: &StandardScene,
    size: u32,
) -> anyhow::Result<Vec<Row>> {
    let optics = Optics::DEFAULT;
    let (exact, exact_dark) = exact_reference(scene, size);
    let dark = |frame: &Frame, off_rhabdom: &Frame| dark_lenses(frame, off_rhabdom, scene);
    let mut rows = vec![Row {
        scene: scene.name,
        preset: Preset::Exact,
        frame_ms: 1e3 * exact.gpu_seconds,
        mean: 0.0,
        p99: 0.0,
        jaccard: 1.0,
        dark: exact_dark.len(),
        tests: renderer::mean_tests_per_pixel(&exact).spheres,
        walk_tests: renderer::mean_tests_per_pixel(&exact).walk,
    }];
    for preset in [Preset::Fast, Preset::Balanced, Preset::High] {
        let quality = preset.quality();
        assert_eq!(quality.backend, Backend::Gpu);
        let draw_with = |optics: &Optics| draw_gpu(gpu, hashed, scene, &quality, optics, size);
        let draw = || draw_with(&optics);
        let frame = draw()?;
        let off_rhabdom = draw_with(&optics.without_rhabdoms())?;
        let times = (0..FRAMES)
            .map(|_| draw().map(|f| f.gpu_seconds))
            .collect::<Result<Vec<_>, _>>()?;
        let error = luminance_error(&frame, &exact, optics.background);
        let frame_dark = dark(&frame, &off_rhabdom);
        rows.push(Row {
            scene: scene.name,
            preset,
            frame_ms: 1e3 * median(times),
            mean: error.mean,
            p99: error.p99,
            jaccard: jaccard(&frame_dark, &exact_dark),
            dark: frame_dark.len(),
            tests: renderer::mean_tests_per_pixel(&frame).spheres,
            walk_tests: renderer::mean_tests_per_pixel(&frame).walk,
        });
    }
    Ok(rows)
}

fn scene_tag(scene: &str) -> &'static str {
    match scene {
        "hemisphere head-on" => "H0",
        "hemisphere 40deg" => "H40",
        "ellipsoid cap" => "cap",
        _ => "head",
    }
}

fn plot(rows: &[Row], path: &std::path::Path, adapter: &str, size: u32) -> anyhow::Result<()> {
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
    )
    .map_err(|_| anyhow::anyhow!("the embedded font does not parse"))?;
    let (w, h) = (900u32, 600u32);
    let mut pixels = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let gpu_rows: Vec<&Row> = rows.iter().filter(|r| r.preset != Preset::Exact).collect();
        let t_lo = gpu_rows
            .iter()
            .map(|r| r.frame_ms)
            .fold(f64::INFINITY, f64::min)
            * 0.7;
        let t_hi = rows.iter().map(|r| r.frame_ms).fold(0.0, f64::max) * 1.6;
        let e_hi = rows.iter().map(|r| r.mean).fold(0.0, f64::max) * 1.15 + 1e-3;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Error against the exact CPU image, {size}x{size} ({adapter})"),
                ("sans-serif", 18),
            )
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d((t_lo..t_hi).log_scale(), 0.0..e_hi)?;
        chart
            .configure_mesh()
            .x_desc("frame time, ms (log; exact = CPU trace time). H0/H40: hemisphere head-on/40deg, cap: ellipsoid cap, head: insect head")
            .y_desc("mean |error| of linear luminance")
            .label_style(("sans-serif", 14))
            .draw()?;
        let colors = [RED, BLUE, GREEN, BLACK];
        for (preset, color) in Preset::ALL.into_iter().zip(colors) {
            let points: Vec<&Row> = rows.iter().filter(|r| r.preset == preset).collect();
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|r| Circle::new((r.frame_ms, r.mean), 6, color.filled())),
                )?
                .label(preset.name())
                .legend(move |(x, y)| Circle::new((x, y), 6, color.filled()));
            if preset != Preset::Exact {
                // Scenes by short tag, beside each point.
                chart.draw_series(points.iter().map(|r| {
                    EmptyElement::at((r.frame_ms, r.mean))
                        + Text::new(scene_tag(r.scene), (8, -6), ("sans-serif", 12))
                }))?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        root.present()?;
    }
    let image = image::RgbImage::from_raw(w, h, pixels).expect("sized w x h");
    let mut png = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
    placement::write_atomically(path, &png)?;
    Ok(())
}

/// Image size of the resolution axis, and the lens counts that make the head-on hemisphere's
/// apex lenses about 6, 12 and 24 pixels across in it (the pixels each measures go in the table).
const SIZES_IMAGE: u32 = 256;
const SIZES_LENSES: [usize; 3] = [2_133, 533, 133];

/// Pixels across the lens nearest the image centre, one spacing wide: its spacing over the width
/// one pixel spans at its distance.
fn apex_lens_pixels(scene: &StandardScene, size: u32) -> f64 {
    let camera = &scene.camera;
    let view = (camera.at - camera.from).normalize();
    let origin = scene.layout.origin();
    let (distance, spacing) = scene
        .layout
        .lenses()
        .iter()
        .map(|l| {
            let to = origin + glam::Vec3::from(l.center).as_dvec3() - camera.from;
            (to.normalize().dot(view), to.length(), l.spacing as f64)
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map_or((1.0, 0.0), |(_, d, s)| (d, s));
    let pixel = 2.0 * distance * (0.5 * camera.fov.to_radians()).tan() / size as f64;
    spacing / pixel
}

/// The standard hemisphere with `lenses` lenses, framed head-on.
fn head_on_hemisphere(lenses: usize) -> anyhow::Result<StandardScene> {
    let layout = bake_mesh(
        &procedural::hemisphere(1.0, 48, 96),
        &BakeOptions::DEFAULT.with_count(lenses),
        &mut |_| {},
    )?
    .layout;
    Ok(StandardScene {
        name: "hemisphere head-on",
        camera: Camera::framing(&layout, Camera::DEFAULT_FOV),
        layout,
    })
}

/// The resolution axis: every preset on the head-on hemisphere with lenses of three sizes.
fn measure_sizes(gpu: &Gpu, hashed: &HashedRenderer, out: &std::path::Path) -> anyhow::Result<()> {
    let mut csv = String::from(
        "lenses,lens_pixels,preset,frame_ms,mean_abs_error,p99_abs_error,pupil_jaccard,dark_lenses\n",
    );
    for lenses in SIZES_LENSES {
        let scene = head_on_hemisphere(lenses)?;
        let across = apex_lens_pixels(&scene, SIZES_IMAGE);
        eprintln!(
            "{lenses} lenses, about {across:.1} pixels across: the exact image, then the presets"
        );
        for r in measure(gpu, hashed, &scene, SIZES_IMAGE)? {
            csv += &format!(
                "{lenses},{across:.1},{},{:.3},{:.5},{:.5},{:.3},{}\n",
                r.preset.name(),
                r.frame_ms,
                r.mean,
                r.p99,
                r.jaccard,
                r.dark
            );
        }
    }
    print!("{csv}");
    std::fs::create_dir_all(out)?;
    placement::write_atomically(&out.join("tradeoff_sizes.csv"), csv.as_bytes())?;
    eprintln!("wrote {}", out.join("tradeoff_sizes.csv").display());
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().map_or("assets", String::as_str));
    let size: u32 = args.get(1).map_or(Ok(512), |s| s.parse())?;
    let gpu = Gpu::new()?;
    let hashed = HashedRenderer::new(&gpu);
    match args.get(2).map(String::as_str) {
        Some("sizes") => return measure_sizes(&gpu, &hashed, &out),
        Some("dense") => return measure_dense(&gpu, &hashed, &out),
        _ => {}
    }
    let mut rows = Vec::new();
    for scene in standard_scenes(STANDARD_LENSES)? {
        eprintln!(
            "{}: tracing the exact image on the CPU, then timing the presets",
            scene.name
        );
        rows.extend(measure(&gpu, &hashed, &scene, size)?);
    }
    let mut csv = String::from(
        "scene,preset,backend,size,frame_ms,mean_abs_error,p99_abs_error,pupil_jaccard,dark_lenses,tests_per_pixel,walk_tests_per_pixel\n",
    );
    for r in &rows {
        let backend = if r.preset == Preset::Exact {
            "cpu"
        } else {
            "gpu"
        };
        csv += &format!(
            "{},{},{backend},{size},{:.3},{:.5},{:.5},{:.3},{},{:.2},{:.2}\n",
            r.scene,
            r.preset.name(),
            r.frame_ms,
            r.mean,
            r.p99,
            r.jaccard,
            r.dark,
            r.tests,
            r.walk_tests
        );
    }
    print!("{csv}");
    std::fs::create_dir_all(&out)?;
    placement::write_atomically(&out.join("tradeoff.csv"), csv.as_bytes())?;
    plot(&rows, &out.join("tradeoff.png"), &gpu.info.name, size)?;
    eprintln!(
        "wrote {} and {}",
        out.join("tradeoff.csv").display(),
        out.join("tradeoff.png").display()
    );
    measure_sizes(&gpu, &hashed, &out)
}

/// The dense end of the trade: the hemisphere with 20,000 lenses at 512², lenses about 3.6 pixels
/// across, where `high` needs all its samples.
const DENSE_LENSES: usize = 20_000;
const DENSE_IMAGE: u32 = 512;
/// Rounds of the dense variants' frames, each round every variant once (alternating, so a change
/// in the host's speed falls on all of them alike).
const DENSE_ROUNDS: usize = 3;

/// `balanced`, `high`, and `high` as it was before it traced the later lenses' reflections and
/// before the facet pass drew a layer for each sample (the samples off the pixel centre walking
/// the hash to their first lens), on the dense hemisphere against the exact image.
fn measure_dense(gpu: &Gpu, hashed: &HashedRenderer, out: &std::path::Path) -> anyhow::Result<()> {
    let scene = head_on_hemisphere(DENSE_LENSES)?;
    let size = DENSE_IMAGE;
    eprintln!(
        "{DENSE_LENSES} lenses, about {:.1} pixels across: the exact image, then the presets",
        apex_lens_pixels(&scene, size)
    );
    let (exact, exact_dark) = exact_reference(&scene, size);
    let walking = Quality {
        sample_facets: false,
        ..Preset::High.quality()
    };
    let first_two_lenses = Quality {
        traced_reflections: 4,
        ..Preset::High.quality()
    };
    let variants = [
        ("balanced", Preset::Balanced.quality()),
        ("high", Preset::High.quality()),
        (
            "high, the later lenses' reflections untraced",
            first_two_lenses,
        ),
        ("high, samples walking the hash", walking),
    ];
    let optics = Optics::DEFAULT;
    let draw =
        |quality: &Quality, optics: &Optics| draw_gpu(gpu, hashed, &scene, quality, optics, size);
    let mut times = vec![Vec::new(); variants.len()];
    for _ in 0..DENSE_ROUNDS {
        for ((_, quality), times) in variants.iter().zip(&mut times) {
            times.push(draw(quality, &optics)?.gpu_seconds);
        }
    }
    let mut csv = String::from(
        "variant,frame_ms,mean_abs_error,signed_error,p99_abs_error,limb_signed_error,pupil_jaccard,dark_lenses,exact_dark_lenses\n",
    );
    for ((name, quality), times) in variants.iter().zip(times) {
        let frame = draw(quality, &optics)?;
        let off_rhabdom = draw(quality, &optics.without_rhabdoms())?;
        let error = luminance_error(&frame, &exact, optics.background);
        let limb = limb_error(
            &frame,
            &exact,
            &scene.layout,
            &scene.camera,
            optics.background,
        );
        let dark = dark_lenses(&frame, &off_rhabdom, &scene);
        csv += &format!(
            "{name},{:.1},{:.5},{:+.5},{:.5},{:+.5},{:.3},{},{}\n",
            1e3 * median(times),
            error.mean,
            error.signed,
            error.p99,
            limb.signed,
            jaccard(&dark, &exact_dark),
            dark.len(),
            exact_dark.len()
        );
    }
    print!("{csv}");
    std::fs::create_dir_all(out)?;
    placement::write_atomically(&out.join("tradeoff_dense.csv"), csv.as_bytes())?;
    eprintln!("wrote {}", out.join("tradeoff_dense.csv").display());
    Ok(())
}
