//! One `render` run: read a layout, draw it, write the PNG and whatever else was asked for.

use crate::axis_pupil::{predicted_pupil, pupil_shape};
use crate::camera::{Camera, ThinLens};
use crate::compare::jaccard;
use crate::cpu::CpuRenderer;
use crate::eye_renderer::EyeRenderer;
use crate::frame::{Frame, PassSeconds};
use crate::gpu::{Gpu, RenderError};
use crate::hashed::View;
use crate::optics::{Optics, RhabdomPattern};
use crate::output::{write_file, write_png, OutputError};
use crate::quality::{Backend, Preset, Quality};
use crate::stats::{lens_stats, mean_tests_per_pixel, pupil, side_pupil};
use crate::sweep::{axes_convergence, pose_camera, pose_path, truth_path, Sweep};
use crate::upload::UploadedLayout;
use crate::uv_grid::UvGridRenderer;
use glam::DVec3;
use placement::{LayoutError, LensLayout};
use std::cell::RefCell;
use std::path::PathBuf;

/// Which renderer draws the eye.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Lenses from the baked hash (the product).
    #[default]
    Hashed,
    /// The paper's UV grid (the baseline); `cells` defaults to the layout's mean spacing.
    UvGrid { cells: Option<(u32, u32)> },
}

/// Everything `render` was told; camera fields left `None` come from [`Camera::framing`].
#[derive(Clone, Debug, PartialEq)]
pub struct RenderJob {
    pub layout: PathBuf,
    pub output: PathBuf,
    pub width: u32,
    pub height: u32,
    pub look_from: Option<DVec3>,
    pub look_at: Option<DVec3>,
    pub up: Option<DVec3>,
    pub fov: f64,
    pub optics: Optics,
    pub quality: Quality,
    pub method: Method,
    /// Write `id,px,py,pixels,brightness,off_rhabdom_brightness` per lens here.
    pub lens_stats: Option<PathBuf>,
    /// Write the JSON report (pupil, cost, timings) here.
    pub report: Option<PathBuf>,
    /// Time this many frames after one warm-up frame.
    pub bench: Option<usize>,
    /// An equirectangular environment image (PNG, z up), instead of the constant colour.
    pub environment: Option<PathBuf>,
    /// A focusing camera: where it focuses and its aperture; `None` is a pinhole.
    pub focus: Option<Focus>,
    /// A goniometer sweep: one image a pose and the ground truth, instead of one view
    /// ([`crate::sweep`] names the files).
    pub sweep: Option<Sweep>,
}

/// Where a focusing camera focuses, and how wide it opens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Focus {
    pub at: FocusAt,
    pub aperture: Aperture,
}

/// The plane in focus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FocusAt {
    /// This far along the view from the camera (world units).
    Distance(f64),
    /// This far below the cornea at the image centre, along the view (world units; 0 is the
    /// cornea, the lens surface the central ray enters first).
    Depth(f64),
}

/// The aperture of a focusing camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aperture {
    /// Numerical aperture in air, in (0, 1).
    Na(f64),
    /// Working f-number: the focus distance over the aperture's diameter.
    FNumber(f64),
}

impl Focus {
    /// The thin lens for `camera` over `layout`, or `None` where a depth is asked for and the
    /// image centre is off the eye.
    pub fn thin_lens(&self, camera: &Camera, layout: &LensLayout) -> Option<ThinLens> {
        let focus = match self.at {
            FocusAt::Distance(d) => d,
            FocusAt::Depth(d) => camera.cornea_distance(layout)? + d,
        };
        Some(match self.aperture {
            Aperture::Na(na) => ThinLens::from_na(focus, na),
            Aperture::FNumber(n) => ThinLens::from_f_number(focus, n),
        })
    }
}

/// Why a render job failed; input errors name the file.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Layout(#[from] LayoutError),
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The environment map is not a readable image.
    #[error("{}: not a readable environment image: {source}", path.display())]
    Environment {
        path: PathBuf,
        source: image::ImageError,
    },
    /// The camera looks from the point it looks at.
    #[error("{}: the camera's position and target are the same point", layout.display())]
    CameraOnTarget { layout: PathBuf },
    /// A focus depth below the cornea was asked for, but the image centre is off the eye.
    #[error("{}: --focus-depth needs the image centre on the eye: its central ray meets no lens", layout.display())]
    FocusOffEye { layout: PathBuf },
    /// A focus distance at or behind the camera, or an aperture outside its range.
    #[error("the focusing camera needs a focus distance > 0 (it was {focus}) and 0 < NA < 1 (it was {na})")]
    BadFocus { focus: f64, na: f64 },
    /// A focusing camera, a rhabdomere pattern or facet lenses with the UV-grid baseline, which
    /// draws the paper's model only (a pinhole camera, one sphere and one rhabdom disk a lens).
    #[error("the UV-grid baseline draws the paper's model only (a pinhole camera, spheres, disk rhabdoms); {what} needs the hashed method")]
    UvGridModel { what: &'static str },
    /// A facet lens the model cannot trace.
    #[error("{0}")]
    BadFacetLens(String),
    /// The CPU tracer asked for the UV-grid method, which only the GPU draws.
    #[error("the CPU tracer traces the baked lenses; the UV-grid method is a GPU baseline only")]
    CpuUvGrid,
    /// A target error asked of the GPU, which renders a fixed count of samples.
    #[error(
        "a target error is the CPU tracer's: the GPU renders a fixed count of samples (--spp)"
    )]
    GpuTargetError,
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// What a job measured, for the terminal.
#[derive(Clone, Debug)]
pub struct JobSummary {
    pub adapter: String,
    pub lenses: usize,
    pub report: serde_json::Value,
}

/// Median and minimum of a set of seconds.
fn median_min(mut seconds: Vec<f64>) -> (f64, f64) {
    seconds.sort_by(f64::total_cmp);
    (seconds[seconds.len() / 2], seconds[0])
}

// One a run: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
enum Renderer {
    Cpu(CpuRenderer),
    /// Kept between frames (a bench's frames make no GPU objects), over the layout uploaded once.
    Hashed(RefCell<EyeRenderer>, UploadedLayout, Gpu),
    UvGrid(UvGridRenderer, Option<(u32, u32)>, Gpu),
}

impl Renderer {
    fn describe(&self) -> String {
        match self {
            Renderer::Cpu(_) => format!("CPU tracer ({} threads)", rayon::current_num_threads()),
            Renderer::Hashed(_, _, gpu) | Renderer::UvGrid(_, _, gpu) => gpu.describe(),
        }
    }
}

pub fn run(job: &RenderJob) -> Result<JobSummary, JobError> {
    let layout = LensLayout::read(&job.layout)?;
    let mut optics = job.optics.clone();
    if let Some(path) = &job.environment {
        let map = image::open(path).map_err(|source| JobError::Environment {
            path: path.clone(),
            source,
        })?;
        optics.environment_map = Some(std::sync::Arc::new(map.to_rgba8()));
    }
    let framing = Camera::framing(&layout, job.fov);
    let camera = Camera {
        from: job.look_from.unwrap_or(framing.from),
        at: job.look_at.unwrap_or(framing.at),
        up: job.up.unwrap_or(framing.up),
        fov: job.fov,
        thin_lens: None,
    };
    if camera.from.distance(camera.at) == 0.0 {
        return Err(JobError::CameraOnTarget {
            layout: job.layout.clone(),
        });
    }
    if matches!(job.method, Method::UvGrid { .. }) && optics.rhabdom_pattern != RhabdomPattern::Disk
    {
        return Err(JobError::UvGridModel {
            what: "a rhabdomere pattern",
        });
    }
    if let Some(lens) = optics.lens.facet() {
        lens.validate().map_err(JobError::BadFacetLens)?;
        if matches!(job.method, Method::UvGrid { .. }) {
            return Err(JobError::UvGridModel {
                what: "facet lenses",
            });
        }
    }
    if job.focus.is_some() && matches!(job.method, Method::UvGrid { .. }) {
        return Err(JobError::UvGridModel { what: "focusing" });
    }
    // A focusing camera's lens, for each view (a focus depth is measured from its own cornea).
    let focused = |camera: Camera| -> Result<Camera, JobError> {
        let Some(focus) = &job.focus else {
            return Ok(camera);
        };
        let lens = focus
            .thin_lens(&camera, &layout)
            .ok_or_else(|| JobError::FocusOffEye {
                layout: job.layout.clone(),
            })?;
        if !(lens.focus > 0.0 && lens.radius > 0.0 && lens.na() < 1.0 && lens.radius.is_finite()) {
            return Err(JobError::BadFocus {
                focus: lens.focus,
                na: lens.na(),
            });
        }
        Ok(camera.with_thin_lens(Some(lens)))
    };
    if job.quality.backend == Backend::Gpu && job.quality.target_error.is_some() {
        return Err(JobError::GpuTargetError);
    }
    let start = camera;
    let camera = focused(start)?;
    let name = job.layout.display().to_string();
    let (w, h, optics, quality) = (job.width, job.height, &optics, &job.quality);
    let renderer = match (quality.backend, job.method) {
        (Backend::Cpu, Method::UvGrid { .. }) => return Err(JobError::CpuUvGrid),
        (Backend::Cpu, Method::Hashed) => Renderer::Cpu(CpuRenderer::new(&layout, optics)),
        (Backend::Gpu, Method::Hashed) => {
            let gpu = Gpu::new()?;
            let uploaded = gpu.scoped(|| UploadedLayout::new(&gpu, &layout, &name))?;
            Renderer::Hashed(RefCell::new(EyeRenderer::new(&gpu)), uploaded, gpu)
        }
        (Backend::Gpu, Method::UvGrid { cells }) => {
            let gpu = Gpu::new()?;
            Renderer::UvGrid(UvGridRenderer::new(&gpu), cells, gpu)
        }
    };
    // The pupil's dark lenses are judged against the same view without rhabdoms: a second frame.
    // It is read for each lens's mean brightness only, which the first round of samples gives
    // well: the CPU tracer draws it at that fixed count rather than to the target error.
    let without_rhabdoms = optics.without_rhabdoms();
    let judging = quality.with_spp(quality.spp);
    let draw_from = |camera: &Camera, rhabdoms: bool| -> Result<Frame, JobError> {
        let optics = if rhabdoms { optics } else { &without_rhabdoms };
        Ok(match &renderer {
            Renderer::Cpu(r) if rhabdoms => r.render(layout.origin(), camera, quality, w, h),
            Renderer::Cpu(r) => {
                r.without_rhabdoms()
                    .render(layout.origin(), camera, &judging, w, h)
            }
            Renderer::Hashed(r, uploaded, gpu) => {
                let view = View {
                    camera,
                    optics,
                    quality,
                    width: w,
                    height: h,
                };
                r.borrow_mut().render(gpu, uploaded, &view)?
            }
            Renderer::UvGrid(r, cells, gpu) => {
                r.render(gpu, &layout, &name, camera, optics, quality, *cells, w, h)?
            }
        })
    };
    if let Some(sweep) = &job.sweep {
        let report = sweep_poses(job, &layout, sweep, &start, focused, draw_from)?;
        return Ok(JobSummary {
            adapter: renderer.describe(),
            lenses: layout.lenses().len(),
            report,
        });
    }
    let draw_with = |rhabdoms: bool| draw_from(&camera, rhabdoms);
    let draw = || draw_with(true);
    let frame: Frame = draw()?;
    let mut bench = serde_json::Value::Null;
    if let Some(frames) = job.bench.filter(|&n| n > 0) {
        let gpu = match &renderer {
            Renderer::Cpu(_) => None,
            Renderer::Hashed(_, _, gpu) | Renderer::UvGrid(_, _, gpu) => Some(gpu),
        };
        let before = gpu.map(Gpu::created);
        // Each frame's timings, not the frame: a thousand 4K frames would not fit in memory.
        let timed: Vec<(f64, Option<PassSeconds>, f64)> = (0..frames)
            .map(|_| draw().map(|f| (f.gpu_seconds, f.passes, f.readback_seconds)))
            .collect::<Result<_, _>>()?;
        // GPU objects the timed frames made (the hashed method keeps its own: none; the UV grid,
        // a baseline drawn one frame at a time, makes its targets each frame).
        let created = gpu.zip(before).map(|(g, b)| g.created().since(&b));
        let (median, min) = median_min(timed.iter().map(|t| t.0).collect());
        let median_ms = |v: Vec<f64>| (!v.is_empty()).then(|| 1e3 * median_min(v).0);
        let passes: Vec<PassSeconds> = timed.iter().filter_map(|t| t.1).collect();
        let empty_frames = gpu
            .map(|gpu| {
                (0..frames)
                    .map(|_| gpu.empty_frame_seconds())
                    .collect::<Result<Vec<_>, _>>()
            })
            .transpose()?;
        bench = serde_json::json!({
            "frames": frames,
            "median_ms": 1e3 * median,
            "min_ms": 1e3 * min,
            "fps": 1.0 / median,
            "timing": match (quality.backend, frame.timestamps) {
                (Backend::Cpu, _) => "CPU trace wall time",
                (Backend::Gpu, true) => "GPU timestamp queries around the render pass",
                (Backend::Gpu, false) => "submit-to-idle wall time (no timestamp queries)",
            },
            // Medians of each pass's GPU time (timestamp queries around each; the facet pass is the
            // hashed method's), of the readback's wall time, and of an empty submission's: the
            // driver's floor under any frame.
            "passes_ms": (!passes.is_empty()).then(|| serde_json::json!({
                "facets": median_ms(passes.iter().filter_map(|p| p.facets).collect()),
                "shading": median_ms(passes.iter().map(|p| p.shading).collect()),
            })),
            "readback_ms": median_ms(timed.iter().map(|t| t.2).collect()),
            "empty_frame_ms": empty_frames.and_then(median_ms),
            "gpu_objects_made": created.map(|c| serde_json::json!({
                "total": c.total(),
                "buffers": c.buffers,
                "textures": c.textures,
                "texture_views": c.texture_views,
                "bind_groups": c.bind_groups,
            })),
        });
    }
    let stats = lens_stats(&frame, &layout, &camera);
    let tests = mean_tests_per_pixel(&frame);
    let off_rhabdom = lens_stats(&draw_with(false)?, &layout, &camera);
    let pupil = pupil(&stats, &off_rhabdom, &layout, &camera);
    let side = side_pupil(&stats, &layout, &camera, optics);
    let predicted = predicted_pupil(&stats, &layout, &camera, optics);
    let elongation = |ids: &[u32]| pupil_shape(&layout, ids).map(|s| s.elongation());
    let report = serde_json::json!({
        "layout": name,
        "lenses": layout.lenses().len(),
        "method": match job.method { Method::Hashed => "hashed", Method::UvGrid { .. } => "uv-grid" },
        "size": [job.width, job.height],
        "adapter": renderer.describe(),
        "backend": match quality.backend { Backend::Gpu => "gpu", Backend::Cpu => "cpu" },
        // The preset the quality is, knob for knob (null once a knob was changed).
        "preset": Preset::ALL.iter().find(|p| p.quality() == *quality).map(|p| p.name()),
        "quality": {
            "max_events": quality.max_events,
            "spp": quality.spp,
            "fresnel": quality.fresnel,
            "target_error": quality.target_error,
            "max_spp": quality.max_spp,
            "path_depth": quality.path_depth,
            "min_weight": quality.min_weight,
            "split_weight": quality.split_weight,
            "shortcuts": quality.shortcuts,
            "neighbour_rhabdoms": quality.neighbour_rhabdoms,
            "traced_reflections": quality.traced_reflections,
            "facet_pixels": quality.facet_pixels,
            "outline_samples": quality.outline_samples,
            "sampled_reflections": quality.sampled_reflections,
            "sample_facets": quality.sample_facets,
        },
        // The lens model, and a facet lens's optics with what the thick-lens formula gives (µm).
        "optics": {
            "lens": optics.lens.name(),
            "facet_lens": optics.lens.facet().map(|l| serde_json::json!({
                "name": l.name, "diameter_um": l.diameter, "r1_um": l.r1, "r2_um": l.r2,
                "thickness_um": l.thickness, "ior": l.ior, "cone_ior": l.cone_ior,
                "focal_length_um": l.focal_length(), "image_focal_length_um": l.image_focal_length(),
                "rhabdom_depth_um": l.rhabdom_depth(),
            })),
            "rhabdom_spacings": optics.rhabdom,
        },
        "camera": {
            "from": camera.from.to_array(), "at": camera.at.to_array(), "up": camera.up.to_array(), "fov": camera.fov,
            // A focusing camera's lens (null for a pinhole).
            "thin_lens": camera.thin_lens.map(|l| serde_json::json!({
                "focus": l.focus, "aperture_radius": l.radius, "na": l.na(),
            })),
        },
        // The frame's own time, as bench times each frame (CPU: the trace's wall time; GPU: its
        // first frame, pipelines compiled already).
        "seconds": frame.gpu_seconds,
        // Where the CPU tracer's sampling to a target error stopped (null for a fixed count).
        "convergence": frame.convergence.map(|c| serde_json::json!({
            "target_error": c.target_error,
            "estimated_error": c.estimated_error,
            "mean_spp": c.mean_spp,
            "max_spp": c.max_spp,
            "rounds": c.rounds,
            "reached": c.reached,
        })),
        "mean_sphere_tests_per_pixel": tests.spheres,
        // Of those, the tests on the camera rays' paths (the first lens found and neighbouring
        // lenses followed), without the first lens's traced reflections.
        "mean_walk_tests_per_pixel": tests.walk,
        // Ray-disk tests of the pigment layer between the lenses, besides.
        "mean_disk_tests_per_pixel": tests.disks,
        "non_finite_pixels": frame.non_finite_pixels,
        // Pixels one sample of which ran past the driver's loop limit (`Frame`): incomplete.
        "loop_limited_pixels": frame.loop_limited_pixels,
        "pupil": {
            "dark_lenses": pupil.dark_lenses.len(),
            "mean_axis": pupil.mean_axis.map(|a| a.to_array()),
            "angle_to_camera_deg": pupil.angle_to_camera,
            "angular_radius_deg": pupil.angular_radius,
            // Its extent along the eye's long axis over the short one.
            "elongation": elongation(&pupil.dark_lenses),
            // The lenses whose axes face the camera within their pupil radius, from the axes alone
            // (the lenses' imaging without Fresnel reflection: compare with --fresnel off).
            "predicted_by_axes": {
                "dark_lenses": predicted.len(),
                "jaccard": jaccard(&pupil.dark_lenses, &predicted),
                "elongation": elongation(&predicted),
            },
        },
        "side_pupil": {
            "predicted_angle_deg": side.predicted_angle,
            "facing_neighbour_brightness": side.facing,
            "facing_neighbour_lenses": side.facing_lenses,
            "between_neighbours_brightness": side.between,
            "between_neighbours_lenses": side.between_lenses,
            "nearer_axis_brightness": side.inner,
            "nearer_axis_lenses": side.inner_lenses,
        },
        "bench": bench,
    });
    write_png(&job.output, &frame.to_image())?;
    if let Some(path) = &job.lens_stats {
        let mut csv = String::from("id,px,py,pixels,brightness,off_rhabdom_brightness\n");
        for (s, off) in stats.iter().zip(&off_rhabdom) {
            csv += &format!(
                "{},{:.3},{:.3},{},{:.6},{:.6}\n",
                s.id, s.px, s.py, s.pixels, s.brightness, off.brightness
            );
        }
        write_file(path, csv.as_bytes())?;
    }
    if let Some(path) = &job.report {
        let json = serde_json::to_string_pretty(&report).expect("JSON serialises");
        write_file(path, json.as_bytes())?;
    }
    Ok(JobSummary {
        adapter: renderer.describe(),
        lenses: layout.lenses().len(),
        report,
    })
}

/// Every pose of `sweep` from `start`: its image beside the job's output, and the ground truth
/// (each pose's camera, pupil lenses and deep-pseudopupil place, and the layout's axes), written
/// beside it and returned.
fn sweep_poses(
    job: &RenderJob,
    layout: &LensLayout,
    sweep: &Sweep,
    start: &Camera,
    focused: impl Fn(Camera) -> Result<Camera, JobError>,
    draw: impl Fn(&Camera, bool) -> Result<Frame, JobError>,
) -> Result<serde_json::Value, JobError> {
    let mut poses = Vec::new();
    for (azimuth, elevation) in sweep.poses() {
        let camera = focused(pose_camera(start, azimuth, elevation))?;
        let frame = draw(&camera, true)?;
        let stats = lens_stats(&frame, layout, &camera);
        let off_rhabdom = lens_stats(&draw(&camera, false)?, layout, &camera);
        let pupil = pupil(&stats, &off_rhabdom, layout, &camera);
        let image = pose_path(&job.output, azimuth, elevation);
        write_png(&image, &frame.to_image())?;
        let dpp = axes_convergence(layout, &pupil.dark_lenses);
        let dpp_pixels = dpp.and_then(|p| camera.project(p, job.width, job.height));
        poses.push(serde_json::json!({
            "azimuth_deg": azimuth,
            "elevation_deg": elevation,
            "image": image.file_name().map(|n| n.to_string_lossy().into_owned()),
            "camera": {
                "from": camera.from.to_array(), "at": camera.at.to_array(), "up": camera.up.to_array(),
                "direction": camera.direction_from(camera.at).to_array(),
            },
            "pupil_lenses": pupil.dark_lenses,
            "pupil_mean_axis": pupil.mean_axis.map(|a| a.to_array()),
            // Where the pupil lenses' axes converge (world units) and its pixel: the deep
            // pseudopupil's place.
            "dpp_centre": dpp.map(|p| p.to_array()),
            "dpp_centre_px": dpp_pixels.map(|(x, y)| [x, y]),
        }));
    }
    let axes: Vec<[f64; 6]> = (0..layout.lenses().len())
        .map(|i| {
            let c = layout.world_center(i);
            let a = glam::Vec3::from(layout.lenses()[i].axis).as_dvec3();
            [c.x, c.y, c.z, a.x, a.y, a.z]
        })
        .collect();
    let truth = serde_json::json!({
        "layout": job.layout.display().to_string(),
        "size": [job.width, job.height],
        "poses": poses,
        // Every lens: its centre (world units) and its optical axis.
        "lenses": axes,
    });
    let json = serde_json::to_string_pretty(&truth).expect("JSON serialises");
    write_file(&truth_path(&job.output), json.as_bytes())?;
    Ok(truth)
}
