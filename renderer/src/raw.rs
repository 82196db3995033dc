//! CPU mirrors of the shader's uniform structs (`hashed.wgsl`), `#[repr(C)]` with WGSL's layout
//! made explicit: every `vec3<f32>` is followed by a scalar that fills its 16-byte slot. A test
//! reflects the WGSL with naga and checks every size and offset.

use bytemuck::{Pod, Zeroable};
use placement::GridRaw;

/// `Globals` in WGSL: camera, optics and the hash grid parameters.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GlobalsRaw {
    pub eye: [f32; 3],
    pub tan_half_fov: f32,
    pub forward: [f32; 3],
    pub aspect: f32,
    pub right: [f32; 3],
    pub width: f32,
    pub up: [f32; 3],
    pub height: f32,
    pub pigment: [f32; 3],
    pub ior: f32,
    pub environment: [f32; 3],
    pub rhabdom: f32,
    pub rhabdom_color: [f32; 3],
    pub depth: f32,
    pub proxy_offset: f32,
    pub facet_pixels: f32,
    pub near: f32,
    pub far: f32,
    pub background: [f32; 3],
    /// A focusing camera's aperture radius (0: a pinhole), relative units as `eye`.
    pub aperture: f32,
    pub grid: GridRaw,
    /// A focusing camera's focus distance along `forward`.
    pub focus: f32,
    /// Facet lenses: radii of curvature and thickness in lens spacings, the cone's index, and the
    /// rhabdom plane's depth behind the apex in spacings (0 for spheres).
    pub facet_r1: f32,
    pub facet_r2: f32,
    pub facet_thickness: f32,
    pub cone_ior: f32,
    pub facet_depth: f32,
    /// Which of each pixel's samples the shading pass takes: [`crate::SamplePass::to_raw`].
    pub sample_pass: u32,
    /// Samples a pixel takes ([`crate::Quality::spp`]), where the facet pass's layers put theirs.
    pub spp: u32,
    /// The pixel's samples this pass takes: `sample_from..sample_to` (`0..u32::MAX`: all; a frame
    /// whose pixels ran past the driver's loop limit is drawn again in parts).
    pub sample_from: u32,
    pub sample_to: u32,
    /// To the WGSL struct's size (a multiple of its 16-byte alignment).
    pub _pad: [u32; 2],
}

/// `UvGrid` in WGSL: the baseline method's grid.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct UvGridRaw {
    pub cells: [f32; 2],
    pub radius: f32,
    pub spacing: f32,
    pub steps: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}
