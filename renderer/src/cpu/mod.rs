//! The exact reference tracer (`render --backend cpu`): the same optical model, camera and outputs
//! as the GPU path, traced in f64 on the CPU without the GPU's shortcuts. It is the ground truth
//! that every GPU preset's error is measured against.
//!
//! Where it is more exact than the GPU path:
//! - every lens sits in an obvhs BVH (spheres by their boxes, intersected exactly), so no lens is
//!   missed however large or small it is against the hash cells;
//! - overlapping spheres are one glass body: a ray crossing from one into another is not refracted;
//! - the pigment layer is a surface (the envelope offset inward by `D` lens radii, as triangles in
//!   a second BVH), not one plane per lens, and rays through the gaps between lenses meet it too;
//! - Fresnel reflection and transmission are both followed at every interface, to
//!   [`Quality::path_depth`] events: split while a path carries at least
//!   [`Quality::split_weight`] of its sample's light, one branch chosen at random below that;
//! - a fixed [`Quality::spp`] traces every sample with the GPU's stratified pattern (and, with a
//!   thin lens, the GPU's aperture samples); a [`Quality::target_error`] samples each pixel until
//!   the image's estimated error is that small (`adaptive`).

mod adaptive;
mod bvh;
mod rng;
mod scene;
mod trace;

use crate::camera::{Camera, PixelRays};
use crate::color::{decode_srgb, encode_srgb};
use crate::frame::{Frame, NO_LENS};
use crate::optics::Optics;
use crate::quality::Quality;
use glam::DVec3;
use placement::LensLayout;
use rayon::prelude::*;
use rng::Rng;
use scene::Scene;

/// The reference tracer's scene for one layout and optics; build once, render many views.
pub struct CpuRenderer {
    scene: std::sync::Arc<Scene>,
    optics: Optics,
}

/// The environment seen along `dir`: the colour, times the equirectangular map (z up) sampled
/// bilinearly as the GPU samples it (u repeats, v clamps, texels decoded from sRGB first).
pub(crate) fn environment(optics: &Optics, dir: DVec3) -> DVec3 {
    let tint = DVec3::from(optics.environment.map(f64::from));
    let Some(map) = &optics.environment_map else {
        return tint;
    };
    let d = dir.normalize();
    let u = d.y.atan2(d.x) / std::f64::consts::TAU + 0.5;
    let v = d.z.clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
    let (w, h) = (map.width() as i64, map.height() as i64);
    let (x, y) = (u * w as f64 - 0.5, v * h as f64 - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |tx: i64, ty: i64| {
        let p = map.get_pixel(tx.rem_euclid(w) as u32, ty.clamp(0, h - 1) as u32);
        DVec3::new(decode_srgb(p[0]), decode_srgb(p[1]), decode_srgb(p[2]))
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let top = texel(x0, y0).lerp(texel(x0 + 1, y0), fx);
    let bottom = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), fx);
    tint * top.lerp(bottom, fy)
}

impl CpuRenderer {
    pub fn new(layout: &LensLayout, optics: &Optics) -> CpuRenderer {
        CpuRenderer {
            scene: std::sync::Arc::new(Scene::new(layout, optics)),
            optics: optics.clone(),
        }
    }

    /// The same scene with the rhabdoms coloured as the pigment ([`Optics::without_rhabdoms`]):
    /// only a colour changes, so the scene is shared, not built again.
    pub fn without_rhabdoms(&self) -> CpuRenderer {
        CpuRenderer {
            scene: self.scene.clone(),
            optics: self.optics.without_rhabdoms(),
        }
    }

    /// Renders from `camera` (world coordinates; `origin` is the layout's) into a frame whose
    /// `gpu_seconds` is the wall time of the trace: a fixed [`Quality::spp`], or with a
    /// [`Quality::target_error`] until the estimated error is that small (the frame's
    /// `convergence` says where it stopped).
    pub fn render(
        &self,
        origin: DVec3,
        camera: &Camera,
        quality: &Quality,
        width: u32,
        height: u32,
    ) -> Frame {
        let start = std::time::Instant::now();
        let rays = camera.pixel_rays(origin, width, height);
        let (pixels, convergence) = match quality.target_error {
            Some(target) => {
                let (pixels, convergence) =
                    adaptive::render(&self.tracer(quality), &rays, target, width, height);
                (pixels, Some(convergence))
            }
            None => {
                let rows: Vec<Vec<Pixel>> = (0..height)
                    .into_par_iter()
                    .map(|y| {
                        (0..width)
                            .map(|x| self.pixel(&rays, quality, x, y))
                            .collect()
                    })
                    .collect();
                (rows.into_iter().flatten().collect(), None)
            }
        };
        let mut frame = Frame {
            width,
            height,
            rgba: Vec::with_capacity(4 * pixels.len()),
            lens_ids: Vec::with_capacity(pixels.len()),
            facets: Vec::new(),
            tests: Vec::with_capacity(pixels.len()),
            walk_tests: Vec::new(),
            disk_tests: vec![0; pixels.len()],
            non_finite_pixels: 0,
            loop_limited_pixels: 0,
            timestamps: false,
            gpu_seconds: 0.0,
            passes: None,
            readback_seconds: 0.0,
            convergence,
        };
        for p in pixels {
            let c = p.color;
            frame
                .rgba
                .extend([encode_srgb(c.x), encode_srgb(c.y), encode_srgb(c.z), 255]);
            frame.lens_ids.push(p.first);
            frame.tests.push(p.tests);
            frame.non_finite_pixels += !c.is_finite() as usize;
        }
        // The reference tracer has no hash walk: every test counts as walking.
        frame.walk_tests = frame.tests.clone();
        frame.facets = frame.lens_ids.clone();
        frame.gpu_seconds = start.elapsed().as_secs_f64();
        frame
    }

    fn tracer<'a>(&'a self, quality: &'a Quality) -> trace::Tracer<'a> {
        trace::Tracer {
            scene: &self.scene,
            optics: &self.optics,
            quality,
        }
    }

    /// One pixel at a fixed count: every sample of `quality.spp` averaged (samples off the eye
    /// see the background).
    fn pixel(&self, rays: &PixelRays, quality: &Quality, x: u32, y: u32) -> Pixel {
        let tracer = self.tracer(quality);
        let background = DVec3::from(self.optics.background.map(f64::from));
        let spp = quality.spp.max(1);
        let (mut sum, mut first, mut tests) = (DVec3::ZERO, NO_LENS, 0);
        for i in 0..spp {
            let (origin, dir) = rays.sample(x, y, i, spp);
            let rng = Rng::new(&[x as u64, y as u64, i as u64]);
            let s = tracer.camera(origin, dir, rng);
            sum += if s.on_eye { s.color } else { background };
            tests += s.tests;
            if i == 0 {
                first = s.first.unwrap_or(NO_LENS);
            }
        }
        Pixel {
            color: sum / spp as f64,
            first,
            tests,
        }
    }
}

/// One traced pixel: its linear colour, the first lens its centre ray entered, the tests made.
struct Pixel {
    color: DVec3,
    first: u32,
    tests: u32,
}
