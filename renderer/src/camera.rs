//! A pinhole camera in world coordinates, as `render --look-from --look-at --up --fov` sets it.

use glam::DVec3;
use placement::LensLayout;

/// Where the camera is and where it looks; `fov` is the vertical field of view in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub from: DVec3,
    pub at: DVec3,
    pub up: DVec3,
    /// Default value: `30`.
    pub fov: f64,
}

impl Camera {
    pub const DEFAULT_FOV: f64 = 30.0;

    /// Frames the whole eye from its mean optical axis, so the central pseudopupil faces the viewer.
    pub fn framing(layout: &LensLayout, fov: f64) -> Camera {
        let n = layout.lenses().len().max(1) as f64;
        let centroid = (0..layout.lenses().len())
            .map(|i| layout.world_center(i))
            .sum::<DVec3>()
            / n;
        let axis = layout
            .lenses()
            .iter()
            .map(|l| glam::Vec3::from(l.axis).as_dvec3())
            .sum::<DVec3>()
            .normalize_or(DVec3::Z);
        let r_max = layout
            .lenses()
            .iter()
            .map(|l| l.radius as f64)
            .fold(0.0, f64::max);
        let extent = (0..layout.lenses().len())
            .map(|i| layout.world_center(i).distance(centroid))
            .fold(0.0, f64::max)
            + r_max;
        let distance = 1.15 * extent.max(f64::MIN_POSITIVE) / (0.5 * fov.to_radians()).sin();
        Camera::toward(centroid, axis, distance, fov)
    }

    /// Looks at `at` from `distance` away in `direction`; up is +z, or +y where the view is within
    /// about 25° of vertical.
    pub fn toward(at: DVec3, direction: DVec3, distance: f64, fov: f64) -> Camera {
        let direction = direction.normalize_or(DVec3::Z);
        Camera {
            from: at + direction * distance,
            at,
            up: if direction.z.abs() < 0.9 {
                DVec3::Z
            } else {
                DVec3::Y
            },
            fov,
        }
    }

    /// Right-handed basis (right, up, forward) with forward toward `at`; `up` re-orthogonalised.
    pub fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let forward = (self.at - self.from).normalize();
        let right = forward
            .cross(self.up)
            .normalize_or(forward.any_orthonormal_vector());
        (right, right.cross(forward), forward)
    }

    /// Direction to the camera from `p`.
    pub fn direction_from(&self, p: DVec3) -> DVec3 {
        (self.from - p).normalize()
    }

    /// Pixel coordinates (x right, y down, pixel centres at +0.5) of world point `p`, if in front.
    pub fn project(&self, p: DVec3, width: u32, height: u32) -> Option<(f64, f64)> {
        let (right, up, forward) = self.basis();
        let d = p - self.from;
        let z = d.dot(forward);
        if z <= 0.0 {
            return None;
        }
        let t = (0.5 * self.fov.to_radians()).tan();
        let aspect = width as f64 / height as f64;
        let (x, y) = (d.dot(right) / (z * t * aspect), d.dot(up) / (z * t));
        Some((
            (x + 1.0) * 0.5 * width as f64,
            (1.0 - y) * 0.5 * height as f64,
        ))
    }

    /// The rays through this camera's pixels for a `width × height` image, relative to `origin`
    /// (the layout's, as the GPU works).
    pub fn pixel_rays(&self, origin: DVec3, width: u32, height: u32) -> PixelRays {
        let (right, up, forward) = self.basis();
        PixelRays {
            eye: self.from - origin,
            right,
            up,
            forward,
            tan: (0.5 * self.fov.to_radians()).tan(),
            aspect: width as f64 / height as f64,
            width: width as f64,
            height: height as f64,
        }
    }
}

/// Camera rays through pixel positions, as the shaders' `camera_ray` makes them.
#[derive(Clone, Copy, Debug)]
pub struct PixelRays {
    eye: DVec3,
    right: DVec3,
    up: DVec3,
    forward: DVec3,
    tan: f64,
    aspect: f64,
    width: f64,
    height: f64,
}

impl PixelRays {
    /// Where every ray starts: the camera, relative to the origin the rays were made for.
    pub fn eye(&self) -> DVec3 {
        self.eye
    }

    /// Unit direction through pixel position (x, y) (x right, y down, pixel centres at +0.5).
    pub fn dir(&self, x: f64, y: f64) -> DVec3 {
        let ndc_x = x / self.width * 2.0 - 1.0;
        let ndc_y = 1.0 - y / self.height * 2.0;
        (self.forward
            + self.right * (ndc_x * self.tan * self.aspect)
            + self.up * (ndc_y * self.tan))
            .normalize()
    }
}
