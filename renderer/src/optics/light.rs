//! How the eye is lit, as a microscope lights it: from outside (orthodromic: the pseudopupil is
//! where the rhabdoms absorb, dark against the lit pigment) or from inside the head (antidromic:
//! light guided out through the rhabdomeres makes their tips glow and the deep pseudopupil bright,
//! as it is usually seen in red-eyed flies; Franceschini 1975). Both are colour settings of the same
//! optics: which surfaces give light, and how much.

use super::Optics;

/// The light a view is drawn in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Light {
    /// Lit from outside: the environment lights the eye; the rhabdoms absorb (dark).
    #[default]
    Ortho,
    /// Lit from inside: every rhabdom tip glows ([`ANTIDROMIC_RHABDOM`]), the screening pigment
    /// passes a little red ([`ANTIDROMIC_PIGMENT`]), and no light comes from outside.
    Antidromic,
}

/// The light a rhabdomere tip gives under antidromic light, linear RGB: the lamp's light after the
/// head's tissue (warm white).
pub const ANTIDROMIC_RHABDOM: [f32; 3] = [1.0, 0.85, 0.7];
/// What the red screening pigment passes of it, linear RGB: a dim red.
pub const ANTIDROMIC_PIGMENT: [f32; 3] = [0.04, 0.005, 0.003];

impl Light {
    pub const ALL: [Light; 2] = [Light::Ortho, Light::Antidromic];

    pub fn name(self) -> &'static str {
        match self {
            Light::Ortho => "ortho",
            Light::Antidromic => "antidromic",
        }
    }

    pub fn from_name(name: &str) -> Option<Light> {
        Light::ALL.into_iter().find(|l| l.name() == name)
    }

    /// `optics` in this light: antidromic light replaces its colours; ortho keeps them.
    pub fn apply(self, optics: Optics) -> Optics {
        match self {
            Light::Ortho => optics,
            Light::Antidromic => Optics {
                rhabdom_color: ANTIDROMIC_RHABDOM,
                pigment: ANTIDROMIC_PIGMENT,
                environment: [0.0; 3],
                environment_map: None,
                background: [0.0; 3],
                ..optics
            },
        }
    }
}
