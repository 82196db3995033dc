//! The GPU: an adapter from `WGPU_BACKEND` (else Vulkan or GL) with its own limits.
//!
//! GPU faults are errors, never panics: every render runs inside error scopes
//! ([`Gpu::scoped`]), a device loss is recorded by the device's lost callback and refused before
//! any further work ([`RenderError::DeviceLost`]), and errors outside any scope are logged rather
//! than left to wgpu's default handler, which panics.

use crate::created::Counts;
use std::sync::{Arc, Mutex};

/// What can go wrong on the GPU side.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter: no GPU and no software driver.
    #[error("no GPU adapter found ({0})")]
    NoAdapter(#[source] wgpu::RequestAdapterError),
    #[error("the GPU refused a device: {0}")]
    Device(#[source] wgpu::RequestDeviceError),
    /// A layout section exceeds what one binding or buffer may hold on this GPU.
    #[error("{path}: the {section} section is {size} bytes, more than this GPU's {limit_name} of {limit} bytes")]
    TooLarge {
        path: String,
        section: &'static str,
        size: u64,
        limit_name: &'static str,
        limit: u64,
    },
    /// A hash cell lists more lenses than a ray may test in one cell.
    #[error("{path}: a hash cell lists {count} lenses, more than the {limit} a ray may test in one cell (lenses piled on one spot?); re-bake it")]
    TooDense {
        path: String,
        count: u32,
        limit: u32,
    },
    /// More lenses than the facet ids can tell apart ([`crate::MAX_LENSES`]).
    #[error("{path}: {count} lenses, more than the {limit} a render can tell apart")]
    TooManyLenses {
        path: String,
        count: usize,
        limit: u32,
    },
    /// An image this GPU cannot draw in one pass.
    #[error("a {width}x{height} image is more than this GPU draws in one pass: 1 to {side} pixels a side and at most {pixels} pixels in all")]
    ImageSize {
        width: u32,
        height: u32,
        side: u32,
        pixels: u64,
    },
    /// The device was lost (driver reset, GPU removed, or destroyed) before or during a render.
    #[error(
        "the GPU device was lost ({0}); nothing was rendered — run again to start a new device"
    )]
    DeviceLost(String),
    /// The UV-grid method was asked for on a mesh without UVs.
    #[error(
        "{path}: the mesh has no UVs, which the UV-grid method needs (the hashed method does not)"
    )]
    NoUvs { path: String },
    /// [`crate::EyeRenderer::encode`] before any [`crate::EyeRenderer::prepare`].
    #[error("the eye renderer was asked to encode a frame before it was prepared")]
    NotPrepared,
    /// A GPU error caught in a render's error scope, or a readback that failed.
    #[error("the GPU failed while rendering: {0}")]
    Gpu(#[source] Box<dyn std::error::Error + Send + Sync>),
}

/// Waits for everything submitted.
pub(crate) const WAIT: wgpu::PollType = wgpu::PollType::Wait {
    submission_index: None,
    timeout: None,
};

/// A failure while waiting for the GPU or reading from it (polling, mapping, the callback's
/// channel).
pub(crate) fn gpu_error(e: impl std::error::Error + Send + Sync + 'static) -> RenderError {
    RenderError::Gpu(Box::new(e))
}

/// A device and queue: opened here ([`Gpu::new`]) or a host application's ([`Gpu::from_device`]).
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    /// The adapter, where this GPU opened the device itself (kept for a window's surface
    /// configuration); `None` for a host's device.
    pub adapter: Option<wgpu::Adapter>,
    /// Why the device was lost, once it has been (only recorded on a device opened here: a host's
    /// device keeps the host's own lost callback).
    lost: Arc<Mutex<Option<String>>>,
    /// What the renderer has made on this device (`created.rs`).
    pub(crate) counts: Arc<Counts>,
}

impl Gpu {
    /// The instance options every GPU here starts from: `WGPU_BACKEND`'s backends (default
    /// Vulkan, then GL). A window adds its display handle.
    pub fn instance_descriptor() -> wgpu::InstanceDescriptor {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends =
            wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL);
        desc
    }

    /// The first adapter of `WGPU_BACKEND`'s backends (default Vulkan, then GL), with the limits it
    /// offers (software drivers offer large storage bindings; so do real GPUs).
    pub fn new() -> Result<Gpu, RenderError> {
        Gpu::from_instance(&wgpu::Instance::new(Gpu::instance_descriptor()), None)
    }

    /// The first adapter of `instance` (able to present to `surface`, if given) and its device.
    pub fn from_instance(
        instance: &wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, RenderError> {
        Gpu::from_instance_with_limits(instance, surface, |_| {})
    }

    /// [`Gpu::from_instance`], with the adapter's limits lowered by `lower` first: to check what a
    /// smaller GPU would do with a layout.
    pub fn from_instance_with_limits(
        instance: &wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
        lower: impl FnOnce(&mut wgpu::Limits),
    ) -> Result<Gpu, RenderError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(RenderError::NoAdapter)?;
        let mut limits = adapter.limits();
        lower(&mut limits);
        // Timestamp queries time the GPU's own work in `--bench`, where the adapter has them.
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("compound-eye"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(RenderError::Device)?;
        let lost = Arc::new(Mutex::new(None));
        let record = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            let why = match message.trim() {
                "" => format!("{reason:?}"),
                message => format!("{reason:?}: {message}"),
            };
            *record.lock().unwrap_or_else(|e| e.into_inner()) = Some(why);
        });
        // Errors outside every scope (a window's surface, say) are reported, not panicked on.
        device.on_uncaptured_error(Arc::new(|error: wgpu::Error| {
            eprintln!("warning: GPU error outside a render: {error}");
        }));
        Ok(Gpu {
            device,
            queue,
            info: adapter.get_info(),
            limits,
            adapter: Some(adapter),
            lost,
            counts: Arc::default(),
        })
    }

    /// A host application's device and queue, to draw the eye into its own frames. Its limits and
    /// features are the host's: `--bench`'s per-pass timings need `TIMESTAMP_QUERY`, and a large
    /// layout needs storage bindings as large as its sections (the renderer refuses one that does
    /// not fit, by name). The host's error handler and lost callback are left as they are; renders
    /// still catch their own errors in scopes.
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue) -> Gpu {
        Gpu {
            info: device.adapter_info(),
            limits: device.limits(),
            device,
            queue,
            adapter: None,
            lost: Arc::default(),
            counts: Arc::default(),
        }
    }

    /// Why the device was lost, if it has been.
    pub fn lost(&self) -> Option<String> {
        // The lost callback runs when the device is polled.
        let _ = self.device.poll(wgpu::PollType::Poll);
        self.lost.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Runs `work` on this GPU inside validation, out-of-memory and internal error scopes: the
    /// first error any of them caught, or a loss of the device, is the result.
    pub fn scoped<T>(
        &self,
        work: impl FnOnce() -> Result<T, RenderError>,
    ) -> Result<T, RenderError> {
        if let Some(reason) = self.lost() {
            return Err(RenderError::DeviceLost(reason));
        }
        let scopes = [
            wgpu::ErrorFilter::Internal,
            wgpu::ErrorFilter::OutOfMemory,
            wgpu::ErrorFilter::Validation,
        ]
        .map(|filter| self.device.push_error_scope(filter));
        let result = work();
        // Scopes pop innermost first, every one of them (a scope left to drop out of order
        // panics), before the first error caught is taken.
        let popped: Vec<Option<wgpu::Error>> = scopes
            .into_iter()
            .rev()
            .map(|scope| pollster::block_on(scope.pop()))
            .collect();
        let caught = popped.into_iter().flatten().next();
        if let Some(reason) = self.lost() {
            return Err(RenderError::DeviceLost(reason));
        }
        match caught {
            Some(error) => Err(RenderError::Gpu(error.into())),
            None => result,
        }
    }

    /// Wall seconds of one empty submission and the wait for it: the floor under every frame's
    /// wall time on this driver.
    pub fn empty_frame_seconds(&self) -> Result<f64, RenderError> {
        let start = std::time::Instant::now();
        let encoder = self.device.create_command_encoder(&Default::default());
        self.queue.submit([encoder.finish()]);
        self.device.poll(WAIT).map_err(gpu_error)?;
        Ok(start.elapsed().as_secs_f64())
    }

    /// "name (backend, device type)", for reports.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }
}
