//! Where a ray meets the pigment layer behind a lens, and whether it lands on the rhabdom there.
//! Each lens's layer is the plane perpendicular to its axis at `depth` lens radii behind its
//! centre; its rhabdom is the disk of `rhabdom` lens spacings about the axis's foot on the plane,
//! or a pattern of rhabdomere tips there ([`super::rhabdom`]).

use super::rhabdom::{on_pattern, RhabdomPattern};
use crate::wgsl::FLOOR_REACH;
use glam::DVec3;

/// One lens as the optics sees it, in f64: what the shaders' `Lens` struct holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensFrame {
    pub center: DVec3,
    pub radius: f64,
    /// Unit outward optical axis.
    pub axis: DVec3,
    /// The local lens spacing, which scales the rhabdom and the reaches.
    pub spacing: f64,
    /// The rhabdomere pattern's x axis (unit, across the axis) and its mirror (±1).
    pub pattern_x: DVec3,
    pub mirror: f64,
}

impl LensFrame {
    /// Lens `i` of `layout`, relative to the layout's origin (as the GPU holds it).
    pub fn of(layout: &placement::LensLayout, i: usize) -> LensFrame {
        let (lens, o) = (&layout.lenses()[i], &layout.orientations()[i]);
        LensFrame {
            center: DVec3::from(lens.center.map(f64::from)),
            radius: lens.radius as f64,
            axis: DVec3::from(lens.axis.map(f64::from)).normalize_or_zero(),
            spacing: lens.spacing as f64,
            pattern_x: DVec3::from(o.x.map(f64::from)),
            mirror: o.mirror as f64,
        }
    }
}

/// The foot of the lens's axis on its pigment layer, `depth` radii behind the centre.
pub fn pigment_foot(lens: &LensFrame, depth: f64) -> DVec3 {
    lens.center - lens.axis * (depth * lens.radius)
}

/// Distance along the ray to the lens's pigment plane from its front (light heading into the
/// eye); `None` when the ray moves away from it or the plane lies behind the origin.
pub fn plane_t(origin: DVec3, dir: DVec3, lens: &LensFrame, depth: f64) -> Option<f64> {
    layer_t(origin, dir, lens, depth).filter(|_| dir.dot(lens.axis) < 0.0)
}

/// Distance along the ray to the lens's pigment plane from either side; `None` when the ray runs
/// along it or the plane lies behind the origin. The layer is opaque both ways: a camera behind
/// an open eye sees its back.
pub fn layer_t(origin: DVec3, dir: DVec3, lens: &LensFrame, depth: f64) -> Option<f64> {
    let facing = dir.dot(lens.axis);
    let t = (pigment_foot(lens, depth) - origin).dot(lens.axis) / facing;
    (facing.abs() > 1e-6 && t >= 0.0).then_some(t)
}

/// Where the ray crosses the lens's pigment plane, from either side, within [`FLOOR_REACH`]
/// spacings of its axis: the disk of pigment layer that stops a ray passing between the spheres
/// (or, from behind an open eye, before it reaches them). `None` where it does not (it passed
/// outside the eye there).
pub fn floor_t(origin: DVec3, dir: DVec3, lens: &LensFrame, depth: f64) -> Option<f64> {
    layer_t(origin, dir, lens, depth).filter(|&t| {
        (origin + dir * t).distance(pigment_foot(lens, depth)) < FLOOR_REACH * lens.spacing
    })
}

/// Whether point `q` of a pigment layer lies on the lens's rhabdom: within a lens radius of the
/// axis's foot along the axis, and on the `pattern` there (a disk of `rhabdom` spacings, or the
/// lens's turned and mirrored rhabdomere tips).
pub fn on_rhabdom(
    q: DVec3,
    lens: &LensFrame,
    depth: f64,
    rhabdom: f64,
    pattern: RhabdomPattern,
) -> bool {
    let v = q - pigment_foot(lens, depth);
    let along = v.dot(lens.axis);
    let lateral = v - lens.axis * along;
    along.abs() <= lens.radius
        && on_pattern(
            lateral,
            lens.axis,
            lens.spacing,
            pattern,
            rhabdom,
            lens.pattern_x,
            lens.mirror,
        )
}
