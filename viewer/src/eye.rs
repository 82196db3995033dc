//! The eye the window shows: the layout as opened and as shown (radii scaled), uploaded to the
//! GPU, drawn only when something it depends on changed, and what the panel reads off the drawing
//! (the pupil, the side pupils, the frame time).

use crate::options::ViewerError;
use crate::overlay::{self, DebugView};
use crate::panel::Settings;
use placement::LensLayout;
use renderer::{
    lens_stats, pupil, side_pupil, Camera, Frame, Gpu, HashedRenderer, Optics, Quality,
    RenderError, SidePupil, UploadedLayout, UvGridRenderer, View,
};

/// The renderers, built once per GPU.
pub struct Renderers {
    pub hashed: HashedRenderer,
    pub uv_grid: UvGridRenderer,
}

impl Renderers {
    pub fn new(gpu: &Gpu) -> Renderers {
        Renderers {
            hashed: HashedRenderer::new(gpu),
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

/// What a fresh drawing says, for the panel.
pub struct Reading {
    pub dark_lenses: usize,
    pub pupil_angle: Option<f64>,
    pub side_pupil: SidePupil,
    pub frame_ms: f64,
    /// The image to show (the eye, or a debug view of it), RGBA8, and the top of its heat scale.
    pub pixels: Vec<u8>,
    pub scale_top: Option<f64>,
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
        let uploaded = self
            .uploaded
            .as_ref()
            .expect("uploaded when the GPU came up");
        let view = View {
            camera,
            optics,
            quality: &settings.quality,
            width: w,
            height: h,
        };
        renderers.hashed.render_uploaded(gpu, uploaded, &view)
    }

    /// Draws the eye again if anything it depends on changed since the last drawing, and reads it:
    /// `None` when nothing changed. The pupil is judged against the same view drawn without
    /// rhabdoms (a second frame), as `render` judges it.
    pub fn refresh(
        &mut self,
        gpu: &Gpu,
        renderers: &Renderers,
        settings: &Settings,
        size: (u32, u32),
        camera: &Camera,
    ) -> Option<Result<Reading, RenderError>> {
        let key = EyeKey {
            camera: *camera,
            view_size: size,
            optics: settings.optics.clone(),
            quality: settings.quality,
            uv_grid: settings.uv_grid,
            debug: settings.debug,
            layout: self.generation,
        };
        if self.drawn.as_ref() == Some(&key) {
            return None;
        }
        self.drawn = Some(key);
        let draw = |optics: &Optics| self.draw(gpu, renderers, settings, size, camera, optics);
        let frame = match draw(&settings.optics) {
            Ok(frame) => frame,
            Err(e) => return Some(Err(e)),
        };
        let off_rhabdom = match draw(&settings.optics.without_rhabdoms()) {
            Ok(frame) => lens_stats(&frame, &self.shown, camera),
            Err(e) => return Some(Err(e)),
        };
        let stats = lens_stats(&frame, &self.shown, camera);
        let p = pupil(&stats, &off_rhabdom, &self.shown, camera);
        let (pixels, scale_top) = overlay::pixels(&frame, &self.shown, settings.debug);
        let reading = Reading {
            dark_lenses: p.dark_lenses.len(),
            pupil_angle: p.angle_to_camera,
            side_pupil: side_pupil(&stats, &self.shown, camera, &settings.optics),
            frame_ms: 1e3 * frame.gpu_seconds,
            pixels,
            scale_top,
        };
        self.frame = Some(frame);
        Some(Ok(reading))
    }
}
