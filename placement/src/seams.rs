//! Where a mesh's UVs break, and how evenly lenses are spaced there: the measure that shows
//! geometry-driven placement has no seams and a UV-driven one does.
//!
//! *UV features* of a layout's mesh are its **seams** (edges reached through different vertices,
//! so with different UVs on either side) and its **UV-distorted vertices** (poles and strong
//! stretch: the 3D area its triangles cover per unit of UV area is more than
//! [`DISTORTION`] times off the mesh's median, either way).
//!
//! The *spacing score* of a set of lens centres is the RMS of `d / a - 1` over its centres, where
//! `d` is a centre's distance to its nearest neighbour and `a` the intended spacing: 0 for a
//! perfect lattice, about 0.05 for a good hexagonal bake, large where lenses bunch, gap or double.
//! A seam defect is a *local* defect, so the score is taken twice: over the centres within `band`
//! of a UV feature, and over the rest (centres within `band` of the mesh's open boundary are left
//! out of both). A sceptical reader can check it needs no image, no camera and no threshold.

use crate::grid::PointGrid;
use crate::layout::LayoutMesh;
use glam::{DVec2, DVec3, Vec3};
use std::collections::HashMap;

/// A vertex is UV-distorted when its triangles' 3D area per unit UV area is this many times off
/// the mesh's median (either way).
pub const DISTORTION: f64 = 4.0;

/// The UV seams, UV-distorted vertices and open boundary of a layout mesh, in world coordinates.
#[derive(Clone, Debug, Default)]
pub struct UvFeatures {
    pub seams: Vec<(DVec3, DVec3)>,
    pub distorted: Vec<DVec3>,
    pub boundary: Vec<(DVec3, DVec3)>,
}

/// Spacing scores near the UV features and away from them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeamScore {
    pub near: f64,
    pub away: f64,
    pub near_count: usize,
    pub away_count: usize,
}

impl SeamScore {
    /// near / away: 1 where the features make no difference.
    pub fn ratio(&self) -> f64 {
        self.near / self.away.max(f64::MIN_POSITIVE)
    }
}

/// Edges (vertex index pairs) of `mesh` that lie on a UV seam: the same edge in space reached
/// through different vertices, that is with different UVs on either side. Empty without UVs.
pub fn uv_seam_edges(mesh: &LayoutMesh) -> Vec<(u32, u32)> {
    if mesh.uvs.is_none() {
        return Vec::new();
    }
    edges_by_place(mesh)
        .into_values()
        .filter(|uses| uses.len() > 1)
        .map(|uses| uses[0].0)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect()
}

/// Where an edge is: its corners' coordinate bits, in order.
type Place = ([u32; 3], [u32; 3]);
/// A vertex pair and how many triangles use it.
type EdgeUse = ((u32, u32), usize);

/// Edges grouped by where they are: each distinct vertex pair reaching that place, with how many
/// triangles use it.
fn edges_by_place(mesh: &LayoutMesh) -> HashMap<Place, Vec<EdgeUse>> {
    let key = |i: u32| mesh.positions[i as usize].map(f32::to_bits);
    let mut by_place: HashMap<Place, Vec<EdgeUse>> = HashMap::new();
    for t in &mesh.indices {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (ka, kb) = (key(a), key(b));
            let (place, edge) = if ka <= kb {
                ((ka, kb), (a, b))
            } else {
                ((kb, ka), (b, a))
            };
            let uses = by_place.entry(place).or_default();
            match uses.iter_mut().find(|(e, _)| *e == edge) {
                Some((_, n)) => *n += 1,
                None => uses.push((edge, 1)),
            }
        }
    }
    by_place
}

impl UvFeatures {
    pub fn of(mesh: &LayoutMesh, origin: DVec3) -> UvFeatures {
        let world = |i: u32| origin + Vec3::from(mesh.positions[i as usize]).as_dvec3();
        if mesh.uvs.is_none() {
            return UvFeatures::default();
        }
        let mut features = UvFeatures::default();
        for uses in edges_by_place(mesh).into_values() {
            let ((a, b), _) = uses[0];
            let triangles: usize = uses.iter().map(|(_, n)| n).sum();
            if uses.len() > 1 {
                features.seams.push((world(a), world(b)));
            } else if triangles == 1 {
                features.boundary.push((world(a), world(b)));
            }
        }
        features.distorted = uv_distorted_vertices(mesh).into_iter().map(world).collect();
        features
    }
}

/// Vertices of `mesh` that are UV-distorted (see the module docs): poles and strong stretch.
/// Empty without UVs.
pub fn uv_distorted_vertices(mesh: &LayoutMesh) -> Vec<u32> {
    let Some(uvs) = &mesh.uvs else {
        return Vec::new();
    };
    // Per vertex: 3D area and UV area of its triangles.
    let mut areas = vec![(0.0f64, 0.0f64); mesh.positions.len()];
    for t in &mesh.indices {
        let p = t.map(|i| Vec3::from(mesh.positions[i as usize]).as_dvec3());
        let q = t.map(|i| DVec2::new(uvs[i as usize][0] as f64, uvs[i as usize][1] as f64));
        let a3 = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        let a2 = 0.5 * (q[1] - q[0]).perp_dot(q[2] - q[0]).abs();
        for &i in t {
            areas[i as usize].0 += a3;
            areas[i as usize].1 += a2;
        }
    }
    let density = |(a3, a2): (f64, f64)| a3 / a2.max(f64::MIN_POSITIVE);
    let mut all: Vec<f64> = areas
        .iter()
        .filter(|a| a.0 > 0.0)
        .map(|&a| density(a))
        .collect();
    if all.is_empty() {
        return Vec::new();
    }
    all.sort_by(f64::total_cmp);
    let median = all[all.len() / 2];
    (0..mesh.positions.len() as u32)
        .filter(|&i| areas[i as usize].0 > 0.0)
        .filter(|&i| {
            let r = density(areas[i as usize]) / median;
            !(1.0 / DISTORTION..=DISTORTION).contains(&r)
        })
        .collect()
}

fn distance_to_segment(p: DVec3, (a, b): (DVec3, DVec3)) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    p.distance(a + ab * t)
}

/// The spacing score (see the module docs) of `centres` against spacing `a`, within `band` of the
/// UV features and away from them.
pub fn seam_score(centres: &[DVec3], a: f64, features: &UvFeatures, band: f64) -> SeamScore {
    let grid = PointGrid::new(centres, a);
    let near_any = |p: DVec3, segments: &[(DVec3, DVec3)]| {
        segments.iter().any(|&s| distance_to_segment(p, s) < band)
    };
    let (mut near, mut away) = (Vec::new(), Vec::new());
    for (i, &p) in centres.iter().enumerate() {
        if near_any(p, &features.boundary) {
            continue;
        }
        let Some((_, d)) = grid.nearest(centres, p, None, Some(i as u32), 8.0 * a) else {
            continue;
        };
        let deviation = (d / a - 1.0).powi(2);
        if near_any(p, &features.seams) || features.distorted.iter().any(|q| q.distance(p) < band) {
            near.push(deviation);
        } else {
            away.push(deviation);
        }
    }
    let rms = |v: &[f64]| (v.iter().sum::<f64>() / v.len().max(1) as f64).sqrt();
    SeamScore {
        near: rms(&near),
        away: rms(&away),
        near_count: near.len(),
        away_count: away.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strip(uvs_split: bool) -> LayoutMesh {
        // Two unit squares side by side; with `uvs_split` the middle edge is reached through copies.
        let mut positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
        ];
        let mut right = [1u32, 4, 5, 2];
        if uvs_split {
            positions.extend([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]);
            right = [6, 4, 5, 7];
        }
        let n = positions.len();
        LayoutMesh {
            normals: vec![[0.0, 0.0, 1.0]; n],
            uvs: Some(positions.iter().map(|p| [p[0] / 2.0, p[1]]).collect()),
            positions,
            indices: vec![
                [0, 1, 2],
                [0, 2, 3],
                [right[0], right[1], right[2]],
                [right[0], right[2], right[3]],
            ],
        }
    }

    #[test]
    fn a_split_edge_is_a_seam_and_open_edges_are_the_boundary() {
        let split = UvFeatures::of(&strip(true), DVec3::ZERO);
        assert_eq!(split.seams.len(), 1);
        assert_eq!(split.boundary.len(), 6);
        assert_eq!(uv_seam_edges(&strip(true)).len(), 1);
        let joined = UvFeatures::of(&strip(false), DVec3::ZERO);
        assert!(joined.seams.is_empty() && joined.distorted.is_empty());
        assert!(uv_seam_edges(&LayoutMesh {
            uvs: None,
            ..strip(true)
        })
        .is_empty());
    }

    #[test]
    fn a_perfect_lattice_scores_zero_and_a_doubled_row_does_not() {
        let a = 0.05;
        let lattice: Vec<DVec3> = (0..40 * 20)
            .map(|i| DVec3::new((i % 40) as f64 * a, (i / 40) as f64 * a, 0.0))
            .collect();
        let features = UvFeatures {
            seams: vec![(DVec3::new(1.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 0.0))],
            ..Default::default()
        };
        let clean = seam_score(&lattice, a, &features, 2.0 * a);
        assert!(clean.near < 1e-9 && clean.away < 1e-9, "{clean:?}");
        // A second copy of the column at the seam, shifted by a fifth of the spacing.
        let mut doubled = lattice.clone();
        doubled.extend((0..20).map(|j| DVec3::new(1.0 + 0.2 * a, j as f64 * a, 0.0)));
        let s = seam_score(&doubled, a, &features, 2.0 * a);
        assert!(s.near > 0.3 && s.away < 1e-9, "{s:?}");
    }
}
