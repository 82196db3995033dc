//! A ray and one glass sphere: where it enters, where it leaves, and its whole passage through.

use super::interface::{fresnel, reflect, refract};
use glam::DVec3;

/// Distance along the unit ray to where it enters the sphere from outside, beyond `t_min`; `None`
/// when it misses or starts inside.
/// The chord's half-length comes from the ray's closest approach (not b² − c), which keeps its
/// precision when the ray starts far from the sphere: from a camera thousands of radii away,
/// b² − c cancels every bit of f32 that r² needs.
pub fn sphere_entry(
    origin: DVec3,
    dir: DVec3,
    center: DVec3,
    radius: f64,
    t_min: f64,
) -> Option<f64> {
    let oc = origin - center;
    let b = oc.dot(dir);
    let closest = oc - b * dir;
    let h = radius * radius - closest.length_squared();
    if h < 0.0 || oc.length_squared() < radius * radius {
        return None;
    }
    let t = -b - h.sqrt();
    (t > t_min).then_some(t)
}

/// Distance along the unit ray from a point inside (or on) the sphere to where it leaves.
pub fn sphere_exit(origin: DVec3, dir: DVec3, center: DVec3, radius: f64) -> f64 {
    let oc = origin - center;
    let b = oc.dot(dir);
    let closest = oc - b * dir;
    let h = (radius * radius - closest.length_squared()).max(0.0);
    (-b + h.sqrt()).max(0.0)
}

/// A ray's passage through one lens, as [`through_lens`] follows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Passage {
    /// Where it leaves the lens, and its direction then.
    pub origin: DVec3,
    pub dir: DVec3,
    /// Where the light reflected at entry goes (it shows the environment).
    pub reflected_dir: DVec3,
    /// Where the light reflected inside at the exit leaves the lens, and its direction.
    pub internal_origin: DVec3,
    pub internal_dir: DVec3,
    /// Fractions of the incoming ray reflected at entry, transmitted through both walls, and
    /// reflected once inside before leaving (0 without Fresnel).
    pub reflected: f64,
    pub transmitted: f64,
    pub internal: f64,
    /// Whether it left within the bounces allowed (else `origin`, `dir` are where it gave up).
    pub escaped: bool,
    /// The light reflected inside at least twice (0 without Fresnel, and for the facet lens,
    /// whose twice-reflected light heads back into its cone), and the direction in which it
    /// first leaves, and where: with no absorption all of it leaves the sphere in the end, near
    /// grazing entry most of what entered.
    pub multiple: f64,
    pub multiple_origin: DVec3,
    pub multiple_dir: DVec3,
}

/// Most total internal reflections [`through_lens`] follows before it gives up. A ray entering a
/// sphere from outside meets its far wall at the angle it refracted to, so below the critical
/// angle: it reflects totally only by rounding at grazing entry, and one retry is plenty.
pub const LENS_BOUNCES: u32 = 4;

/// The passage of a ray that entered the sphere about `center` (index `ior`, in air) at `p`
/// along unit `dir`: Snell in, out through the far wall or, past the critical angle, totally
/// reflected and tried again. With `fresnel`, the reflectance at each wall splits the ray, and
/// the part reflected back inside at the exit is followed one more chord to where it leaves
/// (mostly back toward the viewer: the ball lens's retro-reflection), and what that wall reflects
/// once more, one more chord (near grazing entry every wall reflects nearly all: the inner walls
/// all meet the ray at the angle it refracted to, close to the critical angle).
pub fn through_lens(center: DVec3, p: DVec3, dir: DVec3, ior: f64, fresnel_on: bool) -> Passage {
    // The walls are found from `p`, which lies on the sphere, so the radius is not needed.
    let n = (p - center).normalize();
    let (mut reflected, mut transmitted) = (0.0, 1.0);
    if fresnel_on {
        reflected = fresnel(-dir.dot(n), 1.0, ior);
        transmitted = 1.0 - reflected;
    }
    let chord = |q: DVec3, d: DVec3| q + d * (-2.0 * (q - center).dot(d)).max(0.0);
    let mut d = refract(dir, n, 1.0 / ior).unwrap_or(DVec3::ZERO);
    let mut q = p;
    for _ in 0..LENS_BOUNCES {
        q = chord(q, d);
        let m = (q - center).normalize();
        if let Some(out) = refract(d, -m, ior) {
            let (mut internal, mut q2, mut out2) = (0.0, q, out);
            let (mut multiple, mut q3, mut out3) = (0.0, q, out);
            if fresnel_on {
                let r_exit = fresnel(d.dot(m), ior, 1.0);
                let back = reflect(d, m);
                q2 = chord(q, back);
                let m2 = (q2 - center).normalize();
                match refract(back, -m2, ior) {
                    Some(o) => {
                        out2 = o;
                        let r2 = fresnel(back.dot(m2), ior, 1.0);
                        internal = transmitted * r_exit * (1.0 - r2);
                        let back2 = reflect(back, m2);
                        let third = chord(q2, back2);
                        if let Some(o3) = refract(back2, -(third - center).normalize(), ior) {
                            (q3, out3) = (third, o3);
                            multiple = transmitted * r_exit * r2;
                        }
                    }
                    None => out2 = DVec3::ZERO,
                }
                transmitted *= 1.0 - r_exit;
            }
            return Passage {
                origin: q,
                dir: out,
                reflected_dir: reflect(dir, n),
                internal_origin: q2,
                internal_dir: out2,
                reflected,
                transmitted,
                internal,
                escaped: true,
                multiple,
                multiple_origin: q3,
                multiple_dir: out3,
            };
        }
        d = reflect(d, -m);
    }
    Passage {
        origin: q,
        dir: d,
        reflected_dir: reflect(dir, n),
        internal_origin: q,
        internal_dir: d,
        reflected,
        transmitted,
        internal: 0.0,
        escaped: false,
        multiple: 0.0,
        multiple_origin: q,
        multiple_dir: d,
    }
}
