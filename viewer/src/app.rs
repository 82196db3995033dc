//! The application: winit's events turned into the viewer's actions, and each frame put together
//! from the eye (`eye.rs`), the panels (`panel.rs`, `view_panel.rs`) and the window (`gfx.rs`).
//! (Past 500 lines: the event dispatch, the actions and the frame's assembly, with its bookkeeping
//! for scripted runs and the wait when idle, all act on the one `App` state; everything they use
//! has its own file, the clock between frames included: `frame_clock.rs`.)

use crate::background_bake::{BackgroundBake, Polled};
use crate::bake_dialog::{BakeDialog, BakeRequest, Outcome};
use crate::command::vec3_text;
use crate::exports;
use crate::eye::{Drawing, Eye, PupilReading, Refreshed, Shown};
use crate::frame_clock::FrameClock;
use crate::gfx::{Gfx, WindowOptions};
use crate::microscope::{self, Microscope};
use crate::options::{ViewerError, ViewerOptions};
use crate::orbit::Orbit;
use crate::panel::{side_panel, Action, Readout, Settings};
use crate::script::{FrameTime, Script, ORBIT_STEP};
use crate::view_panel::{EyeImage, ViewPanel};
use placement::LensLayout;
use renderer::{Camera, Frame, RenderError, ThinLens};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, OwnedDisplayHandle};
use winit::keyboard::{Key, NamedKey};
use winit::window::WindowId;

/// The default eye, compiled in so that the viewer runs on a fresh checkout with no argument.
const DEFAULT_LAYOUT: &[u8] = include_bytes!("../../assets/default.lens");
/// The default eye's path in the repository, for the `render` command the viewer prints.
const DEFAULT_LAYOUT_PATH: &str = "assets/default.lens";

/// Radians an arrow key turns the view.
const KEY_ORBIT: f64 = 0.08;
/// Zoom factor of `+` (and, inverted, `-`).
const KEY_ZOOM: f64 = 0.9;

fn is_layout(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("lens"))
}

/// Opens the window and runs until it is closed (or `options.frames` have been drawn).
pub fn run(options: ViewerOptions) -> Result<(), ViewerError> {
    // A mesh given at start is baked in the background, as a dropped one is; the default eye shows
    // meanwhile.
    let (layout, path, mesh) = match &options.layout {
        Some(p) if is_layout(p) => (LensLayout::read(p)?, p.display().to_string(), None),
        other => (
            LensLayout::from_bytes(DEFAULT_LAYOUT, Path::new(DEFAULT_LAYOUT_PATH))?,
            DEFAULT_LAYOUT_PATH.to_string(),
            other.clone(),
        ),
    };
    let event_loop = EventLoop::new().map_err(|e| ViewerError::NoDisplay(e.to_string()))?;
    let display = event_loop.owned_display_handle();
    let mut app = App::new(options, layout, path, display);
    // A mesh named at start is baked with `bake`'s defaults; one opened later asks first.
    if let Some(mesh) = mesh {
        app.bake = Some(BackgroundBake::start(BakeRequest::new(mesh)));
    }
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewerError::Window(e.to_string()))?;
    app.result
}

struct App {
    options: ViewerOptions,
    eye: Eye,
    orbit: Orbit,
    settings: Settings,
    readout: Readout,
    display: OwnedDisplayHandle,
    gfx: Option<Gfx>,
    egui_ctx: egui::Context,
    /// Pixels read back and shown (debug views, the UV grid).
    texture: Option<egui::TextureHandle>,
    /// What the renderer's own textures show, while they are what the view shows.
    shown: Option<Shown>,
    view_size: (u32, u32),
    clock: FrameClock,
    /// Whether the camera's text is behind the camera (it catches up with the panel's numbers).
    camera_text_due: bool,
    bake: Option<BackgroundBake>,
    /// The dialog asking how to bake an opened mesh.
    dialog: Option<BakeDialog>,
    /// The bake that made the shown layout, when the viewer baked it.
    baked_from: Option<BakeRequest>,
    shots: u32,
    script: Script,
    /// A failure a scripted run ends on (a background bake's), kept until the run ends.
    failure: Option<ViewerError>,
    result: Result<(), ViewerError>,
}

impl App {
    fn new(
        options: ViewerOptions,
        layout: LensLayout,
        path: String,
        display: OwnedDisplayHandle,
    ) -> App {
        let mut settings = Settings::new(options.preset, options.vsync);
        settings.turntable_frames = options.turntable_frames;
        settings.deepest_focus = microscope::deepest_focus(&layout);
        settings.microscope = Microscope {
            focusing: options.focus_depth.is_some(),
            depth: options.focus_depth.unwrap_or(0.0),
            na: options.na,
        };
        if settings.microscope.focusing {
            settings.quality.spp = settings.quality.spp.max(ThinLens::DEFAULT_SPP);
        }
        settings.light = options.light;
        if let Some(lens) = options.facet_lens {
            settings.optics = settings.optics.clone().with_facet_lens(lens);
        }
        settings.optics = microscope::lit(
            &settings
                .optics
                .clone()
                .with_rhabdom_pattern(options.rhabdom),
            options.light,
        );
        let egui_ctx = egui::Context::default();
        egui_ctx.set_fonts(crate::panel::fonts());
        let orbit = Orbit::from_camera(&Self::start_camera(&options, &layout));
        let mut app = App {
            view_size: options.view_size.unwrap_or((800, 800)),
            eye: Eye::new(layout, path),
            orbit,
            settings,
            readout: Readout::default(),
            display,
            gfx: None,
            egui_ctx,
            texture: None,
            shown: None,
            clock: FrameClock::new(),
            camera_text_due: false,
            bake: None,
            dialog: None,
            baked_from: None,
            shots: 0,
            script: Script::new(&options),
            failure: None,
            result: Ok(()),
            options,
        };
        app.sync_camera_text();
        app
    }

    /// The camera the options ask for, the rest framed as `render` frames it.
    fn start_camera(options: &ViewerOptions, layout: &LensLayout) -> Camera {
        let framing = Camera::framing(layout, options.fov);
        Camera {
            from: options.look_from.unwrap_or(framing.from),
            at: options.look_at.unwrap_or(framing.at),
            up: options.up.unwrap_or(framing.up),
            fov: options.fov,
            thin_lens: None,
        }
    }

    fn sync_camera_text(&mut self) {
        let c = self.orbit.camera();
        self.settings.camera_text = [
            vec3_text(c.from),
            vec3_text(c.at),
            vec3_text(c.up),
            format!("{}", c.fov),
        ];
    }

    /// The `render` command that writes exactly the current view.
    fn render_command(&self) -> String {
        crate::command::render_command(
            &self.camera(),
            self.view_size,
            &self.settings,
            &self.eye.path,
            self.baked_from.as_ref(),
        )
    }

    /// Shows the outcome of an action in the panel.
    fn report(&mut self, outcome: Result<String, ViewerError>) {
        self.readout.status = match outcome {
            Ok(done) => done,
            Err(e) => format!("error: {e}"),
        };
    }

    fn set_layout(&mut self, layout: LensLayout, path: String) {
        self.settings.radius_scale = 1.0;
        let gpu = self.gfx.as_ref().map(|g| &g.gpu);
        if let Err(e) = self.eye.set_layout(layout, path, 1.0, gpu) {
            self.report(Err(e));
        }
        self.orbit = Orbit::from_camera(&Camera::framing(self.eye.shown(), self.orbit.fov));
        self.settings.deepest_focus = microscope::deepest_focus(self.eye.shown());
        self.sync_camera_text();
    }

    /// The view's camera: the orbit's, through the panel's microscope.
    fn camera(&self) -> Camera {
        self.settings
            .microscope
            .apply(self.orbit.camera(), self.eye.shown())
    }

    fn open(&mut self, path: PathBuf) {
        if !is_layout(&path) {
            // A mesh: ask how to bake it.
            self.dialog = Some(BakeDialog::new(path));
            return;
        }
        match LensLayout::read(&path) {
            Ok(layout) => {
                self.set_layout(layout, path.display().to_string());
                self.baked_from = None;
                self.readout.warnings.clear();
            }
            Err(e) => self.report(Err(e.into())),
        }
    }

    /// Shows a finished background bake's layout, or why it failed.
    fn poll_bake(&mut self) {
        let Some(bake) = &self.bake else { return };
        let polled = bake.poll();
        let request = bake.request().clone();
        let baked = match polled {
            Polled::Running(progress) => {
                if progress.is_some() {
                    self.readout.baking = progress;
                }
                return;
            }
            Polled::Done(result) => (*result).map_err(ViewerError::from),
            Polled::Lost => Err(ViewerError::BakeLost {
                mesh: request.mesh.clone(),
            }),
        };
        self.bake = None;
        self.readout.baking = None;
        let mesh = request.mesh.display().to_string();
        match baked {
            Ok(baked) => {
                self.set_layout(baked.layout, format!("{mesh} (baked)"));
                self.readout.status = format!("baked {mesh}");
                self.readout.warnings = baked.report.warnings();
                self.baked_from = Some(request);
            }
            Err(e) => {
                self.readout.status = format!("error: {e}");
                self.failure.get_or_insert(e);
            }
        }
    }

    /// Draws the eye from `camera` with the panel's parameters.
    fn draw(&self, camera: &Camera) -> Result<Frame, RenderError> {
        let g = self.gfx.as_ref().expect("drawn only with a window");
        let optics = &self.settings.optics;
        let camera = self.settings.microscope.apply(*camera, self.eye.shown());
        self.eye.draw(
            &g.gpu,
            &g.renderers,
            &self.settings,
            self.view_size,
            &camera,
            optics,
        )
    }

    fn screenshot(&mut self) -> Result<String, ViewerError> {
        self.shots += 1;
        let path = PathBuf::from(format!("viewer-{:03}.png", self.shots));
        exports::screenshot(&path, &self.orbit.camera(), |c| self.draw(c))?;
        Ok(format!("wrote {}", path.display()))
    }

    fn turntable(&self) -> Result<String, ViewerError> {
        let n = self.settings.turntable_frames;
        let gif = exports::turntable(Path::new("turntable"), &self.orbit, n, |c| self.draw(c))?;
        Ok(format!("wrote {} and its frames", gif.display()))
    }

    fn apply_camera_text(&mut self) {
        match crate::command::camera_from_text(&self.settings.camera_text) {
            Some(camera) => self.orbit = Orbit::from_camera(&camera),
            None => {
                self.readout.status =
                    "camera: three x,y,z vectors and a field of view in degrees".into()
            }
        }
    }

    fn load_environment(&mut self) {
        let path = self.settings.environment_path.trim().to_string();
        if path.is_empty() {
            self.settings.optics.environment_map = None;
            return;
        }
        match image::open(&path) {
            Ok(map) => self.settings.optics.environment_map = Some(Arc::new(map.to_rgba8())),
            Err(source) => self.report(Err(ViewerError::Environment {
                path: path.into(),
                source,
            })),
        }
    }

    fn act(&mut self, action: Action) {
        let typed_camera = action == Action::ApplyCamera;
        match action {
            Action::ResetView => {
                let camera = Self::start_camera(&self.options, self.eye.shown());
                self.orbit = Orbit::from_camera(&camera);
            }
            Action::FrameEye => {
                let fov = self.orbit.fov;
                self.orbit = Orbit::from_camera(&Camera::framing(self.eye.shown(), fov));
            }
            Action::ApplyCamera => self.apply_camera_text(),
            Action::Screenshot => {
                let done = self.screenshot();
                self.report(done);
            }
            Action::Turntable => {
                let done = self.turntable();
                self.report(done);
            }
            Action::Open(path) => self.open(path),
            Action::RadiusScaled => {
                let gpu = self.gfx.as_ref().map(|g| &g.gpu);
                if let Err(e) = self.eye.rescale(self.settings.radius_scale, gpu) {
                    self.report(Err(e));
                }
            }
            Action::LoadEnvironment => self.load_environment(),
            Action::VsyncToggled => {
                if let Some(g) = &mut self.gfx {
                    g.set_vsync(self.settings.vsync);
                }
            }
        }
        if !typed_camera {
            self.sync_camera_text();
        }
    }

    fn key(&mut self, key: &Key) {
        match key {
            Key::Named(NamedKey::ArrowLeft) => self.orbit.rotate(-KEY_ORBIT, 0.0),
            Key::Named(NamedKey::ArrowRight) => self.orbit.rotate(KEY_ORBIT, 0.0),
            Key::Named(NamedKey::ArrowUp) => self.orbit.rotate(0.0, KEY_ORBIT),
            Key::Named(NamedKey::ArrowDown) => self.orbit.rotate(0.0, -KEY_ORBIT),
            Key::Character(c) => match c.as_str() {
                "+" | "=" => self.orbit.zoom(KEY_ZOOM),
                "-" => self.orbit.zoom(1.0 / KEY_ZOOM),
                "r" | "R" => return self.act(Action::ResetView),
                "f" | "F" => return self.act(Action::FrameEye),
                "p" | "P" => return self.act(Action::Screenshot),
                "t" | "T" => return self.act(Action::Turntable),
                _ => return,
            },
            _ => return,
        }
        self.sync_camera_text();
    }

    /// Shows a fresh drawing of the eye.
    fn show_drawing(&mut self, drawing: Drawing, size: [usize; 2]) {
        self.readout.scale_top = drawing.scale_top;
        self.clock.set_frame_ms(drawing.frame_ms);
        let image = egui::ColorImage::from_rgba_unmultiplied(size, &drawing.pixels);
        match &mut self.texture {
            Some(t) => t.set(image, egui::TextureOptions::NEAREST),
            None => {
                let t = self
                    .egui_ctx
                    .load_texture("eye", image, egui::TextureOptions::NEAREST);
                self.texture = Some(t);
            }
        }
    }

    fn show_pupil(&mut self, reading: PupilReading) {
        self.readout.dark_lenses = reading.dark_lenses;
        self.readout.pupil_angle = reading.pupil_angle;
        self.readout.side_pupil = reading.side_pupil;
        self.readout.incomplete_pixels = reading.incomplete_pixels;
    }

    /// One frame: the eye (drawn again only when it changed), the panels, presentation, and a
    /// scripted run's bookkeeping.
    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.poll_bake();
        let Some(g) = &self.gfx else { return };
        if self.script.lose_device_now() {
            g.gpu.device.destroy();
        }
        if let Some(reason) = g.gpu.lost() {
            self.result = Err(RenderError::DeviceLost(reason).into());
            event_loop.exit();
            return;
        }
        if g.minimised() {
            return;
        }
        let orbiting = self.script.orbiting();
        if orbiting {
            self.orbit.rotate(ORBIT_STEP, 0.0);
            self.camera_text_due = true;
        }
        let camera = self.camera();
        let drawn_size = self.view_size;
        let g = self.gfx.as_mut().expect("checked above");
        let (gpu, renderers) = (&g.gpu, &mut g.renderers);
        let start = Instant::now();
        let refreshed = self
            .eye
            .refresh(gpu, renderers, &self.settings, drawn_size, &camera);
        let eye_ms = 1e3 * start.elapsed().as_secs_f64();
        let drew = match &refreshed {
            Some(Ok(Refreshed::Drawn(_))) => "readback",
            Some(Ok(Refreshed::Shown(Shown::Preview, _))) => "preview",
            Some(Ok(Refreshed::Shown(Shown::Refined { rows, height, .. }, _)))
                if rows == height =>
            {
                "full"
            }
            Some(Ok(Refreshed::Shown(Shown::Sharpened { to, height, .. }, _))) if to == height => {
                "sharp"
            }
            Some(Ok(Refreshed::Shown(..))) => "band",
            Some(Ok(Refreshed::Pupil(_))) => "converged",
            _ => "none",
        };
        let settled = self.eye.settled(renderers);
        let refining = self.eye.refining(renderers);
        let mut fresh = false;
        match refreshed {
            Some(Ok(Refreshed::Drawn(drawing))) => {
                let size = [drawn_size.0 as usize, drawn_size.1 as usize];
                self.shown = None;
                self.show_drawing(drawing, size);
            }
            Some(Ok(Refreshed::Shown(shown, ms))) => {
                fresh = true;
                self.shown = Some(shown);
                self.clock.set_frame_ms(ms);
                self.readout.scale_top = None;
            }
            Some(Ok(Refreshed::Pupil(reading))) => self.show_pupil(reading),
            Some(Err(e)) => self.report(Err(e.into())),
            None => {}
        }
        // What changes every frame while the view moves (the frame rate, the camera's numbers,
        // the render command) reaches the panel when the clock says.
        if let Some(numbers) = self.clock.eye_done(settled, refining) {
            self.readout.fps = numbers.fps;
            self.readout.frame_ms = numbers.frame_ms;
            if std::mem::take(&mut self.camera_text_due) {
                self.sync_camera_text();
            }
            self.readout.command = self.render_command();
        }
        self.readout.view_size = self.view_size;
        self.readout.lenses = self.eye.shown().lenses().len();
        self.readout.layout = self.eye.path.clone();

        let g = self.gfx.as_mut().expect("checked above");
        let image = match (self.shown, &self.texture) {
            (Some(_), _) => EyeImage::Native { size: drawn_size },
            (None, Some(t)) => EyeImage::Pixels(t),
            (None, None) => EyeImage::Nothing,
        };
        let input = g.egui_state.take_egui_input(&g.window);
        let mut actions = Vec::new();
        let mut wanted_size = self.view_size;
        let mut eye_rect = None;
        let (settings, readout) = (&mut self.settings, &self.readout);
        let view = ViewPanel {
            image,
            debug: settings.debug,
            layout: self.eye.shown(),
            frame: self.eye.frame.as_ref(),
            fixed_size: self.options.view_size,
        };
        let (orbit, dialog) = (&mut self.orbit, &mut self.dialog);
        let mut decided = None;
        let output = self.egui_ctx.run_ui(input, |ui| {
            if let Some(d) = dialog.as_mut() {
                decided = d.show(ui.ctx());
            }
            egui::Panel::left("settings")
                .resizable(true)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        actions = side_panel(ui, settings, readout);
                    });
                });
            // No fill: the eye beneath shows through (filling a million pixels costs a software
            // driver about 40 ms a frame).
            egui::CentralPanel::default()
                .frame(egui::Frame::NONE)
                .show(ui, |ui| (wanted_size, eye_rect) = view.show(ui, orbit));
        });
        let dragged = self.egui_ctx.egui_is_using_pointer();
        self.view_size = wanted_size;
        match decided {
            Some(Outcome::Bake(request)) => {
                self.dialog = None;
                self.bake = Some(BackgroundBake::start(request));
            }
            Some(Outcome::Cancel) => self.dialog = None,
            None => {}
        }
        for action in actions {
            self.act(action);
        }
        if dragged {
            self.camera_text_due = true;
        }
        let baking = self.bake.is_some();
        let capture = self.script.capture_now(baking, settled).map(Path::to_owned);
        // egui asks for another frame soon (an animation, a text cursor blinking), or not at all.
        let egui_wants = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_none_or(|v| v.repaint_delay < std::time::Duration::from_secs(1));
        let g = self.gfx.as_mut().expect("checked above");
        let (shown, capture) = (self.shown, capture.as_deref());
        if let Err(e) = g.present(&self.egui_ctx, output, eye_rect, shown, fresh, capture) {
            self.result = Err(e);
        }
        let interval = self.clock.presented();
        g.renderers
            .progressive
            .set_rest_of_frame(interval - 1e-3 * eye_ms);
        self.script.record(FrameTime {
            interval_ms: 1e3 * interval,
            eye_ms,
            drew,
            orbiting,
        });
        if let Some((w, h)) = self.script.frame_drawn(baking) {
            let _ = g
                .window
                .request_inner_size(winit::dpi::LogicalSize::new(w, h));
        }
        self.script.view_settled(settled);
        if self.script.finished(settled) {
            // The run ends once the window has drawn its frames at its final size; a failed one
            // writes nothing.
            let (command, n) = (self.render_command(), self.settings.turntable_frames);
            // The settled view as the window shows it, read back, where it is the final view.
            let shown = self
                .eye
                .frame
                .as_ref()
                .filter(|f| (f.width, f.height) == self.view_size);
            let finished = match self.failure.take() {
                Some(e) => Err(e),
                None => self
                    .script
                    .finish(&self.orbit, n, &command, shown, |c| self.draw(c)),
            };
            if let Err(e) = finished {
                self.result = Err(e);
            }
            event_loop.exit();
            return;
        }
        // Frame after frame while anything is still to draw; once the view has settled and
        // nothing else moves, the window waits for an event (and the CPU rests).
        let busy = !settled || baking || egui_wants || self.dialog.is_some();
        if busy || self.script.active() {
            g.window.request_redraw();
        }
    }

    /// One window event (see [`ApplicationHandler::window_event`], which guards it).
    fn handle(&mut self, event_loop: &ActiveEventLoop, event: WindowEvent) {
        let Some(g) = &mut self.gfx else { return };
        let response = g.egui_state.on_window_event(&g.window, &event);
        // The window's own events draw a frame (a settled view waits for them); egui counts a
        // redraw among them, which would draw for ever.
        let window = g.window.clone();
        if response.repaint && !matches!(event, WindowEvent::RedrawRequested) {
            window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => event_loop.exit(),
            WindowEvent::Resized(size) => g.resize(size.width, size.height),
            WindowEvent::DroppedFile(path) => {
                self.open(path);
                window.request_redraw();
            }
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } if !response.consumed && !self.egui_ctx.egui_wants_keyboard_input() => {
                self.key(&logical_key);
                window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        let window = WindowOptions {
            size: self.options.window,
            vsync: self.settings.vsync,
            capture: self.options.capture_window.is_some(),
            frame_budget: self.options.frame_budget,
            display: &self.display,
            egui_ctx: &self.egui_ctx,
        };
        let started = Gfx::new(event_loop, window).and_then(|gfx| {
            self.eye
                .rescale(self.settings.radius_scale, Some(&gfx.gpu))?;
            Ok(gfx)
        });
        match started {
            Ok(gfx) => {
                self.readout.adapter = gfx.gpu.describe();
                gfx.window.request_redraw();
                self.gfx = Some(gfx);
            }
            Err(e) => {
                self.result = Err(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let Err(message) = crate::guard::catching(|| self.handle(event_loop, event)) {
            // A window destroyed under a frame panics inside winit: that is the window closing.
            let gone = self
                .gfx
                .as_ref()
                .is_none_or(|g| crate::guard::catching(|| g.window.inner_size()).is_err());
            if !gone {
                self.result = Err(ViewerError::Window(format!("a frame failed: {message}")));
            }
            event_loop.exit();
        }
    }
}
