//! Restricted Voronoi cells, approximated in each site's tangent plane.
//!
//! Neighbours are mapped into the plane by projecting and rescaling to their true 3D distance (a
//! first-order log map), the cell is the square around the site clipped by every bisector and by
//! the surface boundary. On a surface whose curvature radius is large against the lens spacing this
//! is the restricted cell to second order, and unlike a cell estimated from surface samples it has
//! no sampling noise, so relaxation can converge to a tolerance.

use crate::grid::PointGrid;
use crate::surface::BoundaryIndex;
use glam::{DVec2, DVec3};

/// Where a cell finds its site's neighbours: a grid, or lists kept between relaxation steps
/// ([`crate::sites::NeighbourLists`]).
pub(crate) trait Neighbours: Sync {
    /// Calls `f(j, distance)` for every site `j` (perhaps `i` itself) facing `normal` and strictly
    /// within `radius` of `sites[i]`.
    fn each_facing(
        &self,
        sites: &[DVec3],
        i: u32,
        normal: DVec3,
        radius: f64,
        f: &mut dyn FnMut(u32, f64),
    );
}

impl Neighbours for PointGrid {
    fn each_facing(
        &self,
        sites: &[DVec3],
        i: u32,
        normal: DVec3,
        radius: f64,
        f: &mut dyn FnMut(u32, f64),
    ) {
        self.for_each_facing(sites, sites[i as usize], normal, radius, f)
    }
}

/// What cut an edge of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EdgeSource {
    /// The bisector with this site.
    Site(u32),
    /// The surface boundary.
    Boundary,
    /// The initial search square: the cell was not closed by anything within the search radius.
    Open,
}

/// A site's cell in its tangent frame.
pub(crate) struct TangentCell {
    /// Tangent basis at the site.
    pub t1: DVec3,
    pub t2: DVec3,
    /// Counter-clockwise cell polygon, relative to the site; edge k runs from vertex k to k+1.
    pub vertices: Vec<DVec2>,
    pub edges: Vec<EdgeSource>,
    /// Every vertex lies within half the final search radius, so no unseen site could cut it.
    complete: bool,
}

/// A cell's area and its first and second moments about its site, in the tangent plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CellMoments {
    pub area: f64,
    /// Centroid relative to the site.
    pub centroid: DVec2,
    /// `∫ |y|² dy` over the cell, `y` measured from the site: the site's share of the CVT energy.
    pub energy: f64,
}

impl TangentCell {
    /// Summed over the triangles (site, v_k, v_k+1): each has area `A = cross / 2`, centroid
    /// `(v_k + v_k+1) / 3` and `∫|y|² = A (|v_k|² + |v_k+1|² + v_k·v_k+1) / 6`.
    pub fn moments(&self) -> CellMoments {
        let (mut area, mut first, mut energy) = (0.0, DVec2::ZERO, 0.0);
        for k in 0..self.vertices.len() {
            let (p, q) = (
                self.vertices[k],
                self.vertices[(k + 1) % self.vertices.len()],
            );
            let a = 0.5 * p.perp_dot(q);
            area += a;
            first += (p + q) * (a / 3.0);
            energy += a * (p.length_squared() + q.length_squared() + p.dot(q)) / 6.0;
        }
        let centroid = if area.abs() < 1e-300 {
            DVec2::ZERO
        } else {
            first / area
        };
        CellMoments {
            area,
            centroid,
            energy,
        }
    }

    /// Farthest distance from the site to its cell: the largest gap this site must cover.
    pub fn radius(&self) -> f64 {
        self.vertices.iter().map(|v| v.length()).fold(0.0, f64::max)
    }

    /// Whether something closed every side: a cell left open lies at a fold the tangent plane
    /// cannot see past (the sharp rim of a thin shell), and its centroid means nothing.
    pub fn is_closed(&self) -> bool {
        self.complete
    }

    /// Clips the cell to the regular octagon of inradius `reach` about its site: what bounds a cell
    /// that nothing closed.
    pub fn clip_to_octagon(&mut self, reach: f64) {
        let mut scratch = (Vec::with_capacity(16), Vec::with_capacity(16));
        for k in 0..8 {
            let angle = k as f64 * std::f64::consts::FRAC_PI_4;
            let n = DVec2::new(angle.cos(), angle.sin());
            clip(
                &mut self.vertices,
                &mut self.edges,
                &mut scratch,
                n,
                reach,
                EdgeSource::Open,
            );
        }
    }

    pub fn neighbours(&self) -> impl Iterator<Item = u32> + '_ {
        self.edges.iter().filter_map(|e| {
            if let EdgeSource::Site(j) = e {
                Some(*j)
            } else {
                None
            }
        })
    }
}

/// An orthonormal tangent basis for unit normal `n`.
pub(crate) fn tangent_basis(n: DVec3) -> (DVec3, DVec3) {
    let t1 = n.any_orthonormal_vector();
    (t1, n.cross(t1))
}

/// Maps `d` (an offset from the site, `length` long) into the tangent plane, keeping its 3D length.
pub(crate) fn to_tangent(d: DVec3, length: f64, t1: DVec3, t2: DVec3) -> DVec2 {
    let flat = DVec2::new(d.dot(t1), d.dot(t2));
    let len = flat.length();
    if len > 0.0 {
        flat * (length / len)
    } else {
        flat
    }
}

/// The cell of site `i`. `search` is the initial neighbour radius; it doubles until the cell is
/// provably complete (every vertex within half the radius) or the radius exceeds `max_search`.
pub(crate) fn tangent_cell(
    i: u32,
    sites: &[DVec3],
    normal: DVec3,
    near: &dyn Neighbours,
    boundary: Option<&BoundaryIndex>,
    search: f64,
    max_search: f64,
) -> TangentCell {
    let p = sites[i as usize];
    let (t1, t2) = tangent_basis(normal);
    let mut radius = search;
    loop {
        let mut neighbours: Vec<(f64, u32, DVec2)> = Vec::with_capacity(32);
        near.each_facing(sites, i, normal, radius, &mut |j, d| {
            if j != i && d > 0.0 {
                neighbours.push((d, j, to_tangent(sites[j as usize] - p, d, t1, t2)));
            }
        });
        neighbours.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let r = radius;
        let mut vertices = Vec::with_capacity(16);
        vertices.extend([
            DVec2::new(-r, -r),
            DVec2::new(r, -r),
            DVec2::new(r, r),
            DVec2::new(-r, r),
        ]);
        let mut edges = Vec::with_capacity(16);
        edges.extend([EdgeSource::Open; 4]);
        let mut scratch = (Vec::with_capacity(16), Vec::with_capacity(16));
        // The farthest vertex's distance, found again only when a clip changed the cell (the
        // root of the largest square is the largest root: the same value, one root).
        let reach_of = |v: &[DVec2]| {
            v.iter()
                .map(|v| v.length_squared())
                .fold(0.0, f64::max)
                .sqrt()
        };
        let mut reach = reach_of(&vertices);
        for &(d, j, q) in &neighbours {
            // A bisector farther than the farthest vertex cannot cut the cell.
            if 0.5 * d > reach {
                break;
            }
            let cut = clip(
                &mut vertices,
                &mut edges,
                &mut scratch,
                q,
                0.5 * q.length_squared(),
                EdgeSource::Site(j),
            );
            if cut {
                reach = reach_of(&vertices);
            }
        }
        if let Some(boundary) = boundary {
            for [a, b, inner] in boundary.edges_near(p, radius) {
                let (a2, b2, c2) = ((a - p), (b - p), (inner - p));
                let (a2, b2, c2) = (
                    DVec2::new(a2.dot(t1), a2.dot(t2)),
                    DVec2::new(b2.dot(t1), b2.dot(t2)),
                    DVec2::new(c2.dot(t1), c2.dot(t2)),
                );
                let dir = b2 - a2;
                if dir.length_squared() < 1e-24 * radius * radius {
                    continue;
                }
                // Keep the side of the edge's own face: outward normal is away from `inner`.
                let mut n = dir.perp();
                if n.dot(c2 - a2) > 0.0 {
                    n = -n;
                }
                clip(
                    &mut vertices,
                    &mut edges,
                    &mut scratch,
                    n,
                    n.dot(a2),
                    EdgeSource::Boundary,
                );
            }
        }
        let complete = vertices.iter().all(|v| v.length() <= 0.5 * radius);
        if complete || radius >= max_search {
            return TangentCell {
                t1,
                t2,
                vertices,
                edges,
                complete,
            };
        }
        radius *= 2.0;
    }
}

/// Clips a convex polygon to the half-plane `dot(n, x) <= offset`; the new edge gets `source`.
/// `scratch` holds the output buffers between calls, so clipping does not allocate. Returns
/// whether the half-plane cut anything off.
fn clip(
    vertices: &mut Vec<DVec2>,
    edges: &mut Vec<EdgeSource>,
    scratch: &mut (Vec<DVec2>, Vec<EdgeSource>),
    n: DVec2,
    offset: f64,
    source: EdgeSource,
) -> bool {
    let count = vertices.len();
    let side = |k: usize| n.dot(vertices[k]) - offset;
    if (0..count).all(|k| side(k) <= 0.0) {
        return false;
    }
    let (out_v, out_e) = scratch;
    out_v.clear();
    out_e.clear();
    for k in 0..count {
        let k1 = (k + 1) % count;
        let (p, q, sp, sq) = (vertices[k], vertices[k1], side(k), side(k1));
        if sp <= 0.0 {
            out_v.push(p);
            out_e.push(edges[k]);
        }
        if (sp <= 0.0) != (sq <= 0.0) {
            let t = sp / (sp - sq);
            out_v.push(p + (q - p) * t);
            // Entering the kept side: the old edge continues; leaving it: the clip line starts.
            out_e.push(if sp <= 0.0 { source } else { edges[k] });
        }
    }
    std::mem::swap(vertices, out_v);
    std::mem::swap(edges, out_e);
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A patch of a perfect hexagonal lattice of spacing `a` in the plane z = 0.
    pub(crate) fn hex_patch(a: f64, rows: i32) -> Vec<DVec3> {
        let mut points = Vec::new();
        for j in -rows..=rows {
            for i in -rows..=rows {
                points.push(DVec3::new(
                    (i as f64 + 0.5 * (j & 1) as f64) * a,
                    j as f64 * a * 3f64.sqrt() / 2.0,
                    0.0,
                ));
            }
        }
        points
    }

    #[test]
    fn cell_of_a_hexagonal_lattice_site_is_the_regular_hexagon() {
        let a = 0.1;
        let sites = hex_patch(a, 4);
        let centre = sites.iter().position(|p| p.length() < 1e-12).unwrap() as u32;
        let grid = PointGrid::new(&sites, 2.5 * a);
        let cell = tangent_cell(centre, &sites, DVec3::Z, &grid, None, 1.6 * a, 10.0);
        assert_eq!(cell.vertices.len(), 6);
        assert_eq!(cell.neighbours().count(), 6);
        assert!(cell.moments().centroid.length() < 1e-12);
        assert!((cell.radius() - a / 3f64.sqrt()).abs() < 1e-12);
        let area: f64 = (0..6)
            .map(|k| cell.vertices[k].perp_dot(cell.vertices[(k + 1) % 6]))
            .sum::<f64>()
            / 2.0;
        assert!(
            (area - a * a * 3f64.sqrt() / 2.0).abs() < 1e-12,
            "the cell has the lattice's area per site"
        );
        // A regular hexagon of side s has polar moment 5√3 s⁴ / 8; here s = a / √3.
        let m = cell.moments();
        assert!((m.area - a * a * 3f64.sqrt() / 2.0).abs() < 1e-12);
        assert!((m.energy - 5.0 * 3f64.sqrt() * a.powi(4) / 72.0).abs() < 1e-15);
    }

    #[test]
    fn off_centre_site_moves_toward_its_centroid() {
        let a = 0.1;
        let mut sites = hex_patch(a, 3);
        let centre = sites.iter().position(|p| p.length() < 1e-12).unwrap();
        sites[centre] = DVec3::new(0.2 * a, 0.0, 0.0);
        let grid = PointGrid::new(&sites, 2.5 * a);
        let cell = tangent_cell(centre as u32, &sites, DVec3::Z, &grid, None, 1.6 * a, 10.0);
        let c = cell.moments().centroid;
        let step = cell.t1 * c.x + cell.t2 * c.y;
        assert!(
            step.x < 0.0 && step.x > -0.2 * a,
            "Lloyd moves it back toward the lattice site: {step}"
        );
    }
}
