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

/// What the central panel shows.
pub struct ViewPanel<'a> {
    pub texture: Option<&'a egui::TextureHandle>,
    pub debug: DebugView,
    pub layout: &'a LensLayout,
    pub frame: Option<&'a Frame>,
    /// A fixed view size (`--view-size`), else the panel's.
    pub fixed_size: Option<(u32, u32)>,
}

impl ViewPanel<'_> {
    /// Shows the panel, moving `orbit` by the pointer; returns the view size in pixels the panel
    /// wants.
    pub fn show(&self, ui: &mut egui::Ui, orbit: &mut Orbit) -> (u32, u32) {
        let ppp = ui.ctx().pixels_per_point();
        let avail = ui.available_size();
        let wanted = self.fixed_size.unwrap_or((
            ((avail.x * ppp) as u32).max(16),
            ((avail.y * ppp) as u32).max(16),
        ));
        let Some(texture) = self.texture else {
            return wanted;
        };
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
        wanted
    }
}
