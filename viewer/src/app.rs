//! The window: winit events, the eye drawn by `renderer` and read back each frame, egui on top.

use crate::bake_dialog::{BakeDialog, BakeRequest, Outcome};
use crate::command::vec3_text;
use crate::options::{ViewerError, ViewerOptions};
use crate::orbit::Orbit;
use crate::overlay::{self, DebugView};
use crate::panel::{side_panel, Action, Readout, Settings};
use placement::{LensLayout, Progress};
use renderer::{
    lens_stats, pupil, side_pupil, Camera, Frame, Gpu, HashedRenderer, UploadedLayout,
    UvGridRenderer, View,
};
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc};
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, OwnedDisplayHandle};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// The default eye, compiled in so that the viewer runs on a fresh checkout with no argument.
const DEFAULT_LAYOUT: &[u8] = include_bytes!("../../assets/default.lens");
/// The default eye's path in the repository, for the `render` command the viewer prints.
const DEFAULT_LAYOUT_PATH: &str = "assets/default.lens";

/// Opens the window and runs until it is closed (or `options.frames` have been drawn).
pub fn run(options: ViewerOptions) -> Result<(), ViewerError> {
    // A mesh given at start is baked in the background, as a dropped one is; the default eye shows
    // meanwhile.
    let is_layout = |p: &Path| {
        p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("lens"))
    };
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
        app.start_bake(BakeRequest::new(mesh));
    }
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewerError::Window(e.to_string()))?;
    app.result
}

/// The panel's font: egui's own fonts are not in this build's registry, so DejaVu Sans (in
/// `assets/fonts`, licence beside it) is compiled in for every text style.
fn fonts() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "DejaVuSans".into(),
        Arc::new(egui::FontData::from_static(include_bytes!(
            "../../assets/fonts/DejaVuSans.ttf"
        ))),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts
            .families
            .entry(family)
            .or_default()
            .push("DejaVuSans".into());
    }
    fonts
}

/// A background bake's messages: progress, then the layout and its warnings (or why not).
enum BakeMessage {
    Progress(String, f32),
    Done(Box<Result<(LensLayout, Vec<String>), String>>, BakeRequest),
}

/// Everything the drawn eye depends on.
#[derive(Clone, Debug, PartialEq)]
struct EyeKey {
    camera: Camera,
    view_size: (u32, u32),
    optics: renderer::Optics,
    quality: renderer::Quality,
    uv_grid: bool,
    debug: DebugView,
    /// Bumped whenever the shown layout changes.
    layout: u64,
}

struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    hashed: HashedRenderer,
    uv_grid: UvGridRenderer,
    uploaded: UploadedLayout,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
}

struct App {
    options: ViewerOptions,
    /// The layout as opened, and as shown (radii scaled).
    base: LensLayout,
    shown: LensLayout,
    path: String,
    orbit: Orbit,
    settings: Settings,
    readout: Readout,
    display: OwnedDisplayHandle,
    gfx: Option<Gfx>,
    egui_ctx: egui::Context,
    texture: Option<egui::TextureHandle>,
    frame: Option<Frame>,
    view_size: (u32, u32),
    frames: u64,
    last: Instant,
    bake: Option<mpsc::Receiver<BakeMessage>>,
    /// The dialog asking how to bake an opened mesh.
    dialog: Option<BakeDialog>,
    /// The bake that made the shown layout, when the viewer baked it.
    baked_from: Option<BakeRequest>,
    shots: u32,
    /// What the current eye image was drawn for, and the shown layout's generation.
    drawn: Option<EyeKey>,
    generation: u64,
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
        let egui_ctx = egui::Context::default();
        egui_ctx.set_fonts(fonts());
        let orbit = Orbit::from_camera(&Self::start_camera(&options, &layout));
        let mut app = App {
            view_size: options.view_size.unwrap_or((800, 800)),
            base: layout.clone(),
            shown: layout,
            path,
            orbit,
            settings,
            readout: Readout::default(),
            display,
            gfx: None,
            egui_ctx,
            texture: None,
            frame: None,
            frames: 0,
            last: Instant::now(),
            bake: None,
            dialog: None,
            baked_from: None,
            shots: 0,
            drawn: None,
            generation: 0,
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
            &self.orbit.camera(),
            self.view_size,
            &self.settings,
            &self.path,
            self.baked_from.as_ref(),
        )
    }

    fn set_layout(&mut self, layout: LensLayout, path: String) {
        self.base = layout;
        self.path = path;
        self.settings.radius_scale = 1.0;
        self.rescale();
        self.orbit = Orbit::from_camera(&Camera::framing(&self.shown, self.orbit.fov));
        self.sync_camera_text();
    }

    /// Applies the radius scale to the shown layout and uploads it.
    fn rescale(&mut self) {
        self.shown = match self.base.with_radius_scale(self.settings.radius_scale) {
            Ok(shown) => shown,
            Err(e) => {
                self.readout.status = e.to_string();
                self.base.clone()
            }
        };
        self.generation += 1;
        if let Some(g) = &mut self.gfx {
            match UploadedLayout::new(&g.gpu, &self.shown, &self.path) {
                Ok(u) => g.uploaded = u,
                Err(e) => self.readout.status = e.to_string(),
            }
        }
    }

    fn open(&mut self, path: PathBuf) {
        let is_layout = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("lens"));
        if is_layout {
            match LensLayout::read(&path) {
                Ok(layout) => {
                    self.set_layout(layout, path.display().to_string());
                    self.baked_from = None;
                    self.readout.warnings.clear();
                }
                Err(e) => self.readout.status = e.to_string(),
            }
            return;
        }
        // A mesh: ask how to bake it.
        self.dialog = Some(BakeDialog::new(path));
    }

    /// Bakes in the background; [`Self::poll_bake`] shows the layout when done.
    fn start_bake(&mut self, request: BakeRequest) {
        let (tx, rx) = mpsc::channel();
        self.bake = Some(rx);
        std::thread::spawn(move || {
            let progress_tx = tx.clone();
            let mut progress = move |p: Progress| {
                let (text, fraction) = match p {
                    Progress::Stage(stage) => (stage.to_string(), 0.0),
                    Progress::Relax { iteration, max, .. } => (
                        format!("relaxing {iteration}/{max}"),
                        iteration as f32 / max.max(1) as f32,
                    ),
                };
                let _ = progress_tx.send(BakeMessage::Progress(text, fraction));
            };
            let result = placement::bake(&request.mesh, &request.options(), &mut progress)
                .map(|b| {
                    let warnings = b.report.warnings();
                    (b.layout, warnings)
                })
                .map_err(|e| e.to_string());
            let _ = tx.send(BakeMessage::Done(Box::new(result), request));
        });
    }

    fn poll_bake(&mut self) {
        let Some(rx) = &self.bake else { return };
        let mut done = None;
        while let Ok(message) = rx.try_recv() {
            match message {
                BakeMessage::Progress(text, f) => self.readout.baking = Some((text, f)),
                BakeMessage::Done(result, request) => done = Some((*result, request)),
            }
        }
        if let Some((result, request)) = done {
            self.bake = None;
            self.readout.baking = None;
            let path = request.mesh.display().to_string();
            match result {
                Ok((layout, warnings)) => {
                    self.set_layout(layout, format!("{path} (baked)"));
                    self.readout.status = format!("baked {path}");
                    self.readout.warnings = warnings;
                    self.baked_from = Some(request);
                }
                Err(e) => self.readout.status = format!("error: {e}"),
            }
        }
    }

    /// Draws the eye at `view_size` from `camera` with the panel's parameters.
    fn draw_eye(&self, camera: &Camera) -> Result<Frame, renderer::RenderError> {
        self.draw_eye_with(camera, &self.settings.optics)
    }

    /// The same with other optics (the pupil's view without rhabdoms).
    fn draw_eye_with(
        &self,
        camera: &Camera,
        optics: &renderer::Optics,
    ) -> Result<Frame, renderer::RenderError> {
        let g = self.gfx.as_ref().expect("drawn only with a window");
        let (w, h) = self.view_size;
        let s = &self.settings;
        if s.uv_grid {
            return g.uv_grid.render(
                &g.gpu,
                &self.shown,
                &self.path,
                camera,
                optics,
                &s.quality,
                None,
                w,
                h,
            );
        }
        let view = View {
            camera,
            optics,
            quality: &s.quality,
            width: w,
            height: h,
        };
        g.hashed.render_uploaded(&g.gpu, &g.uploaded, &view)
    }

    fn write_png(path: &Path, frame: &Frame) -> Result<(), ViewerError> {
        let mut png = Vec::new();
        frame
            .to_image()
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(|e| ViewerError::Output(format!("{}: cannot encode: {e}", path.display())))?;
        placement::write_atomically(path, &png)
            .map_err(|e| ViewerError::Output(format!("{}: cannot write: {e}", path.display())))
    }

    fn screenshot(&mut self, path: Option<PathBuf>) -> Result<PathBuf, ViewerError> {
        let path = path.unwrap_or_else(|| {
            self.shots += 1;
            PathBuf::from(format!("viewer-{:03}.png", self.shots))
        });
        let frame = self.draw_eye(&self.orbit.camera())?;
        Self::write_png(&path, &frame)?;
        Ok(path)
    }

    /// `n` frames orbiting the eye once about its up axis, into `dir`: PNGs and an animated GIF.
    fn turntable(&mut self, dir: &Path, n: u32) -> Result<PathBuf, ViewerError> {
        std::fs::create_dir_all(dir)
            .map_err(|e| ViewerError::Output(format!("{}: {e}", dir.display())))?;
        let n = n.max(2);
        let mut gif_frames = Vec::new();
        for k in 0..n {
            let mut orbit = self.orbit;
            orbit.rotate(std::f64::consts::TAU * k as f64 / n as f64, 0.0);
            let frame = self.draw_eye(&orbit.camera())?;
            Self::write_png(&dir.join(format!("frame_{k:03}.png")), &frame)?;
            gif_frames.push(image::Frame::from_parts(
                frame.to_image(),
                0,
                0,
                image::Delay::from_numer_denom_ms(80, 1),
            ));
        }
        let gif_path = dir.join("turntable.gif");
        let mut bytes = Vec::new();
        {
            let mut encoder = image::codecs::gif::GifEncoder::new(&mut bytes);
            encoder
                .set_repeat(image::codecs::gif::Repeat::Infinite)
                .and_then(|_| encoder.encode_frames(gif_frames))
                .map_err(|e| ViewerError::Output(format!("{}: {e}", gif_path.display())))?;
        }
        placement::write_atomically(&gif_path, &bytes)
            .map_err(|e| ViewerError::Output(format!("{}: {e}", gif_path.display())))?;
        Ok(gif_path)
    }

    fn act(&mut self, action: Action) {
        let typed_camera = action == Action::ApplyCamera;
        match action {
            Action::ResetView => {
                self.orbit = Orbit::from_camera(&Self::start_camera(&self.options, &self.shown));
            }
            Action::FrameEye => {
                let fov = self.orbit.fov;
                self.orbit = Orbit::from_camera(&Camera::framing(&self.shown, fov));
            }
            Action::ApplyCamera => {
                let t = &self.settings.camera_text;
                let parsed = (
                    renderer::parse::parse_vec3(&t[0]).ok(),
                    renderer::parse::parse_vec3(&t[1]).ok(),
                    renderer::parse::parse_vec3(&t[2]).ok(),
                    t[3].trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|f| (1.0..179.0).contains(f)),
                );
                match parsed {
                    (Some(from), Some(at), Some(up), Some(fov)) if from != at => {
                        self.orbit = Orbit::from_camera(&Camera { from, at, up, fov });
                    }
                    _ => {
                        self.readout.status =
                            "camera: three x,y,z vectors and a field of view in degrees".into()
                    }
                }
            }
            Action::Screenshot => {
                self.readout.status = match self.screenshot(None) {
                    Ok(p) => format!("wrote {}", p.display()),
                    Err(e) => e.to_string(),
                }
            }
            Action::Turntable => {
                let n = self.settings.turntable_frames;
                self.readout.status = match self.turntable(Path::new("turntable"), n) {
                    Ok(p) => format!("wrote {} and its frames", p.display()),
                    Err(e) => e.to_string(),
                }
            }
            Action::Open(path) => self.open(path),
            Action::RadiusScaled => self.rescale(),
            Action::LoadEnvironment => {
                let path = self.settings.environment_path.trim().to_string();
                if path.is_empty() {
                    self.settings.optics.environment_map = None;
                } else {
                    match image::open(&path) {
                        Ok(map) => {
                            self.settings.optics.environment_map = Some(Arc::new(map.to_rgba8()))
                        }
                        Err(e) => {
                            self.readout.status = format!("{path}: not a readable image: {e}")
                        }
                    }
                }
            }
            Action::VsyncToggled => {
                if let Some(g) = &mut self.gfx {
                    g.config.present_mode = present_mode(self.settings.vsync);
                    g.surface.configure(&g.gpu.device, &g.config);
                }
            }
        }
        if !typed_camera {
            self.sync_camera_text();
        }
    }

    fn key(&mut self, key: &Key) {
        let step = 0.08;
        match key {
            Key::Named(NamedKey::ArrowLeft) => self.orbit.rotate(-step, 0.0),
            Key::Named(NamedKey::ArrowRight) => self.orbit.rotate(step, 0.0),
            Key::Named(NamedKey::ArrowUp) => self.orbit.rotate(0.0, step),
            Key::Named(NamedKey::ArrowDown) => self.orbit.rotate(0.0, -step),
            Key::Character(c) => match c.as_str() {
                "+" | "=" => self.orbit.zoom(0.9),
                "-" => self.orbit.zoom(1.0 / 0.9),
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

    /// One frame: the eye, the panel, presentation.
    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.poll_bake();
        let Some(g) = &self.gfx else { return };
        if self.options.lose_device_at_frame == Some(self.frames) {
            g.gpu.device.destroy();
        }
        if let Some(reason) = g.gpu.lost() {
            self.result = Err(ViewerError::Render(renderer::RenderError::DeviceLost(
                reason,
            )));
            event_loop.exit();
            return;
        }
        if g.config.width == 0 || g.config.height == 0 {
            return; // minimised
        }
        let camera = self.orbit.camera();
        // The eye is drawn (and its pupil measured) only when something it depends on changed.
        let key = EyeKey {
            camera,
            view_size: self.view_size,
            optics: self.settings.optics.clone(),
            quality: self.settings.quality,
            uv_grid: self.settings.uv_grid,
            debug: self.settings.debug,
            layout: self.generation,
        };
        if self.drawn.as_ref() != Some(&key) {
            let drawn = self.draw_eye(&camera).and_then(|frame| {
                let off = self.draw_eye_with(&camera, &self.settings.optics.without_rhabdoms())?;
                Ok((frame, off))
            });
            match drawn {
                Ok((frame, off_rhabdom)) => {
                    let stats = lens_stats(&frame, &self.shown, &camera);
                    let off_rhabdom = lens_stats(&off_rhabdom, &self.shown, &camera);
                    let p = pupil(&stats, &off_rhabdom, &self.shown, &camera);
                    self.readout.dark_lenses = p.dark_lenses.len();
                    self.readout.pupil_angle = p.angle_to_camera;
                    self.readout.side_pupil =
                        side_pupil(&stats, &self.shown, &camera, &self.settings.optics);
                    let (pixels, top) = overlay::pixels(&frame, &self.shown, self.settings.debug);
                    self.readout.scale_top = top;
                    let size = [frame.width as usize, frame.height as usize];
                    let image = egui::ColorImage::from_rgba_unmultiplied(size, &pixels);
                    match &mut self.texture {
                        Some(t) => t.set(image, egui::TextureOptions::NEAREST),
                        None => {
                            self.texture = Some(self.egui_ctx.load_texture(
                                "eye",
                                image,
                                egui::TextureOptions::NEAREST,
                            ))
                        }
                    }
                    self.readout.frame_ms = 1e3 * frame.gpu_seconds;
                    self.frame = Some(frame);
                }
                Err(e) => self.readout.status = e.to_string(),
            }
            self.drawn = Some(key);
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64().max(1e-6);
        self.last = now;
        self.readout.fps = 0.9 * self.readout.fps + 0.1 / dt;
        self.readout.view_size = self.view_size;
        self.readout.lenses = self.shown.lenses.len();
        self.readout.layout = self.path.clone();
        self.readout.command = self.render_command();

        let g = self.gfx.as_mut().expect("checked above");
        let input = g.egui_state.take_egui_input(&g.window);
        let mut actions = Vec::new();
        let mut wanted_size = self.view_size;
        let (settings, readout) = (&mut self.settings, &self.readout);
        let (orbit, texture) = (&mut self.orbit, &self.texture);
        let (shown, frame_ref) = (&self.shown, &self.frame);
        let fixed_size = self.options.view_size;
        let dialog = &mut self.dialog;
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
            egui::CentralPanel::default().show(ui, |ui| {
                let ppp = ui.ctx().pixels_per_point();
                let avail = ui.available_size();
                wanted_size = fixed_size.unwrap_or((
                    ((avail.x * ppp) as u32).max(16),
                    ((avail.y * ppp) as u32).max(16),
                ));
                let Some(texture) = texture else { return };
                let size = egui::vec2(
                    texture.resolution()[0] as f32,
                    texture.resolution()[1] as f32,
                ) / ppp;
                let response = ui.add(
                    egui::Image::new(texture)
                        .fit_to_exact_size(size)
                        .sense(egui::Sense::click_and_drag()),
                );
                let delta = response.drag_delta();
                let shift = ui.input(|i| i.modifiers.shift);
                let height = size.y.max(1.0) as f64;
                if response.dragged_by(egui::PointerButton::Primary) && !shift {
                    orbit.rotate(-delta.x as f64 * 0.01, delta.y as f64 * 0.01);
                } else if response.dragged() {
                    orbit.pan(-delta.x as f64 / height, delta.y as f64 / height);
                }
                if response.hovered() {
                    let scroll = ui.input(|i| i.smooth_scroll_delta.y) as f64;
                    if scroll != 0.0 {
                        orbit.zoom((-scroll * 0.002).exp());
                    }
                }
                overlay_marks(
                    ui,
                    response.rect,
                    ppp,
                    settings.debug,
                    shown,
                    frame_ref,
                    &orbit.camera(),
                );
            });
        });
        let dragged = self.egui_ctx.egui_is_using_pointer();
        self.view_size = wanted_size;
        match decided {
            Some(Outcome::Bake(request)) => {
                self.dialog = None;
                self.start_bake(request);
            }
            Some(Outcome::Cancel) => self.dialog = None,
            None => {}
        }
        for action in actions {
            self.act(action);
        }
        if dragged {
            self.sync_camera_text();
        }
        let g = self.gfx.as_mut().expect("checked above");
        g.egui_state
            .handle_platform_output(&g.window, output.platform_output);
        let primitives = self
            .egui_ctx
            .tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [g.config.width, g.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        // Texture updates come once (the font atlas in the first frame): apply them even when this
        // frame cannot be presented.
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                g.egui_renderer
                    .update_texture(&g.gpu.device, &g.gpu.queue, *id, delta);
            }
        }
        let surface_texture = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                g.surface.configure(&g.gpu.device, &g.config);
                g.window.request_redraw();
                return;
            }
            _ => {
                g.window.request_redraw();
                return;
            }
        };
        let device = &g.gpu.device;
        let mut encoder = device.create_command_encoder(&Default::default());
        let mut buffers = g.egui_renderer.update_buffers(
            device,
            &g.gpu.queue,
            &mut encoder,
            &primitives,
            &screen,
        );
        let view = surface_texture.texture.create_view(&Default::default());
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            g.egui_renderer
                .render(&mut pass.forget_lifetime(), &primitives, &screen);
        }
        let last = self.bake.is_none() && self.options.frames.is_some_and(|n| self.frames + 1 >= n);
        let capture = match (&self.options.capture_window, last) {
            (Some(path), true) => Some((
                path.clone(),
                window_readback(g, &mut encoder, &surface_texture.texture),
            )),
            _ => None,
        };
        buffers.push(encoder.finish());
        g.gpu.queue.submit(buffers);
        if let Some((path, readback)) = capture {
            if let Err(e) = save_window(g, readback, &path) {
                self.result = Err(e);
            }
        }
        g.window.pre_present_notify();
        g.gpu.queue.present(surface_texture);
        for id in &output.textures_delta.free {
            g.egui_renderer.free_texture(id);
        }
        // Frames drawn while a bake runs do not count toward --frames.
        if self.bake.is_none() {
            self.frames += 1;
        }
        if let (Some(n), Some((w, h))) = (self.options.frames, self.options.resize_to) {
            if self.frames == n / 2 {
                let g = self.gfx.as_ref().expect("checked above");
                let _ = g
                    .window
                    .request_inner_size(winit::dpi::LogicalSize::new(w, h));
            }
        }
        if let Some(n) = self.options.frames {
            // The screenshot is taken once the window has drawn n frames at its final size.
            if self.frames >= n {
                if let Some(path) = self.options.screenshot.clone() {
                    if let Err(e) = self.screenshot(Some(path)) {
                        self.result = Err(e);
                    }
                }
                if let Some(dir) = self.options.turntable.clone() {
                    let n = self.settings.turntable_frames;
                    if let Err(e) = self.turntable(&dir, n) {
                        self.result = Err(e);
                    }
                }
                if let Some(status) = self.readout.status.strip_prefix("error: ") {
                    self.result = Err(ViewerError::Output(status.to_string()));
                }
                if self.options.print_command {
                    println!("{}", self.render_command());
                }
                event_loop.exit();
                return;
            }
        }
        self.gfx
            .as_ref()
            .expect("checked above")
            .window
            .request_redraw();
    }
}

/// Lens centres and UV seams, drawn over the eye image.
fn overlay_marks(
    ui: &egui::Ui,
    rect: egui::Rect,
    ppp: f32,
    debug: DebugView,
    layout: &LensLayout,
    frame: &Option<Frame>,
    camera: &Camera,
) {
    let Some(frame) = frame else { return };
    let painter = ui.painter_at(rect);
    let to_screen = |(x, y): (f64, f64)| rect.min + egui::vec2(x as f32, y as f32) / ppp;
    match debug {
        DebugView::LensCentres => {
            for s in lens_stats(frame, layout, camera)
                .iter()
                .filter(|s| s.pixels > 0)
            {
                painter.circle_filled(to_screen((s.px, s.py)), 1.5, egui::Color32::WHITE);
            }
        }
        DebugView::UvSeams => {
            let m = &layout.mesh;
            let world =
                |i: u32| layout.origin + glam::Vec3::from(m.positions[i as usize]).as_dvec3();
            let stroke = egui::Stroke::new(1.5, egui::Color32::from_rgb(80, 255, 80));
            for (a, b) in placement::uv_seam_edges(m) {
                let (pa, pb) = (world(a), world(b));
                let normal = glam::Vec3::from(m.normals[a as usize]).as_dvec3();
                if normal.dot(camera.from - pa) <= 0.0 {
                    continue; // on the far side of the eye
                }
                let project = |p| camera.project(p, frame.width, frame.height);
                if let (Some(qa), Some(qb)) = (project(pa), project(pb)) {
                    painter.line_segment([to_screen(qa), to_screen(qb)], stroke);
                }
            }
        }
        _ => {}
    }
}

/// The window's pixels, copied into a mappable buffer (rows padded to wgpu's alignment).
struct WindowReadback {
    buffer: wgpu::Buffer,
    row: u32,
    width: u32,
    height: u32,
    bgra: bool,
}

fn window_readback(
    g: &Gfx,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> WindowReadback {
    let (width, height) = (g.config.width, g.config.height);
    let row = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = g.gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("window capture"),
        size: (row * height) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    let bgra = matches!(
        g.config.format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    WindowReadback {
        buffer,
        row,
        width,
        height,
        bgra,
    }
}

fn save_window(g: &Gfx, r: WindowReadback, path: &Path) -> Result<(), ViewerError> {
    let fail = |e: &dyn std::fmt::Display| ViewerError::Output(format!("{}: {e}", path.display()));
    let slice = r.buffer.slice(..);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    g.gpu
        .device
        .poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: None,
        })
        .map_err(|e| fail(&e))?;
    let mapped = slice.get_mapped_range().map_err(|e| fail(&e))?;
    let mut rgba = Vec::with_capacity((4 * r.width * r.height) as usize);
    for y in 0..r.height as usize {
        let at = y * r.row as usize;
        for px in mapped[at..at + 4 * r.width as usize].chunks_exact(4) {
            let [a, b, c, _] = [px[0], px[1], px[2], px[3]];
            rgba.extend(if r.bgra {
                [c, b, a, 255]
            } else {
                [a, b, c, 255]
            });
        }
    }
    let image = image::RgbaImage::from_raw(r.width, r.height, rgba).expect("sized to the window");
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| fail(&e))?;
    placement::write_atomically(path, &png).map_err(|e| fail(&e))
}

fn present_mode(vsync: bool) -> wgpu::PresentMode {
    if vsync {
        wgpu::PresentMode::AutoVsync
    } else {
        wgpu::PresentMode::AutoNoVsync
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match self.start_window(event_loop) {
            Ok(gfx) => {
                self.readout.adapter = gfx.gpu.describe();
                self.gfx = Some(gfx);
                self.rescale();
                self.gfx.as_ref().expect("just set").window.request_redraw();
            }
            Err(e) => {
                self.result = Err(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, id: WindowId, event: WindowEvent) {
        if let Err(message) = crate::guard::catching(|| self.handle(event_loop, id, event)) {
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

impl App {
    /// One window event (see [`ApplicationHandler::window_event`], which guards it).
    fn handle(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = &mut self.gfx else { return };
        let response = g.egui_state.on_window_event(&g.window, &event);
        match event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => event_loop.exit(),
            WindowEvent::Resized(size) => {
                g.config.width = size.width;
                g.config.height = size.height;
                if size.width > 0 && size.height > 0 {
                    g.surface.configure(&g.gpu.device, &g.config);
                }
                g.window.request_redraw();
            }
            WindowEvent::DroppedFile(path) => self.open(path),
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } if !response.consumed && !self.egui_ctx.egui_wants_keyboard_input() => {
                self.key(&logical_key)
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }
}

impl App {
    fn start_window(&self, event_loop: &ActiveEventLoop) -> Result<Gfx, ViewerError> {
        let (w, h) = self.options.window;
        let attributes = Window::default_attributes()
            .with_title("compound-eye viewer")
            .with_inner_size(winit::dpi::LogicalSize::new(w, h));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| ViewerError::NoDisplay(e.to_string()))?,
        );
        let instance = wgpu::Instance::new(
            Gpu::instance_descriptor().with_display_handle(Box::new(self.display.clone())),
        );
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| ViewerError::Window(e.to_string()))?;
        let gpu = Gpu::from_instance(&instance, Some(&surface))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| ViewerError::Window("the GPU cannot present to this window".into()))?;
        // egui expects an sRGB target.
        let caps = surface.get_capabilities(&gpu.adapter);
        if let Some(format) = caps.formats.iter().find(|f| f.is_srgb()) {
            config.format = *format;
        }
        config.present_mode = present_mode(self.settings.vsync);
        if self.options.capture_window.is_some() {
            if !caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
                return Err(ViewerError::Window(
                    "this window's surface cannot be read back for --capture-window".into(),
                ));
            }
            config.usage |= wgpu::TextureUsages::COPY_SRC;
        }
        surface.configure(&gpu.device, &config);
        let egui_state = egui_winit::State::new(
            self.egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.limits.max_texture_dimension_2d as usize),
        );
        let egui_renderer =
            egui_wgpu::Renderer::new(&gpu.device, config.format, Default::default());
        let uploaded = UploadedLayout::new(&gpu, &self.shown, &self.path)?;
        Ok(Gfx {
            hashed: HashedRenderer::new(&gpu),
            uv_grid: UvGridRenderer::new(&gpu),
            uploaded,
            window,
            surface,
            config,
            gpu,
            egui_state,
            egui_renderer,
        })
    }
}
