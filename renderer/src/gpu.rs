//! The GPU: an adapter from `WGPU_BACKEND` (else Vulkan or GL) with its own limits.

/// What can go wrong on the GPU side.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter: no GPU and no software driver.
    #[error("no GPU adapter found ({0}); install a Vulkan driver (on Linux without a GPU: apt-get install mesa-vulkan-drivers libvulkan1) or set WGPU_BACKEND")]
    NoAdapter(String),
    #[error("the GPU refused a device: {0}")]
    Device(String),
    /// A layout section exceeds what one storage binding may hold.
    #[error("{path}: the {section} section is {size} bytes, more than this GPU's storage binding limit of {limit} bytes")]
    TooLarge {
        path: String,
        section: &'static str,
        size: u64,
        limit: u64,
    },
    /// The UV-grid method was asked for on a mesh without UVs.
    #[error(
        "{path}: the mesh has no UVs, which --method uv-grid needs (the hashed method does not)"
    )]
    NoUvs { path: String },
    #[error("the GPU failed while rendering: {0}")]
    Gpu(String),
}

/// An adapter, device and queue.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    /// Kept for a window's surface configuration.
    pub adapter: wgpu::Adapter,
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
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let limits = adapter.limits();
        // Timestamp queries time the GPU's own work in `--bench`, where the adapter has them.
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("compound-eye"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Gpu {
            device,
            queue,
            info: adapter.get_info(),
            limits,
            adapter,
        })
    }

    /// "name (backend, device type)", for reports.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }
}
