//! The paper's ommatidium, defined once for every crate: each lens a glass ball of index
//! [`BALL_IOR`] whose pigment layer (with the rhabdom on the axis) lies at the ball's paraxial focus,
//! [`ball_focal_depth`] radii behind the centre; the rhabdom's radius is [`RHABDOM_FRACTION`] of the
//! local lens spacing. The renderer's `Optics` takes its defaults from here, and exports compute
//! what other tools need (acceptance angle, focal offset) from the same numbers.

/// Refractive index of the lens glass in the published real-time method (PMMA).
pub const BALL_IOR: f64 = 1.491;

/// Rhabdom radius as a fraction of the local lens spacing: large enough for the pseudopupil to
/// span several facets, as it does in the published renders.
pub const RHABDOM_FRACTION: f64 = 0.25;

/// Distance from a ball lens's centre to its paraxial focus, in radii: `n / (2 (n − 1))`
/// (1.518 for n = 1.491; Hecht, *Optics*, ball-lens effective focal length).
pub fn ball_focal_depth(ior: f64) -> f64 {
    ior / (2.0 * (ior - 1.0))
}
