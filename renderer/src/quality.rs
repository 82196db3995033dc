//! How much of the optical model a render computes: the speed–accuracy knobs, and the presets that
//! set them together (`render --preset`). Each knob can also be set on its own.

/// Where a frame is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The WGSL fragment shader (real time).
    #[default]
    Gpu,
    /// The exact reference tracer in f64 on the CPU (the ground truth).
    Cpu,
}

/// Named sets of knobs, from the fastest image that still shows the pseudopupil to the exact one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Preset {
    /// First sphere only, its own rhabdom on its local pigment plane, no Fresnel, one sample.
    Fast,
    /// Neighbouring spheres up to 4 events, neighbouring rhabdoms, Fresnel with the first lens's
    /// reflections seeing the environment (tracing the internal one measured the same error for
    /// twice the cost of a sample); 4 samples in pixels on a lens outline, one elsewhere (one
    /// sample a pixel measured 0.054 against the converged exact tracer with lenses 6 pixels
    /// across and 0.044 at 12, over the 0.04 budget; README, "The trade against lens size").
    #[default]
    Balanced,
    /// As balanced with up to 8 events, every reflection at every lens the camera ray enters
    /// traced (at its surface, once inside and twice or more inside), one of them a sample chosen
    /// by weight, 16 samples a pixel (against the converged exact tracer 8 samples measured
    /// 0.0223 on the accuracy test's hemisphere, over the 0.02 budget; 16 measure 0.0199; with
    /// lenses 24 pixels across, the light reflected twice inside untraced measured 0.0259, traced
    /// 0.0198, and with the second lens's internal reflection traced too 0.0169; with lenses 4
    /// pixels across, tracing the later lenses' reflections too took the limb from 0.025 too
    /// bright to 0.004 and the whole eye from 0.0158 to 0.0139, for the same frame).
    High,
    /// The CPU reference tracer: Fresnel branches to depth 256 (split while a path carries much
    /// light, chosen at random below), samples spent until the estimated error is at most
    /// [`DEFAULT_TARGET_ERROR`].
    Exact,
}

impl Preset {
    pub const ALL: [Preset; 4] = [Preset::Fast, Preset::Balanced, Preset::High, Preset::Exact];

    pub fn name(self) -> &'static str {
        match self {
            Preset::Fast => "fast",
            Preset::Balanced => "balanced",
            Preset::High => "high",
            Preset::Exact => "exact",
        }
    }

    pub fn from_name(name: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.name() == name)
    }

    pub fn quality(self) -> Quality {
        let q = Quality::DEFAULT;
        match self {
            Preset::Fast => {
                let mut q = q.with_max_events(1).with_fresnel(false);
                q.neighbour_rhabdoms = false;
                q.traced_reflections = 0;
                q
            }
            Preset::Balanced => {
                let mut q = q.with_spp(4).with_outline_samples(true);
                q.traced_reflections = 0;
                q
            }
            Preset::High => {
                let mut q = q.with_max_events(8).with_spp(16);
                q.traced_reflections = 5;
                q.sampled_reflections = true;
                q
            }
            Preset::Exact => q
                .with_backend(Backend::Cpu)
                .with_spp(16)
                .with_target_error(Some(DEFAULT_TARGET_ERROR)),
        }
    }
}

/// The exact preset's target: the mean absolute error of linear luminance over the eye that the
/// CPU tracer samples down to. A quarter of `high`'s budget (0.02), so that the reference's own
/// error is small against every preset it measures.
///
/// Default value for [`Preset::Exact`]: `0.004`.
pub const DEFAULT_TARGET_ERROR: f64 = 0.004;

/// The speed–accuracy knobs of one render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quality {
    /// Default value: [`Backend::Gpu`].
    pub backend: Backend,
    /// GPU: most sphere entries a ray may make (1 = the first sphere only; more follows it into
    /// neighbouring lenses).
    ///
    /// Default value: `4`.
    pub max_events: u32,
    /// Camera samples per pixel (stratified, sample 0 at the pixel centre; see `sampling`). With
    /// a [`Quality::target_error`], the CPU tracer's first round instead.
    ///
    /// Default value: `1`.
    pub spp: u32,
    /// CPU: sample each pixel until the image's estimated error is at most this (mean absolute
    /// error of linear luminance over the eye, estimated from two independent half images; see
    /// `cpu::adaptive`), instead of a fixed [`Quality::spp`]; `None` for the fixed count.
    ///
    /// Default value: `None` ([`Preset::Exact`]: [`DEFAULT_TARGET_ERROR`]).
    pub target_error: Option<f64>,
    /// CPU, with a target error: most samples any pixel takes.
    ///
    /// Default value: `1024`.
    pub max_spp: u32,
    /// Whether Fresnel reflection at each interface is modelled (the GPU mixes in the environment
    /// seen in the reflection; the CPU traces the reflected ray).
    ///
    /// Default value: `true`.
    pub fresnel: bool,
    /// GPU: a ray that lands on its lens's pigment plane more than half a lens spacing from the
    /// axis is checked against the rhabdoms of the lenses around the landing point (light crossing
    /// into a neighbour's ommatidium, which the CPU tracer always models); where no lens lies
    /// around the landing point, the ray has left the eye and sees the environment.
    ///
    /// Default value: `true`.
    pub neighbour_rhabdoms: bool,
    /// GPU: how many of the reflections along a camera path are traced on as second paths
    /// through the hash (looking for neighbouring lenses within two spacings): 1 traces the light
    /// reflected back inside the first lens at its exit, 2 also the reflection at its surface
    /// (about 4% each at normal incidence, much more near grazing), 3 also the light reflected
    /// inside it twice or more, from where it first leaves (near grazing entry most of what
    /// entered: every inner wall meets the ray close to the critical angle), 4 also the light
    /// reflected back inside the second lens the ray enters, 5 (with
    /// [`Quality::sampled_reflections`] only; without, 5 traces what 4 does, since every one as
    /// its own path would be three paths a lens) all three at every lens the camera ray enters.
    /// An untraced reflection at the first lens (at its surface, or back inside it at its exit)
    /// is taken to see the environment (for the internal one `balanced` measured the same error
    /// as tracing it, at half the cost of a sample); one inside a later lens is lost, which
    /// darkens the eye by a few percent against the exact tracer (most where each lens sees the
    /// eye curve: 0.013 of luminance on average with 133 lenses on a hemisphere, at 3 against 4).
    /// At the lenses after the first, an untraced surface reflection sees the environment, which
    /// brightens the limb, where the camera ray crosses lens after lens (with 20,000 lenses on
    /// the hemisphere at 512², `high`'s limb, [`crate::limb_error`], measured 0.025 too bright at
    /// 4 against 0.004 at 5), and the light reflected inside twice or more lands on that lens's own
    /// pigment plane.
    /// Needs `fresnel`. (Facet lenses follow their surface reflection into the neighbouring facet
    /// lens whenever `fresnel` is on.)
    ///
    /// Default value: `1` ([`Preset::High`]: `5`).
    pub traced_reflections: u32,
    /// GPU: each camera sample follows one of its [`Quality::traced_reflections`], chosen at
    /// random with probability in proportion to its weight and carrying all their weight, instead
    /// of every one (the one-sample estimator of their sum: unbiased, the mean over a pixel's
    /// samples is every reflection traced). The choice is made as the camera path goes, each
    /// reflection kept over the one before with probability its weight over the total so far
    /// (weighted reservoir sampling of one), so a path may offer a reflection at every lens it
    /// enters for the cost of one second path. The choices are stratified over a pixel's samples
    /// (a radical inverse in base 7 under a shift hashed from the pixel), so the same pixel and
    /// sample always choose the same branch. A sample then traces two paths, not five.
    ///
    /// Default value: `false` ([`Preset::High`]: `true`).
    pub sampled_reflections: bool,
    /// CPU: most interface events along one path before it is cut off.
    ///
    /// Deep enough to be converged: light crossing lens after lens near the rim, or running in the
    /// gap between the lenses and the pigment, takes many events. On the default eye's 6-pixel
    /// view (README, "Speed against accuracy") a cut at 16 lost 4.7% of the light (0.0136 mean
    /// error against depth 512), at 32 1.5% (0.0046), at 64 0.4% (0.0013), at 128 0.0002; so few
    /// paths go on that 256 costs what 128 does, 1.8 times depth 16.
    ///
    /// Default value: `256`.
    pub path_depth: u32,
    /// CPU: a branch whose weight falls below this is cut off.
    ///
    /// Default value: `1e-4`.
    pub min_weight: f64,
    /// CPU: a path carrying at least this fraction of its sample's light follows both branches of
    /// a Fresnel event; below it, one branch is chosen at random by its Fresnel weight (unbiased:
    /// the mean over samples is the split image). 0 splits at every event (a Whitted tree, no
    /// noise but exponential cost), above 1 never (one path a sample, as a path tracer). The
    /// default splits the camera ray's first events, where nearly all the light is, and follows
    /// the weak branches beyond as single paths.
    ///
    /// Default value: `0.1`.
    pub split_weight: f64,
    /// GPU: skip the stages a scene does not need (see the crate docs, "Model only what a scene
    /// requires").
    ///
    /// Default value: `true`.
    pub shortcuts: bool,
    /// GPU, with shortcuts: no supersampling in pixels whose first lens spans more than this many
    /// pixels across (its edges are then a small part of the image).
    ///
    /// Default value: `24`.
    pub facet_pixels: f32,
    /// GPU: take the samples past the first only in pixels on a lens outline (where the facet
    /// pass met another lens, or none, at one of the pixel's four neighbours), one sample
    /// elsewhere. The outlines alias most; inside a lens the rhabdom's edge and the Fresnel rim
    /// still alias, so `high` samples everywhere (outlines only: 0.0265 against 0.0187 with
    /// lenses 12 pixels across).
    ///
    /// Default value: `false` ([`Preset::Balanced`]: `true`).
    pub outline_samples: bool,
    /// GPU: the facet pass finds the first lens of every camera sample, not only the pixel
    /// centre's, drawing every lens once more for each sample's position (one layer of its target
    /// a sample), where that can answer: a pinhole camera, spheres, every pixel sampled alike (see
    /// [`Stages::facet_layers`]). Off, the samples off the pixel centre walk the baked hash (a 3D
    /// DDA over its cells) to their first lens, as before. The first lens is the same either way
    /// (the rasteriser tests each lens's outline and pigment disk at the sample's ray); `high` on
    /// 20,000 lenses at 512² measured 3.3–3.8 s a frame against 4.6–4.8 s walking.
    ///
    /// Default value: `true`.
    pub sample_facets: bool,
}

impl Quality {
    pub const DEFAULT: Quality = Quality {
        backend: Backend::Gpu,
        max_events: 4,
        spp: 1,
        fresnel: true,
        neighbour_rhabdoms: true,
        traced_reflections: 1,
        sampled_reflections: false,
        target_error: None,
        max_spp: 1024,
        path_depth: 256,
        min_weight: 1e-4,
        split_weight: 0.1,
        shortcuts: true,
        facet_pixels: 24.0,
        outline_samples: false,
        sample_facets: true,
    };

    pub fn with_backend(mut self, backend: Backend) -> Self {
        self.backend = backend;
        self
    }
    pub fn with_max_events(mut self, max_events: u32) -> Self {
        self.max_events = max_events;
        self
    }
    /// A fixed count of samples a pixel (it clears [`Quality::target_error`]).
    pub fn with_spp(mut self, spp: u32) -> Self {
        self.spp = spp;
        self.target_error = None;
        self
    }
    pub fn with_target_error(mut self, target_error: Option<f64>) -> Self {
        self.target_error = target_error;
        self
    }
    pub fn with_split_weight(mut self, split_weight: f64) -> Self {
        self.split_weight = split_weight;
        self
    }
    pub fn with_fresnel(mut self, fresnel: bool) -> Self {
        self.fresnel = fresnel;
        self
    }
    pub fn with_path_depth(mut self, path_depth: u32) -> Self {
        self.path_depth = path_depth;
        self
    }
    pub fn with_shortcuts(mut self, shortcuts: bool) -> Self {
        self.shortcuts = shortcuts;
        self
    }
    pub fn with_outline_samples(mut self, outline_samples: bool) -> Self {
        self.outline_samples = outline_samples;
        self
    }
}

impl Default for Quality {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The knobs of a [`Quality`] (and the optics) that decide which stages of a shader run, compiled
/// into its pipeline as override constants rather than read from uniforms: each set of stages
/// compiles only its own code. A SIMD rasteriser (llvmpipe) runs both sides of every branch its
/// lanes may disagree on, so a stage left in the shader costs its time even where no pixel takes
/// it; on llvmpipe this halves the `fast` preset's frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Stages {
    pub max_events: u32,
    pub fresnel: bool,
    pub spp: u32,
    pub outline_samples: bool,
    pub shortcuts: bool,
    /// Whether reflections are looked up: not, with shortcuts, when the environment is black.
    pub reflections: bool,
    pub neighbour_rhabdoms: bool,
    /// 0 without Fresnel; at most 5 with sampled reflections, else 4.
    pub traced_reflections: u32,
    /// Whether a sample follows one traced reflection, chosen by weight.
    pub sampled_reflections: bool,
    /// Whether the camera is a thin lens: its samples start across the aperture.
    pub aperture: bool,
    /// [`crate::optics::RhabdomPattern::code`].
    pub rhabdom_pattern: u32,
    /// Whether each lens is a facet lens ([`crate::LensModel::Facet`]).
    pub facet_lens: bool,
    /// How many of each pixel's samples take their first lens from the facet pass, which draws
    /// one layer of its target a sample, at the sample's position ([`Stages::fitted`]); the rest
    /// walk the hash. With [`Quality::sample_facets`], a pinhole camera and spheres sampled
    /// everywhere, every sample (as far as [`FACET_LAYER_BYTES`] allows); otherwise the pixel
    /// centre's only: a thin lens's samples
    /// start across its aperture, a facet lens's samples look among the centre's facet's
    /// neighbours, and with outline samples too few pixels walk for the layers to pay (`balanced`
    /// on 20,000 lenses at 512², 642 ms a frame with its four layers against 589 ms without; each
    /// layer draws every lens again).
    pub facet_layers: u32,
    /// Whether the environment is a map ([`crate::Optics::environment_map`]); without one, its
    /// lookups are the uniform colour, with no direction to turn into map coordinates (an
    /// `atan2`, an `acos` and a texture sample, several times a sample).
    pub environment_map: bool,
}

/// The most memory the facet pass's layers may take (4 bytes a pixel a layer); past it the later
/// samples walk the hash. 256 MiB holds 16 layers at 2048 × 2048 and 32 at 1920 × 1080.
///
/// Default value: `256 << 20`.
pub const FACET_LAYER_BYTES: u64 = 256 << 20;

impl Stages {
    pub fn of(quality: &Quality, optics: &crate::Optics, camera: &crate::Camera) -> Stages {
        let black = optics.environment == [0.0; 3];
        let aperture = camera.thin_lens.is_some();
        let facet_lens = optics.lens.facet().is_some();
        let spp = quality.spp.max(1);
        let layered = quality.sample_facets && !aperture && !facet_lens && !quality.outline_samples;
        Stages {
            max_events: quality.max_events.max(1),
            fresnel: quality.fresnel,
            spp,
            outline_samples: quality.outline_samples,
            shortcuts: quality.shortcuts,
            reflections: quality.fresnel && !(quality.shortcuts && black),
            neighbour_rhabdoms: quality.neighbour_rhabdoms,
            traced_reflections: match (quality.fresnel, quality.sampled_reflections) {
                (false, _) => 0,
                (true, true) => quality.traced_reflections.min(5),
                (true, false) => quality.traced_reflections.min(4),
            },
            sampled_reflections: quality.sampled_reflections,
            aperture,
            rhabdom_pattern: optics.rhabdom_pattern.code(),
            facet_lens,
            facet_layers: if layered { spp } else { 1 },
            environment_map: optics.environment_map.is_some(),
        }
    }

    /// The stages for `width × height` images on a GPU whose texture arrays hold at most
    /// `max_layers` layers: as many facet layers as those and [`FACET_LAYER_BYTES`] allow (never
    /// more than the stages had).
    pub fn fitted(self, max_layers: u32, width: u32, height: u32) -> Stages {
        let affordable = FACET_LAYER_BYTES / (4 * width.max(1) as u64 * height.max(1) as u64);
        Stages {
            facet_layers: self
                .facet_layers
                .min(max_layers)
                .min(affordable.min(u32::MAX as u64) as u32)
                .max(1),
            ..self
        }
    }

    /// The shaders' override constants (declared in `common.wgsl`).
    pub fn constants(&self) -> [(&'static str, f64); 14] {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        [
            ("MAX_EVENTS", self.max_events as f64),
            ("FRESNEL", flag(self.fresnel)),
            ("SPP", self.spp as f64),
            ("OUTLINE_SAMPLES", flag(self.outline_samples)),
            ("SHORTCUTS", flag(self.shortcuts)),
            ("REFLECTIONS", flag(self.reflections)),
            ("NEIGHBOUR_RHABDOMS", flag(self.neighbour_rhabdoms)),
            ("TRACED_REFLECTIONS", self.traced_reflections as f64),
            ("SAMPLED_REFLECTIONS", flag(self.sampled_reflections)),
            ("APERTURE", flag(self.aperture)),
            ("RHABDOM_PATTERN", self.rhabdom_pattern as f64),
            ("FACET_LENS", flag(self.facet_lens)),
            ("FACET_LAYERS", self.facet_layers as f64),
            ("ENVIRONMENT_MAP", flag(self.environment_map)),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_gets_a_facet_layer_where_the_facet_pass_can_answer_and_memory_allows() {
        let camera = crate::Camera::toward(glam::DVec3::ZERO, glam::DVec3::Z, 3.0, 30.0);
        let optics = crate::Optics::DEFAULT;
        let layers = |quality: &Quality, camera: &crate::Camera| {
            Stages::of(quality, &optics, camera).facet_layers
        };
        let high = Preset::High.quality();
        assert_eq!(layers(&high, &camera), 16);
        assert_eq!(
            layers(&Preset::Balanced.quality(), &camera),
            1,
            "outline samples walk"
        );
        let walking = Quality {
            sample_facets: false,
            ..high
        };
        assert_eq!(layers(&walking, &camera), 1);
        let focusing = crate::Camera {
            thin_lens: Some(crate::ThinLens::from_na(3.0, crate::ThinLens::DEFAULT_NA)),
            ..camera
        };
        assert_eq!(
            layers(&high, &focusing),
            1,
            "a thin lens's samples start off the pinhole"
        );
        // Capped by the GPU's array layers and by FACET_LAYER_BYTES, never below one.
        let stages = Stages::of(&high, &optics, &camera);
        assert_eq!(stages.fitted(4, 512, 512).facet_layers, 4);
        let pixels = FACET_LAYER_BYTES / 4 / 5;
        assert_eq!(stages.fitted(256, pixels as u32, 1).facet_layers, 5);
        assert_eq!(stages.fitted(256, 1 << 15, 1 << 15).facet_layers, 1);
    }
}
