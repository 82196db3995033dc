//! Which of each pixel's samples a shading pass takes, so that a host can show a slow preset's
//! whole view after one sample a pixel and complete it afterwards: a frame drawn
//! [`SamplePass::First`] and then [`SamplePass::Supersampled`] is exactly the frame drawn
//! [`SamplePass::All`], pixel for pixel (the second pass computes each pixel it draws whole, as
//! the one pass does, and leaves the others as the first drew them).

/// Which of each pixel's samples the shading pass takes ([`crate::EyeRenderer::set_sample_pass`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SamplePass {
    /// Every sample the preset takes: the frame `render` draws.
    #[default]
    All,
    /// One sample a pixel, at its centre (the sample every pixel takes first): the whole view at
    /// the cost of one sample. Pixels that take one sample get their final colour.
    First,
    /// Only the pixels that take more than one sample (`balanced`'s lens outlines; every pixel of
    /// `high` or of a focusing camera), each with all its samples; the others keep what the
    /// target holds (what [`SamplePass::First`] drew).
    Supersampled,
}

impl SamplePass {
    /// The value of the shader's `Globals::sample_pass` (`SAMPLE_PASS_*` in the WGSL prelude).
    pub const fn to_raw(self) -> u32 {
        match self {
            SamplePass::All => 0,
            SamplePass::First => 1,
            SamplePass::Supersampled => 2,
        }
    }
}
