//! The camera samples within a pixel, shared by the GPU shader (`sample_offset` in common.wgsl)
//! and the CPU tracer so both supersample the same points: a Hammersley set (stratified along x,
//! base-2 radical inverse along y) shifted toroidally so that sample 0 is the pixel centre, which
//! makes one sample per pixel the plain centre ray.

/// Offset in [0, 1)² of sample `i` of `spp` from the pixel's corner.
pub fn sample_offset(i: u32, spp: u32) -> (f64, f64) {
    let x = (i as f64 / spp.max(1) as f64 + 0.5).fract();
    let y = (i.reverse_bits() as f64 / 4294967296.0 + 0.5).fract();
    (x, y)
}
