//! `viewer`: orbit a baked eye and watch its pseudopupil move. A thin command line over
//! [`viewer::run`].

use clap::Parser;
use renderer::optics::{Light, RhabdomPattern};
use renderer::parse;
use std::path::PathBuf;
use std::process::ExitCode;
use viewer::{ViewerError, ViewerOptions};

/// Open a .lens layout (or the embedded default eye) in a window: drag to orbit, right-drag to
/// pan, scroll to zoom; every optical parameter live in the side panel.
///
/// Examples:
///   viewer                                   (the default eye)
///   viewer eye.lens
///   viewer eye.lens --frames 5 --screenshot shot.png --size 256   (for scripts)
#[derive(Parser, Debug)]
#[command(name = "viewer", version, verbatim_doc_comment)]
struct Args {
    /// The layout to open, or a mesh (OBJ, glTF, GLB, STL) to bake in the background and show
    /// [default: the embedded default eye].
    layout: Option<PathBuf>,
    /// Camera position, as `render` takes it.
    #[arg(long, value_parser = parse::parse_vec3, allow_hyphen_values = true)]
    look_from: Option<glam::DVec3>,
    #[arg(long, value_parser = parse::parse_vec3, allow_hyphen_values = true)]
    look_at: Option<glam::DVec3>,
    #[arg(long, value_parser = parse::parse_vec3, allow_hyphen_values = true)]
    up: Option<glam::DVec3>,
    /// Vertical field of view in degrees.
    #[arg(long, default_value_t = renderer::Camera::DEFAULT_FOV)]
    fov: f64,
    /// Quality preset: fast | balanced | high.
    #[arg(long, default_value = "balanced", value_parser = ["fast", "balanced", "high"])]
    preset: String,
    /// Eye view size, WxH or N [default: the window's central panel].
    #[arg(long, value_parser = parse::parse_size)]
    size: Option<(u32, u32)>,
    /// Exit after this many frames.
    #[arg(long)]
    frames: Option<u64>,
    /// With --frames: write the view here (a PNG identical to `render` of the same view) on exit.
    #[arg(long, requires = "frames")]
    screenshot: Option<PathBuf>,
    /// With --frames: write the whole window (panel included) here on exit.
    #[arg(long, requires = "frames", value_name = "PNG")]
    capture_window: Option<PathBuf>,
    /// With --frames: write a turntable (PNG frames and turntable.gif) into this folder on exit.
    #[arg(long, requires = "frames", value_name = "DIR")]
    turntable: Option<PathBuf>,
    /// Frames in a turntable.
    #[arg(long, default_value_t = 36, value_parser = clap::value_parser!(u32).range(2..=720))]
    turntable_frames: u32,
    /// With --frames: resize the window to WxH halfway through (checks that resizing works).
    #[arg(long, requires = "frames", value_parser = parse::parse_size, value_name = "WxH")]
    resize_to: Option<(u32, u32)>,
    /// Do not wait for the display's refresh between frames.
    #[arg(long)]
    no_vsync: bool,
    /// Seconds of drawing a frame may take while the view moves; a longer full view is
    /// previewed at a third of its size instead [default: 0.05].
    #[arg(long, value_name = "SECONDS", value_parser = parse_budget)]
    frame_budget: Option<f64>,
    /// With --frames: print the `render` command for the final view on exit (for a mesh the
    /// viewer baked, after the `bake` command that makes its layout).
    #[arg(long, requires = "frames")]
    print_command: bool,
    /// Start as a microscope focused this far below the cornea at the view's centre (layout
    /// units; the eye's radius of curvature focuses at its centre, where the deep pseudopupil forms).
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    focus_depth: Option<f64>,
    /// The microscope's numerical aperture.
    #[arg(long, default_value_t = renderer::ThinLens::DEFAULT_NA, value_parser = parse_na)]
    na: f64,
    /// The rhabdom: disk (one a lens) or fly (a fly's seven rhabdomere tips).
    #[arg(long, default_value = "disk", value_parser = ["disk", "fly"])]
    rhabdom: String,
    /// Facet lenses from the literature (drosophila or apis) instead of the paper's spheres.
    #[arg(long, value_parser = ["drosophila", "apis"])]
    optics: Option<String>,
    /// The light: ortho (from outside) or antidromic (from inside the head: the tips glow).
    #[arg(long, default_value = "ortho", value_parser = ["ortho", "antidromic"])]
    light: String,
    /// The window's inner size in logical pixels.
    #[arg(long, value_parser = parse::parse_size, value_name = "WxH", default_value = "1200x800")]
    window: (u32, u32),
    /// A scripted orbit: turn the view a little each of N frames, then hold still until the view
    /// is drawn whole and its pupil read, and exit.
    #[arg(long, value_name = "N")]
    orbit_frames: Option<u64>,
    /// With --orbit-frames: start the orbit once the first view has settled, as a user turns an
    /// eye the window has shown (the bands then follow the rows' costs as last drawn).
    #[arg(long, requires = "orbit_frames")]
    orbit_after_settle: bool,
    /// With --orbit-frames: write every frame's time, the orbit's frame rate and the time the
    /// view took to settle after it, as JSON.
    #[arg(long, requires = "orbit_frames", value_name = "JSON")]
    timings: Option<PathBuf>,
    /// Fault injection for tests: destroy the GPU device before frame N.
    #[arg(long, hide = true, value_name = "N")]
    lose_device_at_frame: Option<u64>,
}

fn parse_na(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(na) if na > 0.0 && na < 1.0 => Ok(na),
        _ => Err(format!("'{text}': a numerical aperture in (0, 1)")),
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    let options = ViewerOptions {
        layout: args.layout,
        look_from: args.look_from,
        look_at: args.look_at,
        up: args.up,
        fov: args.fov,
        preset: renderer::Preset::from_name(&args.preset).expect("clap checks the name"),
        frames: args.frames,
        screenshot: args.screenshot,
        capture_window: args.capture_window,
        turntable: args.turntable,
        resize_to: args.resize_to,
        turntable_frames: args.turntable_frames,
        view_size: args.size,
        vsync: !args.no_vsync,
        frame_budget: args
            .frame_budget
            .unwrap_or(ViewerOptions::DEFAULT.frame_budget),
        lose_device_at_frame: args.lose_device_at_frame,
        print_command: args.print_command,
        focus_depth: args.focus_depth,
        na: args.na,
        rhabdom: RhabdomPattern::from_name(&args.rhabdom).expect("clap checks the name"),
        light: Light::from_name(&args.light).expect("clap checks the name"),
        facet_lens: args
            .optics
            .map(|name| placement::FacetLens::from_name(&name).expect("clap checks the name")),
        window: args.window,
        orbit_frames: args.orbit_frames,
        orbit_after_settle: args.orbit_after_settle,
        timings: args.timings,
    };
    match viewer::run(options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            let hint = match error {
                ViewerError::Render(renderer::RenderError::NoAdapter(_)) => {
                    "; install a Vulkan driver (on Linux without a GPU: apt-get install \
                     mesa-vulkan-drivers libvulkan1) or set WGPU_BACKEND"
                }
                _ => "",
            };
            eprintln!("error: {error}{hint}");
            let input = matches!(error, ViewerError::Layout(_));
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}

/// A frame budget: a finite number of seconds, not negative.
fn parse_budget(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a number of seconds (0 or more)")),
    }
}
