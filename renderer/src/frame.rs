//! A rendered image and what the shader said about each pixel: the first lens, the tests made.

pub use crate::wgsl::NO_LENS;

/// A rendered image, rows top to bottom.
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// sRGB-encoded RGBA8.
    pub rgba: Vec<u8>,
    /// Per pixel: the first layout lens its camera ray entered, or [`NO_LENS`] (also off the eye,
    /// and everywhere for the UV grid, whose spheres are not the layout's).
    pub lens_ids: Vec<u32>,
    /// Per pixel: the sphere its camera ray entered first, or [`NO_LENS`]: the layout lens, or for
    /// the UV grid its grid cell. The facet pattern an image-space seam metric reads.
    pub facets: Vec<u32>,
    /// Per pixel: ray–sphere (or, for the UV grid, plane-step) tests the shader made, all told.
    pub tests: Vec<u32>,
    /// Per pixel: those of `tests` made along the camera rays' paths — finding the first lens and
    /// the neighbours followed — not tracing their reflections; the same as `tests` where nothing
    /// else is traced.
    pub walk_tests: Vec<u32>,
    /// Per pixel: ray–disk tests of the pigment layer (the hashed method's facet pass), besides
    /// `tests`: those its depth test let through that met their disk. The disks are drawn after
    /// the spheres, with the depth test before their shader, so a disk behind a sphere or a nearer
    /// disk is not tested; a test that misses its disk is not counted (counting it would take a
    /// store, which moves the depth test after the shader).
    pub disk_tests: Vec<u32>,
    /// Pixels whose colour came out NaN or infinite (before the 8-bit target clamped it); always 0
    /// unless something is wrong.
    pub non_finite_pixels: usize,
    /// Pixels the driver's loop limit left incomplete: llvmpipe ends every loop of a shader
    /// invocation once it has run 65,535 iterations in all, and a pixel of a few hundred heavy
    /// samples runs past that. A rendered frame draws such a frame's samples again in parts
    /// ([`crate::HashedRenderer::render`]), so this is 0 unless one sample alone runs past it (a
    /// frame drawn in bands, as the viewer draws, is not redrawn: it counts them).
    pub loop_limited_pixels: usize,
    /// Whether `gpu_seconds` comes from GPU timestamp queries around the render pass (else it is
    /// submit-to-idle wall time, readback included).
    pub timestamps: bool,
    /// Seconds the frame took: GPU timestamps around the render pass where the adapter has them
    /// (`timestamps`), else wall time from submitting the frame to the GPU going idle.
    pub gpu_seconds: f64,
    /// Each pass's GPU time, where the adapter has timestamp queries.
    pub passes: Option<PassSeconds>,
    /// Wall time from the GPU going idle to the pixels in memory: mapping the colour and info
    /// targets' copies and taking out their row padding (0 for the CPU tracer).
    pub readback_seconds: f64,
    /// How the CPU tracer's sampling to a target error ended (`None` for a fixed count of samples
    /// and on the GPU).
    pub convergence: Option<Convergence>,
}

/// Where the CPU tracer's sampling to a target error stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// The error it sampled down to.
    pub target_error: f64,
    /// Its estimate of the image's mean absolute error of linear luminance over the eye, from the
    /// difference of two independent half images.
    pub estimated_error: f64,
    /// Samples a pixel: mean over the eye's pixels, and most in one pixel.
    pub mean_spp: f64,
    pub max_spp: u32,
    /// Rounds of sampling it took.
    pub rounds: u32,
    /// Whether the estimate reached the target (else pixels stopped at the most samples allowed).
    pub reached: bool,
}

/// GPU seconds of each pass of a frame, from timestamp queries around each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassSeconds {
    /// The hashed method's facet pass (each pixel centre's first lens), if the method has one.
    pub facets: Option<f64>,
    /// The shading pass.
    pub shading: f64,
}

impl Frame {
    pub fn to_image(&self) -> image::RgbaImage {
        image::RgbaImage::from_raw(self.width, self.height, self.rgba.clone())
            .expect("sized to width x height")
    }
}
