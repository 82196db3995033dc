//! Every GPU object the renderer makes, made here and counted: after its first frame a renderer
//! should make none (it writes its uniforms and draws), and tests hold it to that by reading
//! [`Gpu::created`] before and after. wgpu's own counters count live objects, which a frame that
//! makes and drops its buffers would leave unchanged, so the renderer counts what it makes.
//! (`renderer/clippy.toml` forbids making these objects anywhere else.)

use crate::gpu::Gpu;
use std::sync::atomic::{AtomicU64, Ordering};

/// GPU objects made, by kind, since the [`Gpu`] was opened or wrapped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Created {
    pub buffers: u64,
    pub textures: u64,
    pub texture_views: u64,
    pub bind_groups: u64,
    pub samplers: u64,
    pub query_sets: u64,
}

impl Created {
    /// All objects, of every kind.
    pub fn total(&self) -> u64 {
        self.buffers
            + self.textures
            + self.texture_views
            + self.bind_groups
            + self.samplers
            + self.query_sets
    }

    /// What was made between `earlier` and `self`.
    pub fn since(&self, earlier: &Created) -> Created {
        Created {
            buffers: self.buffers - earlier.buffers,
            textures: self.textures - earlier.textures,
            texture_views: self.texture_views - earlier.texture_views,
            bind_groups: self.bind_groups - earlier.bind_groups,
            samplers: self.samplers - earlier.samplers,
            query_sets: self.query_sets - earlier.query_sets,
        }
    }
}

/// The running counts a [`Gpu`] keeps.
#[derive(Debug, Default)]
pub(crate) struct Counts([AtomicU64; 6]);

#[derive(Clone, Copy)]
enum Kind {
    Buffer,
    Texture,
    View,
    BindGroup,
    Sampler,
    QuerySet,
}

impl Counts {
    fn add(&self, kind: Kind) {
        self.0[kind as usize].fetch_add(1, Ordering::Relaxed);
    }

    fn read(&self) -> Created {
        let [buffers, textures, texture_views, bind_groups, samplers, query_sets] =
            self.0.each_ref().map(|c| c.load(Ordering::Relaxed));
        Created {
            buffers,
            textures,
            texture_views,
            bind_groups,
            samplers,
            query_sets,
        }
    }
}

#[allow(clippy::disallowed_methods)]
impl Gpu {
    /// The GPU objects this renderer has made on this device so far.
    pub fn created(&self) -> Created {
        self.counts.read()
    }

    pub(crate) fn create_buffer(&self, desc: &wgpu::BufferDescriptor<'_>) -> wgpu::Buffer {
        self.counts.add(Kind::Buffer);
        self.device.create_buffer(desc)
    }

    pub(crate) fn create_texture(&self, desc: &wgpu::TextureDescriptor<'_>) -> wgpu::Texture {
        self.counts.add(Kind::Texture);
        self.device.create_texture(desc)
    }

    /// A texture made and filled from `data` (one mip level, layer-major).
    pub(crate) fn create_texture_with_data(
        &self,
        desc: &wgpu::TextureDescriptor<'_>,
        data: &[u8],
    ) -> wgpu::Texture {
        use wgpu::util::DeviceExt as _;
        self.counts.add(Kind::Texture);
        self.device.create_texture_with_data(
            &self.queue,
            desc,
            wgpu::util::TextureDataOrder::LayerMajor,
            data,
        )
    }

    /// The whole of `texture`, as it is.
    pub(crate) fn create_view(&self, texture: &wgpu::Texture) -> wgpu::TextureView {
        self.counts.add(Kind::View);
        texture.create_view(&Default::default())
    }

    /// A view of `texture` as `desc` says.
    pub(crate) fn create_view_with(
        &self,
        texture: &wgpu::Texture,
        desc: &wgpu::TextureViewDescriptor<'_>,
    ) -> wgpu::TextureView {
        self.counts.add(Kind::View);
        texture.create_view(desc)
    }

    pub(crate) fn create_bind_group(
        &self,
        desc: &wgpu::BindGroupDescriptor<'_>,
    ) -> wgpu::BindGroup {
        self.counts.add(Kind::BindGroup);
        self.device.create_bind_group(desc)
    }

    pub(crate) fn create_sampler(&self, desc: &wgpu::SamplerDescriptor<'_>) -> wgpu::Sampler {
        self.counts.add(Kind::Sampler);
        self.device.create_sampler(desc)
    }

    pub(crate) fn create_query_set(&self, desc: &wgpu::QuerySetDescriptor<'_>) -> wgpu::QuerySet {
        self.counts.add(Kind::QuerySet);
        self.device.create_query_set(desc)
    }
}
