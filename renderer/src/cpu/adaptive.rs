//! Sampling to a target error (`render --target-error`, the exact preset's default): each pixel is
//! two independent estimators, and samples go where they differ, until the image's estimated error
//! is at most the target.
//!
//! Why two halves: each half of a pixel's samples follows its own randomly shifted Halton sequence
//! (`sampling::shifted_halton`) and its own random Fresnel choices, so the halves A and B are
//! independent unbiased estimates of the pixel. Their mean M has variance σ²/2 and so has
//! (A − B)/2: |A − B|/2 is distributed as M's error |M − μ| (for normal errors, the same
//! half-normal), and its mean over the eye estimates the image's mean absolute error without a
//! reference. Deterministic Halton halves are not independent (the second half fills the first's
//! gaps), and overestimated the error about twice.
//!
//! Where samples go: a pixel's error falls as s_p / √n_p, with s_p its error at one sample (its
//! estimate times √n_p, smoothed over its 3 × 3 neighbourhood: one pixel's |A − B| can be small by
//! chance where its neighbours' are not). For a total of samples the mean error is least with n_p
//! proportional to s_p^(2/3) (the Lagrange condition of Σ s_p / √n_p at fixed Σ n_p); each round
//! sets the counts so that the predicted mean error is under the target, growing no pixel more than
//! fourfold before the next estimate. Noisy pixels (lens outlines, the pupil's edge, rhabdom
//! rims, the random Fresnel branches) take the samples; quiet ones stop early.

use super::rng::Rng;
use super::trace::Tracer;
use super::Pixel;
use crate::camera::PixelRays;
use crate::color::linear_luminance;
use crate::frame::{Convergence, NO_LENS};
use crate::sampling::shifted_halton;
use glam::DVec3;
use rayon::prelude::*;

/// A refinement round aims this far under the target, so that the estimate's noise does not leave
/// it a hair above and cost a round more.
const AIM: f64 = 0.8;

/// Most a pixel's samples grow in one round.
const GROWTH: u32 = 4;

/// Key separating a half's shift from its samples' random streams.
const SHIFT_KEY: u64 = 0x0053_4849_4654;

/// One pixel's two estimators.
#[derive(Clone)]
struct Estimate {
    /// Linear colour summed over each half's samples.
    sum: [DVec3; 2],
    /// Samples in each half.
    n: u32,
    on_eye: bool,
    tests: u32,
}

impl Estimate {
    fn half(&self, h: usize) -> DVec3 {
        self.sum[h] / self.n.max(1) as f64
    }

    /// |A − B| / 2 in linear luminance: the estimate of this pixel's error.
    fn error(&self) -> f64 {
        let lum = |c: DVec3| linear_luminance([c.x as f32, c.y as f32, c.z as f32]);
        0.5 * (lum(self.half(0)) - lum(self.half(1))).abs()
    }
}

/// Samples one pixel's halves up to `to` samples each.
fn extend(tracer: &Tracer, rays: &PixelRays, x: u32, y: u32, e: &mut Estimate, to: u32) {
    let background = DVec3::from(tracer.optics.background.map(f64::from));
    for h in 0..2 {
        let mut shift = Rng::new(&[x as u64, y as u64, h, SHIFT_KEY]);
        let shift = [0; 4].map(|_| shift.next_f64());
        for k in e.n..to {
            let ((ox, oy), aperture) = shifted_halton(k, shift);
            let (origin, dir) = rays.through(x as f64 + ox, y as f64 + oy, aperture);
            let s = tracer.camera(origin, dir, Rng::new(&[x as u64, y as u64, h, k as u64]));
            e.sum[h as usize] += if s.on_eye { s.color } else { background };
            e.on_eye |= s.on_eye;
            e.tests += s.tests;
        }
    }
    e.n = e.n.max(to);
}

/// Renders every pixel to `target` (see the module docs); the pixels in row order and where the
/// sampling stopped. `tracer.quality.spp` is the first round's samples a pixel, `max_spp` the most.
pub(super) fn render(
    tracer: &Tracer,
    rays: &PixelRays,
    target: f64,
    width: u32,
    height: u32,
) -> (Vec<Pixel>, Convergence) {
    let quality = tracer.quality;
    let (w, h) = (width as usize, height as usize);
    let first_half = (quality.spp / 2).max(1);
    let most_half = (quality.max_spp / 2).max(first_half);
    let empty = Estimate {
        sum: [DVec3::ZERO; 2],
        n: 0,
        on_eye: false,
        tests: 0,
    };
    let mut estimates = vec![empty; w * h];
    let mut todo: Vec<(usize, u32)> = (0..w * h).map(|p| (p, first_half)).collect();
    let mut rounds = 0;
    let (estimated_error, reached) = loop {
        rounds += 1;
        let mut picked: Vec<(usize, Estimate)> = todo
            .par_iter()
            .map(|&(p, to)| {
                let mut e = estimates[p].clone();
                extend(tracer, rays, (p % w) as u32, (p / w) as u32, &mut e, to);
                (p, e)
            })
            .collect();
        for (p, e) in picked.drain(..) {
            estimates[p] = e;
        }
        let errors: Vec<f64> = estimates.iter().map(Estimate::error).collect();
        let eye: Vec<usize> = (0..w * h).filter(|&p| estimates[p].on_eye).collect();
        if eye.is_empty() {
            break (0.0, true);
        }
        let mean = eye.iter().map(|&p| errors[p]).sum::<f64>() / eye.len() as f64;
        if mean <= target {
            break (mean, true);
        }
        // Each pixel's error at one sample a half: its estimate times √n (error falls as 1/√n),
        // averaged over its 3 x 3 neighbourhood on the eye.
        let scale: Vec<f64> = (0..w * h)
            .map(|p| errors[p] * (estimates[p].n as f64).sqrt())
            .collect();
        let smoothed = |p: usize| {
            let (x, y) = (p % w, p / w);
            let (mut sum, mut count) = (0.0, 0);
            for qy in y.saturating_sub(1)..(y + 2).min(h) {
                for qx in x.saturating_sub(1)..(x + 2).min(w) {
                    let q = qy * w + qx;
                    if estimates[q].on_eye {
                        sum += scale[q];
                        count += 1;
                    }
                }
            }
            sum / count as f64
        };
        let scales: Vec<(usize, f64)> = eye.iter().map(|&p| (p, smoothed(p))).collect();
        // The counts n_p = λ s_p^(2/3) minimise the summed error Σ s_p / √n_p for their total;
        // λ is chosen so that the predicted mean is AIM times the target.
        let sum: f64 = scales.iter().map(|&(_, s)| s.powf(2.0 / 3.0)).sum();
        let lambda = (sum / (AIM * target * eye.len() as f64)).powi(2);
        todo.clear();
        for &(p, s) in &scales {
            let n = estimates[p].n;
            let wanted = (lambda * s.powf(2.0 / 3.0)).ceil().min(f64::from(u32::MAX)) as u32;
            // At most four times as many a round: the next round's estimate checks the step.
            let to = wanted.min(GROWTH * n).min(most_half);
            if to > n {
                todo.push((p, to));
            }
        }
        if todo.is_empty() {
            break (mean, false);
        }
    };
    let eye: Vec<&Estimate> = estimates.iter().filter(|e| e.on_eye).collect();
    let convergence = Convergence {
        target_error: target,
        estimated_error,
        mean_spp: eye.iter().map(|e| 2.0 * e.n as f64).sum::<f64>() / eye.len().max(1) as f64,
        max_spp: 2 * estimates.iter().map(|e| e.n).max().unwrap_or(0),
        rounds,
        reached,
    };
    // Each pixel's first lens is its centre's pinhole ray's, as on the GPU.
    let pixels = estimates
        .into_par_iter()
        .enumerate()
        .map(|(p, e)| {
            let (x, y) = ((p % w) as f64 + 0.5, (p / w) as f64 + 0.5);
            let (origin, dir) = rays.through(x, y, (0.0, 0.0));
            Pixel {
                color: 0.5 * (e.half(0) + e.half(1)),
                first: tracer.first_lens(origin, dir).unwrap_or(NO_LENS),
                tests: e.tests,
            }
        })
        .collect();
    (pixels, convergence)
}
