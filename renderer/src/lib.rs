//! # renderer
//!
//! Draws a compound eye and its pseudopupil from a `.lens` layout baked by `placement`, on the GPU
//! (wgpu + WGSL). Lenses are found from the baked spatial hash, never from the mesh's UVs, so the
//! lens pattern has no seams.
//!
//! ## Optical model
//!
//! ```text
//!            view ray
//!               \
//!                \      n = 1.491 glass sphere (centre c, radius r)
//!             .---\---.
//!            /     \   \      Snell at entry, Fresnel reflection shows the environment
//!           |   c   \   |     inside: leave through the far wall, or reflect totally
//!            \       \ /      (TIR) and try again
//!             '-------\
//!                      \      after leaving, the ray may enter a neighbouring sphere
//!     ------------------x------------  pigment layer: plane ⊥ axis a at depth D behind c
//!               |<-ρ->|                dark rhabdom disk of radius ρ on the axis
//! ```
//!
//! - Each lens is a glass sphere of index `n` (1.491 by default) in air; its axis `a` is the
//!   layout's outward optical axis.
//! - Its pigment layer is the plane perpendicular to `a` at depth `D` behind the centre, by default
//!   the ball lens's focal distance `D = n r / (2 (n − 1))`. On it a dark rhabdom disk of radius
//!   `ρ = 0.25 ×` the local lens spacing is centred on the axis; elsewhere it has the pigment colour.
//! - A view ray takes the first sphere it meets (found by a 3D DDA over the hash grid's cells),
//!   refracts in, leaves through the far wall (or is totally internally reflected), may enter
//!   neighbouring spheres up to [`Quality::max_events`] entries in all, and is shaded by the pigment
//!   layer of the last lens it passed. Fresnel reflection at each interface adds the environment
//!   colour. A ray that misses every sphere but crosses the eye's envelope sees the pigment directly.
//!
//! Rays nearly parallel to a lens's axis focus inside its rhabdom disk: those lenses look dark, and
//! together they form the pseudopupil, which follows the viewer over the eye.

mod camera;
mod color;
mod compare;
mod cpu;
mod frame;
mod gpu;
mod hashed;
mod job;
mod optics;
mod quality;
pub mod raw;
mod sampling;
mod scenes;
mod stats;
mod uv_grid;

pub use camera::Camera;
pub use color::{decode_srgb, encode_srgb, luminance};
pub use compare::{jaccard, luminance_error, LuminanceError};
pub use cpu::CpuRenderer;
pub use frame::{Frame, NO_LENS};
pub use gpu::{Gpu, RenderError};
pub use hashed::{globals, HashedRenderer, HASHED_WGSL};
pub use job::{run, JobError, JobSummary, Method, RenderJob};
pub use optics::Optics;
pub use quality::{Backend, Preset, Quality};
pub use sampling::sample_offset;
pub use scenes::{standard_scenes, StandardScene, STANDARD_LENSES};
pub use stats::{lens_stats, mean_tests_per_pixel, pupil, LensStat, Pupil};
pub use uv_grid::{default_cells, UvGridRenderer, UV_GRID_STEPS, UV_GRID_WGSL};
