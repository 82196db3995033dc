use super::*;

/// A `size²` frame on a 12-pixel border of background, where `id_at(x, y)` names each pixel's
/// sphere.
fn frame(size: u32, id_at: impl Fn(u32, u32) -> u32) -> Frame {
    let n = (size * size) as usize;
    let facets: Vec<u32> = (0..size * size)
        .map(|i| {
            let (x, y) = (i % size, i / size);
            if x < 12 || y < 12 || x >= size - 12 || y >= size - 12 {
                NO_LENS
            } else {
                id_at(x, y)
            }
        })
        .collect();
    Frame {
        width: size,
        height: size,
        rgba: vec![0; 4 * n],
        lens_ids: facets.clone(),
        facets,
        tests: vec![0; n],
        walk_tests: vec![0; n],
        disk_tests: vec![0; n],
        non_finite_pixels: 0,
        loop_limited_pixels: 0,
        timestamps: false,
        gpu_seconds: 0.0,
        passes: None,
        readback_seconds: 0.0,
        convergence: None,
    }
}

/// A vertical seam down the middle of a 200-pixel frame.
fn seam() -> ImageFeatures {
    ImageFeatures {
        segments: vec![(DVec2::new(100.0, 0.0), DVec2::new(100.0, 200.0))],
        points: Vec::new(),
    }
}

/// RMS jumps near the seam and away from it, with facets 10 pixels wide and a 15-pixel band.
fn near_and_away(frame: &Frame) -> ((f64, usize), (f64, usize)) {
    let jumps = FacetJumps::of(frame, 10.0, &ImageSeamOptions::DEFAULT);
    (
        jumps.rms(|c| seam().distance(c) < 15.0),
        jumps.rms(|c| seam().distance(c) >= 15.0),
    )
}

fn lattice() -> Frame {
    frame(200, |x, y| (x / 10) + 100 * (y / 10))
}

#[test]
fn a_continuous_pattern_scores_zero_on_and_off_the_seam() {
    let ((near, near_count), (away, away_count)) = near_and_away(&lattice());
    assert!(near < 1e-9 && away < 1e-9, "{near} {away}");
    assert!(
        near_count > 20 && away_count > 50,
        "{near_count} {away_count}"
    );
}

#[test]
fn a_pattern_shifted_across_the_seam_scores_high_there_only() {
    // Right of the seam the lattice is shifted by 3 pixels: the column at the seam is cut.
    let shifted = frame(200, |x, y| {
        if x < 100 {
            (x / 10) + 100 * (y / 10)
        } else {
            1000 + ((x + 3) / 10) + 100 * (y / 10)
        }
    });
    let ((near, _), (away, _)) = near_and_away(&shifted);
    assert!(near > 0.1 && away < 1e-9, "{near} {away}");
    // Against a control view of the unbroken pattern, the same band.
    let view = SeamView {
        at_seam: &shifted,
        features: &seam(),
        control: &lattice(),
        control_features: &ImageFeatures::default(),
        spacing: 10.0,
    };
    let score = image_seam_score(&[view], &ImageSeamOptions::DEFAULT.with_band(1.5));
    assert!(score.near > 0.1 && score.away < 1e-9, "{score:?}");
}

#[test]
fn a_smooth_change_of_scale_is_no_seam_but_a_jump_is() {
    // Facet width growing by one pixel per facet column scores low everywhere; halving the width
    // across the seam scores high at it.
    let column = |x: u32| ((((8 * x) as f64 + 49.0).sqrt() - 7.0) / 2.0) as u32;
    let graded = frame(200, |x, y| column(x) + 100 * (y / 10));
    let ((near, _), (away, _)) = near_and_away(&graded);
    assert!(near < 0.15 && away < 0.15, "{near} {away}");
    let halved = frame(200, |x, y| {
        let w = if x < 100 { 10 } else { 5 };
        1000 * (x >= 100) as u32 + x / w + 100 * (y / 10)
    });
    let ((near, _), (away, _)) = near_and_away(&halved);
    assert!(near > 0.1 && away < 1e-9, "{near} {away}");
}

#[test]
fn facets_cut_by_the_silhouette_are_left_out_and_so_is_the_margin() {
    let (labels, facets) = label_facets(&lattice());
    assert_eq!(facets.len(), 18 * 18);
    assert!(labels[0].is_none());
    // 18 × 18 facets, the outer ring cut by the background.
    let all = ImageSeamOptions::DEFAULT.with_margin(0.0);
    assert_eq!(FacetJumps::of(&lattice(), 10.0, &all).facets.len(), 16 * 16);
    // Two spacings in from the outline (x = 12 and 188): centroids from 35 to 165.
    let inner = FacetJumps::of(&lattice(), 10.0, &ImageSeamOptions::DEFAULT);
    assert_eq!(inner.facets.len(), 14 * 14);
}
