//! Debug views drawn from a rendered frame and the layout (no shader of their own): hash-cell
//! occupancy and sphere tests per pixel as heat maps, lens centres and the mesh's UV seams as marks.

use placement::LensLayout;
use renderer::{Camera, Frame, NO_LENS};

/// What is drawn over (or instead of) the eye.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DebugView {
    #[default]
    Eye,
    /// A dot on every lens centre.
    LensCentres,
    /// Each pixel coloured by how many lenses its first lens's hash cell lists.
    HashOccupancy,
    /// Each pixel coloured by the sphere tests its ray made.
    TestsPerPixel,
    /// The mesh's UV seams, where the UV-grid baseline breaks.
    UvSeams,
}

impl DebugView {
    pub const ALL: [DebugView; 5] = [
        DebugView::Eye,
        DebugView::LensCentres,
        DebugView::HashOccupancy,
        DebugView::TestsPerPixel,
        DebugView::UvSeams,
    ];

    /// Whether the view is drawn from each frame's pixels read back (a heat map, or marks placed
    /// from the frame's lenses): the others are drawn straight into the window.
    pub fn reads_pixels(self) -> bool {
        matches!(
            self,
            DebugView::LensCentres | DebugView::HashOccupancy | DebugView::TestsPerPixel
        )
    }

    pub fn name(self) -> &'static str {
        match self {
            DebugView::Eye => "eye",
            DebugView::LensCentres => "lens centres",
            DebugView::HashOccupancy => "hash-cell occupancy",
            DebugView::TestsPerPixel => "sphere tests per pixel",
            DebugView::UvSeams => "UV seams",
        }
    }
}

/// Blue (0) through green to red (1).
pub fn heat(v: f64) -> [u8; 4] {
    let v = v.clamp(0.0, 1.0);
    let r = (255.0 * (2.0 * v - 1.0).clamp(0.0, 1.0)) as u8;
    let g = (255.0 * (1.0 - (2.0 * v - 1.0).abs())) as u8;
    let b = (255.0 * (1.0 - 2.0 * v).clamp(0.0, 1.0)) as u8;
    [r, g, b, 255]
}

/// The frame's pixels as RGBA, replaced by a heat map for the heat-map views; the scale's top
/// value comes back with it.
pub fn pixels(frame: &Frame, layout: &LensLayout, view: DebugView) -> (Vec<u8>, Option<f64>) {
    match view {
        DebugView::TestsPerPixel => {
            let top = frame.tests.iter().copied().max().unwrap_or(0).max(1) as f64;
            let rgba = frame
                .tests
                .iter()
                .flat_map(|&t| heat(t as f64 / top))
                .collect();
            (rgba, Some(top))
        }
        DebugView::HashOccupancy => {
            let top = layout.hash().grid.max_cell_count.max(1) as f64;
            let rgba = frame
                .lens_ids
                .iter()
                .flat_map(|&id| {
                    if id == NO_LENS || id as usize >= layout.lenses().len() {
                        return [0, 0, 0, 255];
                    }
                    let centre = glam::Vec3::from(layout.lenses()[id as usize].center);
                    let count = layout
                        .hash()
                        .cell_of(centre)
                        .and_then(|c| layout.hash().slot(layout.hash().key(c)))
                        .map_or(0, |s| s.count);
                    heat(count as f64 / top)
                })
                .collect();
            (rgba, Some(top))
        }
        _ => (frame.rgba.clone(), None),
    }
}

/// Lens centres and UV seams, drawn over the eye image at `rect` (`ppp` pixels a point).
pub fn marks(
    ui: &egui::Ui,
    rect: egui::Rect,
    ppp: f32,
    debug: DebugView,
    layout: &LensLayout,
    frame: &Frame,
    camera: &Camera,
) {
    let painter = ui.painter_at(rect);
    let to_screen = |(x, y): (f64, f64)| rect.min + egui::vec2(x as f32, y as f32) / ppp;
    match debug {
        DebugView::LensCentres => {
            for s in renderer::lens_stats(frame, layout, camera)
                .iter()
                .filter(|s| s.pixels > 0)
            {
                painter.circle_filled(to_screen((s.px, s.py)), 1.5, egui::Color32::WHITE);
            }
        }
        DebugView::UvSeams => {
            let m = layout.mesh();
            let world =
                |i: u32| layout.origin() + glam::Vec3::from(m.positions[i as usize]).as_dvec3();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heat_ramp_runs_blue_to_red() {
        assert_eq!(heat(0.0), [0, 0, 255, 255]);
        assert_eq!(heat(1.0), [255, 0, 0, 255]);
        assert_eq!(heat(0.5)[1], 255);
    }
}
