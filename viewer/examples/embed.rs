//! The eye inside your own winit + wgpu app: the app opens its window, device and swapchain; the
//! renderer wraps its device ([`Gpu::from_device`]), keeps its own buffers, and records each frame
//! into the app's encoder and swapchain texture ([`EyeRenderer::prepare`], [`EyeRenderer::encode`]).
//!
//! `cargo run --release -p viewer --example embed [FRAMES [LAST.png]]`: the default eye, framed as
//! `render` frames it, turning slowly; with FRAMES it stops after that many frames (unturned, so
//! the last one is `render`'s view), writing the last to LAST.png (CI does, under Xvfb).
// The app's own window, device and swapchain copy are the host's objects, not the renderer's.
#![allow(clippy::disallowed_methods)]

use renderer::{Camera, EyeRenderer, Gpu, Optics, Quality, UploadedLayout, View};
use std::sync::Arc;
use winit::{application::ApplicationHandler, event::WindowEvent, event_loop::ActiveEventLoop};

const EYE: &[u8] = include_bytes!("../../assets/default.lens");

struct App {
    frames: Option<u32>,
    capture: Option<String>,
    drawn: u32,
    state: Option<State>,
    failed: Option<anyhow::Error>,
}

struct State {
    window: Arc<winit::window::Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    eye: EyeRenderer,
    uploaded: UploadedLayout,
    camera: Camera,
}

impl State {
    fn new(event_loop: &ActiveEventLoop) -> anyhow::Result<State> {
        let size = winit::dpi::PhysicalSize::new(320, 240);
        let window = Arc::new(
            event_loop
                .create_window(winit::window::Window::default_attributes().with_inner_size(size))?,
        );
        // The app's own instance, adapter and device, as any wgpu app has them.
        let instance = wgpu::Instance::new(
            Gpu::instance_descriptor()
                .with_display_handle(Box::new(event_loop.owned_display_handle())),
        );
        let surface = instance.create_surface(window.clone())?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&Default::default()))?;
        let inner = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, inner.width, inner.height)
            .ok_or_else(|| anyhow::anyhow!("the adapter cannot present to this window"))?;
        let caps = surface.get_capabilities(&adapter);
        config.format = *caps
            .formats
            .iter()
            .find(|f| f.is_srgb())
            .unwrap_or(&config.format);
        config.usage |= caps.usages & wgpu::TextureUsages::COPY_SRC;
        surface.configure(&device, &config);
        // The renderer on the app's device; the eye uploaded once.
        let gpu = Gpu::from_device(device, queue);
        let layout = placement::LensLayout::from_bytes(EYE, "default.lens".as_ref())?;
        let uploaded = UploadedLayout::new(&gpu, &layout, "default.lens")?;
        let camera = Camera::framing(&layout, Camera::DEFAULT_FOV);
        let eye = EyeRenderer::new(&gpu);
        Ok(State {
            window,
            surface,
            config,
            gpu,
            eye,
            uploaded,
            camera,
        })
    }

    /// One frame into the swapchain; the surface texture is returned for a capture.
    fn frame(&mut self, turn: f64, capture: Option<&str>) -> anyhow::Result<()> {
        let wgpu::CurrentSurfaceTexture::Success(frame) = self.surface.get_current_texture() else {
            self.surface.configure(&self.gpu.device, &self.config);
            return Ok(());
        };
        let c = &self.camera;
        let (right, ..) = c.basis();
        let offset = c.from - c.at;
        let camera = Camera {
            from: c.at + offset * turn.cos() + right * offset.length() * turn.sin(),
            ..*c
        };
        let (optics, quality) = (Optics::DEFAULT, Quality::DEFAULT);
        let (width, height) = (self.config.width, self.config.height);
        let view = View {
            camera: &camera,
            optics: &optics,
            quality: &quality,
            width,
            height,
        };
        self.eye
            .prepare(&self.gpu, &self.uploaded, &view, self.config.format)?;
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        self.eye.encode(
            &mut encoder,
            &frame.texture.create_view(&Default::default()),
        )?;
        let copy = capture.map(|_| {
            let row = (4 * width).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
            let buffer = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: (row * height) as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            let layout = wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            };
            let to = wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout,
            };
            encoder.copy_texture_to_buffer(frame.texture.as_image_copy(), to, frame.texture.size());
            (buffer, row)
        });
        self.gpu.queue.submit([encoder.finish()]);
        if let (Some((buffer, row)), Some(path)) = (copy, capture) {
            buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
            self.gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
            let bgra = matches!(self.config.format, wgpu::TextureFormat::Bgra8UnormSrgb);
            let mapped = buffer.slice(..).get_mapped_range()?;
            let image = image::RgbaImage::from_fn(width, height, |x, y| {
                let p = &mapped[(y * row + 4 * x) as usize..][..4];
                image::Rgba(if bgra {
                    [p[2], p[1], p[0], 255]
                } else {
                    [p[0], p[1], p[2], 255]
                })
            });
            image.save(path)?;
        }
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        match State::new(event_loop) {
            Ok(state) => self.state = Some(state),
            Err(e) => {
                self.failed = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(
        &mut self,
        event_loop: &ActiveEventLoop,
        _: winit::window::WindowId,
        event: WindowEvent,
    ) {
        let Some(state) = &mut self.state else { return };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                (state.config.width, state.config.height) = (size.width, size.height);
                state.surface.configure(&state.gpu.device, &state.config);
            }
            WindowEvent::RedrawRequested => {
                self.drawn += 1;
                let last = self.frames.is_some_and(|n| self.drawn >= n);
                // A scripted run holds still, so that its last frame is `render`'s view.
                let turn = if self.frames.is_some() {
                    0.0
                } else {
                    0.01 * self.drawn as f64
                };
                let capture = self.capture.as_deref().filter(|_| last);
                if let Err(e) = state.frame(turn, capture) {
                    self.failed = Some(e);
                    event_loop.exit();
                } else if last {
                    event_loop.exit();
                } else {
                    state.window.request_redraw();
                }
            }
            _ => {}
        }
    }
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let frames = args.next().map(|n| n.parse()).transpose()?;
    let mut app = App {
        frames,
        capture: args.next(),
        drawn: 0,
        state: None,
        failed: None,
    };
    winit::event_loop::EventLoop::new()?.run_app(&mut app)?;
    app.failed.map_or(Ok(()), Err)
}
