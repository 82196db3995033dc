//! The optics of one glass sphere over its pigment layer, in f64: one definition in Rust of each
//! function the shaders define in `common.wgsl` (same names, same conventions), which the CPU
//! tracer, [`crate::theory`] and the tests all use. The GPU keeps its own WGSL copy, and
//! `tests/optics_differential.rs` runs each WGSL function in a compute kernel against the one here
//! on tens of thousands of random inputs, grazing and total-internal-reflection cases included.
//!
//! | here | `common.wgsl` |
//! |---|---|
//! | [`fresnel`] | `fresnel` |
//! | [`refract`], [`reflect`] | the WGSL built-ins `refract`, `reflect` |
//! | [`sphere_entry`] | `sphere_hit` |
//! | [`through_lens`] | `through_lens` |
//! | [`pigment_foot`], [`plane_t`], [`layer_t`], [`floor_t`], [`on_rhabdom`] | the same names |
//! | [`FLY_RHABDOMERES`] | `FLY_RHABDOMERES` (generated) |
//! | [`FacetCaps::of`], [`in_facet`], [`through_facet_lens`] | `facet_caps`, `in_facet`, `through_facet_lens` |
//! | [`crate::PixelRays::dir`] | `camera_ray` |
//! | [`crate::sample_offset`] | `sample_offset` |

mod facet_lens;
mod interface;
mod light;
mod params;
mod pigment;
mod rhabdom;
mod sphere;

pub use facet_lens::{in_facet, through_facet_lens, FacetCaps};
pub use interface::{fresnel, reflect, refract};
pub use light::{Light, ANTIDROMIC_PIGMENT, ANTIDROMIC_RHABDOM};
pub use params::{LensModel, Optics};
pub use pigment::{floor_t, layer_t, on_rhabdom, pigment_foot, plane_t, LensFrame};
pub(crate) use rhabdom::fly_wgsl;
pub use rhabdom::{
    on_pattern, pattern_reach, RhabdomPattern, Rhabdomere, FLY_RHABDOMERES, FLY_TIP_STEP,
};
pub use sphere::{sphere_entry, sphere_exit, through_lens, Passage, LENS_BOUNCES};

#[cfg(test)]
mod tests;
