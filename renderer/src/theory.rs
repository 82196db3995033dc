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

use crate::cpu::refract;
use glam::DVec3;

/// Fraction of a lens's aperture (as the viewer sees it) whose light lands on the rhabdom disk, for
/// a view `theta` radians off the lens axis. Lengths in lens radii: `depth` of the pigment plane
/// behind the centre, `rhabdom` the disk's radius. `samples`² stratified entry points.
pub fn dark_fraction(ior: f64, depth: f64, rhabdom: f64, theta: f64, samples: usize) -> f64 {
    let axis = DVec3::Z;
    // Light travels from the viewer toward the lens: along -view.
    let view = DVec3::new(theta.sin(), 0.0, theta.cos());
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
            let Some(d_in) = refract(dir, p, 1.0 / ior) else {
                continue;
            };
            let q = p + d_in * (-2.0 * p.dot(d_in));
            let Some(d_out) = refract(d_in, -q, ior) else {
                continue;
            };
            // The pigment plane z = -depth.
            if d_out.z >= 0.0 {
                continue;
            }
            let t = (-depth - q.z) / d_out.z;
            let hit = q + d_out * t;
            if (hit - axis * hit.dot(axis)).length() < rhabdom {
                dark += 1;
            }
        }
    }
    dark as f64 / inside.max(1) as f64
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
