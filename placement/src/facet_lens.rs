//! The corneal lens as it is: a thick biconvex lens bounded by its facet, with the crystalline cone
//! of a lower index behind it, and the rhabdom at its back focal plane. Defined once for every
//! crate, with the species presets and the thick-lens formulas the renderer's ray tracing is
//! tested against.
//!
//! ## The model
//! A lens of facet diameter `D` (the lens spacing; one lattice step) has an outer spherical surface
//! of radius `r1` whose apex is the lens centre on the corneal surface, an inner spherical surface
//! of radius `r2` (convex toward the cone) whose apex lies `t` behind it on the axis, glass of index
//! `n` and the cone's index `n′` behind it. Where the two surfaces would cross inside the facet (a
//! facet's corners, in a strongly curved lens) the lens has no thickness and the light passes both
//! at one point.
//!
//! ## Thick-lens formulas (Jenkins and White 1976, as Stavenga 2003, appendix 1, uses them)
//! With the outer surface's power `P1 = (n − 1) / r1`, the inner one's `P2 = (n − n′) / r2` (both
//! radii positive for a biconvex lens) and `P = P1 + P2 − (t / n) P1 P2`:
//! - object (front) focal length `f = 1 / P`, image focal length `f′ = n′ / P`;
//! - back focal distance, from the inner apex to the focus in the cone:
//!   `f′ (1 − t P1 / n)` (the second principal plane lies `f′ t P1 / n` before the inner apex);
//! - the rhabdom lies in the back focal plane, `t + f′ (1 − t P1 / n)` behind the outer apex.
//!
//! A distant point `θ` off the axis is imaged `f tan θ` from the axis in that plane, so a rhabdom
//! of radius `ρ` is seen from directions within `atan(ρ / f)` of the axis: the pupil's angular
//! radius.
//!
//! The renderer scales each preset to each lens: every length over `D` times that lens's spacing.

/// A facet reaching farther from its centre than its lens's outer radius of curvature (a long
/// cell at an eye's rim) gets an outer surface of this many times its reach instead, the
/// flattest sphere that covers it: otherwise its corners would have no lens surface at all.
///
/// Value: 1.05 (the surface at the corner then slopes 72° from the axis).
pub const FACET_COVER: f64 = 1.05;

/// One kind of corneal lens, in micrometres as published.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FacetLens {
    /// What it is, for reports.
    pub name: &'static str,
    /// Facet diameter: the lens spacing the other lengths are scaled by.
    pub diameter: f64,
    /// Outer surface's radius of curvature.
    pub r1: f64,
    /// Inner surface's radius of curvature (positive: convex toward the cone).
    pub r2: f64,
    /// Axial thickness.
    pub thickness: f64,
    /// Refractive index of the lens.
    pub ior: f64,
    /// Refractive index behind it (the crystalline cone).
    pub cone_ior: f64,
    /// Radius of the rhabdom disk at the focus.
    pub rhabdom: f64,
}

impl FacetLens {
    /// Drosophila melanogaster. Lens: Stavenga 2003 (J Comp Physiol A 189:1–17, appendix 1):
    /// r1 = 11 µm, r2 = 11 µm, t = 8 µm, n = 1.45, n′ = 1.34, giving f = 20.6 µm and f′ = 27.5 µm;
    /// facet 16 µm (Stavenga 2003). Rhabdom: an outer rhabdomere's tip, 1.7 µm across (the fly's
    /// tips as `--rhabdom-pattern fly` draws them).
    pub const DROSOPHILA: FacetLens = FacetLens {
        name: "drosophila",
        diameter: 16.0,
        r1: 11.0,
        r2: 11.0,
        thickness: 8.0,
        ior: 1.45,
        cone_ior: 1.34,
        rhabdom: 0.85,
    };

    /// Apis mellifera, the worker honeybee. Facet diameter 20 µm, corneal thickness 27–38 µm
    /// (30 taken), focal length 66 µm and acceptance angle 1.75° (Somanathan et al. 2009, J Exp
    /// Biol 212:2448–2453, table 1, after Greiner et al. 2004 and Ribi et al. 1989); lens index
    /// 1.452 and cone index 1.348 as measured by Varela and Wiitanen (1970, J Gen Physiol
    /// 55:336–358). No published pair of radii goes with these, so r1 = r2 = 34.9 µm is solved
    /// from the thick-lens formula for f = 66 µm; the rhabdom radius, 1.0 µm, is f times the
    /// acceptance angle over two (a distal rhabdom 2.0 µm across).
    pub const APIS: FacetLens = FacetLens {
        name: "apis",
        diameter: 20.0,
        r1: 34.9,
        r2: 34.9,
        thickness: 30.0,
        ior: 1.452,
        cone_ior: 1.348,
        rhabdom: 1.0,
    };

    pub const ALL: [FacetLens; 2] = [FacetLens::DROSOPHILA, FacetLens::APIS];

    pub fn from_name(name: &str) -> Option<FacetLens> {
        FacetLens::ALL.into_iter().find(|l| l.name == name)
    }

    /// Checks that this is a lens the model can trace: every length positive and finite, both
    /// indices above 1, and a converging lens focusing behind itself (P > 0, a back focal distance
    /// > 0). The message names the first value that fails.
    pub fn validate(&self) -> Result<(), String> {
        let lengths = [
            ("facet diameter", self.diameter),
            ("r1", self.r1),
            ("r2", self.r2),
            ("thickness", self.thickness),
            ("rhabdom", self.rhabdom),
        ];
        for (name, v) in lengths {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "the facet lens's {name} must be a positive length, not {v}"
                ));
            }
        }
        for (name, v) in [("lens index", self.ior), ("cone index", self.cone_ior)] {
            if !(v.is_finite() && v >= 1.0) {
                return Err(format!(
                    "the facet lens's {name} must be at least 1, not {v}"
                ));
            }
        }
        if !(self.power() > 0.0 && self.back_focal_distance() > 0.0) {
            return Err(format!(
                "this facet lens (r1 {}, r2 {}, thickness {}, n {}, n′ {}) does not focus behind itself",
                self.r1, self.r2, self.thickness, self.ior, self.cone_ior
            ));
        }
        Ok(())
    }

    /// The lens's power `P` (per µm).
    pub fn power(&self) -> f64 {
        let p1 = (self.ior - 1.0) / self.r1;
        let p2 = (self.ior - self.cone_ior) / self.r2;
        p1 + p2 - self.thickness / self.ior * p1 * p2
    }

    /// Object (front) focal length `f = 1 / P`, µm.
    pub fn focal_length(&self) -> f64 {
        1.0 / self.power()
    }

    /// Image focal length `f′ = n′ / P`, µm.
    pub fn image_focal_length(&self) -> f64 {
        self.cone_ior / self.power()
    }

    /// Distance from the inner apex to the back focus, µm.
    pub fn back_focal_distance(&self) -> f64 {
        let p1 = (self.ior - 1.0) / self.r1;
        self.image_focal_length() * (1.0 - self.thickness * p1 / self.ior)
    }

    /// Distance from the outer apex to the back focal plane (the rhabdom), µm.
    pub fn rhabdom_depth(&self) -> f64 {
        self.thickness + self.back_focal_distance()
    }

    /// The pupil's angular radius, `atan(rhabdom / f)`, in radians.
    pub fn pupil_radius(&self) -> f64 {
        (self.rhabdom / self.focal_length()).atan()
    }

    /// The rhabdom's radius over the facet diameter: the renderer's rhabdom in lens spacings.
    pub fn rhabdom_fraction(&self) -> f64 {
        self.rhabdom / self.diameter
    }

    /// This lens on one lens of a layout, whose spacing is `spacing` and whose facet's farthest
    /// vertex lies `reach` from its centre: every length over the facet diameter times the
    /// spacing, the outer radius at least [`FACET_COVER`] times `reach`. What the renderers trace
    /// and the glTF export builds.
    pub fn scaled(&self, spacing: f64, reach: f64) -> ScaledFacetLens {
        let k = spacing / self.diameter;
        ScaledFacetLens {
            outer_radius: (self.r1 * k).max(FACET_COVER * reach),
            inner_radius: self.r2 * k,
            thickness: self.thickness * k,
            rhabdom_depth: self.rhabdom_depth() * k,
        }
    }
}

/// A [`FacetLens`] scaled to one lens ([`FacetLens::scaled`]), in the layout's units. The outer
/// surface's apex is the lens centre; the inner surface's apex lies `thickness` behind it on the
/// axis, and the back focal plane `rhabdom_depth` behind it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaledFacetLens {
    pub outer_radius: f64,
    pub inner_radius: f64,
    pub thickness: f64,
    pub rhabdom_depth: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drosophila_has_stavengas_focal_lengths() {
        let l = FacetLens::DROSOPHILA;
        // Stavenga 2003: P = 0.049 µm⁻¹, f = 20.6 µm, f′ = 27.5 µm.
        assert!((l.power() - 0.0487).abs() < 1e-4, "{}", l.power());
        assert!((l.focal_length() - 20.6).abs() < 0.1);
        assert!((l.image_focal_length() - 27.5).abs() < 0.1);
    }

    #[test]
    fn a_lens_that_cannot_be_traced_is_named() {
        for l in FacetLens::ALL {
            l.validate().unwrap();
        }
        let bad = FacetLens {
            r1: -1.0,
            ..FacetLens::DROSOPHILA
        };
        assert!(bad.validate().unwrap_err().contains("r1"));
        let thick = FacetLens {
            thickness: 500.0,
            ..FacetLens::DROSOPHILA
        };
        assert!(thick.validate().unwrap_err().contains("does not focus"));
        let index = FacetLens {
            cone_ior: f64::NAN,
            ..FacetLens::DROSOPHILA
        };
        assert!(index.validate().unwrap_err().contains("cone index"));
    }

    #[test]
    fn the_bees_radii_give_its_measured_focal_length() {
        let l = FacetLens::APIS;
        assert!(
            (l.focal_length() - 66.0).abs() < 0.1,
            "{}",
            l.focal_length()
        );
        assert!((l.pupil_radius().to_degrees() - 0.87).abs() < 0.01);
    }
}
