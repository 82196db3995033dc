//! A frame drawn in parts of its samples, put back together. llvmpipe ends every loop of a shader
//! invocation once the invocation has run 65,535 loop iterations in all (Mesa's
//! `LP_MAX_TGSI_LOOP_ITERATIONS`, shared by every loop of a shader), so a pixel of a few hundred
//! heavy samples (`high` at 256 samples on 20,000 lenses measured 0.045 too dark) comes out
//! incomplete; the shader says where (`LOOP_LIMIT_BIT`). Such a frame is drawn again, its
//! samples split in halves until no part runs past the limit, and the parts combined here: each
//! pixel the mean, in linear light, of its parts' means weighted by the samples each took. The
//! sample sequence is the one a single pass takes, so the image is the same up to each part's
//! 8-bit rounding (half a level at most).

use crate::color::{decode_srgb, encode_srgb};
use crate::frame::Frame;
use crate::wgsl::{tests_made, LOOP_LIMIT_BIT, NON_FINITE_BIT, SAMPLES_MASK, WALK_TESTS_MASK};
use std::ops::Range;

/// One part: the samples it took of each pixel's, its frame and its info target as read (four
/// words a pixel).
pub(crate) struct Part {
    pub samples: Range<u32>,
    pub frame: Frame,
    pub info: Vec<u32>,
}

/// The most samples any pixel of a frame takes, from its info target.
pub(crate) fn most_samples(info: &[u32]) -> u32 {
    info.chunks_exact(4)
        .map(|p| p[3] & SAMPLES_MASK)
        .max()
        .unwrap_or(0)
}

/// `samples` in two halves, the first first; `None` for a single sample.
pub(crate) fn halves(samples: Range<u32>) -> Option<[Range<u32>; 2]> {
    let mid = samples.start + (samples.end - samples.start) / 2;
    (samples.len() > 1).then_some([samples.start..mid, mid..samples.end])
}

/// The frame the parts make up (`parts` covers each pixel's samples once, the first part from
/// sample 0), taking `spent` seconds besides the parts' own (a first try drawn whole).
pub(crate) fn combine(parts: &[Part], spent: f64) -> Frame {
    let first = parts
        .iter()
        .find(|p| p.samples.start == 0)
        .expect("the parts start at sample 0");
    let pixels = first.frame.lens_ids.len();
    let mut rgba = first.frame.rgba.clone();
    let mut walk_tests = vec![0u32; pixels];
    let mut tests = vec![0u32; pixels];
    let (mut non_finite, mut limited) = (vec![false; pixels], vec![false; pixels]);
    for (i, px) in rgba.chunks_exact_mut(4).enumerate() {
        // A part that drew nothing here (every one of its samples missed the eye) left the
        // background, the mean of its samples; it says nothing of the pixel's count.
        let count = parts
            .iter()
            .map(|p| p.info[4 * i + 3] & SAMPLES_MASK)
            .max()
            .unwrap_or(0);
        let mut sum = [0.0f64; 3];
        let mut taken = 0u32;
        for p in parts {
            let n = p.samples.end.min(count).saturating_sub(p.samples.start);
            let packed = p.info[4 * i + 1];
            walk_tests[i] = walk_tests[i].saturating_add(packed & WALK_TESTS_MASK);
            tests[i] = tests[i].saturating_add(tests_made(packed));
            non_finite[i] |= packed & NON_FINITE_BIT != 0;
            limited[i] |= p.info[4 * i + 3] & LOOP_LIMIT_BIT != 0;
            if n > 0 {
                for (s, &c) in sum.iter_mut().zip(&p.frame.rgba[4 * i..4 * i + 3]) {
                    *s += n as f64 * decode_srgb(c);
                }
                taken += n;
            }
        }
        if taken > 0 {
            for (c, s) in px.iter_mut().zip(sum) {
                *c = encode_srgb(s / taken as f64);
            }
        }
    }
    let count = |flags: Vec<bool>| flags.into_iter().filter(|&f| f).count();
    Frame {
        width: first.frame.width,
        height: first.frame.height,
        rgba,
        lens_ids: first.frame.lens_ids.clone(),
        facets: first.frame.facets.clone(),
        tests,
        walk_tests,
        disk_tests: first.frame.disk_tests.clone(),
        non_finite_pixels: count(non_finite),
        loop_limited_pixels: count(limited),
        timestamps: false,
        gpu_seconds: spent + parts.iter().map(|p| p.frame.gpu_seconds).sum::<f64>(),
        passes: None,
        readback_seconds: parts.iter().map(|p| p.frame.readback_seconds).sum(),
        convergence: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::NO_LENS;

    /// A one-row frame of `colours` (sRGB codes, grey), with each pixel's sample count and flags
    /// in its info.
    fn part(samples: Range<u32>, colours: &[u8], counts: &[u32], tests: u32) -> Part {
        let n = colours.len();
        Part {
            samples,
            frame: Frame {
                width: n as u32,
                height: 1,
                rgba: colours.iter().flat_map(|&c| [c, c, c, 255]).collect(),
                lens_ids: vec![NO_LENS; n],
                facets: vec![NO_LENS; n],
                tests: vec![tests; n],
                walk_tests: vec![tests; n],
                disk_tests: vec![0; n],
                non_finite_pixels: 0,
                loop_limited_pixels: 0,
                timestamps: true,
                gpu_seconds: 1.0,
                passes: None,
                readback_seconds: 0.25,
                convergence: None,
            },
            info: counts
                .iter()
                .flat_map(|&c| [NO_LENS, tests, 0, c])
                .collect(),
        }
    }

    #[test]
    fn each_pixel_is_the_mean_of_its_parts_weighted_by_the_samples_each_took() {
        let (dark, light) = (encode_srgb(0.1), encode_srgb(0.5));
        // Pixel 0 takes 16 samples: 4 in the first part, 12 in the second. Pixel 1 takes one
        // (the second part drew nothing there). Pixel 2 missed the eye in the first part only.
        let parts = [
            part(0..4, &[dark, light, 40], &[16, 1, 0], 3),
            part(4..16, &[light, 40, light], &[16, 0, 16], 5),
        ];
        let frame = combine(&parts, 2.0);
        let grey = |i: usize| decode_srgb(frame.rgba[4 * i]);
        assert!((grey(0) - (4.0 * 0.1 + 12.0 * 0.5) / 16.0).abs() < 0.004);
        assert_eq!(
            frame.rgba[4], light,
            "a part past the pixel's samples counts nothing"
        );
        let background = decode_srgb(40);
        assert!((grey(2) - (4.0 * background + 12.0 * 0.5) / 16.0).abs() < 0.004);
        assert_eq!(frame.rgba[3], 255);
        assert_eq!(frame.tests, vec![8; 3], "tests add up over the parts");
        assert_eq!(
            frame.gpu_seconds, 4.0,
            "the first try's time and both parts'"
        );
        assert_eq!(frame.readback_seconds, 0.5);
        assert!(!frame.timestamps);
    }

    #[test]
    fn a_pixel_no_part_drew_keeps_the_background_and_flags_carry_over() {
        let mut parts = [
            part(0..2, &[40, 90], &[0, 4], 1),
            part(2..4, &[40, 90], &[0, 4], 1),
        ];
        parts[1].info[4 + 3] |= LOOP_LIMIT_BIT;
        parts[0].info[4 + 1] |= NON_FINITE_BIT;
        let frame = combine(&parts, 0.0);
        assert_eq!(frame.rgba[0], 40);
        assert_eq!(frame.rgba[4], 90);
        assert_eq!((frame.loop_limited_pixels, frame.non_finite_pixels), (1, 1));
    }

    #[test]
    fn samples_split_into_halves_down_to_one() {
        assert_eq!(halves(0..256), Some([0..128, 128..256]));
        assert_eq!(halves(5..8), Some([5..6, 6..8]));
        assert_eq!(halves(3..4), None);
        assert_eq!(
            most_samples(&[0, 0, 0, 7 | LOOP_LIMIT_BIT, 0, 0, 0, 12]),
            12
        );
    }
}
