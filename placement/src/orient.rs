//! Each lens's orientation: how its rhabdomere pattern turns about its axis, and on which side of
//! the eye's equator it lies (the pattern is mirrored across the equator, as the ommatidia of a
//! fly's dorsal and ventral halves are).
//!
//! For lens `i` with axis `a`: `u` is the equator's normal projected onto the lens's tangent plane
//! (toward dorsal), `h = u × a`. The lattice's direction is the circular mean of `6 θ` over the
//! lens's six nearest neighbours, `θ` each one's angle from `h` in the tangent plane, divided by 6
//! (a hexagonal lattice repeats every 60°): the pattern's x axis is `h` turned by that angle toward
//! `u`, its y axis `a × x`, flipped below the equator (the plane through the lenses' centroid).

use crate::grid::PointGrid;
use crate::lens::Lens;
use crate::{LensRaw, OrientationRaw};
use glam::DVec3;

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
    let cell = if spacing > 0.0 { spacing } else { 1.0 };
    let grid = PointGrid::new(&centres, cell);
    lenses
        .iter()
        .enumerate()
        .map(|(i, lens)| {
            let a = lens.axis.normalize_or(DVec3::Z);
            let u = (equator - a * a.dot(equator))
                .try_normalize()
                .unwrap_or_else(|| a.any_orthonormal_vector());
            let h = u.cross(a);
            // The six nearest neighbours within two spacings.
            let mut near: Vec<(f64, DVec3)> = Vec::new();
            grid.for_each_within(&centres, lens.center, 2.0 * lens.spacing.max(spacing), |j, _| {
                if j as usize != i {
                    let d = centres[j as usize] - lens.center;
                    near.push((d.length_squared(), d));
                }
            });
            near.sort_by(|x, y| x.0.total_cmp(&y.0));
            let (s, c) = near.iter().take(6).fold((0.0, 0.0), |(s, c), (_, d)| {
                let theta = d.dot(u).atan2(d.dot(h));
                (s + (6.0 * theta).sin(), c + (6.0 * theta).cos())
            });
            let turn = if s * s + c * c > 1e-12 {
                s.atan2(c) / 6.0
            } else {
                0.0
            };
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
                let p = DVec3::new(col as f64 + 0.5 * row as f64, row as f64 * 0.75f64.sqrt(), 0.0);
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
            let centre = lenses.iter().position(|l| l.center.length() < 1e-9).unwrap();
            // u = +y, h = u × a = +y × +z = +x: the x axis is +x turned by the lattice's angle
            // (modulo 60°).
            let x = DVec3::from(o[centre].x.map(f64::from));
            let angle = x.y.atan2(x.x);
            let off = (angle - turn).rem_euclid(std::f64::consts::FRAC_PI_3);
            assert!(off.min(std::f64::consts::FRAC_PI_3 - off) < 1e-5, "{turn}: {angle}");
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
