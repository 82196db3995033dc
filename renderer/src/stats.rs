//! Per-lens statistics of a frame and the pseudopupil they reveal (`render --lens-stats`, the
//! report's `pupil`).
//!
//! A lens's *brightness* is the mean linear luminance of the pixels whose camera ray entered it
//! first. The *dark lenses* are the judged lenses darker than half of what they show where they do
//! not see a rhabdom: their brightness in the same view drawn with the rhabdoms coloured as the
//! pigment ([`Optics::without_rhabdoms`]), reflections and all. Those form the pseudopupil. (Not
//! half the median lens: on a flat eye seen head-on every lens sees its rhabdom, the median lens is
//! dark too, and a median would find no pupil.) A lens is judged when it covers at least a quarter
//! of the median lens's pixels (edge-on lenses at the silhouette are not). The pupil's *mean axis*
//! is the normalised sum of their
//! optical axes; its *angle to the camera* is the angle between that axis and the direction from
//! their mean centre to the camera; its *angular radius* is √2 × the RMS angle between each dark
//! lens's axis and the mean axis (exact for axes filling a disk uniformly).
//!
//! The *side pupils* ([`side_pupil`], the report's `side_pupil`) are measured where the optics puts
//! them ([`crate::theory`]): per judged lens, its view angle (between its axis and the direction to
//! the camera) against its own side-pupil angle `θ_1 = atan(a (1 − D / R) / D)`, with `a` its
//! spacing, `D` the pigment depth and `R` the eye's local radius of curvature (its spacing over the
//! mean angle between its axis and its neighbours'). Lenses in the *ring* (view angle from
//! `θ_1 − 4°` to `θ_1 + 6°`) whose view leans toward a neighbour (within 10° of a lattice
//! direction) are where the image lands on that neighbour's rhabdom; their mean brightness is
//! reported against ring lenses leaning between neighbours (over 20° off) and lenses facing a
//! neighbour nearer the axis (`θ_1 − 22°` to `θ_1 − 12°`).

use crate::camera::Camera;
use crate::color::luminance;
use crate::frame::{Frame, NO_LENS};
use crate::optics::Optics;
use crate::theory::paraxial_side_pupil_angle;
use glam::{DVec3, Vec3};
use placement::{LensLayout, PointGrid};

/// One lens as a frame sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensStat {
    pub id: u32,
    /// Its centre projected to pixel coordinates (x right, y down); NaN behind the camera.
    pub px: f64,
    pub py: f64,
    /// Pixels whose camera ray entered this lens first.
    pub pixels: u32,
    /// Their mean linear luminance (0 when it has none).
    pub brightness: f64,
}

/// The pseudopupil found in a frame; see the module docs for each figure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pupil {
    pub dark_lenses: Vec<u32>,
    pub mean_axis: Option<DVec3>,
    /// Degrees.
    pub angle_to_camera: Option<f64>,
    /// Degrees.
    pub angular_radius: Option<f64>,
}

/// A lens is judged only when it covers at least this fraction of the median lit lens's pixels:
/// lenses seen edge-on at the silhouette, a pixel or two each, say nothing reliable.
pub const MIN_PIXEL_FRACTION: f64 = 0.25;

/// A judged lens is dark when its brightness is below this fraction of its brightness where it
/// sees no rhabdom.
pub const DARK_FRACTION: f64 = 0.5;

/// Degrees between lens `id`'s optical axis and the direction from its centre to `camera`: 0 where
/// the lens faces the camera, 90 where it is seen edge-on.
pub fn view_angle(layout: &LensLayout, camera: &Camera, id: u32) -> f64 {
    let axis = Vec3::from(layout.lenses()[id as usize].axis).as_dvec3();
    let view = camera.direction_from(layout.world_center(id as usize));
    axis.dot(view).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Statistics of every lens of `layout` in `frame`, rendered from `camera`.
pub fn lens_stats(frame: &Frame, layout: &LensLayout, camera: &Camera) -> Vec<LensStat> {
    let mut sums = vec![(0u32, 0.0f64); layout.lenses().len()];
    for (id, px) in frame.lens_ids.iter().zip(frame.rgba.chunks_exact(4)) {
        if let Some(sum) = (*id != NO_LENS)
            .then(|| sums.get_mut(*id as usize))
            .flatten()
        {
            sum.0 += 1;
            sum.1 += luminance(px);
        }
    }
    sums.iter()
        .enumerate()
        .map(|(i, &(pixels, total))| {
            let (px, py) = camera
                .project(layout.world_center(i), frame.width, frame.height)
                .unwrap_or((f64::NAN, f64::NAN));
            LensStat {
                id: i as u32,
                px,
                py,
                pixels,
                brightness: if pixels > 0 {
                    total / pixels as f64
                } else {
                    0.0
                },
            }
        })
        .collect()
}

/// The pseudopupil: the dark lenses and where their axes point. `stats` are a frame's,
/// `off_rhabdom` the same view's drawn with [`Optics::without_rhabdoms`] (what each lens shows
/// where it sees no rhabdom).
pub fn pupil(
    stats: &[LensStat],
    off_rhabdom: &[LensStat],
    layout: &LensLayout,
    camera: &Camera,
) -> Pupil {
    let judged = judged(stats);
    if judged.is_empty() {
        return Pupil::default();
    }
    let dark_lenses: Vec<u32> = judged
        .iter()
        .filter(|s| {
            off_rhabdom
                .get(s.id as usize)
                .is_some_and(|off| off.pixels > 0 && s.brightness < DARK_FRACTION * off.brightness)
        })
        .map(|s| s.id)
        .collect();
    if dark_lenses.is_empty() {
        return Pupil {
            dark_lenses,
            ..Pupil::default()
        };
    }
    let axis_of = |id: u32| Vec3::from(layout.lenses()[id as usize].axis).as_dvec3();
    let mean_axis = dark_lenses
        .iter()
        .map(|&id| axis_of(id))
        .sum::<DVec3>()
        .normalize_or_zero();
    let centre = dark_lenses
        .iter()
        .map(|&id| layout.world_center(id as usize))
        .sum::<DVec3>()
        / dark_lenses.len() as f64;
    let angle = |a: DVec3, b: DVec3| a.dot(b).clamp(-1.0, 1.0).acos().to_degrees();
    let rms = (dark_lenses
        .iter()
        .map(|&id| angle(axis_of(id), mean_axis).powi(2))
        .sum::<f64>()
        / dark_lenses.len() as f64)
        .sqrt();
    Pupil {
        angle_to_camera: Some(angle(mean_axis, camera.direction_from(centre))),
        angular_radius: Some(std::f64::consts::SQRT_2 * rms),
        mean_axis: Some(mean_axis),
        dark_lenses,
    }
}

/// The side-pupil ring of a frame; see the module docs for each figure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SidePupil {
    /// The median of the judged lenses' own side-pupil angles, in degrees.
    pub predicted_angle: Option<f64>,
    /// Mean brightness (and count) of the ring's lenses whose view leans toward a neighbour.
    pub facing: Option<f64>,
    pub facing_lenses: usize,
    /// The same for the ring's lenses whose view leans between neighbours.
    pub between: Option<f64>,
    pub between_lenses: usize,
    /// The same for lenses facing a neighbour nearer the axis than the ring.
    pub inner: Option<f64>,
    pub inner_lenses: usize,
}

/// Where a lens's view leans, for [`side_pupil`]: within this many degrees of a lattice direction
/// it faces a neighbour; beyond [`BETWEEN_NEIGHBOURS`] it leans between two.
pub const FACING_NEIGHBOUR: f64 = 10.0;
pub const BETWEEN_NEIGHBOURS: f64 = 20.0;

/// A judged lens as the side-pupil ring sees it: its view angle and own side-pupil angle
/// (degrees), whether its view leans toward a neighbour (`None`: neither toward nor between), and
/// its brightness.
struct RingLens {
    view: f64,
    theta_1: f64,
    facing: Option<bool>,
    brightness: f64,
}

/// The side-pupil ring (see the module docs) of a frame drawn with `optics`.
pub fn side_pupil(
    stats: &[LensStat],
    layout: &LensLayout,
    camera: &Camera,
    optics: &Optics,
) -> SidePupil {
    let judged = judged(stats);
    if judged.is_empty() {
        return SidePupil::default();
    }
    let centres: Vec<DVec3> = (0..layout.lenses().len())
        .map(|i| layout.world_center(i))
        .collect();
    let axis = |i: usize| Vec3::from(layout.lenses()[i].axis).as_dvec3();
    let grid = PointGrid::new(
        &centres,
        layout.bake_params().spacing.max(f64::MIN_POSITIVE),
    );
    let angle = |a: DVec3, b: DVec3| a.dot(b).clamp(-1.0, 1.0).acos();
    let lenses: Vec<RingLens> = judged
        .iter()
        .filter_map(|s| {
            let i = s.id as usize;
            let lens = layout.lenses()[i];
            let (c, a) = (centres[i], axis(i));
            let view = camera.direction_from(c);
            let lean = (view - a * view.dot(a)).normalize_or_zero();
            let reach = 1.4 * lens.spacing as f64;
            let (mut off_lattice, mut curvature, mut neighbours) = (90f64, 0.0, 0usize);
            grid.for_each_within(&centres, c, reach, |j, distance| {
                let j = j as usize;
                if j == i {
                    return;
                }
                let step = (centres[j] - c) - a * (centres[j] - c).dot(a);
                let off = angle(step.normalize_or_zero(), lean)
                    .min(angle(-step.normalize_or_zero(), lean));
                off_lattice = off_lattice.min(off.to_degrees());
                curvature += angle(a, axis(j)) / distance;
                neighbours += 1;
            });
            if neighbours == 0 {
                return None;
            }
            let eye_radius = (neighbours as f64 / curvature.max(f64::MIN_POSITIVE)).min(f64::MAX);
            let depth = optics.depth_in_radii() * lens.radius as f64;
            let theta_1 =
                paraxial_side_pupil_angle(depth, lens.spacing as f64, eye_radius).to_degrees();
            let facing = if off_lattice < FACING_NEIGHBOUR {
                Some(true)
            } else if off_lattice > BETWEEN_NEIGHBOURS {
                Some(false)
            } else {
                None
            };
            Some(RingLens {
                view: angle(a, view).to_degrees(),
                theta_1,
                facing,
                brightness: s.brightness,
            })
        })
        .collect();
    let mean = |keep: &dyn Fn(&RingLens) -> bool| {
        let b: Vec<f64> = lenses
            .iter()
            .filter(|l| keep(l))
            .map(|l| l.brightness)
            .collect();
        let n = b.len();
        ((n > 0).then(|| b.iter().sum::<f64>() / n as f64), n)
    };
    let in_ring = |l: &RingLens| (l.theta_1 - 4.0..l.theta_1 + 6.0).contains(&l.view);
    let nearer = |l: &RingLens| (l.theta_1 - 22.0..l.theta_1 - 12.0).contains(&l.view);
    let (facing, facing_lenses) = mean(&|l| in_ring(l) && l.facing == Some(true));
    let (between, between_lenses) = mean(&|l| in_ring(l) && l.facing == Some(false));
    let (inner, inner_lenses) = mean(&|l| nearer(l) && l.facing == Some(true));
    let mut predicted: Vec<f64> = lenses.iter().map(|l| l.theta_1).collect();
    predicted.sort_by(f64::total_cmp);
    SidePupil {
        predicted_angle: predicted.get(predicted.len() / 2).copied(),
        facing,
        facing_lenses,
        between,
        between_lenses,
        inner,
        inner_lenses,
    }
}

/// The lenses a frame says something reliable about: those covering at least
/// [`MIN_PIXEL_FRACTION`] of the median lens's pixels.
pub(crate) fn judged(stats: &[LensStat]) -> Vec<&LensStat> {
    let mut pixels: Vec<u32> = stats.iter().map(|s| s.pixels).filter(|&p| p > 0).collect();
    if pixels.is_empty() {
        return Vec::new();
    }
    pixels.sort_unstable();
    let min_pixels = (pixels[pixels.len() / 2] as f64 * MIN_PIXEL_FRACTION).max(1.0) as u32;
    stats.iter().filter(|s| s.pixels >= min_pixels).collect()
}

/// Mean tests a pixel made, over the pixels on the eye (those whose ray made any test).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestsPerPixel {
    /// Ray–sphere tests, all told.
    pub spheres: f64,
    /// Of those, the tests on the camera rays' paths, without traced reflections (see
    /// [`Frame::walk_tests`]).
    pub walk: f64,
    /// Ray–disk tests of the pigment layer besides (see [`Frame::disk_tests`]).
    pub disks: f64,
}

pub fn mean_tests_per_pixel(frame: &Frame) -> TestsPerPixel {
    let disks = |i: usize| frame.disk_tests.get(i).copied().unwrap_or(0);
    let on_eye: Vec<usize> = (0..frame.tests.len())
        .filter(|&i| frame.tests[i] + disks(i) > 0)
        .collect();
    let n = on_eye.len().max(1) as f64;
    let mean = |v: &dyn Fn(usize) -> u32| on_eye.iter().map(|&i| v(i) as f64).sum::<f64>() / n;
    TestsPerPixel {
        spheres: mean(&|i| frame.tests[i]),
        walk: mean(&|i| frame.walk_tests[i]),
        disks: mean(&disks),
    }
}
