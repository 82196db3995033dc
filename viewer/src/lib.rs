//! # viewer
//!
//! An interactive window onto a baked `.lens` layout (winit + wgpu + egui): orbit the eye and watch
//! the pseudopupil slide over it. Every frame is drawn by the same [`renderer::HashedRenderer`]
//! (or the UV-grid baseline) that `render` uses and read back, so a screenshot is exactly what
//! `render` writes for the same camera and parameters, and the pupil read-out comes from the same
//! lens statistics.
//!
//! Controls: drag to orbit, right- or middle-drag (or shift-drag) to pan, scroll to zoom; arrow keys
//! orbit, `+`/`-` zoom, `R` resets the view, `F` frames the eye, `P` writes a screenshot, `T` a
//! turntable. A layout or a mesh can be opened or dropped on the window; a mesh asks for its lens count,
//! placement method and side (a closed mesh keeps its outer side by default), then bakes in the
//! background and shows the bake's warnings. The printed `render` command of a baked mesh starts
//! with the `bake` command that makes the same layout.

mod app;
mod background_bake;
mod bake_dialog;
mod capture;
mod command;
mod exports;
mod eye;
mod eye_blit;
mod frame_clock;
mod gfx;
mod guard;
mod microscope;
mod options;
mod orbit;
mod overlay;
mod pace;
mod panel;
mod progressive;
mod script;
mod ui_layer;
mod view_panel;

pub use app::run;
pub use options::{ViewerError, ViewerOptions};
pub use orbit::Orbit;
