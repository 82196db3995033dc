//! What every pipeline compiles before its method's own WGSL: the constants the shaders share with
//! the Rust around them, each defined once here and written into the source as a generated prelude
//! (so no shader holds a copy of its own), then `common.wgsl`. The quality knobs are pipeline
//! overrides instead (`quality::Stages`): they change per preset, these never do.

use crate::sample_pass::SamplePass;
use std::sync::LazyLock;

/// A lens id meaning "no lens": a pixel whose ray entered none, an empty neighbour slot.
pub const NO_LENS: u32 = u32::MAX;

/// Bit of a facet id (the facet pass's target) set where the pixel's first surface is the pigment
/// layer around a lens rather than its sphere.
pub const FLOOR_FACET: u32 = 1 << 31;

/// The most lenses a layout may hold on the GPU: a facet id is a lens id with [`FLOOR_FACET`]
/// perhaps set, and must never read as [`NO_LENS`], so ids stay below `FLOOR_FACET - 1`.
pub const MAX_LENSES: u32 = FLOOR_FACET - 1;
const _: () = assert!((MAX_LENSES - 1) | FLOOR_FACET != NO_LENS);

/// A camera ray that passes between the spheres sees the pigment layer where it crosses a lens's
/// pigment plane within this many lens spacings of that lens's axis: the disk of pigment layer each
/// lens brings to the facet pass (`facets.wgsl`), and the floor of a walk (`hashed.wgsl`).
///
/// Value: 1, so that neighbouring disks (a spacing apart) overlap and leave no gap.
pub const FLOOR_REACH: f64 = 1.0;

/// With shortcuts, a ray leaving a lens is not walked to its neighbours when it stays within this
/// many lens spacings (less a radius) of the lens's axis all the way to the pigment plane: the
/// neighbouring spheres lie outside that cylinder (their centres are about a spacing away).
///
/// Value: 0.9, a tenth of a spacing inside the nearest neighbour's centre line.
pub const NEIGHBOUR_CLEARANCE: f64 = 0.9;

/// With neighbour rhabdoms, a ray landing on its lens's pigment plane farther than this many lens
/// spacings from the axis has crossed into another ommatidium: it is followed onto the pigment
/// plane of the lens nearest the landing point (the layer curves with the eye).
///
/// Value: 0.5, half way to the next axis, where the next lens is the nearer.
pub const CROSSTALK_REACH: f64 = 0.5;

/// How far (in lens spacings) a secondary ray leaving the first lens is followed looking for
/// another lens before it is taken to have left the eye.
///
/// Value: 2, past the ring of nearest neighbours (one spacing) and their far walls.
pub const SECONDARY_REACH: f64 = 2.0;

/// How far (in lens spacings) outside its facet polygon a point still counts as in the facet:
/// neighbouring facets lie in planes tilted by the angle between their axes, and their surfaces
/// meet in a groove below them, so a ray down the groove can pass each surface a hair outside
/// its own facet and meet neither. Where two facets then overlap, the nearer surface is seen.
///
/// Value: 0.02. On the default eye seen head-on (24,000 pixels of eye) 3 pixels met no facet at 0,
/// missing by up to 0.004 spacings, and one still did at 0.01, by 0.0106, where a seven-sided
/// facet meets two others; none do at 0.02.
pub const FACET_SEAM: f64 = 0.02;

/// The flattest outer surface a facet lens gets ([`placement::FACET_COVER`]), for the shaders.
pub use placement::FACET_COVER;

/// The info target's second channel packs a pixel's walk tests in its low bits (saturating at
/// this mask)...
pub const WALK_TESTS_MASK: u32 = 0xffff;
/// ...its reflection tests above them, from this bit (saturating at [`REFLECTION_TESTS_MASK`])...
pub const REFLECTION_TESTS_SHIFT: u32 = 16;
pub const REFLECTION_TESTS_MASK: u32 = 0x7fff;
/// ...and this bit where its colour came out NaN or infinite.
pub const NON_FINITE_BIT: u32 = 1 << 31;
const _: () = assert!(
    (REFLECTION_TESTS_MASK << REFLECTION_TESTS_SHIFT) & (WALK_TESTS_MASK | NON_FINITE_BIT) == 0
);

/// All the sphere tests a pixel's packed info word counts: its walk tests and its reflection tests.
pub(crate) fn tests_made(packed: u32) -> u32 {
    (packed & WALK_TESTS_MASK) + ((packed >> REFLECTION_TESTS_SHIFT) & REFLECTION_TESTS_MASK)
}

/// The info target's fourth channel holds the samples a pixel takes in all (below this mask)...
pub const SAMPLES_MASK: u32 = 0x7fff_ffff;
/// ...and this bit where the driver's loop limit cut the pass short (the shader's
/// `loops_cut_short`; llvmpipe allows 65,535 loop iterations an invocation).
pub const LOOP_LIMIT_BIT: u32 = 1 << 31;
const _: () = assert!(SAMPLES_MASK & LOOP_LIMIT_BIT == 0);

/// A WGSL constant's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShaderValue {
    U32(u32),
    F32(f32),
}

/// Every constant the prelude defines, by its WGSL name (the same as the Rust one).
pub const SHADER_CONSTANTS: &[(&str, ShaderValue)] = {
    use ShaderValue::{F32, U32};
    &[
        ("NO_LENS", U32(NO_LENS)),
        ("FLOOR_FACET", U32(FLOOR_FACET)),
        ("FLOOR_REACH", F32(FLOOR_REACH as f32)),
        ("NEIGHBOUR_CLEARANCE", F32(NEIGHBOUR_CLEARANCE as f32)),
        ("CROSSTALK_REACH", F32(CROSSTALK_REACH as f32)),
        ("SECONDARY_REACH", F32(SECONDARY_REACH as f32)),
        ("FACET_SEAM", F32(FACET_SEAM as f32)),
        ("FACET_COVER", F32(FACET_COVER as f32)),
        ("WALK_TESTS_MASK", U32(WALK_TESTS_MASK)),
        ("REFLECTION_TESTS_SHIFT", U32(REFLECTION_TESTS_SHIFT)),
        ("REFLECTION_TESTS_MASK", U32(REFLECTION_TESTS_MASK)),
        ("NON_FINITE_BIT", U32(NON_FINITE_BIT)),
        ("SAMPLES_MASK", U32(SAMPLES_MASK)),
        ("LOOP_LIMIT_BIT", U32(LOOP_LIMIT_BIT)),
        ("LENS_BOUNCES", U32(crate::optics::LENS_BOUNCES)),
        (
            "NEIGHBOUR_SLOTS",
            U32(crate::neighbours::NEIGHBOUR_SLOTS as u32),
        ),
        ("NEIGHBOUR_REACH", F32(crate::neighbours::NEIGHBOUR_REACH)),
        ("EMPTY_KEY", U32(placement::EMPTY_KEY)),
        ("SAMPLE_PASS_FIRST", U32(SamplePass::First.to_raw())),
        (
            "SAMPLE_PASS_SUPERSAMPLED",
            U32(SamplePass::Supersampled.to_raw()),
        ),
    ]
};

/// The generated prelude, then `common.wgsl`: what each method's WGSL follows.
pub static COMMON_WGSL: LazyLock<String> = LazyLock::new(|| {
    let mut source =
        String::from("// Generated from renderer/src/wgsl.rs: the constants shared with Rust.\n");
    for (name, value) in SHADER_CONSTANTS {
        source += &match value {
            ShaderValue::U32(v) => format!("const {name}: u32 = {v}u;\n"),
            ShaderValue::F32(v) => format!("const {name}: f32 = {v:?};\n"),
        };
    }
    source += &crate::optics::fly_wgsl();
    source + "\n" + include_str!("common.wgsl")
});

/// A method's whole shader: [`COMMON_WGSL`], then the method's own file.
pub(crate) fn with_common(method: &str) -> String {
    format!("{}{method}", *COMMON_WGSL)
}
