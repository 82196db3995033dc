//! What geometric optics predicts for the principal pseudopupil, to test the renders against.
//!
//! ## Derivation
//!
//! A lens of radius `r` and index `n` is seen from far away along a direction at angle `θ` to its
//! axis. A ball lens's nodal points are its centre, so the paraxial image of the distant viewer lies
//! on the line through the centre along the view direction, at the focal distance
//! `f = n r / (2 (n − 1))`. The pigment layer is the plane at depth `D` behind the centre,
//! perpendicular to the axis; the image lands on it at `D tan θ` from the axis foot, so the lens
//! looks dark while `D tan θ < ρ`, the rhabdom radius. The principal pupil is the set of lenses
//! whose axes lie within
//!
//! ```text
//!     θ_p = atan(ρ / D)        (paraxial; D = f puts the layer at focus)
//! ```
//!
//! of the view direction, so its angular radius is `θ_p` (18.2° for ρ = 0.25 spacing, touching
//! lenses at focus). A ball lens has strong spherical aberration: rays entering at height `h`
//! focus short of `f`, so away from the axis of a lens only part of its aperture lands on the
//! rhabdom. [`dark_fraction`] traces that exactly — every entry point of the aperture, refracted
//! in and out of the sphere, landed on the plane — and [`pupil_radius`] finds the angle at which
//! the dark fraction falls to the threshold a render's statistics use. Off focus (`D ≠ f`) the
//! image of the viewer is a blur disk on the layer: lenses go partly dark, the fraction falls more
//! slowly with `θ`, and the pupil's edge softens; the same trace predicts it.
//!
//! A camera at a finite distance `L` from the centre of a spherical eye of radius `R` sees the lens
//! at angle `ψ` from the eye's pole (its axis is `ψ` off the camera's direction) at the view angle
//! `θ = ψ + atan(R sin ψ / (L − R cos ψ))`, which is larger: the dark lenses' axes then spread over
//! the `ψ` that solves that for `θ_p` ([`axis_radius`]), about `θ_p (L − R) / L`.
//!
//! ## Side pupils
//!
//! The image of the viewer keeps sliding over the pigment layer as `θ` grows, and on a lattice it
//! reaches the *next* lens's rhabdom, a lattice step `a` away: the lens looks dark again. On a
//! flat patch that happens at `D tan θ = a`; on an eye of radius `R` the axes converge, so the next
//! rhabdom is only `a (1 − D / R)` away on the layer, and
//!
//! ```text
//!     θ_1 = atan(a (1 − D / R) / D)        (52.8° flat, touching lenses at focus)
//! ```
//!
//! ([`paraxial_side_pupil_angle`]). A hexagonal lattice has six such directions, so seen head-on
//! the eye shows a ring of lenses at `θ_1` whose view leans toward a neighbour — six side pupils
//! where the lattice is regular. Between lattice directions the next rhabdom is `√3 a` away, beyond
//! where the ball lens still images cleanly, so there is little to see. [`lattice_dark_fraction`]
//! traces this on the flat lattice, and [`side_pupil_angle`] is where it peaks.
//!
//! ## The deep pseudopupil
//!
//! A microscope focused at a point `P` below the cornea collects, through each facet its aperture
//! cone covers, the rays heading for `P`. Take a spherical eye with centre of curvature `C`, a lens
//! centre `L` at distance `R_L` from `C`, axis `a = (L − C) / R_L`, and its pigment layer `D` lens
//! radii behind `L`. The ball's nodal point is its centre, so the ray through `L` toward `P` keeps
//! its direction `w = (P − L) / |P − L|` and lands on the layer where `L + t w` meets it: for `P`
//! near `C`, at `P − C = δ` across the axis, `w ≈ −a + δ / R_L` and the landing point lies
//! `(D r) δ / R_L` from the axis's foot. A rhabdomere tip at offset `p` from the foot is therefore
//! seen at
//!
//! ```text
//!     δ = p R_L / (D r)        (an upright image, magnified M = R_L / (D r))
//! ```
//!
//! and the same `δ` holds for every facet whose axis passes through `C`: the virtual images of all
//! their rhabdom patterns superimpose on the plane through `C` ([`deep_pseudopupil_magnification`]).
//! Focused elsewhere, each facet's image lands at a different place and the superposition blurs,
//! so the sharpest deep pseudopupil is at the centre of curvature. A point `δ` on that plane stands
//! for the view direction `δ / R_L` away from the axis toward the camera, so an error `e` there is
//! an angle `e / R_L`: one interommatidial angle `Δφ` is `R_L Δφ`, one lens spacing on a sphere.
//!
//! That is the chief ray of a lens facing straight up the view. A point `δ` off the view line
//! through `C` is shown mostly by the lenses on the view line through `δ` itself, whose axes lie
//! `β = asin(|δ| / R_L)` off the view; tilted so, the chief ray from a tip crosses the plane at
//!
//! ```text
//!     |δ| = q R_L / (cos β + q sin β),        q = |p| / (D r)
//! ```
//!
//! (its direction is `−a + q x` in the lens's tilted frame), so the outer tips are seen a few per
//! cent nearer the centre than `M` says: 3.7% for the fly's R1 on the default eye. The spot is the
//! fixed point of that, which `tests/tests/deep_pseudopupil.rs` solves on the layout's own lenses.
//! The ball's spherical aberration adds little: traced through the whole aperture, a tip's spot
//! lies within about 1% of its chief ray's.

use crate::optics::through_lens;
use glam::DVec3;

/// Fraction of a lens's aperture (as the viewer sees it) whose light lands on the rhabdom disk, for
/// a view `theta` radians off the lens axis. Lengths in lens radii: `depth` of the pigment plane
/// behind the centre, `rhabdom` the disk's radius. `samples`² stratified entry points.
pub fn dark_fraction(ior: f64, depth: f64, rhabdom: f64, theta: f64, samples: usize) -> f64 {
    landed_fraction(ior, depth, theta, 0.0, samples, |x, y| {
        x * x + y * y < rhabdom * rhabdom
    })
}

/// [`dark_fraction`] over a flat hexagonal lattice of lenses `spacing` apart (lens radii), each with
/// its rhabdom: the fraction of one lens's aperture whose light lands on *any* lens's rhabdom, for
/// a view `theta` off the axes toward `azimuth` (radians from a lattice direction). Along a lattice
/// direction it peaks again near [`paraxial_side_pupil_angle`]: a side pupil.
pub fn lattice_dark_fraction(
    ior: f64,
    depth: f64,
    rhabdom: f64,
    spacing: f64,
    theta: f64,
    azimuth: f64,
    samples: usize,
) -> f64 {
    let row = spacing * 3f64.sqrt() / 2.0;
    landed_fraction(ior, depth, theta, azimuth, samples, |x, y| {
        // The nearest lattice point is among the 3 × 3 around the rounded lattice coordinates.
        (-1..=1).any(|dj| {
            let j = (y / row).round() + dj as f64;
            (-1..=1).any(|di| {
                let i = (x / spacing - 0.5 * j).round() + di as f64;
                let (cx, cy) = ((i + 0.5 * j) * spacing, j * row);
                (x - cx).powi(2) + (y - cy).powi(2) < rhabdom * rhabdom
            })
        })
    })
}

/// The fraction of the unit ball lens's aperture, seen from direction (`theta` off the +z axis,
/// toward `azimuth`), whose light refracts in and out and lands on the pigment plane
/// `z = -depth` at a point `(x, y)` where `is_dark(x, y)`.
fn landed_fraction(
    ior: f64,
    depth: f64,
    theta: f64,
    azimuth: f64,
    samples: usize,
    is_dark: impl Fn(f64, f64) -> bool,
) -> f64 {
    // Light travels from the viewer toward the lens: along -view.
    let view = DVec3::new(
        theta.sin() * azimuth.cos(),
        theta.sin() * azimuth.sin(),
        theta.cos(),
    );
    let dir = -view;
    let (e1, e2) = (
        view.any_orthonormal_vector(),
        view.cross(view.any_orthonormal_vector()),
    );
    let (mut inside, mut dark) = (0usize, 0usize);
    for i in 0..samples {
        for j in 0..samples {
            let (u, v) = (
                2.0 * (i as f64 + 0.5) / samples as f64 - 1.0,
                2.0 * (j as f64 + 0.5) / samples as f64 - 1.0,
            );
            if u * u + v * v >= 1.0 {
                continue;
            }
            inside += 1;
            // Entry point on the unit sphere's viewer-facing side.
            let p = e1 * u + e2 * v + view * (1.0 - u * u - v * v).sqrt();
            let out = through_lens(DVec3::ZERO, p, dir, ior, false);
            let (q, d_out) = (out.origin, out.dir);
            if !out.escaped || d_out.z >= 0.0 {
                continue;
            }
            let hit = q + d_out * ((-depth - q.z) / d_out.z);
            if is_dark(hit.x, hit.y) {
                dark += 1;
            }
        }
    }
    dark as f64 / inside.max(1) as f64
}

/// The paraxial side-pupil angle `atan(a (1 − D / R) / D)` in radians: the view angle off a lens's
/// axis at which its centre's image lands on the next lens's rhabdom, `spacing` (a) away along a
/// lattice direction, on an eye of radius `eye_radius` (R; `f64::INFINITY` for a flat patch).
/// Lengths in any one unit.
pub fn paraxial_side_pupil_angle(depth: f64, spacing: f64, eye_radius: f64) -> f64 {
    (spacing * (1.0 - depth / eye_radius) / depth).atan()
}

/// The side pupil's view angle as traced (radians): where [`lattice_dark_fraction`] peaks along a
/// lattice direction beyond the principal pupil, searched between `from` and 80°. Lengths in lens
/// radii.
pub fn side_pupil_angle(ior: f64, depth: f64, rhabdom: f64, spacing: f64, from: f64) -> f64 {
    let to = 80f64.to_radians();
    let steps = 160;
    (0..=steps)
        .map(|k| from + (to - from) * k as f64 / steps as f64)
        .map(|theta| {
            let dark = lattice_dark_fraction(ior, depth, rhabdom, spacing, theta, 0.0, 64);
            (theta, dark)
        })
        .fold((from, f64::NEG_INFINITY), |best, (theta, dark)| {
            if dark > best.1 {
                (theta, dark)
            } else {
                best
            }
        })
        .0
}

/// The paraxial pupil radius `atan(ρ / D)` in radians (lengths in any one unit).
pub fn paraxial_pupil_radius(depth: f64, rhabdom: f64) -> f64 {
    (rhabdom / depth).atan()
}

/// The view angle (radians) at which the dark fraction falls to `threshold`: the pupil's
/// angular radius as lens statistics that call a lens dark above that fraction measure it.
pub fn pupil_radius(ior: f64, depth: f64, rhabdom: f64, threshold: f64) -> f64 {
    let f = |theta: f64| dark_fraction(ior, depth, rhabdom, theta, 96) - threshold;
    let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2 * 0.95);
    if f(lo) <= 0.0 {
        return 0.0;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The spread of the dark lenses' axes (radians from the camera's direction) on a spherical eye of
/// radius `eye_radius` seen from `camera_distance` from its centre, for a pupil of view-angle
/// radius `theta_p` (see the module docs).
pub fn axis_radius(theta_p: f64, eye_radius: f64, camera_distance: f64) -> f64 {
    let view_angle =
        |psi: f64| psi + (eye_radius * psi.sin()).atan2(camera_distance - eye_radius * psi.cos());
    let (mut lo, mut hi) = (0.0, theta_p);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if view_angle(mid) < theta_p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The deep pseudopupil's magnification: a rhabdomere tip `p` from its lens's axis foot is seen at
/// `p × M` across the axis on the plane through the eye's centre of curvature, for a lens whose
/// centre lies `lens_distance` from that centre with its pigment layer `depth` (a length, `D r`)
/// behind it (see the module docs).
pub fn deep_pseudopupil_magnification(lens_distance: f64, depth: f64) -> f64 {
    lens_distance / depth
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_axis_at_focus_the_centre_is_dark_and_far_off_axis_nothing_is() {
        let n = 1.491;
        let f = n / (2.0 * (n - 1.0));
        assert!(dark_fraction(n, f, 0.5, 0.0, 64) > 0.5);
        assert!(dark_fraction(n, f, 0.5, 60f64.to_radians(), 64) < 0.01);
    }

    #[test]
    fn a_hex_lattice_darkens_again_at_the_side_pupil_angle_along_its_lattice_only() {
        let n = 1.491;
        let f = n / (2.0 * (n - 1.0));
        let side = side_pupil_angle(n, f, 0.5, 2.0, 30f64.to_radians());
        let paraxial = paraxial_side_pupil_angle(f, 2.0, f64::INFINITY);
        assert!(
            (side - paraxial).abs() < 2f64.to_radians(),
            "{side} {paraxial}"
        );
        let dark = |theta: f64, azimuth: f64| {
            lattice_dark_fraction(n, f, 0.5, 2.0, theta, azimuth.to_radians(), 64)
        };
        assert!(dark(side, 0.0) > 2.0 * dark(35f64.to_radians(), 0.0));
        assert!(dark(side, 0.0) > 2.0 * dark(side, 30.0));
        // On axis the neighbours add only the few most aberrated marginal rays.
        let own = dark_fraction(n, f, 0.5, 0.0, 64);
        assert!((own..own + 0.03).contains(&dark(0.0, 0.0)), "{own}");
    }

    #[test]
    fn the_traced_pupil_is_within_the_paraxial_one_and_grows_with_the_rhabdom() {
        let n = 1.491;
        let f = n / (2.0 * (n - 1.0));
        let radii: Vec<f64> = [0.3, 0.5, 0.8]
            .iter()
            .map(|&rho| pupil_radius(n, f, rho, 0.5))
            .collect();
        assert!(radii[0] < radii[1] && radii[1] < radii[2], "{radii:?}");
        for (&rho, &traced) in [0.3, 0.5, 0.8].iter().zip(&radii) {
            assert!(
                traced <= paraxial_pupil_radius(f, rho) * 1.05,
                "{rho}: {traced}"
            );
        }
    }
}
