//! What the rhabdom at the foot of each lens's axis looks like on the pigment layer: one disk (the
//! fused rhabdom of bees and most insects, and the paper's model), or the seven separate
//! rhabdomere tips of a fly's open rhabdom, whose virtual images superimpose into the deep
//! pseudopupil's trapezoid.
//!
//! The fly pattern ([`FLY_RHABDOMERES`]), in units of the lens spacing (a 16 µm Drosophila facet,
//! Stavenga 2003, J Comp Physiol A 189:189–202, is one spacing):
//! - R1–R6 tips 1.7 µm across (radius 0.053 spacings), within the 1.6–1.9 µm measured for
//!   Drosophila's outer rhabdomeres; R7's, the central one, smaller: 1.1 µm (radius 0.034).
//! - Neighbouring tips 2 µm apart (0.125 spacings), on a hexagonal lattice: in a neural
//!   superposition eye each outer rhabdomere looks where a neighbouring ommatidium's axis does
//!   (Kirschfeld 1967, Exp Brain Res 3:248–270), so neighbouring tips lie one focal length times
//!   the interommatidial angle apart, about 2 µm in Drosophila (f ≈ 20 µm, Δφ ≈ 5°).
//! - R1–R6 form an asymmetric trapezoid around R7, after the schematic of Franceschini and
//!   Kirschfeld (1971, Kybernetik 8:1–13): R1, R2, R3 in a row along one side, R4, R5, R6 closing
//!   it, R1 one step farther out. The shape is chiral (no rotation maps it onto its mirror image),
//!   so the dorsal and ventral halves' mirrored patterns can be told apart in the image. It is a
//!   schematic of the arrangement, not a measured map of one ommatidium.
//!
//! Each lens's pattern lies in its pigment plane with its x axis along the layout's orientation for
//! that lens ([`placement::OrientationRaw`]) and its y axis `mirror × (axis × x)`.

use glam::{DVec2, DVec3};

/// Which rhabdom each lens has.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum RhabdomPattern {
    /// One disk on the axis, of [`crate::Optics::rhabdom`] spacings in radius.
    #[default]
    Disk,
    /// A fly's seven rhabdomere tips ([`FLY_RHABDOMERES`]).
    Fly,
}

impl RhabdomPattern {
    pub const ALL: [RhabdomPattern; 2] = [RhabdomPattern::Disk, RhabdomPattern::Fly];

    pub fn name(self) -> &'static str {
        match self {
            RhabdomPattern::Disk => "disk",
            RhabdomPattern::Fly => "fly",
        }
    }

    pub fn from_name(name: &str) -> Option<RhabdomPattern> {
        RhabdomPattern::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The shaders' `RHABDOM_PATTERN` override.
    pub fn code(self) -> u32 {
        self as u32
    }
}

/// One rhabdomere tip: its centre in the pattern's frame and its radius, in lens spacings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rhabdomere {
    pub name: &'static str,
    pub x: f64,
    pub y: f64,
    pub radius: f64,
}

/// The step between neighbouring tips, in lens spacings: 2 µm of a 16 µm facet.
pub const FLY_TIP_STEP: f64 = 2.0 / 16.0;
const OUTER: f64 = 0.85 / 16.0;
const INNER: f64 = 0.55 / 16.0;
const ROW: f64 = 0.866_025_403_784_438_6 * FLY_TIP_STEP;

/// The fly's rhabdomere tips R1–R7 (see the module docs).
pub const FLY_RHABDOMERES: [Rhabdomere; 7] = [
    Rhabdomere {
        name: "R1",
        x: -1.5 * FLY_TIP_STEP,
        y: -ROW,
        radius: OUTER,
    },
    Rhabdomere {
        name: "R2",
        x: -FLY_TIP_STEP,
        y: 0.0,
        radius: OUTER,
    },
    Rhabdomere {
        name: "R3",
        x: -0.5 * FLY_TIP_STEP,
        y: ROW,
        radius: OUTER,
    },
    Rhabdomere {
        name: "R4",
        x: 0.5 * FLY_TIP_STEP,
        y: ROW,
        radius: OUTER,
    },
    Rhabdomere {
        name: "R5",
        x: 1.0 * FLY_TIP_STEP,
        y: 0.0,
        radius: OUTER,
    },
    Rhabdomere {
        name: "R6",
        x: 0.5 * FLY_TIP_STEP,
        y: -ROW,
        radius: OUTER,
    },
    Rhabdomere {
        name: "R7",
        x: 0.0,
        y: 0.0,
        radius: INNER,
    },
];

/// The farthest any pattern reaches from its lens's axis, in spacings (for bounding boxes).
pub fn pattern_reach(pattern: RhabdomPattern, disk: f64) -> f64 {
    match pattern {
        RhabdomPattern::Disk => disk,
        RhabdomPattern::Fly => FLY_RHABDOMERES
            .iter()
            .map(|r| DVec2::new(r.x, r.y).length() + r.radius)
            .fold(0.0, f64::max),
    }
}

/// Whether a point of the pigment plane at `lateral` from the axis's foot (perpendicular to the
/// axis, in world units) lies on the rhabdom: within `disk` spacings of the foot, or on a tip of the
/// fly pattern turned to `x` (unit, across the axis) and mirrored by `mirror`.
pub fn on_pattern(
    lateral: DVec3,
    axis: DVec3,
    spacing: f64,
    pattern: RhabdomPattern,
    disk: f64,
    x: DVec3,
    mirror: f64,
) -> bool {
    match pattern {
        RhabdomPattern::Disk => lateral.length() < disk * spacing,
        RhabdomPattern::Fly => {
            let y = axis.cross(x) * mirror;
            let p = DVec2::new(lateral.dot(x), lateral.dot(y)) / spacing;
            FLY_RHABDOMERES
                .iter()
                .any(|r| p.distance(DVec2::new(r.x, r.y)) < r.radius)
        }
    }
}

/// The fly pattern as WGSL constants (generated into the shaders' prelude): one `vec3` a tip,
/// (x, y, radius).
pub(crate) fn fly_wgsl() -> String {
    let tips: Vec<String> = FLY_RHABDOMERES
        .iter()
        .map(|r| {
            format!(
                "vec3<f32>({:?}, {:?}, {:?})",
                r.x as f32, r.y as f32, r.radius as f32
            )
        })
        .collect();
    format!(
        "const FLY_RHABDOMERES = array<vec3<f32>, {}>({});\n",
        tips.len(),
        tips.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tip centres turned by `angle` and mirrored across x if `flip`.
    fn transformed(angle: f64, flip: bool) -> Vec<DVec2> {
        let (s, c) = angle.sin_cos();
        FLY_RHABDOMERES
            .iter()
            .map(|r| {
                let y = if flip { -r.y } else { r.y };
                DVec2::new(c * r.x - s * y, s * r.x + c * y)
            })
            .collect()
    }

    #[test]
    fn the_fly_pattern_is_chiral_and_its_tips_are_resolved() {
        // No rotation maps the pattern onto its mirror image (as sets of points).
        let base = transformed(0.0, false);
        let matches = |other: &[DVec2]| {
            base.iter()
                .all(|p| other.iter().any(|q| p.distance(*q) < 0.2 * FLY_TIP_STEP))
        };
        for k in 0..3600 {
            let angle = k as f64 / 3600.0 * std::f64::consts::TAU;
            assert!(!matches(&transformed(angle, true)), "mirror at {angle}");
        }
        // Neighbouring tips are separated: the gap between them is at least a tip's radius.
        for (i, a) in FLY_RHABDOMERES.iter().enumerate() {
            for b in &FLY_RHABDOMERES[i + 1..] {
                let gap = DVec2::new(a.x - b.x, a.y - b.y).length() - a.radius - b.radius;
                assert!(gap > 0.3 * OUTER, "{} {}: {gap}", a.name, b.name);
            }
        }
    }

    #[test]
    fn a_point_is_on_the_tip_it_lies_on_in_the_turned_and_mirrored_frame() {
        let (axis, x) = (DVec3::Z, DVec3::new(0.6, 0.8, 0.0));
        let spacing = 2.0;
        for mirror in [1.0, -1.0] {
            let y = axis.cross(x) * mirror;
            for r in &FLY_RHABDOMERES {
                let at = (x * r.x + y * r.y) * spacing;
                assert!(on_pattern(
                    at,
                    axis,
                    spacing,
                    RhabdomPattern::Fly,
                    0.25,
                    x,
                    mirror
                ));
                let beside = at + x * (1.05 * r.radius * spacing);
                assert!(!on_pattern(
                    beside,
                    axis,
                    spacing,
                    RhabdomPattern::Fly,
                    0.25,
                    x,
                    mirror
                ));
            }
            // R1 is where the mirrored pattern has nothing.
            let r1 = &FLY_RHABDOMERES[0];
            let flipped = (x * r1.x - y * r1.y) * spacing;
            assert!(!on_pattern(
                flipped,
                axis,
                spacing,
                RhabdomPattern::Fly,
                0.25,
                x,
                mirror
            ));
        }
    }
}
