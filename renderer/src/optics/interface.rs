//! What happens where a ray meets a glass surface: Snell refraction, mirror reflection and the
//! Fresnel split between them.

use glam::DVec3;

/// Unpolarised Fresnel reflectance for a ray meeting a surface at `cos_i`, from index `n1` into
/// `n2`; 1 past the critical angle (total internal reflection).
pub fn fresnel(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = n1 / n2 * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    0.5 * (rs * rs + rp * rp)
}

/// Snell refraction of unit `d` through a surface with unit normal `n` facing against `d`, for
/// the index ratio `eta` = n1 / n2; `None` past the critical angle (total internal reflection).
/// WGSL's `refract` is the same formula, with a zero vector for `None`.
pub fn refract(d: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    let cos_i = -d.dot(n);
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    (k >= 0.0).then(|| (eta * d + (eta * cos_i - k.sqrt()) * n).normalize())
}

/// Mirror reflection of `d` off a surface with unit normal `n` (either side).
pub fn reflect(d: DVec3, n: DVec3) -> DVec3 {
    (d - 2.0 * d.dot(n) * n).normalize()
}
