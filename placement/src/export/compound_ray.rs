//! CompoundRay's `.eye` format: one ommatidium a line, `px py pz dx dy dz acceptance
//! focal_offset`, single spaces, no header, millimetres (CompoundRay's
//! `data/eyes/eye-specification.txt`).
//!
//! Position and axis are the lens's centre (on the corneal surface) and optical axis. The
//! acceptance angle follows from this eye's optics as the rhabdom's angular diameter seen from
//! the lens, `Δρ = d / f` (Snyder 1977; `d = 2 ρ` the rhabdom diameter, `ρ` = rhabdom fraction ×
//! the lens's spacing, `f = D` the pigment depth behind the centre, `D` = depth × radius); the
//! focal offset is `D`, the distance back into the eye at which the rhabdom sits. Lenses imported
//! from a `.eye` file keep the file's own acceptance and focal offset (this optical model does not
//! use them), and where a lens is where the file put it, the file's own position and axis (the
//! layout holds them in f32): a bee file imported and exported gives back its own numbers.

use crate::layout::LensLayout;
use crate::mesh::Units;
use crate::optics::Ommatidium;
use crate::sample::ImportedLens;
use glam::{DVec3, Vec3};

/// The optics an export computes acceptance angles and focal offsets from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeExportOptions {
    /// Default value: [`Ommatidium::DEFAULT`].
    pub optics: Ommatidium,
    /// One acceptance angle (radians) for every lens, instead of `d / f` or an imported file's own.
    /// Default value: `None`.
    pub acceptance: Option<f64>,
}

impl EyeExportOptions {
    pub const DEFAULT: EyeExportOptions = EyeExportOptions {
        optics: Ommatidium::DEFAULT,
        acceptance: None,
    };
}

impl Default for EyeExportOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Millimetres per layout unit; an unspecified unit is taken as millimetres (CompoundRay's own).
fn to_mm(units: Units) -> f64 {
    units.metres().map_or(1.0, |m| m * 1e3)
}

/// The layout's lenses as a CompoundRay `.eye` file. `imported` is the bake's imported lenses in
/// layout order (empty when the lenses were placed, not imported).
pub fn compound_ray_eye(
    layout: &LensLayout,
    imported: &[ImportedLens],
    options: &EyeExportOptions,
) -> String {
    let scale = to_mm(layout.units);
    let depth = options.optics.depth_in_radii();
    let (lo, hi) =
        (0..layout.lenses.len()).fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), i| {
            let c = layout.world_center(i);
            (lo.min(c), hi.max(c))
        });
    // What f32 storage can have moved a point by: a few ulps of the eye's extent.
    let tolerance = 1e-6 * (hi - lo).length().max(layout.origin.length());
    let mut out = String::with_capacity(layout.lenses.len() * 100);
    for (i, lens) in layout.lenses.iter().enumerate() {
        let centre = layout.world_center(i);
        let axis = Vec3::from(lens.axis).as_dvec3();
        let source = imported.get(i);
        let position = source
            .map(|s| s.position)
            .filter(|p| p.distance(centre) <= tolerance)
            .unwrap_or(centre);
        let axis = source
            .and_then(|s| s.axis)
            .filter(|a| a.distance(axis) <= 1e-6)
            .unwrap_or(axis);
        let focal = depth * lens.radius as f64;
        let kept = source.and_then(|s| s.compound_ray);
        let acceptance = options
            .acceptance
            .or(kept.map(|k| k[0]))
            .unwrap_or(2.0 * options.optics.rhabdom * lens.spacing as f64 / focal);
        let focal_offset = kept.map_or(focal * scale, |k| k[1]);
        let p = position * scale;
        out += &format!(
            "{:.10} {:.10} {:.10} {:.10} {:.10} {:.10} {:.10} {:.10}\n",
            p.x, p.y, p.z, axis.x, axis.y, axis.z, acceptance, focal_offset
        );
    }
    out
}
