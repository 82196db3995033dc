//! The eye the window shows: the layout as opened and as shown (radii scaled), uploaded to the
//! GPU, drawn only when something it depends on changed (straight into the window's textures,
//! progressively: `progressive.rs`; read back for the debug views and the UV-grid baseline), and
//! what the panel reads off the drawing (the pupil, the side pupils, the frame time).

use crate::options::ViewerError;
use crate::overlay::{self, DebugView};
use crate::panel::Settings;
use crate::progressive::{Progressive, Step};
use placement::LensLayout;
use renderer::{
    lens_stats, pupil, side_pupil, Camera, Frame, Gpu, HashedRenderer, Optics, Quality,
    RenderError, SidePupil, UploadedLayout, UvGridRenderer, View,
};
use std::sync::Arc;

/// The renderers, built once per GPU.
pub struct Renderers {
    /// The eye as the window shows it.
    pub progressive: Progressive,
    /// Frames read back now and then (debug views, exports), over the shaders the progressive
    /// renderers share.
    pub hashed: Arc<HashedRenderer>,
    pub uv_grid: UvGridRenderer,
}

impl Renderers {
    pub fn new(gpu: &Gpu) -> Renderers {
        let hashed = Arc::new(HashedRenderer::new(gpu));
        Renderers {
            progressive: Progressive::new(&hashed),
            hashed,
            uv_grid: UvGridRenderer::new(gpu),
        }
    }
}

/// Everything the drawn eye depends on.
#[derive(Clone, Debug, PartialEq)]
struct EyeKey {
    camera: Camera,
    view_size: (u32, u32),
    optics: Optics,
    quality: Quality,
    uv_grid: bool,
    debug: DebugView,
    /// Bumped whenever the shown layout changes.
    layout: u64,
}

/// A fresh drawing, for the panel.
pub struct Drawing {
    pub frame_ms: f64,
    /// The image to show (the eye, or a debug view of it), RGBA8, and the top of its heat scale.
    pub pixels: Vec<u8>,
    pub scale_top: Option<f64>,
}

/// The pupil read off the drawing, against the same view drawn without rhabdoms.
pub struct PupilReading {
    pub dark_lenses: usize,
    pub pupil_angle: Option<f64>,
    pub side_pupil: SidePupil,
    /// Pixels of the converged view the driver's loop limit left incomplete
    /// ([`Frame::loop_limited_pixels`]: the viewer's bands are not drawn again in parts).
    pub incomplete_pixels: usize,
}

/// What [`Eye::refresh`] did this frame.
pub enum Refreshed {
    /// The view changed: drawn again and read back (its pupil is read once the view holds
    /// still).
    Drawn(Drawing),
    /// Drawn into the window's textures: what they now show, and the milliseconds it took.
    Shown(Shown, f64),
    /// The view held still: its pupil read.
    Pupil(PupilReading),
}

/// What the window's eye textures show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// The preview of the current view.
    Preview,
    /// The full view down to `rows` (the preview, if any, below them); the rows from `from` are
    /// new this frame. At one sample a pixel where the preset takes more.
    Refined { from: u32, rows: u32, height: u32 },
    /// The full view whole; its rows `from..to` took the preset's samples this frame (`to` =
    /// `height`: the view is as `render` draws it).
    Sharpened { from: u32, to: u32, height: u32 },
}

pub struct Eye {
    /// The layout as opened, and as shown (radii scaled).
    base: LensLayout,
    shown: LensLayout,
    /// The layout's name in the panel and the printed command.
    pub path: String,
    /// The shown layout on the GPU, once there is one.
    uploaded: Option<UploadedLayout>,
    generation: u64,
    drawn: Option<EyeKey>,
    /// Whether the last drawing's pupil is still to be read.
    pupil_due: bool,
    /// Whether the view had changed at the last [`Eye::refresh`].
    moved: bool,
    /// The last drawing.
    pub frame: Option<Frame>,
}

impl Eye {
    pub fn new(layout: LensLayout, path: String) -> Eye {
        Eye {
            base: layout.clone(),
            shown: layout,
            path,
            uploaded: None,
            generation: 0,
            drawn: None,
            pupil_due: false,
            moved: false,
            frame: None,
        }
    }

    pub fn shown(&self) -> &LensLayout {
        &self.shown
    }

    /// Shows `layout` at `radius_scale`, uploaded to `gpu` if there is one.
    pub fn set_layout(
        &mut self,
        layout: LensLayout,
        path: String,
        radius_scale: f32,
        gpu: Option<&Gpu>,
    ) -> Result<(), ViewerError> {
        self.base = layout;
        self.path = path;
        self.rescale(radius_scale, gpu)
    }

    /// Shows the layout with its radii scaled, and uploads it to `gpu` if there is one. On a
    /// failure the layout is shown unscaled.
    pub fn rescale(&mut self, radius_scale: f32, gpu: Option<&Gpu>) -> Result<(), ViewerError> {
        let scaled = self.base.with_radius_scale(radius_scale);
        self.shown = scaled.as_ref().unwrap_or(&self.base).clone();
        self.generation += 1;
        if let Some(gpu) = gpu {
            self.uploaded = Some(UploadedLayout::new(gpu, &self.shown, &self.path)?);
        }
        scaled.map(|_| ()).map_err(ViewerError::from)
    }

    /// Draws the shown eye at `size` from `camera` with the panel's method and quality, and
    /// `optics`.
    pub fn draw(
        &self,
        gpu: &Gpu,
        renderers: &Renderers,
        settings: &Settings,
        size: (u32, u32),
        camera: &Camera,
        optics: &Optics,
    ) -> Result<Frame, RenderError> {
        let (w, h) = size;
        if settings.uv_grid {
            return renderers.uv_grid.render(
                gpu,
                &self.shown,
                &self.path,
                camera,
                optics,
                &settings.quality,
                None,
                w,
                h,
            );
        }
        let view = view(camera, optics, settings, size);
        renderers
            .hashed
            .render_uploaded(gpu, self.uploaded(), &view)
    }

    /// The shown layout on the GPU (uploaded when the GPU came up, before any drawing).
    fn uploaded(&self) -> &UploadedLayout {
        self.uploaded
            .as_ref()
            .expect("uploaded when the GPU came up")
    }

    /// Whether the current view is drawn as its settings say and its pupil read: nothing is left
    /// to draw until something changes.
    pub fn settled(&self, renderers: &Renderers) -> bool {
        match &self.drawn {
            Some(key) if Self::progressive(key) => renderers.progressive.converged(),
            Some(_) => !self.pupil_due,
            None => false,
        }
    }

    /// Whether the current view is still being drawn, the view unchanged since the last
    /// refresh: refining toward the preset's image, or reading its pupil.
    pub fn refining(&self, renderers: &Renderers) -> bool {
        !self.moved && !self.settled(renderers)
    }

    /// Whether `key` is drawn straight into the window (else read back).
    fn progressive(key: &EyeKey) -> bool {
        !key.uv_grid && !key.debug.reads_pixels()
    }

    /// Draws this frame's share of the view, straight into the window's textures: a preview when
    /// it moved, then the full view band by band, then its pupil read ([`Progressive`]). `None`:
    /// nothing to do.
    fn refresh_progressive(
        &mut self,
        gpu: &Gpu,
        progressive: &mut Progressive,
        settings: &Settings,
        size: (u32, u32),
        camera: &Camera,
        moved: bool,
    ) -> Option<Result<Refreshed, RenderError>> {
        let view = view(camera, &settings.optics, settings, size);
        let start = std::time::Instant::now();
        let step = match progressive.step(gpu, self.uploaded(), &view, moved) {
            Ok(step) => step,
            Err(e) => return Some(Err(e)),
        };
        let ms = 1e3 * start.elapsed().as_secs_f64();
        match step {
            Step::Preview => Some(Ok(Refreshed::Shown(Shown::Preview, ms))),
            Step::Refined { from, rows, height } => Some(Ok(Refreshed::Shown(
                Shown::Refined { from, rows, height },
                ms,
            ))),
            Step::Sharpened { from, to, height } => Some(Ok(Refreshed::Shown(
                Shown::Sharpened { from, to, height },
                ms,
            ))),
            Step::Judged | Step::Idle => None,
            Step::Converged {
                frame,
                without_rhabdoms,
            } => {
                let reading = self.pupil_reading(&frame, &without_rhabdoms, camera, settings);
                self.frame = Some(*frame);
                Some(Ok(Refreshed::Pupil(reading)))
            }
        }
    }

    /// The pupil of `frame`, judged against `without_rhabdoms` (as `render` judges it).
    fn pupil_reading(
        &self,
        frame: &Frame,
        without_rhabdoms: &Frame,
        camera: &Camera,
        settings: &Settings,
    ) -> PupilReading {
        let off_rhabdom = lens_stats(without_rhabdoms, &self.shown, camera);
        let stats = lens_stats(frame, &self.shown, camera);
        let p = pupil(&stats, &off_rhabdom, &self.shown, camera);
        PupilReading {
            dark_lenses: p.dark_lenses.len(),
            pupil_angle: p.angle_to_camera,
            side_pupil: side_pupil(&stats, &self.shown, camera, &settings.optics),
            incomplete_pixels: frame.loop_limited_pixels,
        }
    }

    /// Draws the eye again if anything it depends on changed since the last drawing. The eye view
    /// goes straight into the window ([`Eye::refresh_progressive`]); a debug view reading pixels,
    /// or the UV grid, is drawn and read back, and once the view holds still for a frame its pupil
    /// is read against the same view drawn without rhabdoms (as `render` judges it), so that moving
    /// the view costs one drawing a frame, not two. `None`: nothing to do.
    pub fn refresh(
        &mut self,
        gpu: &Gpu,
        renderers: &mut Renderers,
        settings: &Settings,
        size: (u32, u32),
        camera: &Camera,
    ) -> Option<Result<Refreshed, RenderError>> {
        let key = EyeKey {
            camera: *camera,
            view_size: size,
            optics: settings.optics.clone(),
            quality: settings.quality,
            uv_grid: settings.uv_grid,
            debug: settings.debug,
            layout: self.generation,
        };
        let moved = self.drawn.as_ref() != Some(&key);
        self.moved = moved;
        if Self::progressive(&key) {
            self.drawn = Some(key);
            let p = &mut renderers.progressive;
            return self.refresh_progressive(gpu, p, settings, size, camera, moved);
        }
        if moved {
            self.drawn = Some(key);
            let frame = match self.draw(gpu, renderers, settings, size, camera, &settings.optics) {
                Ok(frame) => frame,
                Err(e) => return Some(Err(e)),
            };
            let (pixels, scale_top) = overlay::pixels(&frame, &self.shown, settings.debug);
            let drawing = Drawing {
                frame_ms: 1e3 * frame.gpu_seconds,
                pixels,
                scale_top,
            };
            self.frame = Some(frame);
            self.pupil_due = true;
            return Some(Ok(Refreshed::Drawn(drawing)));
        }
        if !self.pupil_due {
            return None;
        }
        self.pupil_due = false;
        let frame = self.frame.as_ref()?;
        let without = settings.optics.without_rhabdoms();
        match self.draw(gpu, renderers, settings, size, camera, &without) {
            Ok(off) => Some(Ok(Refreshed::Pupil(
                self.pupil_reading(frame, &off, camera, settings),
            ))),
            Err(e) => Some(Err(e)),
        }
    }
}

/// The view of `size` pixels from `camera` with `optics` and the panel's quality.
fn view<'a>(
    camera: &'a Camera,
    optics: &'a Optics,
    settings: &'a Settings,
    size: (u32, u32),
) -> View<'a> {
    View {
        camera,
        optics,
        quality: &settings.quality,
        width: size.0,
        height: size.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Setup {
        gpu: Gpu,
        renderers: Renderers,
        eye: Eye,
        camera: Camera,
    }

    fn setup() -> Setup {
        let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
        let renderers = Renderers::new(&gpu);
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/default.lens");
        let layout = LensLayout::read(std::path::Path::new(path)).unwrap();
        let camera = Camera::framing(&layout, Camera::DEFAULT_FOV);
        let mut eye = Eye::new(layout, path.into());
        eye.rescale(1.0, Some(&gpu)).unwrap();
        Setup {
            gpu,
            renderers,
            eye,
            camera,
        }
    }

    fn moved(camera: &Camera, k: f64) -> Camera {
        Camera::toward(
            camera.at,
            camera.from - camera.at + camera.up * (0.3 * k),
            3.0,
            30.0,
        )
    }

    /// Framed from its mean axis, the default eye shows its central pupil facing the camera.
    fn assert_central_pupil(p: &PupilReading) {
        assert!(p.dark_lenses > 3, "{} dark lenses", p.dark_lenses);
        assert!(p.pupil_angle.unwrap() < 5.0);
        assert_eq!(p.incomplete_pixels, 0, "the converged view is whole");
    }

    #[test]
    fn a_debug_view_is_drawn_and_read_back_at_once_and_its_pupil_read_when_it_holds_still() {
        let Setup {
            gpu,
            mut renderers,
            mut eye,
            camera,
        } = setup();
        let mut settings = Settings::new(renderer::Preset::Fast, false);
        settings.debug = DebugView::TestsPerPixel;
        let mut refresh = |camera: &Camera| {
            eye.refresh(&gpu, &mut renderers, &settings, (96, 96), camera)
                .map(|r| r.unwrap())
        };
        assert!(
            matches!(refresh(&camera), Some(Refreshed::Drawn(d)) if d.pixels.len() == 4 * 96 * 96)
        );
        match refresh(&camera) {
            Some(Refreshed::Pupil(p)) => assert_central_pupil(&p),
            _ => panic!("the pupil is read once the view holds still"),
        }
        assert!(refresh(&camera).is_none(), "then nothing is drawn");
        assert!(matches!(
            refresh(&moved(&camera, 1.0)),
            Some(Refreshed::Drawn(_))
        ));
    }

    /// Refreshes until the view converges; returns what each frame showed and the reading.
    fn converge(
        s: &mut Setup,
        settings: &Settings,
        camera: &Camera,
        size: (u32, u32),
    ) -> (Vec<Shown>, PupilReading) {
        let mut shown = Vec::new();
        for _ in 0..10_000 {
            match s
                .eye
                .refresh(&s.gpu, &mut s.renderers, settings, size, camera)
            {
                Some(Ok(Refreshed::Shown(what, _))) => shown.push(what),
                Some(Ok(Refreshed::Pupil(reading))) => return (shown, reading),
                Some(Ok(Refreshed::Drawn(_))) => panic!("the eye view is not read back"),
                Some(Err(e)) => panic!("{e}"),
                None => assert!(!s.eye.settled(&s.renderers)),
            }
        }
        panic!("the view did not converge");
    }

    #[test]
    fn the_eye_view_previews_then_converges_band_by_band_to_renders_image() {
        // `balanced` (more samples on the outlines only) in one pass.
        converges_to_renders_image(renderer::Preset::Balanced, false);
    }

    #[test]
    fn a_view_supersampled_everywhere_shows_one_sample_first_then_converges_to_renders_image() {
        converges_to_renders_image(renderer::Preset::High, true);
    }

    #[test]
    fn a_moved_view_whose_whole_frame_fits_the_budget_is_drawn_whole_not_previewed() {
        // As on a real GPU: a view this small draws whole within the frame budget, as its first
        // drawing measured. (The budget is one no band of this view takes even on a loaded host:
        // at the default 0.05 s a busy moment in a parallel test run could make it preview.)
        let mut s = setup();
        s.renderers.progressive.set_frame_budget(1.0);
        let settings = Settings::new(renderer::Preset::Balanced, false);
        let size = (16, 12);
        let camera = s.camera;
        converge(&mut s, &settings, &camera, size);
        let (shown, _) = converge(&mut s, &settings, &moved(&camera, 1.0), size);
        assert!(
            matches!(shown[0], Shown::Refined { rows, height, .. } if rows == height),
            "{:?}",
            shown[0]
        );
    }

    /// The view at `preset` converges band by band to `render`'s image, first at one sample a
    /// pixel where `one_sample_first`.
    fn converges_to_renders_image(preset: renderer::Preset, one_sample_first: bool) {
        let mut s = setup();
        let settings = Settings::new(preset, false);
        let size = (150, 120);
        let camera = s.camera;
        let (shown, reading) = converge(&mut s, &settings, &camera, size);
        assert!(s.eye.settled(&s.renderers));
        // First the preview, then bands growing down to the whole view (at one sample a pixel
        // where the preset takes more everywhere, and then bands of all its samples, top to
        // bottom).
        assert_eq!(shown[0], Shown::Preview);
        let whole = shown
            .iter()
            .position(|s| matches!(s, Shown::Refined { rows, .. } if *rows == size.1))
            .expect("the whole view shown");
        let rows: Vec<u32> = shown[1..=whole]
            .iter()
            .map(|s| match s {
                Shown::Refined { rows, height, .. } if *height == size.1 => *rows,
                other => panic!("{other:?}"),
            })
            .collect();
        assert!(rows.windows(2).all(|w| w[0] < w[1]));
        let mut sharpened = 0;
        for s in &shown[whole + 1..] {
            match s {
                Shown::Sharpened { from, to, height }
                    if *from == sharpened && *height == size.1 =>
                {
                    assert!(to > from);
                    sharpened = *to;
                }
                other => panic!("{other:?}"),
            }
        }
        let expected_sharpened = if one_sample_first { size.1 } else { 0 };
        assert_eq!(
            sharpened, expected_sharpened,
            "the supersampled bands cover the view"
        );
        // What the window shows, read back, is what `render` draws.
        let render = |optics: &Optics| {
            let q = &settings.quality;
            let r = &s.renderers.hashed;
            r.render(
                &s.gpu,
                s.eye.shown(),
                "default",
                &camera,
                optics,
                q,
                size.0,
                size.1,
            )
            .unwrap()
        };
        let expected = render(&settings.optics);
        let frame = s.eye.frame.as_ref().unwrap();
        assert!(
            frame.rgba == expected.rgba,
            "the converged view differs from render"
        );
        // And its pupil is read as `render` reads it, against the view without rhabdoms.
        let without = render(&settings.optics.without_rhabdoms());
        let judged = s.eye.pupil_reading(&expected, &without, &camera, &settings);
        assert_eq!(reading.dark_lenses, judged.dark_lenses);
        assert!(reading.dark_lenses > 3 && reading.pupil_angle == judged.pupil_angle);
        let refreshed = s
            .eye
            .refresh(&s.gpu, &mut s.renderers, &settings, size, &camera);
        assert!(refreshed.is_none(), "then nothing is drawn");

        // Moving and converging again makes no GPU object: every renderer keeps its own.
        let made = s.gpu.created();
        for k in 1..4 {
            let (shown, reading) = converge(&mut s, &settings, &moved(&camera, k as f64), size);
            assert!(!shown.is_empty() && reading.dark_lenses > 0);
        }
        assert_eq!(s.gpu.created().since(&made).total(), 0);
    }
}
