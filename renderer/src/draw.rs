//! One method's frame: the render targets of one view size (made once and kept), the passes
//! recorded into a command encoder, and the readback (colour, the info target's first lens and
//! tests, GPU timestamps) into a [`Frame`]. (Past 500 lines: the targets, the passes, the timer
//! and the readback buffers are the one frame's parts, kept together so that a kept frame and a
//! one-off one share every line.)

use crate::frame::{Frame, PassSeconds, NO_LENS};
use crate::gpu::{gpu_error, Gpu, RenderError, WAIT};
use crate::wgsl::{tests_made, LOOP_LIMIT_BIT, NON_FINITE_BIT, WALK_TESTS_MASK};

pub(crate) const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
pub(crate) const INFO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
pub(crate) const FACET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// What one draw needs.
pub(crate) struct Draw<'a> {
    pub pipeline: wgpu::RenderPipeline,
    pub bind_group: &'a wgpu::BindGroup,
    pub vertex_buffers: Vec<&'a wgpu::Buffer>,
    /// Indexed: the index buffer; otherwise `count` vertices.
    pub indices: Option<&'a wgpu::Buffer>,
    pub count: u32,
    pub background: [f32; 3],
    /// A pass drawn first, whole (timed with the draw), whose targets the draw's bind group reads.
    pub prepass: Option<Prepass<'a>>,
    /// Only these rows of the image (the draw scissored; its targets cleared only where the
    /// band starts at the top, so that bands drawn one after another make up the whole image),
    /// or all of it.
    pub rows: Option<std::ops::Range<u32>>,
    /// Draw over what the targets hold, at the top too: the pass of the supersampled pixels
    /// ([`crate::SamplePass::Supersampled`]) completes the frame the first pass drew.
    pub keep: bool,
}

/// A pass before the draw, once for each of its targets: `draw` (a pipeline, its vertices and
/// instances, numbered from the target's index counted from `first`, so that the shader knows
/// which layer it draws), then `disks` (a pipeline and its vertices, one instance so numbered), no
/// vertex buffers, into an integer target cleared to [`NO_LENS`] and a depth target; `disks` adds
/// to `disk_tests` too, cleared before layer 0.
pub(crate) struct Prepass<'a> {
    pub draw: (&'a wgpu::RenderPipeline, u32, u32),
    pub disks: (&'a wgpu::RenderPipeline, u32),
    pub disk_tests: &'a wgpu::TextureView,
    pub bind_group: &'a wgpu::BindGroup,
    pub first: u32,
    pub targets: &'a [wgpu::TextureView],
    pub depth: &'a wgpu::TextureView,
}

/// The spheres a shader's info target names per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Spheres {
    LayoutLenses,
    GridCells,
}

/// A `width × height` texture drawn into (and used as `usage` says).
pub(crate) fn render_target(
    gpu: &Gpu,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
    width: u32,
    height: u32,
) -> wgpu::Texture {
    render_target_viewed_as(gpu, format, &[], usage, width, height)
}

/// [`render_target`], its texels also viewable as `view_formats`.
fn render_target_viewed_as(
    gpu: &Gpu,
    format: wgpu::TextureFormat,
    view_formats: &[wgpu::TextureFormat],
    usage: wgpu::TextureUsages,
    width: u32,
    height: u32,
) -> wgpu::Texture {
    gpu.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: usage | wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats,
    })
}

/// The render targets of one view size: colour (sRGB; drawn into unless the caller gives its own
/// target, and sampled or read back from), info (first lens and tests per pixel) and depth; the
/// GPU timer where the device has timestamp queries, and the readback buffers once a frame is
/// first read back.
pub(crate) struct Targets {
    width: u32,
    height: u32,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    info: wgpu::Texture,
    info_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    timer: Option<Timer>,
    /// Whether the last draw wrote the timer's timestamps.
    timed: std::cell::Cell<bool>,
    readback: Option<[Readback; 2]>,
}

impl Targets {
    /// Targets for a draw with or without a `prepass` (which the timer also times).
    pub fn new(gpu: &Gpu, width: u32, height: u32, prepass: bool) -> Targets {
        let target = |format, usage| render_target(gpu, format, usage, width, height);
        let readable = wgpu::TextureUsages::COPY_SRC;
        // Also viewable as plain RGBA8 for a host that samples the encoded bytes (egui does).
        let color = render_target_viewed_as(
            gpu,
            COLOR_FORMAT,
            &[COLOR_FORMAT.remove_srgb_suffix()],
            readable | wgpu::TextureUsages::TEXTURE_BINDING,
            width,
            height,
        );
        let info = target(INFO_FORMAT, readable);
        let depth = target(DEPTH_FORMAT, wgpu::TextureUsages::empty());
        Targets {
            width,
            height,
            color_view: gpu.create_view(&color),
            color,
            info_view: gpu.create_view(&info),
            info,
            depth_view: gpu.create_view(&depth),
            timer: gpu
                .device
                .features()
                .contains(wgpu::Features::TIMESTAMP_QUERY)
                .then(|| Timer::new(gpu, prepass)),
            timed: Default::default(),
            readback: None,
        }
    }

    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The colour target ([`COLOR_FORMAT`], also viewable without the sRGB suffix; it can be
    /// sampled and copied from).
    pub fn color(&self) -> &wgpu::Texture {
        &self.color
    }

    pub fn color_view(&self) -> &wgpu::TextureView {
        &self.color_view
    }

    fn extent(&self) -> wgpu::Extent3d {
        wgpu::Extent3d {
            width: self.width,
            height: self.height,
            depth_or_array_layers: 1,
        }
    }

    /// Records one draw (its targets cleared first) into `color` (a caller's target of this size),
    /// or this colour target; `timed` writes the GPU timestamps [`Targets::read`] reports.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        d: &Draw<'_>,
        color: Option<&wgpu::TextureView>,
        timed: bool,
    ) {
        let timestamps = self.timer.as_ref().filter(|_| timed).map(|t| &t.queries);
        self.timed.set(timestamps.is_some());
        encode(
            encoder,
            d,
            color.unwrap_or(&self.color_view),
            &self.info_view,
            &self.depth_view,
            timestamps,
        );
    }

    /// Records the copies of the colour and info targets (and the last draw's timestamps, if it
    /// wrote them) that [`Targets::submit_and_read`] reads, after drawing into this colour target.
    pub fn record_readback(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder) {
        let extent = self.extent();
        let [color, info] = self.readback.get_or_insert_with(|| {
            [
                Readback::new(gpu, 4, extent),
                Readback::new(gpu, 16, extent),
            ]
        });
        color.record(encoder, &self.color, extent);
        info.record(encoder, &self.info, extent);
        if let Some(t) = self.timer.as_ref().filter(|_| self.timed.get()) {
            t.resolve(encoder);
        }
    }

    /// Submits `encoder` (with a draw and [`Targets::record_readback`] in it), waits, and reads the
    /// frame back; `spheres` says what the info target names.
    pub fn submit_and_read(
        &self,
        gpu: &Gpu,
        encoder: wgpu::CommandEncoder,
        spheres: Spheres,
    ) -> Result<Frame, RenderError> {
        Ok(self.submit_and_read_info(gpu, encoder, spheres)?.0)
    }

    /// [`Targets::submit_and_read`], with the info target as read (four words a pixel).
    pub fn submit_and_read_info(
        &self,
        gpu: &Gpu,
        encoder: wgpu::CommandEncoder,
        spheres: Spheres,
    ) -> Result<(Frame, Vec<u32>), RenderError> {
        let Some([color_rows, info_rows]) = &self.readback else {
            unreachable!("the readback is recorded before it is read");
        };
        let start = std::time::Instant::now();
        gpu.queue.submit([encoder.finish()]);
        gpu.device.poll(WAIT).map_err(gpu_error)?;
        let idle = std::time::Instant::now();
        let rgba = color_rows.read(&gpu.device)?;
        let wall_seconds = start.elapsed().as_secs_f64();
        let info: Vec<u32> = bytemuck::pod_collect_to_vec(&info_rows.read(&gpu.device)?);
        let readback_seconds = idle.elapsed().as_secs_f64();
        let timer = self.timer.as_ref().filter(|_| self.timed.get());
        let (gpu_seconds, passes) = match timer {
            Some(t) => {
                let (total, passes) = t.seconds(gpu)?;
                (total, Some(passes))
            }
            None => (wall_seconds, None),
        };
        let facets: Vec<u32> = info.chunks_exact(4).map(|p| p[0]).collect();
        let packed: Vec<u32> = info.chunks_exact(4).map(|p| p[1]).collect();
        let disk_tests: Vec<u32> = info.chunks_exact(4).map(|p| p[2]).collect();
        let lens_ids = match spheres {
            Spheres::LayoutLenses => facets.clone(),
            Spheres::GridCells => vec![NO_LENS; facets.len()],
        };
        let walk_tests: Vec<u32> = packed.iter().map(|t| t & WALK_TESTS_MASK).collect();
        let tests = packed.iter().map(|&t| tests_made(t)).collect();
        let non_finite_pixels = packed.iter().filter(|&&t| t & NON_FINITE_BIT != 0).count();
        let loop_limited_pixels = info
            .chunks_exact(4)
            .filter(|p| p[3] & LOOP_LIMIT_BIT != 0)
            .count();
        let frame = Frame {
            width: self.width,
            height: self.height,
            rgba,
            lens_ids,
            facets,
            tests,
            walk_tests,
            disk_tests,
            non_finite_pixels,
            loop_limited_pixels,
            timestamps: timer.is_some(),
            gpu_seconds,
            passes,
            readback_seconds,
            convergence: None,
        };
        Ok((frame, info))
    }
}

/// Records one draw into the given targets (cleared first).
fn encode(
    encoder: &mut wgpu::CommandEncoder,
    d: &Draw<'_>,
    color_view: &wgpu::TextureView,
    info_view: &wgpu::TextureView,
    depth_view: &wgpu::TextureView,
    timestamps: Option<&wgpu::QuerySet>,
) {
    // Integer targets clear to exact values: no lens, no tests.
    let no_lens = wgpu::Color {
        r: NO_LENS as f64,
        g: 0.0,
        b: 0.0,
        a: 0.0,
    };
    // A band below the top keeps what the bands above it drew.
    let keep = d.keep || d.rows.as_ref().is_some_and(|r| r.start > 0);
    let attachment = |view, clear, keep: bool| {
        Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: if keep {
                    wgpu::LoadOp::Load
                } else {
                    wgpu::LoadOp::Clear(clear)
                },
                store: wgpu::StoreOp::Store,
            },
        })
    };
    // The prepass is drawn whole even for a band: its caller draws it once a view, and the bands
    // after the first read what it drew.
    let scissor = |pass: &mut wgpu::RenderPass<'_>, target: &wgpu::TextureView| {
        if let Some(rows) = &d.rows {
            pass.set_scissor_rect(0, rows.start, target.texture().width(), rows.len() as u32);
        }
    };
    let depth_attachment = |view, keep: bool, store: bool| {
        Some(wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations {
                load: if keep {
                    wgpu::LoadOp::Load
                } else {
                    // Reversed depth: 0 is the far plane.
                    wgpu::LoadOp::Clear(0.0)
                },
                store: if store {
                    wgpu::StoreOp::Store
                } else {
                    wgpu::StoreOp::Discard
                },
            }),
            stencil_ops: None,
        })
    };
    // Timestamps 0 and 1 bracket the prepass, then the draw; without a prepass, the draw.
    let draw_queries = if d.prepass.is_some() { 2 } else { 0 };
    if let Some(p) = &d.prepass {
        let last = p.targets.len() - 1;
        for (k, target) in p.targets.iter().enumerate() {
            let first = p.first + k as u32;
            // The spheres' (or prisms') draw, then the disks' over what it kept, its depth too. The
            // disk tests add up over the layers from layer 0's, whichever call draws them.
            for disks in [false, true] {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: None,
                    color_attachments: &[
                        attachment(target, no_lens, disks),
                        attachment(p.disk_tests, wgpu::Color::TRANSPARENT, first > 0),
                    ][..if disks { 2 } else { 1 }],
                    depth_stencil_attachment: depth_attachment(p.depth, disks, !disks),
                    // The first layer's start and the last one's end time them all.
                    timestamp_writes: timestamps
                        .filter(|_| (k == 0 && !disks) || (k == last && disks))
                        .map(|query_set| wgpu::RenderPassTimestampWrites {
                            query_set,
                            beginning_of_pass_write_index: (k == 0 && !disks).then_some(0),
                            end_of_pass_write_index: (k == last && disks).then_some(1),
                        }),
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_bind_group(0, p.bind_group, &[]);
                if disks {
                    pass.set_pipeline(p.disks.0);
                    pass.draw(0..p.disks.1, first..first + 1);
                } else {
                    let (pipeline, vertices, instances) = p.draw;
                    pass.set_pipeline(pipeline);
                    pass.draw(0..vertices, first..first + instances);
                }
            }
        }
    }
    let [r, g, b] = d.background.map(f64::from);
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: None,
        color_attachments: &[
            attachment(color_view, wgpu::Color { r, g, b, a: 1.0 }, keep),
            attachment(info_view, no_lens, keep),
        ],
        depth_stencil_attachment: depth_attachment(depth_view, false, false),
        timestamp_writes: timestamps.map(|query_set| wgpu::RenderPassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(draw_queries),
            end_of_pass_write_index: Some(draw_queries + 1),
        }),
        occlusion_query_set: None,
        multiview_mask: None,
    });
    scissor(&mut pass, color_view);
    pass.set_pipeline(&d.pipeline);
    pass.set_bind_group(0, d.bind_group, &[]);
    for (slot, vb) in d.vertex_buffers.iter().enumerate() {
        pass.set_vertex_buffer(slot as u32, vb.slice(..));
    }
    match d.indices {
        Some(ib) => {
            pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..d.count, 0, 0..1);
        }
        None => pass.draw(0..d.count, 0..1),
    }
}

/// Refuses an image larger than this GPU draws in one pass: a side over its largest texture, or
/// more pixels than one buffer reads back (the info target, 16 bytes a pixel) or one storage
/// binding holds (the facet pass's test counts, 4 bytes a pixel).
pub(crate) fn check_image_size(gpu: &Gpu, width: u32, height: u32) -> Result<(), RenderError> {
    let limits = &gpu.limits;
    let side = limits.max_texture_dimension_2d;
    let pixels = (limits.max_buffer_size / 16).min(limits.max_storage_buffer_binding_size / 4);
    let fits = (1..=side).contains(&width) && (1..=side).contains(&height);
    if !fits || width as u64 * height as u64 > pixels {
        return Err(RenderError::ImageSize {
            width,
            height,
            side,
            pixels,
        });
    }
    Ok(())
}

/// Draws once into fresh `width × height` targets (sized within [`check_image_size`], which the
/// caller checks before making anything) and reads both back.
pub(crate) fn draw(
    gpu: &Gpu,
    d: &Draw<'_>,
    spheres: Spheres,
    width: u32,
    height: u32,
) -> Result<Frame, RenderError> {
    let mut targets = Targets::new(gpu, width, height, d.prepass.is_some());
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    targets.encode(&mut encoder, d, None, true);
    targets.record_readback(gpu, &mut encoder);
    targets.submit_and_read(gpu, encoder, spheres)
}

/// GPU timestamps around each pass (the prepass's, then the draw's), resolved into a mappable
/// buffer.
struct Timer {
    queries: wgpu::QuerySet,
    resolved: wgpu::Buffer,
    readable: wgpu::Buffer,
    prepass: bool,
}

impl Timer {
    fn new(gpu: &Gpu, prepass: bool) -> Timer {
        let count = Self::count(prepass);
        let buffer = |usage| {
            gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 8 * count as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        Timer {
            queries: gpu.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("passes"),
                ty: wgpu::QueryType::Timestamp,
                count,
            }),
            resolved: buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            readable: buffer(wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ),
            prepass,
        }
    }

    fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        let count = Self::count(self.prepass);
        encoder.resolve_query_set(&self.queries, 0..count, &self.resolved, 0);
        encoder.copy_buffer_to_buffer(&self.resolved, 0, &self.readable, 0, 8 * count as u64);
    }

    /// Two timestamps a pass.
    fn count(prepass: bool) -> u32 {
        2 + 2 * prepass as u32
    }

    /// The GPU time from the first pass's start to the last one's end, and each pass's (call after
    /// the submission completed).
    fn seconds(&self, gpu: &Gpu) -> Result<(f64, PassSeconds), RenderError> {
        let slice = self.readable.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        gpu.device.poll(WAIT).map_err(gpu_error)?;
        let ticks: Vec<u64> =
            bytemuck::pod_collect_to_vec(&slice.get_mapped_range().map_err(gpu_error)?);
        self.readable.unmap();
        let period_ns = gpu.queue.get_timestamp_period() as f64;
        let between =
            |a: usize, b: usize| ticks[b].saturating_sub(ticks[a]) as f64 * period_ns * 1e-9;
        let last = ticks.len() - 1;
        let passes = if self.prepass {
            PassSeconds {
                facets: Some(between(0, 1)),
                shading: between(2, 3),
            }
        } else {
            PassSeconds {
                facets: None,
                shading: between(0, 1),
            }
        };
        Ok((between(0, last), passes))
    }
}

/// A mappable buffer a texture of one size is copied into (rows padded to wgpu's alignment).
struct Readback {
    buffer: wgpu::Buffer,
    row: u32,
    unpadded: u32,
    height: u32,
}

impl Readback {
    /// For `extent`-sized textures of `texel` bytes a texel.
    fn new(gpu: &Gpu, texel: u32, extent: wgpu::Extent3d) -> Readback {
        let unpadded = texel * extent.width;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let row = unpadded.div_ceil(align) * align;
        let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: row as u64 * extent.height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Readback {
            buffer,
            row,
            unpadded,
            height: extent.height,
        }
    }

    /// Records the copy of `texture` into the buffer.
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        extent: wgpu::Extent3d,
    ) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.row),
                    rows_per_image: Some(extent.height),
                },
            },
            extent,
        );
    }

    /// Waits for the GPU and returns the rows without their padding (the buffer unmapped again
    /// for the next frame).
    fn read(&self, device: &wgpu::Device) -> Result<Vec<u8>, RenderError> {
        let (tx, rx) = std::sync::mpsc::channel();
        self.buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
        device.poll(WAIT).map_err(gpu_error)?;
        rx.recv().map_err(gpu_error)?.map_err(gpu_error)?;
        let mut out = Vec::with_capacity((self.unpadded * self.height) as usize);
        {
            let mapped = self
                .buffer
                .slice(..)
                .get_mapped_range()
                .map_err(gpu_error)?;
            for y in 0..self.height as usize {
                let at = y * self.row as usize;
                out.extend_from_slice(&mapped[at..at + self.unpadded as usize]);
            }
        }
        self.buffer.unmap();
        Ok(out)
    }
}
