//! The central panel: the eye's image at its own pixel size, orbited by dragging, panned by
//! shift-, right- or middle-dragging, zoomed by scrolling, with the debug marks over it.

use crate::orbit::Orbit;
use crate::overlay::{self, DebugView};
use placement::LensLayout;
use renderer::Frame;

/// Radians the view turns per point dragged.
const ORBIT_PER_POINT: f64 = 0.01;
/// Zoom factor per point scrolled, as an exponent.
const ZOOM_PER_POINT: f64 = 0.002;

/// The eye's image.
pub enum EyeImage<'a> {
    /// Nothing drawn yet.
    Nothing,
    /// Pixels read back and uploaded (debug views, the UV grid).
    Pixels(&'a egui::TextureHandle),
    /// The renderer's own textures, which the window's own pass puts beneath the panels
    /// (`eye_blit.rs`): the panel leaves `size` pixels for them.
    Native { size: (u32, u32) },
}

/// What the central panel shows.
pub struct ViewPanel<'a> {
    pub image: EyeImage<'a>,
    pub debug: DebugView,
    pub layout: &'a LensLayout,
    pub frame: Option<&'a Frame>,
    /// A fixed view size (`--view-size`), else the panel's.
    pub fixed_size: Option<(u32, u32)>,
}

impl ViewPanel<'_> {
    /// Paints the image into `rect`.
    fn paint(&self, painter: &egui::Painter, rect: egui::Rect) {
        let uv =
            |bottom: f32| egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, bottom));
        let white = egui::Color32::WHITE;
        match &self.image {
            EyeImage::Nothing => {}
            EyeImage::Pixels(t) => {
                painter.image(t.id(), rect, uv(1.0), white);
            }
            EyeImage::Native { .. } => {}
        }
    }

    /// Shows the panel, moving `orbit` by the pointer; returns the view size in pixels the panel
    /// wants, and the rectangle (in pixels) the image takes.
    pub fn show(&self, ui: &mut egui::Ui, orbit: &mut Orbit) -> ((u32, u32), Option<[u32; 4]>) {
        let ppp = ui.ctx().pixels_per_point();
        let avail = ui.available_size();
        let wanted = self.fixed_size.unwrap_or((
            ((avail.x * ppp) as u32).max(16),
            ((avail.y * ppp) as u32).max(16),
        ));
        let pixels = match &self.image {
            EyeImage::Nothing => return (wanted, None),
            EyeImage::Pixels(t) => (t.resolution()[0] as u32, t.resolution()[1] as u32),
            EyeImage::Native { size, .. } => *size,
        };
        let size = egui::vec2(pixels.0 as f32, pixels.1 as f32) / ppp;
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        self.paint(&ui.painter_at(rect), rect);
        let delta = response.drag_delta();
        let shift = ui.input(|i| i.modifiers.shift);
        let height = size.y.max(1.0) as f64;
        if response.dragged_by(egui::PointerButton::Primary) && !shift {
            orbit.rotate(
                -delta.x as f64 * ORBIT_PER_POINT,
                delta.y as f64 * ORBIT_PER_POINT,
            );
        } else if response.dragged() {
            orbit.pan(-delta.x as f64 / height, delta.y as f64 / height);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y) as f64;
            if scroll != 0.0 {
                orbit.zoom((-scroll * ZOOM_PER_POINT).exp());
            }
        }
        if let Some(frame) = self.frame {
            overlay::marks(
                ui,
                response.rect,
                ppp,
                self.debug,
                self.layout,
                frame,
                &orbit.camera(),
            );
        }
        let px = |v: f32| (v * ppp).round().max(0.0) as u32;
        let at = [px(rect.min.x), px(rect.min.y), pixels.0, pixels.1];
        (wanted, Some(at))
    }
}
