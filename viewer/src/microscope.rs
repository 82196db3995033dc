//! The viewer as a microscope: a focusing camera (focus below the cornea, numerical aperture), the
//! rhabdom's pattern and the light, as the panel sets them and every drawing applies them. Focused
//! down toward the eye's centre of curvature with fly rhabdoms lit from inside, the deep
//! pseudopupil appears.

use placement::LensLayout;
use renderer::optics::{Light, RhabdomPattern};
use renderer::{Camera, Optics, ThinLens};

/// The focusing camera's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microscope {
    /// Whether the camera focuses (a thin lens) rather than a pinhole.
    ///
    /// Default value: `false`.
    pub focusing: bool,
    /// Focus this far below the cornea at the view's centre, in the layout's units.
    ///
    /// Default value: `0` (on the cornea).
    pub depth: f64,
    /// Numerical aperture.
    ///
    /// Default value: [`ThinLens::DEFAULT_NA`].
    pub na: f64,
}

impl Microscope {
    pub const DEFAULT: Microscope = Microscope {
        focusing: false,
        depth: 0.0,
        na: ThinLens::DEFAULT_NA,
    };

    /// `camera` with this microscope's lens over `layout` (a pinhole where it does not focus, or
    /// where the view's centre is off the eye).
    pub fn apply(&self, camera: Camera, layout: &LensLayout) -> Camera {
        let lens = self
            .focusing
            .then(|| camera.cornea_distance(layout))
            .flatten()
            .map(|cornea| ThinLens::from_na(cornea + self.depth, self.na));
        camera.with_thin_lens(lens)
    }
}

/// `optics` in `light`, keeping everything but the colours: ortho light puts back the default
/// colours that antidromic light replaced.
pub fn lit(optics: &Optics, light: Light) -> Optics {
    let colours = light.apply(Optics::DEFAULT);
    Optics {
        pigment: colours.pigment,
        rhabdom_color: colours.rhabdom_color,
        environment: colours.environment,
        background: colours.background,
        ..optics.clone()
    }
}

/// The panel's microscope section: focusing, depth (up to `deepest`, in layout units) and NA, the
/// rhabdom pattern and the light (the colours follow the light).
pub fn panel(
    ui: &mut egui::Ui,
    m: &mut Microscope,
    optics: &mut Optics,
    light: &mut Light,
    spp: &mut u32,
    deepest: f64,
) {
    ui.label("microscope");
    if ui.checkbox(&mut m.focusing, "focusing camera").changed() && m.focusing {
        // One sample a pixel is the pinhole ray: the aperture needs many.
        *spp = (*spp).max(16);
    }
    if m.focusing {
        ui.add(egui::Slider::new(&mut m.depth, 0.0..=deepest).text("focus below the cornea"));
        ui.add(
            egui::Slider::new(&mut m.na, 0.005..=0.6)
                .logarithmic(true)
                .text("numerical aperture"),
        );
    }
    ui.horizontal(|ui| {
        ui.label("rhabdom");
        for p in RhabdomPattern::ALL {
            ui.selectable_value(&mut optics.rhabdom_pattern, p, p.name());
        }
    });
    ui.horizontal(|ui| {
        ui.label("light");
        for l in Light::ALL {
            if ui.selectable_value(light, l, l.name()).changed() {
                *optics = lit(optics, l);
            }
        }
    });
    if m.focusing && optics.rhabdom_pattern == RhabdomPattern::Fly && *light == Light::Antidromic {
        ui.label(
            "focus down toward the eye's centre of curvature: the deep pseudopupil forms there",
        );
    }
}

/// The deepest focus the panel offers: twice the eye's extent from the lenses' centroid (past the
/// centre of curvature of any eye that is not flatter than a hemisphere).
pub fn deepest_focus(layout: &LensLayout) -> f64 {
    let n = layout.lenses().len().max(1) as f64;
    let centroid = (0..layout.lenses().len())
        .map(|i| layout.world_center(i))
        .sum::<glam::DVec3>()
        / n;
    let extent = (0..layout.lenses().len())
        .map(|i| layout.world_center(i).distance(centroid))
        .fold(0.0, f64::max);
    2.0 * extent.max(f64::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_microscope_focuses_below_the_cornea_and_the_light_sets_only_colours() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/default.lens");
        let layout = LensLayout::read(std::path::Path::new(path)).unwrap();
        let camera = Camera::toward(glam::DVec3::ZERO, glam::DVec3::Z, 5.0, 20.0);
        assert_eq!(Microscope::DEFAULT.apply(camera, &layout).thin_lens, None);
        let m = Microscope {
            focusing: true,
            depth: 1.0,
            na: 0.2,
        };
        let lens = m.apply(camera, &layout).thin_lens.unwrap();
        let cornea = camera.cornea_distance(&layout).unwrap();
        assert!(
            (cornea - 3.975).abs() < 0.01,
            "the apex lens's top: {cornea}"
        );
        assert!((lens.focus - (cornea + 1.0)).abs() < 1e-12 && (lens.na() - 0.2).abs() < 1e-12);
        // Off the eye: a pinhole.
        let away = Camera::toward(glam::DVec3::new(5.0, 0.0, 0.0), glam::DVec3::Z, 5.0, 20.0);
        assert_eq!(m.apply(away, &layout).thin_lens, None);
        let optics = Optics::DEFAULT.with_ior(1.6);
        let inside = lit(&optics, Light::Antidromic);
        assert_eq!(inside.ior, 1.6);
        assert_eq!(inside.rhabdom_color, renderer::optics::ANTIDROMIC_RHABDOM);
        assert_eq!(lit(&inside, Light::Ortho), optics);
    }
}
