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
}

/// What [`Eye::refresh`] did this frame.
pub enum Refreshed {
    /// The view changed: drawn again (its pupil is read once the view holds still).
    Drawn(Drawing),
    /// The view held still: its pupil read.
    Pupil(PupilReading),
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

    /// Draws the eye again if anything it depends on changed since the last drawing; once the view
    /// holds still for a frame, reads its pupil against the same view drawn without rhabdoms (as
    /// `render` judges it), so that moving the view costs one drawing a frame, not two. `None`:
    /// nothing to do.
    pub fn refresh(
        &mut self,
        gpu: &Gpu,
        renderers: &Renderers,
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
        if self.drawn.as_ref() != Some(&key) {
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
        let off_rhabdom = match self.draw(gpu, renderers, settings, size, camera, &without) {
            Ok(off) => lens_stats(&off, &self.shown, camera),
            Err(e) => return Some(Err(e)),
        };
        let stats = lens_stats(frame, &self.shown, camera);
        let p = pupil(&stats, &off_rhabdom, &self.shown, camera);
        Some(Ok(Refreshed::Pupil(PupilReading {
            dark_lenses: p.dark_lenses.len(),
            pupil_angle: p.angle_to_camera,
            side_pupil: side_pupil(&stats, &self.shown, camera, &settings.optics),
        })))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_moved_view_is_drawn_at_once_and_its_pupil_read_when_it_holds_still() {
        let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
        let renderers = Renderers::new(&gpu);
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/default.lens");
        let layout = LensLayout::read(std::path::Path::new(path)).unwrap();
        let camera = Camera::framing(&layout, Camera::DEFAULT_FOV);
        let mut eye = Eye::new(layout, path.into());
        eye.rescale(1.0, Some(&gpu)).unwrap();
        let settings = Settings::new(renderer::Preset::Fast, false);
        let mut refresh = |camera: &Camera| {
            eye.refresh(&gpu, &renderers, &settings, (96, 96), camera)
                .map(|r| r.unwrap())
        };
        assert!(
            matches!(refresh(&camera), Some(Refreshed::Drawn(d)) if d.pixels.len() == 4 * 96 * 96)
        );
        // Framed from its mean axis, the default eye shows its central pupil facing the camera.
        match refresh(&camera) {
            Some(Refreshed::Pupil(p)) => {
                assert!(p.dark_lenses > 3, "{} dark lenses", p.dark_lenses);
                assert!(p.pupil_angle.unwrap() < 5.0);
            }
            _ => panic!("the pupil is read once the view holds still"),
        }
        assert!(refresh(&camera).is_none(), "then nothing is drawn");
        let moved = Camera::toward(
            camera.at,
            camera.from - camera.at + camera.up * 0.3,
            3.0,
            30.0,
        );
        assert!(matches!(refresh(&moved), Some(Refreshed::Drawn(_))));
    }
}
