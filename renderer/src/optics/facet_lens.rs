//! A ray and one facet lens ([`placement::FacetLens`], scaled to one lens of a layout): where it
//! enters the outer surface, and its passage through the lens into the cone. The shaders' twins
//! are `facet_caps` and `through_facet_lens` in `common.wgsl`.

use super::interface::{fresnel, reflect, refract};
use super::pigment::LensFrame;
use super::sphere::{sphere_exit, Passage};
use crate::wgsl::FACET_SEAM;
use glam::{DVec2, DVec3};
use placement::FacetLens;

/// One lens's facet lens in the layout's units: its two spherical surfaces, its indices and the
/// depth of its rhabdom plane behind the outer apex (the lens centre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FacetCaps {
    pub apex: DVec3,
    pub axis: DVec3,
    pub outer_center: DVec3,
    pub outer_radius: f64,
    pub inner_center: DVec3,
    pub inner_radius: f64,
    pub ior: f64,
    pub cone_ior: f64,
    /// From the outer apex to the back focal plane, along the axis.
    pub depth: f64,
}

impl FacetCaps {
    /// `model` scaled to `lens` ([`FacetLens::scaled`]; `reach` is its facet's farthest vertex).
    pub fn of(lens: &LensFrame, model: &FacetLens, reach: f64) -> FacetCaps {
        let scaled = model.scaled(lens.spacing, reach);
        let (r1, r2, t) = (scaled.outer_radius, scaled.inner_radius, scaled.thickness);
        FacetCaps {
            apex: lens.center,
            axis: lens.axis,
            outer_center: lens.center - lens.axis * r1,
            outer_radius: r1,
            inner_center: lens.center - lens.axis * (t - r2),
            inner_radius: r2,
            ior: model.ior,
            cone_ior: model.cone_ior,
            depth: scaled.rhabdom_depth,
        }
    }

    /// The rhabdom plane's depth in the lens's radii, as the pigment functions take it.
    pub fn depth_in_radii(&self, lens: &LensFrame) -> f64 {
        self.depth / lens.radius
    }
}

/// Whether `p`, projected along the lens's axis, lies in its facet `polygon` (counter-clockwise in
/// [`placement::facet_frame`], relative to the centre), or within `FACET_SEAM` (`wgsl.rs`) spacings of it.
pub fn in_facet(p: DVec3, lens: &LensFrame, polygon: &[[f32; 2]]) -> bool {
    let (t1, t2) = placement::facet_frame(lens.axis);
    let d = p - lens.center;
    let q = DVec2::new(d.dot(t1), d.dot(t2));
    !polygon.is_empty()
        && (0..polygon.len()).all(|k| {
            let a = DVec2::from(polygon[k].map(f64::from));
            let b = DVec2::from(polygon[(k + 1) % polygon.len()].map(f64::from));
            let e = b - a;
            e.perp_dot(q - a) >= -FACET_SEAM * lens.spacing * e.length()
        })
}

/// The passage of a ray that met the outer surface of `caps` at `p` along unit `dir`: Snell into
/// the lens, out of the inner surface of `exit` into the cone (index `n′`), with Fresnel's split
/// at both surfaces when `fresnel_on`; the light the inner surface reflects is followed back out
/// through `exit`'s outer surface. Past the inner surface's critical angle (n > n′) all of it is
/// reflected.
///
/// `exit` is `caps` unless the ray, crossing the lens, leaves it under a neighbouring facet: the
/// corneal lenses are one sheet of glass, so it then leaves through that neighbour's inner surface
/// into the neighbour's cone (the caller finds which, from where the ray meets `caps`'s inner
/// surface: [`Passage::origin`]). The passage's `dir` is in the cone; `escaped` is always true.
pub fn through_facet_lens(
    caps: &FacetCaps,
    exit: &FacetCaps,
    p: DVec3,
    dir: DVec3,
    fresnel_on: bool,
) -> Passage {
    let n = caps.ior;
    let outward = (p - caps.outer_center).normalize();
    let reflected = if fresnel_on {
        fresnel(-dir.dot(outward), 1.0, n)
    } else {
        0.0
    };
    let d = refract(dir, outward, 1.0 / n).unwrap_or(dir);
    // Where the surfaces cross (the facet's corners of a strongly curved lens) the lens has no
    // thickness: the ray meets the inner surface where it entered, and the two surfaces are one
    // there, with the outer one's normal (so the light passes as from the air into the cone).
    let inside = p.distance_squared(exit.inner_center) < exit.inner_radius * exit.inner_radius;
    let (q, m) = if inside {
        let q = p + d * sphere_exit(p, d, exit.inner_center, exit.inner_radius);
        (q, (q - exit.inner_center).normalize())
    } else {
        (p, -outward)
    };
    // Turned along the ray: near the crossing the ray may meet the surface from its far side.
    let m = if d.dot(m) < 0.0 { -m } else { m };
    let out = refract(d, -m, n / exit.cone_ior);
    let r_inner = match out {
        None => 1.0,
        Some(_) if fresnel_on => fresnel(d.dot(m), n, exit.cone_ior),
        Some(_) => 0.0,
    };
    let back = reflect(d, m);
    let q2 = q + back * sphere_exit(q, back, exit.outer_center, exit.outer_radius);
    let m2 = (q2 - exit.outer_center).normalize();
    let (internal_dir, internal) = match refract(back, -m2, n) {
        Some(o) if r_inner > 0.0 => (
            o,
            (1.0 - reflected) * r_inner * (1.0 - fresnel(back.dot(m2), n, 1.0)),
        ),
        _ => (back, 0.0),
    };
    Passage {
        origin: q,
        dir: out.unwrap_or(back),
        reflected_dir: reflect(dir, outward),
        internal_origin: q2,
        internal_dir,
        reflected,
        transmitted: (1.0 - reflected) * (1.0 - r_inner),
        internal,
        escaped: true,
        multiple: 0.0,
        multiple_origin: q2,
        multiple_dir: internal_dir,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lens() -> LensFrame {
        LensFrame {
            center: DVec3::ZERO,
            radius: 0.5,
            axis: DVec3::Z,
            spacing: 1.0,
            pattern_x: DVec3::X,
            mirror: 1.0,
        }
    }

    /// Where a ray parallel to the axis at `h` (in spacings) crosses the axis behind the lens,
    /// below the outer apex, and its focal length `h / tan u′` (Gaussian optics: f′ = h / u′).
    fn traced_focus(model: &FacetLens, h: f64) -> (f64, f64) {
        let caps = FacetCaps::of(&lens(), model, 0.5);
        let start = DVec3::new(h, 0.0, 1.0);
        let t =
            super::super::sphere_entry(start, -DVec3::Z, caps.outer_center, caps.outer_radius, 0.0)
                .unwrap();
        let pass = through_facet_lens(&caps, &caps, start - DVec3::Z * t, -DVec3::Z, false);
        let s = -pass.origin.x / pass.dir.x;
        let crossing = pass.origin + pass.dir * s;
        let u = (pass.dir.x / -pass.dir.z).abs();
        (-crossing.z, h / u)
    }

    #[test]
    fn traced_focal_lengths_match_the_thick_lens_formula_within_one_percent() {
        for model in FacetLens::ALL {
            let d = model.diameter;
            // Paraxial: a hundredth of the facet off the axis.
            let (depth, f_image) = traced_focus(&model, 0.01);
            let want_depth = model.rhabdom_depth() / d;
            let want_f = model.image_focal_length() / d;
            eprintln!(
                "{}: traced focus {:.4} spacings deep (formula {want_depth:.4}), f′ {f_image:.4} (formula {want_f:.4})",
                model.name, depth
            );
            assert!(
                (depth - want_depth).abs() < 0.01 * want_depth,
                "{}: focus {depth} spacings deep, formula {want_depth}",
                model.name
            );
            assert!(
                (f_image - want_f).abs() < 0.01 * want_f,
                "{}: f′ {f_image}, formula {want_f}",
                model.name
            );
            // A real lens's aberration: rays at half the facet's radius focus shorter, but not
            // by much (what the rhabdom plane at the paraxial focus means).
            let (marginal, _) = traced_focus(&model, 0.25);
            assert!(
                marginal < depth && marginal > 0.8 * depth,
                "{}: {marginal}",
                model.name
            );
        }
    }

    #[test]
    fn fresnel_splits_the_light_and_conserves_it() {
        let caps = FacetCaps::of(&lens(), &FacetLens::DROSOPHILA, 0.5);
        let dir = DVec3::new(0.3, 0.0, -1.0).normalize();
        let start = caps.apex + DVec3::new(0.1, 0.05, 1.0);
        let t = super::super::sphere_entry(start, dir, caps.outer_center, caps.outer_radius, 0.0);
        let entry = start + dir * t.unwrap();
        let pass = through_facet_lens(&caps, &caps, entry, dir, true);
        let normal = (entry - caps.outer_center).normalize();
        let want = fresnel(-dir.dot(normal), 1.0, 1.45);
        assert!(
            (pass.reflected - want).abs() < 1e-12 && want > 0.03,
            "{}",
            pass.reflected
        );
        // Inner reflection between 1.45 and 1.34 is small.
        assert!(
            pass.internal > 0.0 && pass.internal < 0.01,
            "{}",
            pass.internal
        );
        let total = pass.reflected + pass.transmitted + pass.internal;
        assert!(total <= 1.0 + 1e-12 && total > 0.999, "{total}");
        let off = through_facet_lens(&caps, &caps, entry, dir, false);
        assert_eq!(
            (off.reflected, off.internal, off.transmitted),
            (0.0, 0.0, 1.0)
        );
    }

    #[test]
    fn a_point_is_in_the_facet_polygon_it_lies_over() {
        let square = [[-0.5f32, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]];
        let l = lens();
        let (t1, t2) = placement::facet_frame(l.axis);
        assert!(in_facet(t1 * 0.4 + t2 * 0.4 - DVec3::Z, &l, &square));
        assert!(!in_facet(t1 * 0.6, &l, &square));
        assert!(in_facet(t1 * (0.5 + 0.5 * FACET_SEAM), &l, &square));
        assert!(!in_facet(DVec3::ZERO, &l, &[]));
    }
}
