//! The camera in world coordinates, as `render --look-from --look-at --up --fov` sets it: a pinhole
//! by default, or a thin lens focused on a plane (`--focus`, `--na`), as a microscope sees the eye.
//!
//! The thin lens: an aperture disk of radius `a` in the plane through `from` perpendicular to the
//! view, and a plane in focus at distance `F` along the view. The ray of a pinhole camera through
//! a pixel meets the focus plane at a point P; the thin lens's rays for that pixel start at points
//! of the aperture and all pass through P, so the focus plane is sharp and a point at another depth
//! spreads into a disk of radius `a |z − F| / F` on it. The cone of rays converging on P has half-angle
//! `atan(a / F)`, so the numerical aperture in air is `NA = sin(atan(a / F))` and the working f-number
//! `N = F / (2 a)`.

use crate::optics::sphere_entry;
use crate::sampling::{aperture_offset, sample_offset};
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
    /// A thin lens focused on a plane; `None` is a pinhole, everything sharp.
    ///
    /// Default value: `None`.
    pub thin_lens: Option<ThinLens>,
}

/// A focusing camera's lens: where it focuses and how wide its aperture is (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// Distance of the plane in focus along the view from the camera, in world units.
    pub focus: f64,
    /// Radius of the aperture disk, in world units.
    pub radius: f64,
}

impl ThinLens {
    /// A focusing camera's numerical aperture unless one is given: a low-power microscope
    /// objective's (a 10× objective's is about 0.25).
    pub const DEFAULT_NA: f64 = 0.2;
    /// Samples a pixel a focusing camera takes unless told: one sample is the pinhole ray, so the
    /// aperture needs many (the CPU tracer and the GPU take the same ones).
    pub const DEFAULT_SPP: u32 = 32;

    /// Focused at `focus` with numerical aperture `na` (in air, 0 < NA < 1).
    pub fn from_na(focus: f64, na: f64) -> ThinLens {
        ThinLens {
            focus,
            radius: focus * na.asin().tan(),
        }
    }

    /// Focused at `focus` with working f-number `n` (the focus distance over the aperture's
    /// diameter).
    pub fn from_f_number(focus: f64, n: f64) -> ThinLens {
        ThinLens {
            focus,
            radius: focus / (2.0 * n),
        }
    }

    /// The numerical aperture of the cone converging on a point in focus.
    pub fn na(&self) -> f64 {
        (self.radius / self.focus).atan().sin()
    }

    /// Radius, on the focus plane, of the disk a point at view depth `z` spreads into.
    pub fn blur_radius(&self, z: f64) -> f64 {
        self.radius * (z - self.focus).abs() / self.focus
    }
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
            thin_lens: None,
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
            thin_lens: self.thin_lens,
        }
    }

    /// Distance along the view to the cornea at the image centre: where its central ray first
    /// enters a lens of `layout`, or where it passes between lenses, the near side of the lens
    /// whose centre it passes within a spacing of first; `None` off the eye.
    pub fn cornea_distance(&self, layout: &LensLayout) -> Option<f64> {
        let (_, _, forward) = self.basis();
        let lenses = layout.lenses();
        let entered = (0..lenses.len())
            .filter_map(|i| {
                let radius = lenses[i].radius as f64;
                sphere_entry(self.from, forward, layout.world_center(i), radius, 0.0)
            })
            .min_by(f64::total_cmp);
        entered.or_else(|| {
            (0..lenses.len())
                .filter_map(|i| {
                    let to = layout.world_center(i) - self.from;
                    let along = to.dot(forward);
                    let near = (to - forward * along).length() < lenses[i].spacing as f64;
                    (near && along > 0.0).then(|| along - lenses[i].radius as f64)
                })
                .min_by(f64::total_cmp)
        })
    }

    /// This camera with a thin lens (or a pinhole, with `None`).
    pub fn with_thin_lens(self, thin_lens: Option<ThinLens>) -> Camera {
        Camera { thin_lens, ..self }
    }
}

/// Camera rays through pixel positions, as the shaders' `camera_ray` and `camera_sample` make them.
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
    thin_lens: Option<ThinLens>,
}

impl PixelRays {
    /// Where the pinhole rays start: the camera, relative to the origin the rays were made for.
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

    /// Sample `i` of `spp` of pixel (x, y) (its corner), as origin and unit direction: through the
    /// pixel at [`sample_offset`], and with a thin lens from the aperture at [`aperture_offset`]
    /// toward where the pinhole ray meets the focus plane.
    pub fn sample(&self, x: u32, y: u32, i: u32, spp: u32) -> (DVec3, DVec3) {
        let (ox, oy) = sample_offset(i, spp);
        self.sample_at(x as f64 + ox, y as f64 + oy, i)
    }

    /// Sample `i`'s ray through pixel position (x, y): the pinhole ray, or with a thin lens the
    /// ray from aperture point `i` through where the pinhole ray meets the focus plane.
    pub fn sample_at(&self, x: f64, y: f64, i: u32) -> (DVec3, DVec3) {
        self.through(x, y, aperture_offset(i))
    }

    /// The ray through pixel position (x, y) from aperture point (u, v) (on the unit disk; the
    /// pinhole ray without a thin lens).
    pub fn through(&self, x: f64, y: f64, (u, v): (f64, f64)) -> (DVec3, DVec3) {
        let dir = self.dir(x, y);
        let Some(lens) = self.thin_lens else {
            return (self.eye, dir);
        };
        let start = (self.right * u + self.up * v) * lens.radius;
        let focused = dir * (lens.focus / dir.dot(self.forward));
        (self.eye + start, (focused - start).normalize())
    }
}
