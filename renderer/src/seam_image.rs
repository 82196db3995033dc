//! Seam continuity measured in the picture: does the rendered lens pattern break where the mesh's
//! UVs do?
//!
//! A render's *facets* are the pixels that show the same sphere first ([`Frame::facets`]: a
//! layout lens, or a UV-grid cell). The **facet jump** of a facet is `|ln(A / Ā)|`, its pixel area
//! `A` against the geometric mean `Ā` of its neighbours' (facets whose centroids lie within
//! [`ImageSeamOptions::reach`]). A continuous pattern has every facet about the size of its
//! neighbours — foreshortening and perspective change facet size smoothly, so they cancel between
//! neighbours — and scores near 0. A pattern that breaks at a seam leaves facets cut in two by it,
//! spheres drawn twice from both sides (slivers), or a change of scale across it, each a large
//! jump; at a UV pole facets bunch into slivers. The log makes halving and doubling count alike.
//! Facets near the silhouette (within [`ImageSeamOptions::margin`] of the eye's outline) are left
//! out: neighbours hide more of each other there whatever the pattern.
//!
//! **The score** ([`image_seam_score`]) is the RMS facet jump over facets whose centroid lies within
//! [`ImageSeamOptions::band`] of the seams' and poles' projected curves, in a view looking straight
//! at them, against the RMS over the same image band in a **control view**: the camera turned
//! about the eye to where the surface has no seam, so that the band covers the same obliquities
//! and the same distances from the outline, only without the seam. A ratio near 1 means the
//! pattern does not see the seam. It reads only which sphere each pixel shows — no colour, no
//! threshold, nothing the two methods draw differently — and both methods get the same cameras and
//! band.

use crate::camera::Camera;
use crate::frame::{Frame, NO_LENS};
use glam::{DVec2, Vec3};
use placement::{uv_distorted_vertices, uv_seam_edges, LensLayout, SeamScore};
use std::collections::HashMap;

/// Where the image seam score looks, in lens spacings (as pixels at the view's target).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageSeamOptions {
    /// Facets within this distance of a seam or pole are near it.
    ///
    /// Default value: `2.0`.
    pub band: f64,
    /// Facets within this distance of the eye's outline are left out.
    ///
    /// Default value: `2.0`.
    pub margin: f64,
    /// A facet's neighbours are the facets whose centroids lie within this distance of its own.
    ///
    /// Default value: `1.5`.
    pub reach: f64,
}

impl ImageSeamOptions {
    pub const DEFAULT: ImageSeamOptions = ImageSeamOptions {
        band: 2.0,
        margin: 2.0,
        reach: 1.5,
    };

    pub fn with_band(self, band: f64) -> Self {
        ImageSeamOptions { band, ..self }
    }

    pub fn with_margin(self, margin: f64) -> Self {
        ImageSeamOptions { margin, ..self }
    }

    pub fn with_reach(self, reach: f64) -> Self {
        ImageSeamOptions { reach, ..self }
    }
}

impl Default for ImageSeamOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A layout's UV seams and UV-distorted vertices as a camera sees them: the parts on the side of
/// the eye facing it, projected to pixels.
#[derive(Clone, Debug, Default)]
pub struct ImageFeatures {
    pub segments: Vec<(DVec2, DVec2)>,
    pub points: Vec<DVec2>,
}

impl ImageFeatures {
    pub fn of(layout: &LensLayout, camera: &Camera, width: u32, height: u32) -> ImageFeatures {
        let m = layout.mesh();
        // A vertex faces the camera when its normal does: the eye is seen from outside.
        let facing = |i: u32| -> Option<DVec2> {
            let p = layout.origin() + Vec3::from(m.positions[i as usize]).as_dvec3();
            let normal = Vec3::from(m.normals[i as usize]).as_dvec3();
            if normal.dot(camera.from - p) <= 0.0 {
                return None;
            }
            camera
                .project(p, width, height)
                .map(|(x, y)| DVec2::new(x, y))
        };
        ImageFeatures {
            segments: uv_seam_edges(m)
                .into_iter()
                .filter_map(|(a, b)| Some((facing(a)?, facing(b)?)))
                .collect(),
            points: uv_distorted_vertices(m)
                .into_iter()
                .filter_map(facing)
                .collect(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.segments.is_empty() && self.points.is_empty()
    }

    /// Distance in pixels from `p` to the nearest feature.
    pub fn distance(&self, p: DVec2) -> f64 {
        let to_segment = |(a, b): (DVec2, DVec2)| {
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            p.distance(a + ab * t)
        };
        self.segments
            .iter()
            .map(|&s| to_segment(s))
            .chain(self.points.iter().map(|q| q.distance(p)))
            .fold(f64::INFINITY, f64::min)
    }
}

/// One facet: its pixel count, centroid, and whether the silhouette or the border cuts it.
#[derive(Clone, Copy, Debug, Default)]
struct Facet {
    area: f64,
    sum: DVec2,
    cut: bool,
}

impl Facet {
    fn centroid(&self) -> DVec2 {
        self.sum / self.area
    }
}

/// The facet jumps of one frame (see the module docs): each interior facet's centroid (pixels)
/// and jump.
#[derive(Clone, Debug, Default)]
pub struct FacetJumps {
    pub facets: Vec<(DVec2, f64)>,
}

impl FacetJumps {
    /// The facet jumps of `frame`, whose lens spacing spans `spacing` pixels.
    pub fn of(frame: &Frame, spacing: f64, options: &ImageSeamOptions) -> FacetJumps {
        let (w, h) = (frame.width as usize, frame.height as usize);
        let (labels, mut facets) = label_facets(frame);
        // The eye's outline: the spheres' pixels closed over the gaps between them.
        let eye = close(
            &labels.iter().map(Option::is_some).collect::<Vec<_>>(),
            w,
            h,
            (0.5 * spacing).ceil() as usize,
        );
        let interior = erode(&eye, w, h, (options.margin * spacing).ceil() as usize);
        for (i, label) in labels.iter().enumerate() {
            let Some(label) = label else { continue };
            let (x, y) = (i % w, i / w);
            let neighbours = [
                (x > 0).then(|| i - 1),
                (x + 1 < w).then(|| i + 1),
                (y > 0).then(|| i - w),
                (y + 1 < h).then(|| i + w),
            ];
            facets[*label as usize].cut |=
                neighbours.into_iter().any(|j| j.is_none_or(|j| !eye[j]));
        }
        let whole: Vec<&Facet> = facets.iter().filter(|f| !f.cut).collect();
        let reach = options.reach * spacing;
        let buckets = PointBuckets::new(whole.iter().map(|f| f.centroid()), reach);
        let facets = whole
            .iter()
            .enumerate()
            .filter_map(|(k, facet)| {
                let c = facet.centroid();
                if !interior[c.x as usize + w * c.y as usize] {
                    return None;
                }
                let (log_sum, count) = buckets
                    .within(c, reach)
                    .filter(|&j| j != k)
                    .fold((0.0, 0usize), |(s, n), j| (s + whole[j].area.ln(), n + 1));
                (count > 0).then(|| (c, (facet.area.ln() - log_sum / count as f64).abs()))
            })
            .collect();
        FacetJumps { facets }
    }

    /// RMS jump and count of the facets whose centroids `keep` accepts.
    pub fn rms(&self, keep: impl Fn(DVec2) -> bool) -> (f64, usize) {
        let jumps: Vec<f64> = self
            .facets
            .iter()
            .filter(|(c, _)| keep(*c))
            .map(|(_, j)| j * j)
            .collect();
        (
            (jumps.iter().sum::<f64>() / jumps.len().max(1) as f64).sqrt(),
            jumps.len(),
        )
    }
}

/// One view pair of the image seam score: a view straight at a seam or pole and its features, its
/// control view (turned to where the surface has no seam) and the control's own features, and how
/// many pixels a lens spacing spans in both.
pub struct SeamView<'a> {
    pub at_seam: &'a Frame,
    pub features: &'a ImageFeatures,
    pub control: &'a Frame,
    pub control_features: &'a ImageFeatures,
    pub spacing: f64,
}

/// The image seam score (see the module docs) over `views` of one eye: the RMS facet jump near
/// each view's features (`near`) against the same image bands in the control views, less any
/// part near the control's own features (`away`).
pub fn image_seam_score(views: &[SeamView<'_>], options: &ImageSeamOptions) -> SeamScore {
    let (mut near, mut away) = ((0.0, 0usize), (0.0, 0usize));
    let pool = |sum: &mut (f64, usize), (rms, count): (f64, usize)| {
        sum.0 += rms * rms * count as f64;
        sum.1 += count;
    };
    for view in views {
        let band = options.band * view.spacing;
        let jumps = |frame| FacetJumps::of(frame, view.spacing, options);
        pool(
            &mut near,
            jumps(view.at_seam).rms(|c| view.features.distance(c) < band),
        );
        pool(
            &mut away,
            jumps(view.control).rms(|c| {
                view.features.distance(c) < band && view.control_features.distance(c) >= band
            }),
        );
    }
    let rms = |(sum, count): (f64, usize)| (sum / count.max(1) as f64).sqrt();
    SeamScore {
        near: rms(near),
        away: rms(away),
        near_count: near.1,
        away_count: away.1,
    }
}

/// Erosion of a `w × h` mask by a `(2k + 1)²` square, the image's outside counting as unset.
fn erode(mask: &[bool], w: usize, h: usize, k: usize) -> Vec<bool> {
    square_filter(mask, w, h, k, Filter::Erode { outside: false })
}

/// Morphological closing of a `w × h` mask by a `(2k + 1)²` square: gaps narrower than about
/// `2k` pixels are filled, the outline kept (also where it meets the image's edge).
fn close(mask: &[bool], w: usize, h: usize, k: usize) -> Vec<bool> {
    let dilated = square_filter(mask, w, h, k, Filter::Dilate);
    square_filter(&dilated, w, h, k, Filter::Erode { outside: true })
}

#[derive(Clone, Copy)]
enum Filter {
    /// Set where any pixel of the square is.
    Dilate,
    /// Set where every pixel of the square is, pixels off the image counting as `outside`.
    Erode { outside: bool },
}

/// A square filter of half-width `k` over a `w × h` mask, one axis at a time.
fn square_filter(mask: &[bool], w: usize, h: usize, k: usize, filter: Filter) -> Vec<bool> {
    let along = |m: &[bool], step: usize, len: usize, lines: usize, stride: usize| {
        let mut out = vec![false; m.len()];
        for line in 0..lines {
            for t in 0..len {
                let (lo, hi) = (t.saturating_sub(k), (t + k).min(len - 1));
                let at = |u: usize| m[line * stride + u * step];
                out[line * stride + t * step] = match filter {
                    Filter::Dilate => (lo..=hi).any(at),
                    Filter::Erode { outside } => {
                        (outside || (t >= k && t + k < len)) && (lo..=hi).all(at)
                    }
                };
            }
        }
        out
    };
    along(&along(mask, 1, w, h, w), w, h, w, 1)
}

/// Points bucketed on a square grid of cell `cell`, for neighbourhood queries.
struct PointBuckets {
    cell: f64,
    points: Vec<DVec2>,
    cells: HashMap<(i64, i64), Vec<usize>>,
}

impl PointBuckets {
    fn new(points: impl Iterator<Item = DVec2>, cell: f64) -> PointBuckets {
        let points: Vec<DVec2> = points.collect();
        let mut cells: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            cells.entry(Self::key(*p, cell)).or_default().push(i);
        }
        PointBuckets {
            cell,
            points,
            cells,
        }
    }

    fn key(p: DVec2, cell: f64) -> (i64, i64) {
        ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64)
    }

    /// Indices of the points within `radius` (at most one cell) of `p`.
    fn within(&self, p: DVec2, radius: f64) -> impl Iterator<Item = usize> + '_ {
        let (cx, cy) = Self::key(p, self.cell);
        (cx - 1..=cx + 1)
            .flat_map(move |x| (cy - 1..=cy + 1).map(move |y| (x, y)))
            .filter_map(|c| self.cells.get(&c))
            .flatten()
            .copied()
            .filter(move |&i| self.points[i].distance(p) < radius)
    }
}

/// The pixels showing each sphere: a facet label per pixel (`None` off the spheres) and the
/// facets' areas and centroid sums. A sphere is one facet even where aliasing scatters a few of its
/// pixels apart.
fn label_facets(frame: &Frame) -> (Vec<Option<u32>>, Vec<Facet>) {
    let mut by_sphere: HashMap<u32, u32> = HashMap::new();
    let mut facets: Vec<Facet> = Vec::new();
    let labels = frame
        .facets
        .iter()
        .enumerate()
        .map(|(i, &id)| {
            (id != NO_LENS).then(|| {
                let label = *by_sphere.entry(id).or_insert_with(|| {
                    facets.push(Facet::default());
                    facets.len() as u32 - 1
                });
                let facet = &mut facets[label as usize];
                facet.area += 1.0;
                facet.sum += DVec2::new(
                    (i as u32 % frame.width) as f64 + 0.5,
                    (i as u32 / frame.width) as f64 + 0.5,
                );
                label
            })
        })
        .collect();
    (labels, facets)
}

/// How many pixels one lens spacing of `layout` spans at the camera's target, for an image
/// `height` pixels tall: the natural unit for a band around the seams, the same for both methods.
pub fn pixels_per_spacing(layout: &LensLayout, camera: &Camera, height: u32) -> f64 {
    let distance = camera.from.distance(camera.at);
    let view_height = 2.0 * distance * (0.5 * camera.fov.to_radians()).tan();
    layout.bake_params().spacing * height as f64 / view_height
}

#[cfg(test)]
#[path = "seam_image_tests.rs"]
mod tests;
