//! What the viewer is started with, and what can go wrong.

use renderer::optics::{Light, RhabdomPattern};
use renderer::Preset;
use std::path::PathBuf;

/// The viewer's start-up options (`viewer --help`).
#[derive(Clone, Debug, PartialEq)]
pub struct ViewerOptions {
    /// The layout to open, or a mesh to bake and show; `None` shows the embedded default eye.
    ///
    /// Default value: `None`.
    pub layout: Option<PathBuf>,
    /// Camera fields as `render` takes them; `None` frames the eye from its mean axis.
    ///
    /// Default value: `None` (each).
    pub look_from: Option<glam::DVec3>,
    pub look_at: Option<glam::DVec3>,
    pub up: Option<glam::DVec3>,
    /// Vertical field of view in degrees.
    ///
    /// Default value: `30`.
    pub fov: f64,
    /// Quality preset at start.
    ///
    /// Default value: [`Preset::Balanced`].
    pub preset: Preset,
    /// Inner size of the window in logical pixels.
    ///
    /// Default value: `(1200, 800)`.
    pub window: (u32, u32),
    /// Exit after this many frames (with `screenshot`, after writing it): for scripts and tests.
    ///
    /// Default value: `None`.
    pub frames: Option<u64>,
    /// Write the view as a PNG here when exiting after `frames`.
    ///
    /// Default value: `None`.
    pub screenshot: Option<PathBuf>,
    /// Write the whole window (panel included) as a PNG here when exiting after `frames`.
    ///
    /// Default value: `None`.
    pub capture_window: Option<PathBuf>,
    /// Write a turntable (PNG frames and an animated GIF) into this folder when exiting after
    /// `frames`.
    ///
    /// Default value: `None`.
    pub turntable: Option<PathBuf>,
    /// Frames in a turntable.
    ///
    /// Default value: `36`.
    pub turntable_frames: u32,
    /// With `frames`: resize the window to this logical size halfway through (a resize check).
    ///
    /// Default value: `None`.
    pub resize_to: Option<(u32, u32)>,
    /// Size of the eye view (the image `render` would write), overriding the window's panel.
    ///
    /// Default value: `None`.
    pub view_size: Option<(u32, u32)>,
    /// Wait for the display's refresh (vsync) between frames.
    ///
    /// Default value: `true`.
    pub vsync: bool,
    /// Seconds of drawing a frame may take while the view moves: where the full view would take
    /// longer (as its rows cost when last drawn), a third-size preview is drawn instead.
    ///
    /// Default value: `0.05` (20 frames a second, what llvmpipe on 2 cores holds).
    pub frame_budget: f64,
    /// Fault injection, for tests: destroy the GPU device before this frame, as a driver reset
    /// would.
    ///
    /// Default value: `None`.
    pub lose_device_at_frame: Option<u64>,
    /// When exiting after `frames`, print the panel's `render` command for the final view to
    /// stdout (preceded by the `bake` command of a mesh the viewer baked).
    ///
    /// Default value: `false`.
    pub print_command: bool,
    /// Start as a microscope focused this far below the cornea at the view's centre (layout
    /// units); `None` is a pinhole.
    ///
    /// Default value: `None`.
    pub focus_depth: Option<f64>,
    /// The microscope's numerical aperture.
    ///
    /// Default value: [`renderer::ThinLens::DEFAULT_NA`].
    pub na: f64,
    /// The rhabdom's pattern at start.
    ///
    /// Default value: [`RhabdomPattern::Disk`].
    pub rhabdom: RhabdomPattern,
    /// The light at start.
    ///
    /// Default value: [`Light::Ortho`].
    pub light: Light,
    /// Facet lenses at start (`None`: the paper's spheres).
    ///
    /// Default value: `None`.
    pub facet_lens: Option<placement::FacetLens>,
    /// A scripted orbit: turn the view a step (`script::ORBIT_STEP`) each of this many
    /// frames, then hold still until the view settles, and exit.
    ///
    /// Default value: `None`.
    pub orbit_frames: Option<u64>,
    /// Start the scripted orbit once the first view has settled (drawn whole, its pupil read), as
    /// a user turns an eye the window has shown, instead of at the first frame.
    ///
    /// Default value: `false`.
    pub orbit_after_settle: bool,
    /// Write every frame's time (and the orbit's frame rate, and the time the view took to settle
    /// after it) here as JSON when exiting after `frames` or `orbit_frames`.
    ///
    /// Default value: `None`.
    pub timings: Option<PathBuf>,
}

impl ViewerOptions {
    pub const DEFAULT: ViewerOptions = ViewerOptions {
        layout: None,
        look_from: None,
        look_at: None,
        up: None,
        fov: renderer::Camera::DEFAULT_FOV,
        preset: Preset::Balanced,
        window: (1200, 800),
        frames: None,
        screenshot: None,
        capture_window: None,
        turntable: None,
        resize_to: None,
        turntable_frames: 36,
        view_size: None,
        vsync: true,
        frame_budget: crate::progressive::Progressive::FRAME_BUDGET,
        lose_device_at_frame: None,
        print_command: false,
        focus_depth: None,
        na: renderer::ThinLens::DEFAULT_NA,
        rhabdom: RhabdomPattern::Disk,
        light: Light::Ortho,
        facet_lens: None,
        orbit_frames: None,
        orbit_after_settle: false,
        timings: None,
    };
}

impl Default for ViewerOptions {
    fn default() -> Self {
        Self::DEFAULT.clone()
    }
}

/// Why the viewer stopped, or what the panel reports as failed.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// No window system to open a window on.
    #[error("no display to open a window on ({0}); `render LAYOUT -o OUT.png` draws without one")]
    NoDisplay(String),
    #[error(transparent)]
    Layout(#[from] placement::LayoutError),
    #[error(transparent)]
    Render(#[from] renderer::RenderError),
    /// A mesh baked in the background failed.
    #[error(transparent)]
    Bake(#[from] placement::BakeError),
    /// The background bake ended without a result.
    #[error("{}: the bake stopped without a result", mesh.display())]
    BakeLost { mesh: PathBuf },
    /// A screenshot, turntable frame or GIF that could not be made.
    #[error(transparent)]
    Output(#[from] renderer::OutputError),
    /// The window's pixels could not be read back for `--capture-window`.
    #[error("{}: cannot read the window back: {source}", path.display())]
    Capture {
        path: PathBuf,
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// An environment map that is not a readable image.
    #[error("{}: not a readable image: {source}", path.display())]
    Environment {
        path: PathBuf,
        source: image::ImageError,
    },
    #[error("the window system failed: {0}")]
    Window(String),
}
