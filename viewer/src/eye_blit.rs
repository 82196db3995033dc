//! The eye put into the window: one pass over the view's rectangle of the swapchain texture,
//! before egui draws the panels over the rest, copying each pixel's encoded bytes from the
//! renderer's full view (the rows drawn so far) or, below them, from the preview at its fraction
//! of the size. On a software driver a textured egui quad over a million pixels costs about 60 ms
//! (blending, gamma conversion in its shader); this load-and-store pass about 13 ms.

const BLIT_WGSL: &str = r#"
struct Blit {
    // The view's top-left corner in the window, in pixels.
    origin: vec2<f32>,
    // Rows of the full view drawn; the preview's divisor.
    rows: u32,
    divisor: u32,
};
@group(0) @binding(0) var<uniform> blit: Blit;
@group(0) @binding(1) var full: texture_2d<f32>;
@group(0) @binding(2) var preview: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle over the viewport.
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<u32>(at.xy - blit.origin);
    if (pixel.y < blit.rows) {
        return textureLoad(full, pixel, 0);
    }
    let size = textureDimensions(preview);
    return textureLoad(preview, min(pixel / blit.divisor, size - 1u), 0);
}
"#;

/// What the blit shows this frame.
pub struct EyeInWindow<'a> {
    /// The view's rectangle in the window, in pixels: x, y, width, height.
    pub rect: [u32; 4],
    /// The full view and the rows of it drawn.
    pub full: Option<(&'a wgpu::Texture, u32)>,
    /// The preview and its divisor.
    pub preview: Option<(&'a wgpu::Texture, u32)>,
}

/// The compiled pass and its uniform buffer, made once.
pub struct EyeBlit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    /// The bind group and the textures it was made for (made again only when one changes).
    bound: Option<(wgpu::BindGroup, [wgpu::Texture; 2])>,
}

impl EyeBlit {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> EyeBlit {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("eye blit"),
            source: wgpu::ShaderSource::Wgsl(BLIT_WGSL.into()),
        });
        let texture = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("eye blit"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                texture(1),
                texture(2),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("eye blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("eye blit"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("eye blit"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        EyeBlit {
            pipeline,
            layout,
            uniform,
            bound: None,
        }
    }

    /// Records the pass into `target` (the window's picture), clearing it first with `clear`
    /// (else only the eye's `rows` change: those of its rectangle drawn anew).
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        eye: Option<&EyeInWindow<'_>>,
        rows: std::ops::Range<u32>,
        clear: bool,
    ) {
        let drawn = eye.and_then(|e| {
            // Where only one of them exists, it stands in for the other (never read).
            let full = e.full.or(e.preview.map(|(t, _)| (t, 0)))?;
            let preview = e.preview.unwrap_or((full.0, 1));
            Some((e, full, preview))
        });
        if (drawn.is_none() || rows.is_empty()) && !clear {
            return;
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("eye blit"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if clear {
                        wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                    } else {
                        wgpu::LoadOp::Load
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let Some((e, (full, full_rows), (preview, divisor))) = drawn else {
            return;
        };
        let [x, y, w, h] = e.rect;
        let size = target.texture().size();
        let (w, h) = (
            w.min(size.width.saturating_sub(x)),
            h.min(size.height.saturating_sub(y)),
        );
        if w == 0 || h == 0 {
            return;
        }
        let textures = [full.clone(), preview.clone()];
        if self.bound.as_ref().is_none_or(|(_, t)| *t != textures) {
            // The encoded bytes, copied as they are into the window's bytes.
            let view = |t: &wgpu::Texture| {
                t.create_view(&wgpu::TextureViewDescriptor {
                    format: Some(t.format().remove_srgb_suffix()),
                    ..Default::default()
                })
            };
            let (full_view, preview_view) = (view(full), view(preview));
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("eye blit"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.uniform.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&full_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::TextureView(&preview_view),
                    },
                ],
            });
            self.bound = Some((group, textures));
        }
        let mut uniform = [0u8; 16];
        uniform[0..4].copy_from_slice(&(x as f32).to_le_bytes());
        uniform[4..8].copy_from_slice(&(y as f32).to_le_bytes());
        uniform[8..12].copy_from_slice(&full_rows.to_le_bytes());
        uniform[12..16].copy_from_slice(&divisor.max(1).to_le_bytes());
        queue.write_buffer(&self.uniform, 0, &uniform);
        pass.set_viewport(x as f32, y as f32, w as f32, h as f32, 0.0, 1.0);
        let rows = rows.start.min(h)..rows.end.min(h);
        if rows.is_empty() {
            return;
        }
        pass.set_scissor_rect(x, y + rows.start, w, rows.end - rows.start);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bound.as_ref().expect("made above").0, &[]);
        pass.draw(0..3, 0..1);
    }
}
