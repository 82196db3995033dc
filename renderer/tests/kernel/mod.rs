//! Runs WGSL functions in a compute kernel on the GPU adapter: the kernel source follows
//! `renderer::COMMON_WGSL` (the shaders' shared constants and optics), reads its cases from
//! binding 1, writes one output per case to binding 2, and sees the globals at binding 0.
// The kernel's buffers are this test's, not the renderer's: they need no counting.
#![allow(clippy::disallowed_methods)]

use renderer::raw::GlobalsRaw;
use renderer::Gpu;
use std::sync::OnceLock;
use wgpu::util::DeviceExt;

/// The adapter, shared by every kernel of a test binary.
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        Gpu::new()
            .unwrap_or_else(|e| panic!("the optics tests run the shaders on a GPU adapter: {e}"))
    })
}

/// One compiled entry point of a kernel.
pub struct Kernel {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

/// Threads a workgroup; kernels declare `@workgroup_size(64)` and skip ids past the cases.
pub const WORKGROUP: usize = 64;

impl Kernel {
    /// Compiles `entry` of `kernel` (WGSL appended to `COMMON_WGSL`).
    pub fn new(kernel: &str, entry: &str) -> Kernel {
        Kernel::with_constants(kernel, entry, &[])
    }

    /// As [`Kernel::new`], with these override constants set (the others keep their defaults).
    pub fn with_constants(kernel: &str, entry: &str, constants: &[(&str, f64)]) -> Kernel {
        let device = &gpu().device;
        let source = format!("{}{kernel}", *renderer::COMMON_WGSL);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(entry),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        // Declared, not derived from the entry point, so a kernel need not read all three.
        let binding = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(entry),
            entries: &[
                binding(0, wgpu::BufferBindingType::Uniform),
                binding(1, wgpu::BufferBindingType::Storage { read_only: true }),
                binding(2, wgpu::BufferBindingType::Storage { read_only: false }),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(entry),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants,
                ..Default::default()
            },
            cache: None,
        });
        Kernel { pipeline, layout }
    }

    /// Runs every case under `globals`; one output each.
    pub fn run<C: bytemuck::Pod, O: bytemuck::Pod>(
        &self,
        globals: &GlobalsRaw,
        cases: &[C],
    ) -> Vec<O> {
        let gpu = gpu();
        let device = &gpu.device;
        let init = |contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents,
                usage,
            })
        };
        let uniform = init(bytemuck::bytes_of(globals), wgpu::BufferUsages::UNIFORM);
        let input = init(bytemuck::cast_slice(cases), wgpu::BufferUsages::STORAGE);
        let size = (cases.len() * size_of::<O>()) as u64;
        let buffer = |usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let output = buffer(wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC);
        let readback = buffer(wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ);
        let entries = [(0, &uniform), (1, &input), (2, &output)].map(|(binding, buffer)| {
            wgpu::BindGroupEntry {
                binding,
                resource: buffer.as_entire_binding(),
            }
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.layout,
            entries: &entries,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(cases.len().div_ceil(WORKGROUP) as u32, 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
        gpu.queue.submit([encoder.finish()]);
        readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, |r| r.expect("maps"));
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .expect("GPU idle");
        let out =
            bytemuck::pod_collect_to_vec(&readback.slice(..).get_mapped_range().expect("mapped"));
        out
    }
}
