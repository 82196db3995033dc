//! Each lens's orientation: how its rhabdomere pattern turns about its axis, and on which side of
//! the eye's equator it lies (the pattern is mirrored across the equator, as the ommatidia of a
//! fly's dorsal and ventral halves are).
//!
//! For lens `i` with axis `a`: `u` is the equator's normal projected onto the lens's tangent plane
//! (toward dorsal), `h = u × a`. The lattice's direction at a lens is the circular mean of `6 θ`
//! over its six nearest neighbours, `θ` each one's angle from `h` in the tangent plane (a hexagonal
//! lattice repeats every 60°); that is averaged again over [`SMOOTHING`] spacings (Gaussian
//! weights, each neighbour's carried into this lens's frame) and divided by 6, taking of the
//! angles 60° apart the one nearest the whole eye's mean direction: the pattern's x axis is `h`
//! turned by that angle toward `u`, its y axis `a × x`, flipped below the equator (the
//! plane through the lenses' centroid). Without the second average, the lattice's lens-to-lens
//! jitter turns neighbouring patterns by tens of degrees, and their superposed images (the deep
//! pseudopupil) smear into arcs.

use crate::grid::PointGrid;
use crate::lens::Lens;
use crate::{LensRaw, OrientationRaw};
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// How far the lattice's direction is averaged, in lens spacings: over about two rings of
/// neighbours, so the pattern turns with the lattice but not with each lens's jitter.
pub const SMOOTHING: f64 = 3.0;

/// The equator's normal when none is given: +z, or +y where the eye looks within about 25° of
/// ±z (its mean axis), so that it never lies along the eye's own view.
pub fn default_equator(lenses: &[Lens]) -> DVec3 {
    let mean = lenses
        .iter()
        .map(|l| l.axis)
        .sum::<DVec3>()
        .normalize_or(DVec3::Z);
    if mean.z.abs() < 0.9 {
        DVec3::Z
    } else {
        DVec3::Y
    }
}

/// The orientations of lenses as a layout stores them (relative to any origin), against `equator`
/// or the default one.
pub fn orientations_of_raw(lenses: &[LensRaw], equator: Option<DVec3>) -> Vec<OrientationRaw> {
    let lenses: Vec<Lens> = lenses
        .iter()
        .map(|l| Lens {
            center: glam::Vec3::from(l.center).as_dvec3(),
            axis: glam::Vec3::from(l.axis).as_dvec3(),
            radius: l.radius as f64,
            spacing: l.spacing as f64,
        })
        .collect();
    orientations(&lenses, equator.unwrap_or_else(|| default_equator(&lenses)))
}

/// Every lens's orientation against the equator whose normal is `equator`.
pub fn orientations(lenses: &[Lens], equator: DVec3) -> Vec<OrientationRaw> {
    let equator = equator.normalize_or(DVec3::Z);
    let centres: Vec<DVec3> = lenses.iter().map(|l| l.center).collect();
    let centroid = centres.iter().sum::<DVec3>() / centres.len().max(1) as f64;
    let mut spacings: Vec<f64> = lenses.iter().map(|l| l.spacing).collect();
    spacings.sort_by(f64::total_cmp);
    let spacing = spacings.get(spacings.len() / 2).copied().unwrap_or(1.0);
    // Cells as wide as the smoothing reach: its queries then look at 27 cells, not 343.
    let cell = SMOOTHING * if spacing > 0.0 { spacing } else { 1.0 };
    let grid = PointGrid::new(&centres, cell);
    // Each lens's tangent frame (u toward the equator's normal, h = u × a) and its lattice's
    // direction there, as the unit vector of 6θ (a hexagonal lattice repeats every 60°).
    let frames: Vec<(DVec3, DVec3, DVec3)> = lenses
        .iter()
        .map(|lens| {
            let a = lens.axis.normalize_or(DVec3::Z);
            let u = (equator - a * a.dot(equator))
                .try_normalize()
                .unwrap_or_else(|| a.any_orthonormal_vector());
            (a, u, u.cross(a))
        })
        .collect();
    // The unit vector of 6θ, θ the angle of `d` from h toward u: the sixth power of the unit
    // complex number (d·h, d·u), without trigonometry.
    let six_theta = |(_, u, h): &(DVec3, DVec3, DVec3), d: DVec3| {
        let z = DVec2::new(d.dot(*h), d.dot(*u)).normalize_or(DVec2::X);
        let z2 = DVec2::new(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y);
        let z3 = DVec2::new(z2.x * z.x - z2.y * z.y, z2.x * z.y + z2.y * z.x);
        DVec2::new(z3.x * z3.x - z3.y * z3.y, 2.0 * z3.x * z3.y)
    };
    let lattice: Vec<DVec2> = (0..lenses.len())
        .into_par_iter()
        .map(|i| {
            let lens = &lenses[i];
            let mut near: Vec<(f64, DVec3)> = Vec::new();
            grid.for_each_within(
                &centres,
                lens.center,
                2.0 * lens.spacing.max(spacing),
                |j, _| {
                    if j as usize != i {
                        let d = centres[j as usize] - lens.center;
                        near.push((d.length_squared(), d));
                    }
                },
            );
            near.sort_by(|x, y| x.0.total_cmp(&y.0));
            near.iter()
                .take(6)
                .fold(DVec2::ZERO, |sum, (_, d)| sum + six_theta(&frames[i], *d))
        })
        .collect();
    let smoothed: Vec<DVec2> = (0..lenses.len())
        .into_par_iter()
        .map(|i| {
            let lens = &lenses[i];
            // The lattice's direction smoothed over SMOOTHING spacings, each neighbour's carried
            // into this lens's frame (their frames turn with the surface): the pattern follows the
            // lattice's mean direction, not each lens's own jitter.
            let reach = SMOOTHING * lens.spacing.max(spacing);
            let mut sum = DVec2::ZERO;
            grid.for_each_within(&centres, lens.center, reach, |j, d| {
                let (_, _, hj) = frames[j as usize];
                let v = lattice[j as usize];
                // Neighbour j's lattice angle is measured from its own h; its h lies at this
                // angle in this lens's frame.
                let r = six_theta(&frames[i], hj);
                let turned = DVec2::new(r.x * v.x - r.y * v.y, r.y * v.x + r.x * v.y);
                sum += turned * (-(d / (0.5 * reach)).powi(2)).exp();
            });
            sum
        })
        .collect();
    // A lattice direction is known only modulo 60°, and the pattern is not symmetric under a 60°
    // turn: each lens takes the representative nearest the eye's mean, so that where the lattice
    // lies near 30° from h its lenses do not split between +30° and −30°.
    let mean = smoothed
        .iter()
        .map(|v| v.normalize_or_zero())
        .sum::<DVec2>();
    let reference = mean.y.atan2(mean.x) / 6.0;
    let sixty = std::f64::consts::FRAC_PI_3;
    (0..lenses.len())
        .into_par_iter()
        .map(|i| {
            let lens = &lenses[i];
            let (_, u, h) = frames[i];
            let v = smoothed[i];
            let own = if v.length_squared() > 1e-12 {
                v.y.atan2(v.x) / 6.0
            } else {
                reference
            };
            let turn = own + ((reference - own) / sixty).round() * sixty;
            let x = h * turn.cos() + u * turn.sin();
            let mirror = if (lens.center - centroid).dot(equator) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            OrientationRaw {
                x: x.as_vec3().to_array(),
                mirror,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat hexagonal patch turned by `turn` radians about z, lenses looking up.
    fn patch(turn: f64) -> Vec<Lens> {
        let mut lenses = Vec::new();
        for row in -4i32..=4 {
            for col in -4i32..=4 {
                let p = DVec3::new(
                    col as f64 + 0.5 * row as f64,
                    row as f64 * 0.75f64.sqrt(),
                    0.0,
                );
                let (s, c) = turn.sin_cos();
                lenses.push(Lens {
                    center: DVec3::new(c * p.x - s * p.y, s * p.x + c * p.y, 0.0),
                    axis: DVec3::Z,
                    radius: 0.5,
                    spacing: 1.0,
                });
            }
        }
        lenses
    }

    #[test]
    fn the_pattern_turns_with_the_lattice_and_mirrors_across_the_equator() {
        for turn in [0.0, 0.2, -0.4] {
            let lenses = patch(turn);
            let o = orientations(&lenses, DVec3::Y);
            let centre = lenses
                .iter()
                .position(|l| l.center.length() < 1e-9)
                .unwrap();
            // u = +y, h = u × a = +y × +z = +x: the x axis is +x turned by the lattice's angle
            // (modulo 60°).
            let x = DVec3::from(o[centre].x.map(f64::from));
            let angle = x.y.atan2(x.x);
            let off = (angle - turn).rem_euclid(std::f64::consts::FRAC_PI_3);
            assert!(
                off.min(std::f64::consts::FRAC_PI_3 - off) < 1e-5,
                "{turn}: {angle}"
            );
            for (l, o) in lenses.iter().zip(&o) {
                // (Lenses on the equator go either way, by rounding of the centroid.)
                if l.center.y.abs() > 1e-9 {
                    let above = l.center.y > 0.0;
                    assert_eq!(o.mirror, if above { 1.0 } else { -1.0 }, "{:?}", l.center);
                }
                let x = glam::Vec3::from(o.x);
                assert!((x.length() - 1.0).abs() < 1e-5 && x.z.abs() < 1e-6);
            }
        }
    }

    #[test]
    fn the_default_equator_is_never_along_the_view() {
        let mut lenses = patch(0.0);
        assert_eq!(default_equator(&lenses), DVec3::Y);
        for l in &mut lenses {
            l.axis = DVec3::X;
        }
        assert_eq!(default_equator(&lenses), DVec3::Z);
    }
}
