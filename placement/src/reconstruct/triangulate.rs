//! One eye's corneal surface from its lens centres: a chart, its Delaunay triangulation, and the
//! triangles a surface keeps.

use super::split::{bounds, duplicate};
use super::{ReconstructError, ReconstructOptions};
use crate::grid::PointGrid;
use glam::{DVec2, DVec3};
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};

/// A sphere's radius above this many eye extents treats the eye as flat (plane chart).
const FLAT_RADIUS: f64 = 1e4;

/// A centre in the chart, remembering which lens it is.
struct Charted {
    at: Point2<f64>,
    lens: usize,
}

impl HasPosition for Charted {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.at
    }
}

/// Triangles over `positions` (indices into it) forming the eye's surface, wound so that their
/// normals agree with `axes`. `spacing` is the eye's lens spacing (see [`super::median_spacing`]).
pub fn triangulate_eye(
    positions: &[DVec3],
    axes: &[DVec3],
    spacing: f64,
    options: &ReconstructOptions,
) -> Result<Vec<[u32; 3]>, ReconstructError> {
    if positions.len() < 3 {
        return Err(ReconstructError::TooFew {
            count: positions.len(),
        });
    }
    if let Some((first, second)) = duplicate(positions, spacing) {
        return Err(ReconstructError::Duplicate { first, second });
    }
    // A lens with no neighbour within reach can be in no kept triangle; said first, since in the
    // chart it may also hide the lenses it stands over.
    let (lo, hi) = bounds(positions);
    let extent = (hi - lo).length();
    let grid = PointGrid::new(positions, spacing.max(extent * 1e-9));
    let longest = options.max_edge * spacing;
    let sparse = |lens: usize| {
        let distance = grid
            .nearest(positions, positions[lens], None, Some(lens as u32), extent)
            .map_or(f64::INFINITY, |(_, d)| d);
        ReconstructError::Sparse {
            lens,
            distance: distance / spacing,
            max_edge: options.max_edge,
        }
    };
    if let Some(lens) = (0..positions.len()).find(|&i| {
        grid.nearest(positions, positions[i], None, Some(i as u32), longest)
            .is_none_or(|(_, d)| d > longest)
    }) {
        return Err(sparse(lens));
    }
    let mean_axis = axes.iter().sum::<DVec3>().normalize_or_zero();
    let chart = chart(positions, mean_axis);
    let vertices: Vec<Charted> = chart
        .iter()
        .enumerate()
        .map(|(lens, c)| Charted {
            at: Point2::new(c.x, c.y),
            lens,
        })
        .collect();
    // Only non-finite coordinates fail a bulk load; the chart of finite centres is finite.
    let delaunay: DelaunayTriangulation<Charted> =
        DelaunayTriangulation::bulk_load(vertices).map_err(|_| ReconstructError::Collinear)?;
    if delaunay.num_inner_faces() == 0 {
        return Err(ReconstructError::Collinear);
    }
    let triangles: Vec<[u32; 3]> = delaunay
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.data().lens as u32))
        .filter(|t| {
            (0..3).all(|k| {
                positions[t[k] as usize].distance(positions[t[(k + 1) % 3] as usize]) <= longest
            })
        })
        .collect();
    let mut used = vec![false; positions.len()];
    triangles
        .iter()
        .flatten()
        .for_each(|&v| used[v as usize] = true);
    if let Some(lens) = used.iter().position(|u| !u) {
        return Err(sparse(lens));
    }
    let triangles = super::flip::smoothest(positions, &chart, triangles, options.sliver);
    let mut triangles = super::flip::peel_rim(positions, triangles, options.sliver);
    orient(positions, axes, &mut triangles)?;
    // Spade orders its faces by insertion history; sorting makes the mesh depend on the centres alone.
    triangles.sort_unstable();
    Ok(triangles)
}

/// The centres in a plane chart: stereographic from the best-fit sphere, or the plane across
/// `mean_axis` for a flat eye.
fn chart(positions: &[DVec3], mean_axis: DVec3) -> Vec<DVec2> {
    let (lo, hi) = bounds(positions);
    let extent = (hi - lo).length().max(f64::MIN_POSITIVE);
    let mid = (lo + hi) * 0.5;
    let local: Vec<DVec3> = positions.iter().map(|p| (*p - mid) / extent).collect();
    let sphere = crate::fit::fit_sphere(&local).filter(|(_, r)| *r < FLAT_RADIUS);
    match sphere {
        Some((centre, _)) => {
            let directions: Vec<DVec3> = local
                .iter()
                .map(|p| (*p - centre).normalize_or_zero())
                .collect();
            let pole = directions.iter().sum::<DVec3>().normalize_or(DVec3::Z);
            let (e1, e2) = pole.any_orthonormal_pair();
            directions
                .iter()
                .map(|u| DVec2::new(u.dot(e1), u.dot(e2)) / (1.0 + u.dot(pole)).max(1e-12))
                .collect()
        }
        None => {
            let (e1, e2) = mean_axis.normalize_or(DVec3::Z).any_orthonormal_pair();
            local
                .iter()
                .map(|p| DVec2::new(p.dot(e1), p.dot(e2)))
                .collect()
        }
    }
}

/// Winds every triangle so that its normal agrees with the sum of its corners' axes; refuses a
/// triangulation whose chart folded (triangles of both windings).
fn orient(
    positions: &[DVec3],
    axes: &[DVec3],
    triangles: &mut [[u32; 3]],
) -> Result<(), ReconstructError> {
    let facing = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let axis: DVec3 = t.iter().map(|&v| axes[v as usize]).sum();
        (b - a).cross(c - a).dot(axis)
    };
    let against = triangles.iter().filter(|t| facing(t) < 0.0).count();
    if against * 2 > triangles.len() {
        triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    let folded = against.min(triangles.len() - against);
    if folded > 0 {
        return Err(ReconstructError::Folded { folded });
    }
    Ok(())
}
