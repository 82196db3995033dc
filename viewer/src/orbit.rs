//! The viewer's camera: an orbit about a target point, with `up` as its pole. It converts to and
//! from the [`Camera`] that `render` takes, so a view can be typed in or copied out exactly.

use glam::DVec3;
use renderer::Camera;

/// An orbit camera. Angles in radians; `pitch` is the elevation above the plane normal to `up`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub target: DVec3,
    pub up: DVec3,
    pub distance: f64,
    pub yaw: f64,
    pub pitch: f64,
    /// Vertical field of view, degrees.
    pub fov: f64,
}

/// Elevation is kept this far (radians) from the poles, where yaw would be undefined.
const POLE_MARGIN: f64 = 1e-3;

impl Orbit {
    /// The orbit that reproduces `camera` (its `up` becomes the pole).
    pub fn from_camera(camera: &Camera) -> Orbit {
        let up = camera.up.normalize_or(DVec3::Z);
        let offset = camera.from - camera.at;
        let distance = offset.length().max(f64::MIN_POSITIVE);
        let (e1, e2) = basis(up);
        let d = offset / distance;
        Orbit {
            target: camera.at,
            up,
            distance,
            yaw: d.dot(e2).atan2(d.dot(e1)),
            pitch: d.dot(up).clamp(-1.0, 1.0).asin(),
            fov: camera.fov,
        }
    }

    pub fn camera(&self) -> Camera {
        let (e1, e2) = basis(self.up);
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let d = (e1 * cy + e2 * sy) * cp + self.up * sp;
        Camera {
            from: self.target + d * self.distance,
            at: self.target,
            up: self.up,
            fov: self.fov,
            thin_lens: None,
        }
    }

    /// Turns about the target by (yaw, pitch) radians.
    pub fn rotate(&mut self, yaw: f64, pitch: f64) {
        self.yaw += yaw;
        let limit = std::f64::consts::FRAC_PI_2 - POLE_MARGIN;
        self.pitch = (self.pitch + pitch).clamp(-limit, limit);
    }

    /// Moves the target across the view by (right, up) fractions of the view's height.
    pub fn pan(&mut self, right: f64, up: f64) {
        let (r, u, _) = self.camera().basis();
        let height = 2.0 * self.distance * (0.5 * self.fov.to_radians()).tan();
        self.target += (r * right + u * up) * height;
    }

    /// Multiplies the distance to the target by `factor`.
    pub fn zoom(&mut self, factor: f64) {
        self.distance = (self.distance * factor).max(1e-9);
    }
}

/// Two unit vectors spanning the plane normal to `up`.
fn basis(up: DVec3) -> (DVec3, DVec3) {
    let e1 = up.any_orthonormal_vector();
    (e1, up.cross(e1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_camera_survives_the_round_trip() {
        let camera = Camera {
            from: DVec3::new(1.5, -2.5, 3.5),
            at: DVec3::new(0.0, 0.1, 0.3),
            up: DVec3::Z,
            fov: 32.0,
            thin_lens: None,
        };
        let back = Orbit::from_camera(&camera).camera();
        assert!(back.from.abs_diff_eq(camera.from, 1e-12), "{back:?}");
        assert_eq!(
            (back.at, back.up, back.fov),
            (camera.at, camera.up, camera.fov)
        );
    }

    #[test]
    fn rotating_keeps_the_distance_and_stops_short_of_the_pole() {
        let mut orbit = Orbit::from_camera(&Camera {
            from: DVec3::new(0.0, -3.0, 0.0),
            at: DVec3::ZERO,
            up: DVec3::Z,
            fov: 30.0,
            thin_lens: None,
        });
        orbit.rotate(0.7, 10.0);
        let c = orbit.camera();
        assert!((c.from.length() - 3.0).abs() < 1e-12);
        assert!(c.from.z < 3.0 && c.basis().0.is_finite());
    }

    #[test]
    fn panning_moves_the_target_across_the_view() {
        let mut orbit = Orbit::from_camera(&Camera {
            from: DVec3::new(0.0, 0.0, 5.0),
            at: DVec3::ZERO,
            up: DVec3::Y,
            fov: 90.0,
            thin_lens: None,
        });
        orbit.pan(0.5, 0.0);
        // The view is 10 units high at distance 5 with a 90° field: half a height is 5 units.
        let (right, _, _) = orbit.camera().basis();
        assert!(
            (orbit.target.dot(right) - 5.0).abs() < 1e-9,
            "{:?}",
            orbit.target
        );
    }
}
