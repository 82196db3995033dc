//! The eye drawn straight into textures the window shows, with no GPU → CPU → GPU copy a frame.
//! While the view moves, a preview: the `fast` stages at a fraction of the pixels
//! ([`Progressive::PREVIEW_DIVISOR`]), unless the preset's whole frame fits the frame budget, as
//! on a real GPU. Once the view holds still, the preset's image at full size, drawn in bands
//! across frames (each band sized to the budget, so the window keeps answering): a preset of more
//! than one sample in every pixel first at one sample a pixel (the whole view, about as soon as
//! one sample allows), then its pixels of more samples over it ([`SamplePass`]); the bands make up
//! exactly the image `render` draws. Then the same view without rhabdoms (the pupil's judging
//! frame, never shown), and both read back once for the pupil, the lens under the pointer and the
//! screenshot.

use crate::pace::Pace;
use renderer::{
    EyeRenderer, Frame, Gpu, HashedRenderer, Preset, Quality, RenderError, SamplePass,
    UploadedLayout, View,
};
use std::sync::Arc;

/// What one [`Progressive::step`] drew.
pub enum Step {
    /// The moved view's preview, into [`Progressive::preview_texture`].
    Preview,
    /// The full view, down to `rows` of its `height`, into [`Progressive::full_texture`] (this
    /// step drew the rows from `from`), at one sample a pixel where the preset takes more.
    Refined { from: u32, rows: u32, height: u32 },
    /// The full view whole, its rows `from..to` given the preset's samples where it takes more
    /// than one (`to` = `height`: the view as `render` draws it).
    Sharpened { from: u32, to: u32, height: u32 },
    /// A band of the judging frame.
    Judged,
    /// The full view and its judging frame complete, read back.
    Converged {
        frame: Box<Frame>,
        without_rhabdoms: Box<Frame>,
    },
    /// Nothing left to draw for this view.
    Idle,
}

/// Where the still view has got to: the full view's rows drawn in `pass` (all its samples, or
/// the first and then the rest), then the judging frame's (all their samples).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Refining { rows: u32, pass: SamplePass },
    Judging { rows: u32 },
    Converged,
}

/// The three renderers (each keeps its targets and bind groups) and the refinement's state.
pub struct Progressive {
    preview: EyeRenderer,
    full: EyeRenderer,
    judge: EyeRenderer,
    stage: Stage,
    /// The pace of each kind of band ([`Which::pace`]).
    pace: [Pace; 3],
    /// Seconds the window spent on the rest of its last frame (the panels, presenting).
    rest_seconds: f64,
    /// Whether the last step drew a preview.
    previewing: bool,
    /// [`Progressive::set_frame_budget`].
    frame_budget: f64,
}

impl Progressive {
    /// The preview's pixels are this fraction of the view's, per axis: at 1/3, the default eye in
    /// the default window previews at about 30 frames a second on llvmpipe (2 cores), where the
    /// `balanced` full view takes about 1 s at one sample a pixel and 2–2.4 s whole.
    pub const PREVIEW_DIVISOR: u32 = 3;
    /// Seconds of drawing a frame may take while the view moves: a preview is drawn instead of
    /// the full view where the full view would take longer.
    ///
    /// Default value for [`Progressive::set_frame_budget`]: `0.05` (20 frames a second).
    pub const FRAME_BUDGET: f64 = 0.05;
    /// Seconds of drawing a band of the still view may take, or the rest of the window's frame
    /// where that takes longer: the refinement gets at least half of each frame. Each frame costs
    /// a software driver 10 ms or more besides the eye (the eye put into the window, presenting),
    /// so the larger the band the less of the refinement that is. In alternating runs of the
    /// default eye on llvmpipe, bands of 0.05 s, 0.1 s and 0.2 s finished the `balanced` view in
    /// 5.4–7.1 s (panels drawn every fourth band then), 4.0–5.3 s and 3.1–3.8 s of a slow hour;
    /// the longest frame after the stop was 0.29–0.40 s in each (the preview frames queued before
    /// it), so a band of 0.2 s does not make the window answer later than it did.
    pub const STILL_BUDGET: f64 = 0.2;
    /// Seconds a sample of a pixel is taken to cost where a pass has not yet been drawn at its
    /// size, to size its first band: about twice what llvmpipe on 2 cores measures (0.8–1.1 µs:
    /// `balanced`'s 1115×1000 frame 0.85 s at one to four samples a pixel, `high`'s 512² frame
    /// 4.8 s at 16), so that the first band stays within the budget. (Before, a first band of one
    /// row doubled band by band: six frames over the background above the eye.)
    pub const SAMPLE_SECONDS: f64 = 2e-6;

    /// Three renderers over the shaders `hashed` holds.
    pub fn new(hashed: &Arc<HashedRenderer>) -> Progressive {
        Progressive {
            preview: EyeRenderer::sharing(hashed.clone()),
            full: EyeRenderer::sharing(hashed.clone()),
            judge: EyeRenderer::sharing(hashed.clone()),
            stage: Stage::Converged,
            pace: Default::default(),
            rest_seconds: 0.0,
            previewing: false,
            frame_budget: Self::FRAME_BUDGET,
        }
    }

    /// Seconds of drawing a frame may take while the view moves ([`Progressive::FRAME_BUDGET`]
    /// until set).
    pub fn set_frame_budget(&mut self, seconds: f64) {
        self.frame_budget = seconds.max(0.0);
    }

    /// Tells the refinement how long the window's last frame took besides the eye's drawing.
    pub fn set_rest_of_frame(&mut self, seconds: f64) {
        self.rest_seconds = seconds.max(0.0);
    }

    /// Whether the still view has been drawn whole and read back.
    pub fn converged(&self) -> bool {
        self.stage == Stage::Converged
    }

    /// The preview ([`EyeRenderer::TEXTURE_FORMAT`]), once one was drawn.
    pub fn preview_texture(&self) -> Option<&wgpu::Texture> {
        self.preview.texture()
    }

    /// The full view, drawn down to the rows [`Step::Refined`] said.
    pub fn full_texture(&self) -> Option<&wgpu::Texture> {
        self.full.texture()
    }

    /// Draws this frame's share of `view`: `moved` says it changed since the last step (which
    /// starts it again).
    pub fn step(
        &mut self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
        moved: bool,
    ) -> Result<Step, RenderError> {
        if moved {
            let pass = if supersamples_every_pixel(view) {
                SamplePass::First
            } else {
                SamplePass::All
            };
            self.stage = Stage::Refining { rows: 0, pass };
            // The still view's first pass in one frame, where it fits, else the preview.
            let first_pass = &self.pace[Which::Full(pass).pace()];
            if !first_pass.fits_whole(view.height, self.frame_budget) {
                self.draw_preview(gpu, uploaded, view)?;
                // The still view's pipeline compiled now, on the motion's first frame (a software
                // driver takes tens of milliseconds), not in the first band after it stops.
                // (Once: preparing waits for the GPU, which every frame cost the orbit 6 ms.)
                if !self.previewing {
                    self.full
                        .prepare(gpu, uploaded, view, EyeRenderer::TEXTURE_FORMAT)?;
                    self.previewing = true;
                }
                return Ok(Step::Preview);
            }
        }
        self.previewing = false;
        let without = view.optics.without_rhabdoms();
        let height = view.height;
        match self.stage {
            Stage::Refining { rows: from, pass } => {
                let rows = self.band(gpu, uploaded, view, Which::Full(pass), from)?;
                self.stage = match pass {
                    _ if rows < height => Stage::Refining { rows, pass },
                    SamplePass::First => Stage::Refining {
                        rows: 0,
                        pass: SamplePass::Supersampled,
                    },
                    _ => Stage::Judging { rows: 0 },
                };
                Ok(match pass {
                    SamplePass::Supersampled => Step::Sharpened {
                        from,
                        to: rows,
                        height,
                    },
                    _ => Step::Refined { from, rows, height },
                })
            }
            Stage::Judging { rows } => {
                let judged = View {
                    optics: &without,
                    ..*view
                };
                let rows = self.band(gpu, uploaded, &judged, Which::Judge, rows)?;
                if rows < view.height {
                    self.stage = Stage::Judging { rows };
                    return Ok(Step::Judged);
                }
                self.stage = Stage::Converged;
                Ok(Step::Converged {
                    frame: Box::new(self.full.read(gpu)?),
                    without_rhabdoms: Box::new(self.judge.read(gpu)?),
                })
            }
            Stage::Converged => Ok(Step::Idle),
        }
    }

    fn draw_preview(
        &mut self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
    ) -> Result<(), RenderError> {
        let d = Self::PREVIEW_DIVISOR;
        let quality = preview_quality(view.quality);
        let small = View {
            quality: &quality,
            width: view.width.div_ceil(d),
            height: view.height.div_ceil(d),
            ..*view
        };
        let p = &mut self.preview;
        p.prepare(gpu, uploaded, &small, EyeRenderer::TEXTURE_FORMAT)?;
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        p.encode(&mut encoder, p.texture_view().expect("prepared"))?;
        gpu.queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Draws the next band of `which` from row `from` (preparing it at the top of its first
    /// pass), timed to size the next band of its kind; returns the rows drawn so far.
    fn band(
        &mut self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
        which: Which,
        from: u32,
    ) -> Result<u32, RenderError> {
        let (eye, pass) = match which {
            Which::Full(pass) => (&mut self.full, pass),
            Which::Judge => (&mut self.judge, SamplePass::All),
        };
        if from == 0 && pass != SamplePass::Supersampled {
            eye.prepare(gpu, uploaded, view, EyeRenderer::TEXTURE_FORMAT)?;
        }
        if from == 0 {
            eye.set_sample_pass(gpu, pass)?;
        }
        let pace = &mut self.pace[which.pace()];
        let budget = Self::STILL_BUDGET.max(self.rest_seconds);
        let samples = match pass {
            SamplePass::First => 1,
            _ => view.quality.spp.max(1),
        };
        let first = budget / (Self::SAMPLE_SECONDS * f64::from(samples * view.width));
        let to = from + pace.rows(from, view.height, budget, first as u32);
        let start = std::time::Instant::now();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        eye.encode_rows(
            &mut encoder,
            eye.texture_view().expect("prepared"),
            from..to,
        )?;
        gpu.queue.submit([encoder.finish()]);
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Gpu(e.into()))?;
        pace.measured(from..to, start.elapsed().as_secs_f64(), view.height);
        Ok(to)
    }
}

/// Whether every pixel of `view` takes more than one sample (`high`, a focusing camera), so that
/// the whole view at one sample a pixel comes first and the rest after. Where only the lens
/// outlines do (`balanced`'s pinhole view), one pass draws the view sooner: the second pass
/// computes each outline pixel whole again, and its bands pay the frame's cost once more. On the
/// default eye at `balanced` (1115×1000, llvmpipe) the two passes drew 0.41 s and 0.75 s against
/// `render`'s 0.85 s frame (one sample a pixel: 0.29 s).
fn supersamples_every_pixel(view: &View<'_>) -> bool {
    let q = view.quality;
    q.spp > 1 && (!q.outline_samples || view.camera.thin_lens.is_some())
}

#[derive(Clone, Copy)]
enum Which {
    Full(SamplePass),
    Judge,
}

impl Which {
    /// Bands of one sample a pixel, of the supersampled pixels, and of every sample (a view in
    /// one pass, and the judging frame, whose rows cost what the view's did): each kind has its
    /// own pace.
    fn pace(self) -> usize {
        match self {
            Which::Full(SamplePass::First) => 0,
            Which::Full(SamplePass::Supersampled) => 1,
            Which::Full(SamplePass::All) | Which::Judge => 2,
        }
    }
}

/// The preview's quality: the `fast` stages, keeping the chosen preset's shortcuts setting.
fn preview_quality(chosen: &Quality) -> Quality {
    Quality {
        shortcuts: chosen.shortcuts,
        ..Preset::Fast.quality()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use renderer::{Camera, Optics, ThinLens};

    #[test]
    fn one_sample_first_only_where_every_pixel_takes_more() {
        let pinhole = Camera::toward(glam::DVec3::ZERO, glam::DVec3::Z, 3.0, 30.0);
        let focusing = Camera {
            thin_lens: Some(ThinLens::from_na(3.0, ThinLens::DEFAULT_NA)),
            ..pinhole
        };
        let first = |preset: Preset, camera: &Camera| {
            let quality = Quality {
                // A focusing camera takes its aperture's samples (`app.rs`).
                spp: if camera.thin_lens.is_some() {
                    ThinLens::DEFAULT_SPP
                } else {
                    preset.quality().spp
                },
                ..preset.quality()
            };
            supersamples_every_pixel(&View {
                camera,
                optics: &Optics::DEFAULT,
                quality: &quality,
                width: 64,
                height: 64,
            })
        };
        assert!(first(Preset::High, &pinhole));
        assert!(
            !first(Preset::Balanced, &pinhole),
            "outlines only: one pass"
        );
        assert!(
            first(Preset::Balanced, &focusing),
            "the aperture everywhere"
        );
        assert!(!first(Preset::Fast, &pinhole));
    }
}
