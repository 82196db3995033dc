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
//! - A view ray takes the first sphere it meets, refracts in, leaves through the far wall (or is
//!   totally internally reflected), may enter neighbouring spheres up to
//!   [`Quality::max_events`] entries in all, and lands on the pigment
//!   layer behind the last lens it passed. Where it lands more than half a spacing off that lens's
//!   axis it has crossed into another ommatidium: it is followed onto the plane of the lens nearest
//!   the landing point (so the layer curves with the eye) and shaded by that lens's rhabdom; where
//!   no lens lies around the landing point it has left the eye and sees the environment. Fresnel
//!   reflection at the lens surface, and in `balanced` the light reflected back inside at the
//!   first lens's exit, show the environment (past the first lens the twice-reflected light lands
//!   on that lens's pigment plane); in `high` every reflection at every lens the camera ray enters
//!   (at its surface, back inside at its exit, and inside twice or more) is traced on as a second
//!   path ([`Quality::traced_reflections`]), each sample following one of them, chosen by weight
//!   from a pool the camera path fills as it goes, and carrying all their weight
//!   ([`Quality::sampled_reflections`]: unbiased, two paths a sample). A secondary ray that
//!   meets no lens but heads into the eye lands on the pigment. A ray that passes between the
//!   spheres sees the pigment layer directly, which stops it: on a closed eye no lens of the far
//!   side shows through the gaps between the near lenses.
//!
//! ## Finding the spheres
//!
//! - **The camera ray's first lens** at each pixel centre comes from a first pass (`facets.wgsl`):
//!   every lens draws a triangle holding its sphere's outline, then, after every sphere, one over
//!   the disk of pigment layer around its axis (one spacing in radius); each fragment tests its own
//!   ray against that one sphere or disk. A sphere's writes the hit's exact depth; a disk's
//!   triangle lies in its plane, so the depth test (reversed: the greater kept) runs before its
//!   shader. The depth test keeps whatever the ray meets first. The rasteriser does the search; a
//!   pixel pays for the few triangles that cover it.
//! - **A ray leaving a lens** (for a neighbouring lens, or reflected off it) tests that lens's
//!   neighbours: the lenses within 1.5 of its spacings ([`neighbour_lists`], found through the
//!   baked hash on upload, at most 8, nearest first). Where it enters none, it moves on to
//!   the neighbour nearest the far end of its reach and tests that one's, at most three times. A
//!   short fixed list runs every SIMD lane through the same few iterations, where a walk through
//!   the hash would run each group of pixels for as long as its longest walk.
//! - **A camera sample off the pixel centre** (`high`'s supersampling, and `balanced`'s on lens
//!   outlines: [`Quality::outline_samples`]) walks the baked hash: a 3D
//!   DDA over the grid's cells, each sphere tested once, stopping once the nearest hit lies within
//!   the current cell. One that finds a lens with the camera behind its pigment layer (across a
//!   closed eye, or just past the limb) is walked again, stopping at the first pigment plane it
//!   crosses near a lens's axis. Where a ray crosses into another ommatidium, the hash also names
//!   the lens whose pigment plane it lands on.
//! - The quality knobs that choose stages are compiled into each pipeline ([`Stages`]): a preset
//!   that traces no neighbours and one sample per pixel has no walk in its shader at all.
//!
//! Rays nearly parallel to a lens's axis focus inside its rhabdom disk: those lenses look dark, and
//! together they form the pseudopupil, which follows the viewer over the eye.
//!
//! ## Embedding
//!
//! [`EyeRenderer`] draws into another wgpu app's frames: [`Gpu::from_device`] wraps the app's
//! device, [`EyeRenderer::prepare`] writes the view's uniforms (targets and bind groups are made
//! once per size and layout), [`EyeRenderer::encode`] records into the app's encoder and colour
//! target, [`EyeRenderer::encode_rows`] a band of it, [`EyeRenderer::set_sample_pass`] one
//! sample a pixel first and the pixels of more samples afterwards ([`SamplePass`]: the two make up
//! the one-pass frame exactly), and [`EyeRenderer::render`] reads a [`Frame`] back when asked. [`Gpu::created`] counts every GPU object the renderer makes.
//!
//! ## Backends, presets and the measured trade
//!
//! [`CpuRenderer`] (`render --backend cpu`, the `exact` preset) traces the same model exactly, in
//! f64: every lens in a BVH, overlapping spheres as one glass body, the pigment layer as a surface
//! (the envelope offset inward), both Fresnel branches followed (split where a path carries much
//! light, one chosen at random where it carries little) to depth 256, each pixel sampled until the
//! image's estimated error is under a target. It is the ground truth. The GPU presets ([`Preset`]) trade accuracy for speed; `cargo run --release -p renderer
//! --example tradeoff` measures each one's frame time and its error against the exact image on the
//! standard scenes ([`standard_scenes`]), and the accuracy tests hold `high` and `balanced` to
//! their budgets (mean luminance error 0.02 and 0.04, pupil Jaccard 0.9 and 0.85).
//!
//! ## Model only what a scene requires
//!
//! With [`Quality::shortcuts`] (the default) the GPU skips what a scene does not need; each is
//! tested to change the image by less than the preset's error budget:
//! - **no reflection lookups when the environment is black** (they would add zero);
//! - **no neighbour walk where the refracted ray cannot reach another lens**: a ray leaving a lens
//!   that stays within 0.9 spacings (less its radius) of the lens's axis all the way down to the
//!   pigment plane cannot meet a neighbouring sphere, whose centre lies about a spacing away;
//! - **no supersampling where a facet covers many pixels**: when the first lens of a pixel spans
//!   more than [`Quality::facet_pixels`] pixels, one sample is taken.

mod axis_pupil;
mod camera;
mod color;
mod compare;
mod cpu;
mod created;
mod draw;
mod eye_renderer;
mod facets;
mod frame;
mod gpu;
mod hashed;
mod job;
mod neighbours;
pub mod optics;
mod output;
pub mod parse;
mod pipeline;
mod quality;
pub mod raw;
mod sample_parts;
mod sample_pass;
mod sampling;
mod scenes;
mod seam_image;
mod stats;
pub mod sweep;
pub mod theory;
mod upload;
mod uv_grid;
mod wgsl;

pub use axis_pupil::{dark_threshold, eye_axes, predicted_pupil, pupil_shape, PupilShape};
pub use camera::{Camera, PixelRays, ThinLens};
pub use color::{decode_srgb, encode_srgb, linear_luminance, luminance};
pub use compare::{
    jaccard, limb_error, luminance_error, luminance_error_where, LuminanceError, LIMB_VIEW_ANGLE,
};
pub use cpu::CpuRenderer;
pub use created::Created;
pub use eye_renderer::EyeRenderer;
pub use facets::FACETS_WGSL;
pub use frame::{Convergence, Frame, PassSeconds, NO_LENS};
pub use gpu::{Gpu, RenderError};
pub use hashed::{globals, HashedRenderer, LayoutFrame, View, HASHED_WGSL, MAX_CELL_LENSES};
pub use job::{run, Aperture, Focus, FocusAt, JobError, JobSummary, Method, RenderJob};
pub use neighbours::{neighbour_lists, NEIGHBOUR_REACH, NEIGHBOUR_SLOTS};
pub use optics::{LensModel, Optics};
pub use output::{write_file, write_png, OutputError};
pub use quality::{Backend, Preset, Quality, Stages, DEFAULT_TARGET_ERROR, FACET_LAYER_BYTES};
pub use sample_pass::SamplePass;
pub use sampling::{aperture_offset, sample_offset, shifted_halton};
pub use scenes::{standard_scenes, StandardScene, STANDARD_LENSES};
pub use seam_image::{
    image_seam_score, pixels_per_spacing, FacetJumps, ImageFeatures, ImageSeamOptions, SeamView,
};
pub use stats::{
    lens_stats, mean_tests_per_pixel, pupil, side_pupil, view_angle, LensStat, Pupil, SidePupil,
    TestsPerPixel, BETWEEN_NEIGHBOURS, FACING_NEIGHBOUR,
};
pub use upload::UploadedLayout;
pub use uv_grid::{default_cells, uv_grid_centres, UvGridRenderer, UV_GRID_STEPS, UV_GRID_WGSL};
pub use wgsl::{
    ShaderValue, COMMON_WGSL, CROSSTALK_REACH, FLOOR_FACET, FLOOR_REACH, MAX_LENSES,
    NEIGHBOUR_CLEARANCE, NON_FINITE_BIT, REFLECTION_TESTS_MASK, REFLECTION_TESTS_SHIFT,
    SECONDARY_REACH, SHADER_CONSTANTS, WALK_TESTS_MASK,
};
