//! `render`: draw a baked eye and its pseudopupil to a PNG, headless. A thin command line over
//! [`renderer::HashedRenderer`].

use clap::Parser;
use glam::DVec3;
use placement::FacetLens;
use renderer::{
    optics::{Light, RhabdomPattern},
    parse,
    sweep::Sweep,
    Aperture, Backend, Camera, Focus, FocusAt, JobError, Method, Optics, Preset, Quality,
    RenderError, RenderJob, ThinLens,
};
use std::path::PathBuf;
use std::process::ExitCode;

/// Render a .lens layout (from `bake`) to an sRGB PNG: refraction through every lens found from the
/// baked hash, the pigment layer behind them, and the pseudopupil where their axes face the camera.
///
/// Examples:
///   render eye.lens -o eye.png                      (framed from the eye's mean axis)
///   render eye.lens -o side.png --look-from 2,0,1 --look-at 0,0,0.5 --size 800x600
///   render eye.lens -o eye.png --report eye.json --lens-stats lenses.csv --bench 20
///   render eye.lens -o exact.png --preset exact     (the CPU reference tracer)
///   render eye.lens -o deep.png --focus-depth 1 --na 0.2   (a microscope focused 1 unit deep)
#[derive(Parser, Debug)]
#[command(name = "render", version, verbatim_doc_comment)]
struct Args {
    /// The layout to draw.
    layout: PathBuf,
    /// The PNG to write.
    #[arg(short, long, value_name = "OUT.png")]
    output: PathBuf,
    /// Image size: WxH, or one number for a square.
    #[arg(long, default_value = "512", value_parser = parse::parse_size)]
    size: (u32, u32),
    /// Camera position (world units) [default: on the eye's mean axis, framing it].
    #[arg(long, value_parser = parse::parse_vec3, allow_hyphen_values = true)]
    look_from: Option<DVec3>,
    /// Point the camera looks at [default: the centre of the lenses].
    #[arg(long, value_parser = parse::parse_vec3, allow_hyphen_values = true)]
    look_at: Option<DVec3>,
    /// Camera up direction [default: +z, or +y when looking along z].
    #[arg(long, value_parser = parse::parse_vec3, allow_hyphen_values = true)]
    up: Option<DVec3>,
    /// Vertical field of view in degrees.
    #[arg(long, default_value_t = Camera::DEFAULT_FOV)]
    fov: f64,
    /// The lens model: `sphere` (the paper's glass ball) or `facet` (a thick corneal lens bounded
    /// by its facet, with the crystalline cone behind it; --optics says whose).
    #[arg(long, default_value = "sphere", value_parser = ["sphere", "facet"])]
    lens: String,
    /// Facet lenses from the literature: `drosophila` (Stavenga 2003) or `apis` (the worker
    /// honeybee); implies --lens facet [default with --lens facet: drosophila].
    #[arg(long, value_parser = ["drosophila", "apis"])]
    optics: Option<String>,
    /// Facet lens overrides, in the preset's micrometres (its facet is one lens spacing): the outer
    /// and inner radii of curvature, the thickness, the lens's and the cone's indices.
    #[arg(long, value_name = "UM")]
    r1: Option<f64>,
    #[arg(long, value_name = "UM")]
    r2: Option<f64>,
    #[arg(long, value_name = "UM")]
    thickness: Option<f64>,
    #[arg(long)]
    lens_ior: Option<f64>,
    #[arg(long)]
    cone_ior: Option<f64>,
    /// Refractive index of the spheres.
    #[arg(long, default_value_t = Optics::DEFAULT.ior)]
    ior: f64,
    /// Pigment depth behind each lens centre in lens radii [default: the focal distance n/(2(n-1))].
    #[arg(long)]
    depth: Option<f64>,
    /// The rhabdom behind each lens: `disk` (one disk, 0.25 of the local lens spacing in radius,
    /// or the facet lens preset's), a number (a disk of that radius, in lens spacings), or `fly`
    /// (the seven rhabdomere tips of a fly's open rhabdom, turned and mirrored as the layout's
    /// orientations say: see bake --equator).
    #[arg(long, default_value = "disk", value_parser = parse_rhabdom)]
    rhabdom: (RhabdomPattern, Option<f64>),
    /// The light: `ortho` (from outside; the pupil is dark) or `antidromic` (from inside the head:
    /// the rhabdomere tips glow, nothing outside gives light; the deep pseudopupil is bright).
    #[arg(long, default_value = "ortho", value_parser = ["ortho", "antidromic"])]
    light: String,
    /// Pigment colour, linear R,G,B in [0, 1].
    #[arg(long, value_parser = parse::parse_color)]
    pigment: Option<[f32; 3]>,
    /// Equirectangular environment image (PNG, z up) seen in reflections and by rays leaving the eye.
    #[arg(long, value_name = "FILE")]
    env: Option<PathBuf>,
    /// Environment colour, linear R,G,B in [0, 1].
    #[arg(long, value_parser = parse::parse_color)]
    env_color: Option<[f32; 3]>,
    /// Quality preset: fast | balanced | high (GPU) | exact (the CPU reference tracer). The
    /// options below override single knobs of it [default: balanced; with --backend cpu, exact].
    #[arg(long, value_parser = ["fast", "balanced", "high", "exact"])]
    preset: Option<String>,
    /// Where to render: gpu, or cpu (the exact reference tracer) [default: the preset's].
    #[arg(long, value_parser = ["gpu", "cpu"])]
    backend: Option<String>,
    /// Most sphere entries per ray on the GPU (1: first sphere only) [default: the preset's].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    max_events: Option<u32>,
    /// Camera samples per pixel, a fixed count [default: the preset's; exact samples to
    /// --target-error instead].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256), conflicts_with = "target_error")]
    spp: Option<u32>,
    /// CPU backend: sample each pixel until the image's estimated mean error of linear luminance
    /// over the eye is at most this (estimated from two independent half images; in the report)
    /// [default with --preset exact: 0.004].
    #[arg(long, value_name = "E", value_parser = parse_positive)]
    target_error: Option<f64>,
    /// CPU backend with a target error: most samples one pixel may take [default: 1024].
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=65536))]
    max_spp: Option<u32>,
    /// CPU backend: a path carrying at least this fraction of its sample's light follows both
    /// branches of a Fresnel event, one chosen at random below it (0: always both, a noiseless
    /// Whitted tree; above 1: never, one path a sample) [default: 0.1].
    #[arg(long, value_name = "W", value_parser = parse_non_negative)]
    split_weight: Option<f64>,
    /// Fresnel reflection at the lens surfaces: on or off [default: the preset's].
    #[arg(long, value_parser = ["on", "off"])]
    fresnel: Option<String>,
    /// CPU backend: most interface events along a path [default: 256].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
    path_depth: Option<u32>,
    /// Compute every stage even where the scene does not need it (see the crate docs).
    #[arg(long)]
    no_shortcuts: bool,
    /// GPU: take the samples past the first only in pixels on a lens outline (on), or in every
    /// pixel (off) [default: the preset's: on for balanced].
    #[arg(long, value_parser = ["on", "off"])]
    outline_samples: Option<String>,
    /// GPU: each sample follows one of its traced reflections, chosen by weight (on), or every
    /// one (off) [default: the preset's: on for high].
    #[arg(long, value_parser = ["on", "off"])]
    sampled_reflections: Option<String>,
    /// GPU: the facet pass finds every camera sample's first lens (on), or only the pixel
    /// centre's, the other samples walking the hash (off) [default: on].
    #[arg(long, value_parser = ["on", "off"])]
    sample_facets: Option<String>,
    /// Which renderer: `hashed` finds lenses from the baked hash; `uv-grid` is the published
    /// baseline that derives them from the mesh's UVs (for comparison: it breaks at UV seams).
    #[arg(long, default_value = "hashed", value_parser = ["hashed", "uv-grid"])]
    method: String,
    /// Grid cells along u and v for --method uv-grid [default: the layout's mean lens spacing].
    #[arg(long, value_name = "NU,NV", value_parser = parse::parse_cells)]
    uv_grid: Option<(u32, u32)>,
    /// Write per-lens statistics (id,px,py,pixels,brightness) as CSV here.
    #[arg(long, value_name = "CSV")]
    lens_stats: Option<PathBuf>,
    /// Write a JSON report here: the pupil, sphere tests per pixel, bench timings.
    #[arg(long, value_name = "JSON")]
    report: Option<PathBuf>,
    /// Time this many frames after a warm-up frame (median and minimum in the report).
    #[arg(long, value_name = "FRAMES")]
    bench: Option<usize>,
    /// Focus a thin-lens camera (a microscope) this far along the view from the camera, in world
    /// units. Any of --focus, --focus-depth, --na, --f-number makes the camera focus; without
    /// them it is a pinhole, everything sharp.
    #[arg(long, value_name = "DIST", conflicts_with = "focus_depth")]
    focus: Option<f64>,
    /// Focus this far below the cornea at the image centre, along the view, in the layout's units
    /// (0: on the cornea; the eye's radius of curvature: its centre, where the deep pseudopupil
    /// forms) [default with a focusing camera: 0].
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    focus_depth: Option<f64>,
    /// The focusing camera's numerical aperture, sin of the half-angle of the cone converging on a
    /// point in focus [default: 0.2].
    #[arg(long, value_name = "NA", conflicts_with = "f_number")]
    na: Option<f64>,
    /// A simulated goniometer: the camera turned about the point it looks at to every pose
    /// AZ0:AZ1:STEP,EL0:EL1:STEP (degrees; an axis may be one angle): azimuth about the camera's up
    /// (positive to its right), then elevation (positive up). Writes OUT_az+AAA.A_el+EEE.E.png a
    /// pose and OUT_truth.json: each pose's camera, pupil lenses and deep-pseudopupil place (where
    /// the pupil lenses' axes converge), and every lens's centre and axis.
    #[arg(long, value_name = "AZ0:AZ1:STEP,EL0:EL1:STEP", value_parser = Sweep::parse, allow_hyphen_values = true)]
    sweep: Option<Sweep>,
    /// The focusing camera's working f-number, focus distance over aperture diameter
    /// (NA = sin(atan(1 / 2N))).
    #[arg(long, value_name = "N")]
    f_number: Option<f64>,
}

fn parse_positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!("'{text}': expected a number > 0")),
    }
}

fn parse_non_negative(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v >= 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!("'{text}': expected a number >= 0")),
    }
}

fn parse_rhabdom(text: &str) -> Result<(RhabdomPattern, Option<f64>), String> {
    match RhabdomPattern::from_name(text) {
        Some(pattern) => Ok((pattern, None)),
        None => match text.parse::<f64>() {
            Ok(r) if r > 0.0 && r.is_finite() => Ok((RhabdomPattern::Disk, Some(r))),
            _ => Err(format!(
                "'{text}': expected disk, fly or a disk radius > 0 in lens spacings"
            )),
        },
    }
}

/// What to do without a GPU adapter, after the error.
const NO_ADAPTER_HINT: &str = "; install a Vulkan driver (on Linux without a GPU: \
    apt-get install mesa-vulkan-drivers libvulkan1) or set WGPU_BACKEND";

fn main() -> ExitCode {
    let args = Args::parse();
    // Vulkan's loader probes Wayland and prints an error without a runtime dir; give it one.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let light = Light::from_name(&args.light).expect("clap checks the name");
    let mut optics = Optics::DEFAULT.with_ior(args.ior).with_depth(args.depth);
    if args.lens == "facet" || args.optics.is_some() {
        let name = args.optics.as_deref().unwrap_or("drosophila");
        let mut lens = FacetLens::from_name(name).expect("clap checks the name");
        lens.r1 = args.r1.unwrap_or(lens.r1);
        lens.r2 = args.r2.unwrap_or(lens.r2);
        lens.thickness = args.thickness.unwrap_or(lens.thickness);
        lens.ior = args.lens_ior.unwrap_or(lens.ior);
        lens.cone_ior = args.cone_ior.unwrap_or(lens.cone_ior);
        optics = optics.with_facet_lens(lens);
    }
    let rhabdom = args.rhabdom.1.unwrap_or(optics.rhabdom);
    let mut optics = light.apply(
        optics
            .with_rhabdom(rhabdom)
            .with_rhabdom_pattern(args.rhabdom.0),
    );
    optics.pigment = args.pigment.unwrap_or(optics.pigment);
    // An image is seen as it is unless a colour is given to tint it.
    let untinted = if args.env.is_some() {
        [1.0; 3]
    } else {
        optics.environment
    };
    optics.environment = args.env_color.unwrap_or(untinted);
    // The CPU backend on its own means the reference.
    let cpu = args.backend.as_deref() == Some("cpu");
    let preset = match &args.preset {
        Some(name) => Preset::from_name(name).expect("clap checks the name"),
        None if cpu => Preset::Exact,
        None => Preset::Balanced,
    };
    let mut quality = preset.quality();
    if let Some(backend) = &args.backend {
        quality.backend = if backend == "cpu" {
            Backend::Cpu
        } else {
            Backend::Gpu
        };
    }
    quality.max_events = args.max_events.unwrap_or(quality.max_events);
    let focusing = args.focus.is_some()
        || args.focus_depth.is_some()
        || args.na.is_some()
        || args.f_number.is_some();
    let focus = focusing.then(|| Focus {
        at: match args.focus {
            Some(d) => FocusAt::Distance(d),
            None => FocusAt::Depth(args.focus_depth.unwrap_or(0.0)),
        },
        aperture: match args.f_number {
            Some(n) => Aperture::FNumber(n),
            None => Aperture::Na(args.na.unwrap_or(ThinLens::DEFAULT_NA)),
        },
    });
    // One sample is the pinhole ray: a focusing camera samples its aperture.
    let preset_spp = if focusing {
        quality.spp.max(ThinLens::DEFAULT_SPP)
    } else {
        quality.spp
    };
    quality.spp = preset_spp;
    if let Some(spp) = args.spp {
        quality = quality.with_spp(spp);
    }
    quality.target_error = args.target_error.or(quality.target_error);
    quality.max_spp = args.max_spp.unwrap_or(quality.max_spp);
    quality.split_weight = args.split_weight.unwrap_or(quality.split_weight);
    quality.fresnel = args.fresnel.map_or(quality.fresnel, |f| f == "on");
    quality.path_depth = args.path_depth.unwrap_or(quality.path_depth);
    quality.shortcuts &= !args.no_shortcuts;
    quality.outline_samples = args
        .outline_samples
        .map_or(quality.outline_samples, |o| o == "on");
    quality.sampled_reflections = args
        .sampled_reflections
        .map_or(quality.sampled_reflections, |o| o == "on");
    quality.sample_facets = args
        .sample_facets
        .map_or(quality.sample_facets, |o| o == "on");
    // Say so when the CPU tracer was asked for something less than the reference: a fixed count,
    // or other knobs than exact's (its target and sample counts may change).
    let exact = Preset::Exact.quality();
    let reference_settings_changed = quality.backend == Backend::Cpu
        && (quality.target_error.is_none()
            || Quality {
                spp: exact.spp,
                target_error: exact.target_error,
                max_spp: exact.max_spp,
                ..quality
            } != exact);
    let job = RenderJob {
        layout: args.layout,
        output: args.output.clone(),
        width: args.size.0,
        height: args.size.1,
        look_from: args.look_from,
        look_at: args.look_at,
        up: args.up,
        fov: args.fov,
        optics,
        quality,
        method: match args.method.as_str() {
            "uv-grid" => Method::UvGrid {
                cells: args.uv_grid,
            },
            _ => Method::Hashed,
        },
        lens_stats: args.lens_stats,
        report: args.report,
        bench: args.bench,
        environment: args.env,
        focus,
        sweep: args.sweep,
    };
    match renderer::run(&job) {
        Ok(summary) if job.sweep.is_some() => {
            let poses = summary.report["poses"].as_array().map_or(0, Vec::len);
            eprintln!(
                "rendered {} lenses on {} from {poses} poses; wrote {} and {}",
                summary.lenses,
                summary.adapter,
                args.output
                    .with_file_name(format!(
                        "{}_az*_el*.png",
                        args.output
                            .file_stem()
                            .unwrap_or_default()
                            .to_string_lossy()
                    ))
                    .display(),
                renderer::sweep::truth_path(&args.output).display()
            );
            ExitCode::SUCCESS
        }
        Ok(summary) => {
            let pupil = &summary.report["pupil"];
            let seen = match pupil["angle_to_camera_deg"].as_f64() {
                Some(angle) => format!(
                    "pupil of {} dark lenses, {angle:.1} deg from the view direction",
                    pupil["dark_lenses"]
                ),
                None if summary.report["method"] == "uv-grid" => {
                    "no lens statistics (they come from the hashed method)".into()
                }
                None => "no pupil found".into(),
            };
            eprintln!(
                "rendered {} lenses on {}: {seen}; wrote {}",
                summary.lenses,
                summary.adapter,
                args.output.display()
            );
            let limited = &summary.report["loop_limited_pixels"];
            if limited.as_u64().is_some_and(|n| n > 0) {
                eprintln!(
                    "warning: {limited} pixels are incomplete: one sample of theirs alone ran \
                     past the driver's loop limit (llvmpipe: 65,535 iterations a pixel)"
                );
            }
            if reference_settings_changed {
                eprintln!(
                    "note: the CPU tracer drew {} at path depth {}: not the exact reference, \
                     which --preset exact alone draws",
                    match quality.target_error {
                        Some(e) => format!("to a target error of {e}"),
                        None => format!("{} sample(s) a pixel", quality.spp),
                    },
                    quality.path_depth
                );
            }
            let c = &summary.report["convergence"];
            if let (Some(estimated), Some(spp)) =
                (c["estimated_error"].as_f64(), c["mean_spp"].as_f64())
            {
                eprintln!(
                    "sampled to an estimated error of {estimated:.4} (target {}{}): {spp:.1} \
                     samples a pixel on the eye, at most {}, in {} rounds",
                    c["target_error"],
                    if c["reached"] == true {
                        ""
                    } else {
                        ", not reached: --max-spp stopped it"
                    },
                    c["max_spp"],
                    c["rounds"]
                );
            }
            let bench = &summary.report["bench"];
            if let Some(ms) = bench["median_ms"].as_f64() {
                eprintln!("bench: median {ms:.2} ms a frame ({:.1} fps)", 1e3 / ms);
            }
            let ms = |v: &serde_json::Value| v.as_f64().map(|ms| format!("{ms:.2} ms"));
            if let (Some(shading), Some(readback), Some(empty)) = (
                ms(&bench["passes_ms"]["shading"]),
                ms(&bench["readback_ms"]),
                ms(&bench["empty_frame_ms"]),
            ) {
                let facets = ms(&bench["passes_ms"]["facets"])
                    .map(|f| format!("facet pass {f}, "))
                    .unwrap_or_default();
                eprintln!(
                    "bench: {facets}shading pass {shading}, readback {readback}; an empty frame \
                     takes {empty} on this driver"
                );
            }
            ExitCode::SUCCESS
        }
        Err(error) => {
            // The library says what failed; how to install a driver is the command line's to say.
            let hint = match error {
                JobError::Render(RenderError::NoAdapter(_)) => NO_ADAPTER_HINT,
                JobError::CameraOnTarget { .. } => " (--look-from, --look-at)",
                JobError::CpuUvGrid => " (--backend cpu, --method uv-grid)",
                JobError::GpuTargetError => " (--target-error, --backend cpu)",
                JobError::UvGridModel { .. } => " (--method uv-grid)",
                JobError::FocusOffEye { .. } => {
                    " (--focus-depth; --focus DIST focuses by distance)"
                }
                JobError::BadFocus { .. } => " (--focus, --focus-depth, --na, --f-number)",
                JobError::BadFacetLens(_) => {
                    " (--r1, --r2, --thickness, --lens-ior, --cone-ior, --rhabdom)"
                }
                JobError::Render(RenderError::NoUvs { .. }) => " (--method uv-grid)",
                _ => "",
            };
            eprintln!("error: {error}{hint}");
            // Bad input is 2; a GPU or internal failure is 1.
            let input = matches!(
                error,
                JobError::Layout(_)
                    | JobError::Environment { .. }
                    | JobError::CameraOnTarget { .. }
                    | JobError::CpuUvGrid
                    | JobError::GpuTargetError
                    | JobError::UvGridModel { .. }
                    | JobError::FocusOffEye { .. }
                    | JobError::BadFocus { .. }
                    | JobError::BadFacetLens(_)
                    | JobError::Output(_)
                    | JobError::Render(
                        RenderError::TooLarge { .. }
                            | RenderError::TooDense { .. }
                            | RenderError::TooManyLenses { .. }
                            | RenderError::ImageSize { .. }
                            | RenderError::NoUvs { .. }
                    )
            );
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}
