//! Packing metrics: how close a lens set is to the hexagonal lattice of real compound eyes.
//!
#![doc = include_str!("../METRICS.md")]

use crate::sites::SiteCells;
use crate::surface::{BoundaryIndex, Surface, SurfacePoint};
use crate::voronoi::EdgeSource;
use rayon::prelude::*;

/// The packing figures of a lens set; see the module docs for each.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Packing {
    pub lenses: usize,
    pub interior_lenses: usize,
    pub spacing: f64,
    pub rho: f64,
    pub nn_cv: f64,
    pub coverage: f64,
    pub valence6: f64,
    /// Fractions of interior lenses with 5 and 7 Delaunay neighbours (the usual defects).
    pub valence5: f64,
    pub valence7: f64,
    /// Interior lenses whose cell no neighbour closed (at a sharp fold); left out of `coverage`.
    pub open_cells: usize,
}

/// What the metrics need to know about one lens.
struct LensMeasure {
    nearest: f64,
    interior: bool,
    /// Farthest point of its Voronoi cell, if the cell is closed (interior lenses only).
    cell_radius: Option<f64>,
    /// Delaunay neighbours (interior lenses only, else 0).
    valence: usize,
}

fn measure_each(cells: &SiteCells) -> Vec<LensMeasure> {
    let (a, search, sites, boundary) = (cells.spacing, cells.search, &cells.sites, cells.boundary);
    (0..sites.positions.len())
        .into_par_iter()
        .map(|i| {
            let p = sites.positions[i];
            let nearest = cells.nearest[i].unwrap_or(0.0);
            let interior = boundary.is_none_or(|b| b.distance_within(p, 2.0 * a).is_none());
            if !interior {
                return LensMeasure {
                    nearest,
                    interior,
                    cell_radius: None,
                    valence: 0,
                };
            }
            let cell = &cells.cells[i];
            // By duality a site's Voronoi neighbours are its Delaunay neighbours: the cell names
            // them, so no triangulation is built (a test checks the two agree). The valence counts
            // the lens's neighbours, not where the surface ends: where a boundary edge within the
            // search cut the cell (on a scanned eye's ragged rim, a far edge seen in the tangent
            // plane can cut it away whole), the cell without the boundary names them.
            let cut = cell.vertices.is_empty() || cell.edges.contains(&EdgeSource::Boundary);
            let valence = if cut {
                sites.cell(i, None, search).neighbours().count()
            } else {
                cell.neighbours().count()
            };
            LensMeasure {
                nearest,
                interior,
                cell_radius: cell.is_closed().then(|| cell.radius()),
                valence,
            }
        })
        .collect()
}

/// Measures the packing of lens centres `points` on `surface`.
pub fn measure_packing(
    surface: &Surface,
    boundary: Option<&BoundaryIndex>,
    points: &[SurfacePoint],
) -> Packing {
    packing_of(&SiteCells::new(surface, boundary, points))
}

/// [`measure_packing`] from the sites' cells, found already.
pub(crate) fn packing_of(cells: &SiteCells) -> Packing {
    let n = cells.sites.positions.len();
    let a = cells.spacing;
    if n < 2 {
        return Packing {
            lenses: n,
            spacing: a,
            ..Packing::default()
        };
    }
    let each = measure_each(cells);
    let nn: Vec<f64> = each.iter().map(|e| e.nearest).collect();
    let mean = nn.iter().sum::<f64>() / n as f64;
    let var = nn.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n as f64;
    let interior: Vec<&LensMeasure> = each.iter().filter(|e| e.interior).collect();
    let fraction = |v: usize| {
        interior.iter().filter(|e| e.valence == v).count() as f64 / interior.len().max(1) as f64
    };
    Packing {
        lenses: n,
        interior_lenses: interior.len(),
        spacing: a,
        rho: nn.iter().copied().fold(f64::INFINITY, f64::min) / a,
        nn_cv: var.sqrt() / mean,
        coverage: interior
            .iter()
            .filter_map(|e| e.cell_radius)
            .fold(0.0, f64::max)
            / a,
        valence6: fraction(6),
        valence5: fraction(5),
        valence7: fraction(7),
        open_cells: interior.iter().filter(|e| e.cell_radius.is_none()).count(),
    }
}

/// Each lens's number of Delaunay neighbours in its tangent plane, for interior lenses (`None`
/// within `2a` of the boundary), as counted by `valence6`.
pub fn lens_valences(
    surface: &Surface,
    boundary: Option<&BoundaryIndex>,
    points: &[SurfacePoint],
) -> Vec<Option<usize>> {
    measure_each(&SiteCells::new(surface, boundary, points))
        .into_iter()
        .map(|e| e.interior.then_some(e.valence))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::PointGrid;
    use crate::surface::{ClosestPoint, SurfaceOptions};
    use crate::voronoi::{tangent_basis, to_tangent};
    use glam::DVec3;
    use spade::{DelaunayTriangulation, Point2, Triangulation};

    #[test]
    fn perfect_hexagonal_lattice_scores_the_documented_ideal() {
        // A lattice whose points each own one hexagonal cell of area sqrt(3)/2 a²: a square of side L
        // holding N points has hex spacing a exactly when N = 2 L² / (sqrt(3) a²).
        let a = 0.05;
        let (nx, ny) = (40, 46);
        let (w, h) = (nx as f64 * a, ny as f64 * a * 3f64.sqrt() / 2.0);
        let mesh = crate::procedural::rectangle(w, h);
        let surface = Surface::new(&mesh, &SurfaceOptions::DEFAULT).unwrap();
        let closest = ClosestPoint::new(&surface);
        let points: Vec<SurfacePoint> = (0..ny)
            .flat_map(|j| {
                (0..nx).map(move |i| {
                    DVec3::new(
                        (i as f64 + 0.25 + 0.5 * (j & 1) as f64) * a,
                        (j as f64 + 0.5) * a * 3f64.sqrt() / 2.0,
                        0.0,
                    )
                })
            })
            .map(|p| closest.query(&surface, p, None))
            .collect();
        let boundary = BoundaryIndex::new(&surface, 0.25 * a, 2.5 * a);
        let p = measure_packing(&surface, Some(&boundary), &points);
        assert!((p.spacing - a).abs() < 1e-12, "spacing {}", p.spacing);
        assert!((p.rho - 1.0).abs() < 1e-9, "rho {}", p.rho);
        assert!(p.nn_cv < 1e-9, "nn_cv {}", p.nn_cv);
        assert!(
            (p.coverage - 1.0 / 3f64.sqrt()).abs() < 1e-9,
            "coverage {}",
            p.coverage
        );
        assert_eq!(p.valence6, 1.0);
        assert!(p.interior_lenses > 0 && p.interior_lenses < points.len());
    }

    /// Independent of the cells: spade's Delaunay triangulation of the neighbourhood.
    fn delaunay_valence(
        sites: &[DVec3],
        i: usize,
        normal: DVec3,
        grid: &PointGrid,
        search: f64,
    ) -> usize {
        let p = sites[i];
        let (t1, t2) = tangent_basis(normal);
        let mut triangulation: DelaunayTriangulation<Point2<f64>> = DelaunayTriangulation::new();
        let Ok(centre) = triangulation.insert(Point2::new(0.0, 0.0)) else {
            return 0;
        };
        let mut ok = true;
        grid.for_each_facing(sites, p, normal, search, |j, d| {
            if j as usize != i && d > 0.0 {
                let q = to_tangent(sites[j as usize] - p, sites[j as usize].distance(p), t1, t2);
                ok &= triangulation.insert(Point2::new(q.x, q.y)).is_ok();
            }
        });
        if !ok {
            return 0;
        }
        triangulation.vertex(centre).out_edges().count()
    }

    #[test]
    fn voronoi_valence_is_the_delaunay_valence() {
        use rand::{RngExt, SeedableRng};
        let mesh = crate::procedural::rectangle(1.0, 1.0);
        let surface = Surface::new(&mesh, &SurfaceOptions::DEFAULT).unwrap();
        let closest = ClosestPoint::new(&surface);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let points: Vec<SurfacePoint> = (0..2000)
            .map(|_| DVec3::new(rng.random(), rng.random(), 0.0))
            .map(|p| closest.query(&surface, p, None))
            .collect();
        let a = surface.hex_spacing(points.len());
        let boundary = BoundaryIndex::new(&surface, 0.25 * a, 2.5 * a);
        let valences = lens_valences(&surface, Some(&boundary), &points);
        let sites = crate::sites::Sites::new(&surface, &points, 2.5 * a);
        let mut interior = 0;
        for (i, v) in valences.iter().enumerate() {
            if let Some(v) = v {
                // Every site within reach: random points have cells whose neighbours lie beyond
                // the 2.5 a a lattice needs (the cells' search widens for them; spade's must too).
                let expected =
                    delaunay_valence(&sites.positions, i, sites.normals[i], &sites.grid, 10.0 * a);
                assert_eq!(*v, expected, "lens {i}");
                interior += 1;
            }
        }
        // Random points have many 4-, 5-, 7- and 8-valent sites: the check is not a lattice's.
        assert!(interior > 1000, "{interior} interior lenses");
    }
}
