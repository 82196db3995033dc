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

/// Linear RGB of the screening pigment around the rhabdoms: a reddish eye, as in the published
/// renders. The renderer's default and the glTF export's pigment material.
pub const PIGMENT_COLOR: [f32; 3] = [0.55, 0.20, 0.08];

/// Linear RGB of the rhabdom: near black, it absorbs what the lens focuses on it (that is what
/// makes the pseudopupil dark).
pub const RHABDOM_COLOR: [f32; 3] = [0.01, 0.01, 0.012];

/// Linear RGB of the constant environment the eye sits in: a pale sky.
pub const ENVIRONMENT_COLOR: [f32; 3] = [0.60, 0.65, 0.72];

/// The ommatidium that exports describe to other tools: one ball lens, its pigment layer and its
/// rhabdom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ommatidium {
    /// Refractive index of the lens. Default value: [`BALL_IOR`].
    pub ior: f64,
    /// Pigment depth behind the lens centre, in radii; `None` is the ball's focus
    /// ([`ball_focal_depth`]). Default value: `None`.
    pub depth: Option<f64>,
    /// Rhabdom radius over the lens spacing. Default value: [`RHABDOM_FRACTION`].
    pub rhabdom: f64,
}

impl Ommatidium {
    pub const DEFAULT: Ommatidium = Ommatidium {
        ior: BALL_IOR,
        depth: None,
        rhabdom: RHABDOM_FRACTION,
    };

    /// The pigment depth behind the centre, in radii.
    pub fn depth_in_radii(&self) -> f64 {
        self.depth.unwrap_or_else(|| ball_focal_depth(self.ior))
    }
}

impl Default for Ommatidium {
    fn default() -> Self {
        Self::DEFAULT
    }
}
