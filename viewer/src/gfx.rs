//! The window and what draws into it: the wgpu surface on the viewer's GPU, the renderers, and the
//! egui pass that presents each frame (the eye is put into the window by its own pass beneath
//! egui's, or, read back as pixels, is an egui image).

use crate::capture::WindowReadback;
use crate::eye::{Renderers, Shown};
use crate::eye_blit::{EyeBlit, EyeInWindow};
use crate::options::ViewerError;
use crate::progressive::Progressive;
use crate::ui_layer::{over_eye, ui_hash, UiLayer};
use renderer::Gpu;
use std::path::Path;
use std::sync::Arc;
use winit::event_loop::{ActiveEventLoop, OwnedDisplayHandle};
use winit::window::Window;

pub struct Gfx {
    pub window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    pub gpu: Gpu,
    pub renderers: Renderers,
    pub egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    /// The pass that puts the eye into the window.
    eye_blit: EyeBlit,
    /// The window's picture kept between frames (where the surface can be copied into).
    layer: Option<UiLayer>,
    /// Where the eye was last put into it.
    eye_rect: Option<[u32; 4]>,
}

/// What the window needs to know to open.
pub struct WindowOptions<'a> {
    /// Inner size in logical pixels.
    pub size: (u32, u32),
    pub vsync: bool,
    /// Whether the window's pixels will be read back (`--capture-window`).
    pub capture: bool,
    /// [`crate::ViewerOptions::frame_budget`].
    pub frame_budget: f64,
    pub display: &'a OwnedDisplayHandle,
    pub egui_ctx: &'a egui::Context,
}

fn present_mode(vsync: bool) -> wgpu::PresentMode {
    if vsync {
        wgpu::PresentMode::AutoVsync
    } else {
        wgpu::PresentMode::AutoNoVsync
    }
}

impl Gfx {
    pub fn new(event_loop: &ActiveEventLoop, o: WindowOptions<'_>) -> Result<Gfx, ViewerError> {
        let (w, h) = o.size;
        let attributes = Window::default_attributes()
            .with_title("compound-eye viewer")
            .with_inner_size(winit::dpi::LogicalSize::new(w, h));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| ViewerError::NoDisplay(e.to_string()))?,
        );
        let instance = wgpu::Instance::new(
            Gpu::instance_descriptor().with_display_handle(Box::new(o.display.clone())),
        );
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| ViewerError::Window(e.to_string()))?;
        let gpu = Gpu::from_instance(&instance, Some(&surface))?;
        let adapter = gpu
            .adapter
            .clone()
            .ok_or_else(|| ViewerError::Window("the GPU has no adapter to present with".into()))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| ViewerError::Window("the GPU cannot present to this window".into()))?;
        // egui expects an sRGB target.
        let caps = surface.get_capabilities(&adapter);
        if let Some(format) = caps.formats.iter().find(|f| f.is_srgb()) {
            config.format = *format;
        }
        config.present_mode = present_mode(o.vsync);
        // egui and the eye's pass draw into the surface's bytes as they are (no sRGB view): egui's
        // shader then blends in gamma space without converting each fragment (a third of its cost
        // on a software driver), and the eye's pass copies the renderer's encoded bytes.
        let raw = config.format.remove_srgb_suffix();
        if raw != config.format {
            config.view_formats.push(raw);
        }
        if o.capture {
            if !caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
                return Err(ViewerError::Window(
                    "this window's surface cannot be read back for --capture-window".into(),
                ));
            }
            config.usage |= wgpu::TextureUsages::COPY_SRC;
        }
        // Where the surface can be copied into, the window's picture is kept and egui redrawn only
        // when it changed.
        let kept = caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        if kept {
            config.usage |= wgpu::TextureUsages::COPY_DST;
        }
        surface.configure(&gpu.device, &config);
        let layer = kept.then(|| UiLayer::new(&gpu.device, &config));
        let egui_state = egui_winit::State::new(
            o.egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.limits.max_texture_dimension_2d as usize),
        );
        let egui_renderer = egui_wgpu::Renderer::new(&gpu.device, raw, Default::default());
        let eye_blit = EyeBlit::new(&gpu.device, raw);
        let mut renderers = Renderers::new(&gpu);
        renderers.progressive.set_frame_budget(o.frame_budget);
        Ok(Gfx {
            renderers,
            window,
            surface,
            config,
            gpu,
            egui_state,
            egui_renderer,
            eye_blit,
            layer,
            eye_rect: None,
        })
    }

    /// Whether the window has no area (minimised).
    pub fn minimised(&self) -> bool {
        self.config.width == 0 || self.config.height == 0
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        self.config.width = width;
        self.config.height = height;
        if width > 0 && height > 0 {
            self.configure();
        }
        self.window.request_redraw();
    }

    pub fn set_vsync(&mut self, vsync: bool) {
        self.config.present_mode = present_mode(vsync);
        self.configure();
    }

    /// Configures the surface, unless its adapter no longer presents to it: once the display's
    /// connection is gone (the window killed, the X server shut down) configuring it is a
    /// validation error, which printed a warning of several lines before the display's own
    /// one-line end.
    fn configure(&self) {
        let presents = (self.gpu.adapter.as_ref())
            .is_none_or(|a| !self.surface.get_capabilities(a).formats.is_empty());
        if presents {
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }

    /// Draws the `eye` (where the window shows the renderer's own textures), then egui's `output`
    /// over it, into the window and presents it; with `capture`, the window's pixels are written
    /// there too. A surface that cannot give a texture this frame (outdated, lost,
    /// timed out) is reconfigured and the frame skipped.
    pub fn present(
        &mut self,
        egui_ctx: &egui::Context,
        output: egui::FullOutput,
        eye: Option<[u32; 4]>,
        shown: Option<Shown>,
        fresh: bool,
        capture: Option<&Path>,
    ) -> Result<(), ViewerError> {
        self.egui_state
            .handle_platform_output(&self.window, output.platform_output);
        let primitives = egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        let device = &self.gpu.device;
        // Texture updates come once (the font atlas in the first frame): apply them even when this
        // frame cannot be presented.
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                self.egui_renderer
                    .update_texture(device, &self.gpu.queue, *id, delta);
            }
        }
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.configure();
                self.window.request_redraw();
                return Ok(());
            }
            _ => {
                self.window.request_redraw();
                return Ok(());
            }
        };
        let mut encoder = device.create_command_encoder(&Default::default());
        let mut buffers = self.egui_renderer.update_buffers(
            device,
            &self.gpu.queue,
            &mut encoder,
            &primitives,
            &screen,
        );
        let view = surface_texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor {
                format: Some(self.config.format.remove_srgb_suffix()),
                ..Default::default()
            });
        let in_window = eye
            .zip(shown)
            .map(|(rect, shown)| eye_in_window(&self.renderers.progressive, rect, shown));
        // Into the kept picture (egui only where it changed), then copied into the window; else
        // straight into the window.
        let layer = self.layer.as_mut().map(|layer| {
            if !layer.fits(&self.config) {
                *layer = UiLayer::new(device, &self.config);
            }
            let ui = ui_hash(&primitives, &screen);
            let over = eye.is_some_and(|r| over_eye(&primitives, r, screen.pixels_per_point));
            let fresh_textures = !output.textures_delta.set.is_empty();
            let redraw = fresh_textures || layer.needs_ui(ui, eye, over);
            if redraw {
                layer.drew_ui(ui, eye);
            }
            (&*layer, redraw)
        });
        let (target, redraw_ui) = match &layer {
            Some((layer, redraw)) => (layer.view(), *redraw),
            None => (&view, true),
        };
        // The eye's rows to put in: all of them into a cleared picture or a moved rectangle, else
        // those drawn anew this frame.
        let moved = std::mem::replace(&mut self.eye_rect, eye) != eye;
        let all = 0..eye.map_or(0, |r| r[3]);
        let rows = match shown.filter(|_| fresh) {
            _ if redraw_ui || moved => all,
            Some(Shown::Refined { from, rows, .. }) => from..rows,
            Some(Shown::Sharpened { from, to, .. }) => from..to,
            Some(Shown::Preview) => all,
            None => 0..0,
        };
        self.eye_blit.encode(
            device,
            &self.gpu.queue,
            &mut encoder,
            target,
            in_window.as_ref(),
            rows,
            redraw_ui,
        );
        if redraw_ui {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    // Over the eye the blit drew (and the window it cleared).
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.egui_renderer
                .render(&mut pass.forget_lifetime(), &primitives, &screen);
        }
        if let Some((layer, _)) = &layer {
            layer.copy_to(&mut encoder, &surface_texture.texture);
        }
        let readback = capture.map(|_| {
            WindowReadback::record(
                device,
                &mut encoder,
                &surface_texture.texture,
                self.config.format,
            )
        });
        buffers.push(encoder.finish());
        self.gpu.queue.submit(buffers);
        let saved = match (readback, capture) {
            (Some(readback), Some(path)) => readback.save(device, path),
            _ => Ok(()),
        };
        self.window.pre_present_notify();
        self.gpu.queue.present(surface_texture);
        for id in &output.textures_delta.free {
            self.egui_renderer.free_texture(id);
        }
        saved
    }
}

/// The progressive renderer's view as the window shows it: its rectangle (`rect`, pixels)
/// and `shown`, what of it is drawn.
fn eye_in_window(p: &Progressive, rect: [u32; 4], shown: Shown) -> EyeInWindow<'_> {
    let rows = match shown {
        Shown::Preview => 0,
        Shown::Refined { rows, .. } => rows,
        Shown::Sharpened { height, .. } => height,
    };
    EyeInWindow {
        rect,
        full: p.full_texture().map(|t| (t, rows)),
        preview: p
            .preview_texture()
            .filter(|_| rows < rect[3])
            .map(|t| (t, Progressive::PREVIEW_DIVISOR)),
    }
}
