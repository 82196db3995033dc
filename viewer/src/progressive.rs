//! The eye drawn straight into textures the window shows, with no GPU → CPU → GPU copy a frame.
//! While the view moves, a preview: the `fast` stages at a fraction of the pixels
//! ([`Progressive::PREVIEW_DIVISOR`]), unless the preset's whole frame fits the frame budget, as
//! on a real GPU. Once the view holds still, the preset's image at full size, drawn in bands
//! across frames (each band sized to the budget, so the window keeps answering); bands make up
//! exactly the image `render` draws. Then the same view without rhabdoms (the pupil's judging
//! frame, never shown), and both read back once for the pupil, the lens under the pointer and the
//! screenshot.

use renderer::{
    EyeRenderer, Frame, Gpu, HashedRenderer, Preset, Quality, RenderError, UploadedLayout, View,
};
use std::sync::Arc;

/// What one [`Progressive::step`] drew.
pub enum Step {
    /// The moved view's preview, into [`Progressive::preview_texture`].
    Preview,
    /// The full view, down to `rows` of its `height`, into [`Progressive::full_texture`] (this
    /// step drew the rows from `from`).
    Refined { from: u32, rows: u32, height: u32 },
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

/// Where the still view has got to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Refining { rows: u32 },
    Judging { rows: u32 },
    Converged,
}

/// The three renderers (each keeps its targets and bind groups) and the refinement's state.
pub struct Progressive {
    preview: EyeRenderer,
    full: EyeRenderer,
    judge: EyeRenderer,
    stage: Stage,
    /// Rows of the full view drawn a frame, sized to the budget from the last band's time.
    rows_per_frame: u32,
    /// Seconds one row of the full view took, last measured.
    row_seconds: Option<f64>,
    /// Seconds the window spent on the rest of its last frame (the panels, presenting).
    rest_seconds: f64,
}

impl Progressive {
    /// The preview's pixels are this fraction of the view's, per axis: at 1/3, the default eye in
    /// the default window previews at about 30 frames a second on llvmpipe (2 cores), where the
    /// `balanced` full view takes about 0.8 s.
    pub const PREVIEW_DIVISOR: u32 = 3;
    /// Seconds of drawing a frame may take: a preview is drawn instead of the full view where the
    /// full view would take longer, and each band of the still view is sized to it, or to the
    /// rest of the window's frame where that takes longer (a large window on a software driver
    /// spends 0.1 s a frame on its panels and presenting): the refinement gets at least half of
    /// each frame.
    pub const FRAME_BUDGET: f64 = 0.05;

    /// Three renderers over the shaders `hashed` holds.
    pub fn new(hashed: &Arc<HashedRenderer>) -> Progressive {
        Progressive {
            preview: EyeRenderer::sharing(hashed.clone()),
            full: EyeRenderer::sharing(hashed.clone()),
            judge: EyeRenderer::sharing(hashed.clone()),
            stage: Stage::Converged,
            rows_per_frame: 1,
            row_seconds: None,
            rest_seconds: 0.0,
        }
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
            self.stage = Stage::Refining { rows: 0 };
            let whole = self.row_seconds.map(|s| s * view.height as f64);
            if whole.is_none_or(|t| t > Self::FRAME_BUDGET) {
                self.draw_preview(gpu, uploaded, view)?;
                return Ok(Step::Preview);
            }
        }
        let without = view.optics.without_rhabdoms();
        match self.stage {
            Stage::Refining { rows: from } => {
                let rows = self.band(gpu, uploaded, view, Which::Full, from)?;
                self.stage = if rows < view.height {
                    Stage::Refining { rows }
                } else {
                    Stage::Judging { rows: 0 }
                };
                Ok(Step::Refined {
                    from,
                    rows,
                    height: view.height,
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

    /// Draws the next band of `which` from row `from` (preparing it at the top), timed to size
    /// the next band; returns the rows drawn so far.
    fn band(
        &mut self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
        which: Which,
        from: u32,
    ) -> Result<u32, RenderError> {
        let eye = match which {
            Which::Full => &mut self.full,
            Which::Judge => &mut self.judge,
        };
        if from == 0 {
            eye.prepare(gpu, uploaded, view, EyeRenderer::TEXTURE_FORMAT)?;
        }
        let to = (from + self.rows_per_frame).min(view.height);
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
        let seconds = start.elapsed().as_secs_f64() / (to - from) as f64;
        self.row_seconds = Some(seconds);
        let budget = Self::FRAME_BUDGET.max(self.rest_seconds);
        self.rows_per_frame = ((budget / seconds) as u32).clamp(1, view.height);
        Ok(to)
    }
}

#[derive(Clone, Copy)]
enum Which {
    Full,
    Judge,
}

/// The preview's quality: the `fast` stages, keeping the chosen preset's shortcuts setting.
fn preview_quality(chosen: &Quality) -> Quality {
    Quality {
        shortcuts: chosen.shortcuts,
        ..Preset::Fast.quality()
    }
}
