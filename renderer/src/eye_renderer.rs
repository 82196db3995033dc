//! The renderer another wgpu app embeds: it keeps one view size's targets, uniforms and bind
//! groups between frames (made again only when the size or the layout changes, or the optics
//! name another environment map), writes the view's uniforms with `queue.write_buffer`, and
//! records its passes into the caller's command encoder and colour target. Pixels come back to
//! the CPU only when asked ([`EyeRenderer::render`]).

use crate::draw::{check_image_size, Draw, Spheres, Targets, COLOR_FORMAT};
use crate::facets::FacetTargets;
use crate::frame::Frame;
use crate::gpu::{Gpu, RenderError};
use crate::hashed::{globals, screen_triangle, HashedRenderer, View};
use crate::pipeline::{bind_group, buffer, Environment};
use crate::quality::Stages;
use crate::raw::GlobalsRaw;
use crate::sample_parts;
use crate::sample_pass::SamplePass;
use crate::upload::UploadedLayout;
use std::sync::Arc;

/// The hashed method drawing frame after frame: build once with [`EyeRenderer::new`], then for
/// each frame [`EyeRenderer::prepare`] and [`EyeRenderer::encode`] into your own target (as the
/// wgpu examples draw), or [`EyeRenderer::render`] for a [`Frame`] read back.
///
/// ```no_run
/// # fn frame(gpu: &renderer::Gpu, layout: &placement::LensLayout, target: &wgpu::TextureView,
/// #          format: wgpu::TextureFormat, view: &renderer::View) -> Result<(), renderer::RenderError> {
/// let mut eye = renderer::EyeRenderer::new(gpu);
/// let uploaded = renderer::UploadedLayout::new(gpu, layout, "eye.lens")?;
/// // Each frame:
/// eye.prepare(gpu, &uploaded, view, format)?;
/// let mut encoder = gpu.device.create_command_encoder(&Default::default());
/// eye.encode(&mut encoder, target)?;
/// gpu.queue.submit([encoder.finish()]);
/// # Ok(()) }
/// ```
pub struct EyeRenderer {
    /// The compiled shaders, which several renderers of one GPU may share.
    hashed: Arc<HashedRenderer>,
    bound: Option<Bound>,
}

impl EyeRenderer {
    /// The colour format of the renderer's own target ([`EyeRenderer::texture`]), which
    /// [`EyeRenderer::render`] draws into and reads back. A caller's target may have any
    /// renderable colour format; the shader writes linear colour, which an sRGB target encodes as
    /// `render`'s PNG does.
    pub const TEXTURE_FORMAT: wgpu::TextureFormat = COLOR_FORMAT;

    /// Compiles the method's shaders for `gpu` (pipelines for other stage sets and target
    /// formats compile when first drawn).
    pub fn new(gpu: &Gpu) -> EyeRenderer {
        EyeRenderer::sharing(Arc::new(HashedRenderer::new(gpu)))
    }

    /// A renderer of its own targets over shaders already compiled (each pipeline compiles once
    /// for all the renderers sharing them).
    pub fn sharing(hashed: Arc<HashedRenderer>) -> EyeRenderer {
        EyeRenderer {
            hashed,
            bound: None,
        }
    }

    /// Gets ready to draw `uploaded` as `view` says into a target of `format` and the view's size:
    /// writes the uniforms, and makes the targets and bind groups only where the size or the
    /// layout changed since the last frame (or the environment map did).
    pub fn prepare(
        &mut self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
        format: wgpu::TextureFormat,
    ) -> Result<(), RenderError> {
        check_image_size(gpu, view.width, view.height)?;
        gpu.scoped(|| {
            let fits = self.bound.as_ref().is_some_and(|b| {
                b.layout.id == uploaded.id && b.targets.size() == (view.width, view.height)
            });
            if !fits {
                self.bound = Some(Bound::new(gpu, &self.hashed, uploaded, view));
            }
            let bound = self.bound.as_mut().expect("made above");
            bound.prepare(gpu, &self.hashed, view, format);
            Ok(())
        })
    }

    /// Which of each pixel's samples the frames encoded from now on take, until the next
    /// [`EyeRenderer::prepare`] (which draws [`SamplePass::All`]): a slow preset's view shown
    /// whole after one sample a pixel ([`SamplePass::First`]), then completed, band by band too
    /// ([`SamplePass::Supersampled`], drawn over the first pass's target). Writes one uniform.
    pub fn set_sample_pass(&mut self, gpu: &Gpu, pass: SamplePass) -> Result<(), RenderError> {
        let bound = self.bound.as_mut().ok_or(RenderError::NotPrepared)?;
        bound.sample_pass = pass;
        gpu.queue.write_buffer(
            &bound.globals,
            std::mem::offset_of!(GlobalsRaw, sample_pass) as u64,
            bytemuck::bytes_of(&pass.to_raw()),
        );
        Ok(())
    }

    /// Records the prepared frame into `encoder`, drawing into `target` (of the size and format
    /// last prepared; cleared to the optics' background first, except after
    /// [`SamplePass::Supersampled`]).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let bound = self.bound.as_ref().ok_or(RenderError::NotPrepared)?;
        bound.encode(&self.hashed, encoder, Some(target), None, false);
        Ok(())
    }

    /// Records only `rows` of the prepared frame (clamped to its height) into `target`. Bands
    /// drawn one after another from the top make up exactly the frame [`EyeRenderer::encode`]
    /// draws, each pixel computed as there: a host spreads a slow frame over several of its own
    /// and stays responsive (the viewer does, once the view holds still).
    pub fn encode_rows(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        rows: std::ops::Range<u32>,
    ) -> Result<(), RenderError> {
        let bound = self.bound.as_ref().ok_or(RenderError::NotPrepared)?;
        let height = bound.targets.size().1;
        let rows = rows.start.min(height)..rows.end.min(height);
        if !rows.is_empty() {
            bound.encode(&self.hashed, encoder, Some(target), Some(rows), false);
        }
        Ok(())
    }

    /// Reads back what was last drawn into the renderer's own texture
    /// ([`EyeRenderer::texture_view`]), with its info target: a frame drawn in bands, read once
    /// it is complete. (Its GPU time is the wall time of the copy.)
    pub fn read(&mut self, gpu: &Gpu) -> Result<Frame, RenderError> {
        let bound = self.bound.as_mut().ok_or(RenderError::NotPrepared)?;
        gpu.scoped(|| {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            bound.targets.record_readback(gpu, &mut encoder);
            bound
                .targets
                .submit_and_read(gpu, encoder, Spheres::LayoutLenses)
        })
    }

    /// The renderer's own colour target of the last prepared size ([`Self::TEXTURE_FORMAT`],
    /// also viewable as `Rgba8Unorm` for a host that samples the encoded bytes; usable as a texture
    /// binding and a copy source), for a host that shows the eye as a texture (the viewer
    /// registers it with egui): prepare with [`Self::TEXTURE_FORMAT`] and encode into
    /// [`EyeRenderer::texture_view`]. `None` before the first prepare. It is made again when the
    /// size or the layout changes.
    pub fn texture(&self) -> Option<&wgpu::Texture> {
        self.bound.as_ref().map(|b| b.targets.color())
    }

    /// The view of [`EyeRenderer::texture`].
    pub fn texture_view(&self) -> Option<&wgpu::TextureView> {
        self.bound.as_ref().map(|b| b.targets.color_view())
    }

    /// Draws `view` into the renderer's own target and reads it back, with what the shader said
    /// about each pixel and the GPU's timings: prepare, encode, submit and wait.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        uploaded: &UploadedLayout,
        view: &View<'_>,
    ) -> Result<Frame, RenderError> {
        self.prepare(gpu, uploaded, view, COLOR_FORMAT)?;
        let bound = self.bound.as_mut().expect("prepared above");
        gpu.scoped(|| bound.render(gpu, &self.hashed))
    }
}

/// What a frame of one size and one layout needs, made once: the uniforms, the facet pass's
/// targets, the shading pass's targets and bind group, and the vertex buffers of a focusing
/// camera's screen triangle.
pub(crate) struct Bound {
    layout: UploadedLayout,
    globals: wgpu::Buffer,
    facets: FacetTargets,
    targets: Targets,
    environment: Environment,
    bind_group: wgpu::BindGroup,
    /// The screen triangle's positions and normals (written for a focusing camera).
    screen: [wgpu::Buffer; 2],
    /// What the last prepare chose.
    drawn: Option<Prepared>,
    /// What [`EyeRenderer::set_sample_pass`] chose since.
    sample_pass: SamplePass,
    /// How many of the facet pass's layers have been recorded since the last prepare: a view's
    /// bands and sample passes read what its encodes drew before (the one-sample pass the first
    /// layer only).
    facets_drawn: std::cell::Cell<u32>,
}

/// The pipeline and the draw's few settings for one view.
struct Prepared {
    pipeline: wgpu::RenderPipeline,
    background: [f32; 3],
    /// A focusing camera draws the screen triangle, not the proxy.
    screen: bool,
    /// Facet lenses: the facet pass draws prisms.
    facet_lens: bool,
    /// The facet layers the view's samples read ([`Stages::facet_layers`]).
    facet_layers: u32,
}

impl Bound {
    pub fn new(
        gpu: &Gpu,
        hashed: &HashedRenderer,
        uploaded: &UploadedLayout,
        view: &View<'_>,
    ) -> Bound {
        let (w, h) = (view.width, view.height);
        let globals = buffer(
            gpu,
            "globals",
            &[0; size_of::<GlobalsRaw>()],
            wgpu::BufferUsages::UNIFORM,
        );
        let u = uploaded;
        let layers = Self::stages(gpu, view).facet_layers;
        let facets = hashed.facet_pass().targets(gpu, &globals, u, w, h, layers);
        let environment = Environment::new(gpu, view.optics.environment_map.as_ref());
        let bind_group = Self::bind_group(gpu, hashed, u, &globals, &facets, &environment);
        let vertices = |label| buffer(gpu, label, &[0; 36], wgpu::BufferUsages::VERTEX);
        Bound {
            layout: uploaded.clone(),
            targets: Targets::new(gpu, w, h, true),
            globals,
            facets,
            environment,
            bind_group,
            screen: [vertices("screen positions"), vertices("screen normals")],
            drawn: None,
            sample_pass: SamplePass::All,
            facets_drawn: Default::default(),
        }
    }

    /// The view's stages, with the facet layers its size affords.
    fn stages(gpu: &Gpu, v: &View<'_>) -> Stages {
        Stages::of(v.quality, v.optics, v.camera).fitted(
            gpu.limits.max_texture_array_layers,
            v.width,
            v.height,
        )
    }

    fn bind_group(
        gpu: &Gpu,
        hashed: &HashedRenderer,
        u: &UploadedLayout,
        globals: &wgpu::Buffer,
        facets: &FacetTargets,
        environment: &Environment,
    ) -> wgpu::BindGroup {
        bind_group(
            gpu,
            hashed.pipelines().bind_group_layout(),
            "hashed",
            &[
                globals,
                &u.lenses,
                &u.slots,
                &u.ids,
                &facets.tests,
                &u.neighbours,
            ],
            &[&facets.facets],
            &[&u.orientations],
            &[&u.facet_ranges, &u.facet_vertices],
            &[&facets.disk_tests],
            environment,
        )
    }

    /// Writes the view's uniforms (and a focusing camera's screen triangle), and picks the
    /// pipeline for its stages and `format`.
    pub fn prepare(
        &mut self,
        gpu: &Gpu,
        hashed: &HashedRenderer,
        v: &View<'_>,
        format: wgpu::TextureFormat,
    ) {
        let stages = Self::stages(gpu, v);
        // The facet layers are made for the most samples any view has asked for (views with fewer
        // draw into the first), so that a viewer moving between presets makes them once.
        let more_layers = stages.facet_layers > self.facets.layers();
        if more_layers {
            self.facets = hashed.facet_pass().targets(
                gpu,
                &self.globals,
                &self.layout,
                v.width,
                v.height,
                stages.facet_layers,
            );
        }
        let map = v.optics.environment_map.as_ref();
        let new_environment = !self.environment.holds(map);
        if new_environment {
            self.environment = Environment::new(gpu, map);
        }
        if more_layers || new_environment {
            self.bind_group = Self::bind_group(
                gpu,
                hashed,
                &self.layout,
                &self.globals,
                &self.facets,
                &self.environment,
            );
        }
        let frame = &self.layout.frame;
        let g = globals(frame, v.camera, v.optics, v.quality, v.width, v.height);
        gpu.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
        self.sample_pass = SamplePass::All;
        self.facets_drawn.set(0);
        // A focusing camera's samples spread the eye's image past the proxy's outline (out of
        // focus, each point is a disk): it shades every pixel.
        let screen = v.camera.thin_lens.is_some();
        if screen {
            let corners = screen_triangle(frame, v.camera, v.width, v.height);
            // (Its normals stay the zeros the buffer was made with.)
            gpu.queue
                .write_buffer(&self.screen[0], 0, bytemuck::cast_slice(&corners));
        }
        self.drawn = Some(Prepared {
            pipeline: hashed.pipelines().get(gpu, &stages, format),
            background: v.optics.background,
            screen,
            facet_lens: stages.facet_lens,
            facet_layers: stages.facet_layers,
        });
    }

    /// Records the prepared frame (or its `rows`) into `color` (else the own colour target);
    /// `timed` writes the GPU timestamps.
    fn encode(
        &self,
        hashed: &HashedRenderer,
        encoder: &mut wgpu::CommandEncoder,
        color: Option<&wgpu::TextureView>,
        rows: Option<std::ops::Range<u32>>,
        timed: bool,
    ) {
        let p = self.drawn.as_ref().expect("prepared before it is encoded");
        let u = &self.layout;
        let (vertex_buffers, indices, count) = if p.screen {
            (self.screen.iter().collect(), None, 3)
        } else {
            (
                vec![&u.positions, &u.normals],
                Some(&u.indices),
                u.index_count,
            )
        };
        // Each facet layer once a view (a layer draws every lens, whatever the band), when a pass
        // first reads it.
        let drawn = self.facets_drawn.get();
        let needed = match self.sample_pass {
            SamplePass::First => 1,
            SamplePass::All | SamplePass::Supersampled => p.facet_layers,
        };
        self.facets_drawn.set(drawn.max(needed));
        // (A timed frame's timer brackets its facet pass: it follows a prepare.)
        debug_assert!(
            drawn == 0 || !timed,
            "a timed frame is the first encode of its view"
        );
        let d = Draw {
            pipeline: p.pipeline.clone(),
            bind_group: &self.bind_group,
            vertex_buffers,
            indices,
            count,
            background: p.background,
            prepass: (needed > drawn).then(|| {
                self.facets
                    .prepass(hashed.facet_pass(), p.facet_lens, drawn..needed)
            }),
            rows,
            keep: self.sample_pass == SamplePass::Supersampled,
        };
        if drawn == 0 {
            self.facets.clear(encoder);
        }
        self.targets.encode(encoder, &d, color, timed);
    }

    /// Draws the prepared frame into the own target and reads it back. Where the driver's loop
    /// limit left pixels incomplete, the frame's samples are drawn again in parts, each halved
    /// until it runs within the limit, and put back together (`sample_parts`).
    pub fn render(&mut self, gpu: &Gpu, hashed: &HashedRenderer) -> Result<Frame, RenderError> {
        let (whole, info) = self.render_samples(gpu, hashed, 0..u32::MAX, true)?;
        let Some(halves) = (whole.loop_limited_pixels > 0)
            .then(|| sample_parts::halves(0..sample_parts::most_samples(&info)))
            .flatten()
        else {
            return Ok(whole);
        };
        let mut spent = whole.gpu_seconds;
        let mut parts = Vec::new();
        let mut pending = Vec::from(halves);
        pending.reverse();
        while let Some(samples) = pending.pop() {
            let (frame, info) = self.render_samples(gpu, hashed, samples.clone(), false)?;
            match (frame.loop_limited_pixels > 0)
                .then(|| sample_parts::halves(samples.clone()))
                .flatten()
            {
                Some([a, b]) => {
                    spent += frame.gpu_seconds;
                    pending.extend([b, a]);
                }
                None => parts.push(sample_parts::Part {
                    samples,
                    frame,
                    info,
                }),
            }
        }
        self.write_samples(gpu, 0..u32::MAX);
        Ok(sample_parts::combine(&parts, spent))
    }

    /// Draws `samples` of each pixel's into the own target and reads them back with the info
    /// target as read; `timed` as for [`Bound::encode`].
    fn render_samples(
        &mut self,
        gpu: &Gpu,
        hashed: &HashedRenderer,
        samples: std::ops::Range<u32>,
        timed: bool,
    ) -> Result<(Frame, Vec<u32>), RenderError> {
        self.write_samples(gpu, samples);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        self.encode(hashed, &mut encoder, None, None, timed);
        self.targets.record_readback(gpu, &mut encoder);
        self.targets
            .submit_and_read_info(gpu, encoder, Spheres::LayoutLenses)
    }

    /// Writes which of each pixel's samples the next pass takes (two uniforms).
    fn write_samples(&self, gpu: &Gpu, samples: std::ops::Range<u32>) {
        gpu.queue.write_buffer(
            &self.globals,
            std::mem::offset_of!(GlobalsRaw, sample_from) as u64,
            bytemuck::cast_slice(&[samples.start, samples.end]),
        );
    }
}
