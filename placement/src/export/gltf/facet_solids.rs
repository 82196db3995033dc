//! Facet lenses as closed solids for the glTF export: each lens's corneal lens over its facet
//! polygon, and its crystalline cone behind it, the geometry the renderers trace
//! ([`FacetLens::scaled`]).
//!
//! - **The lens**: the outer spherical cap and the inner one over the facet polygon (the polygon's
//!   fan, each triangle cut in `rings` rows), joined by walls along the lens's axis at the
//!   polygon's edges. Where the two surfaces would cross (a facet's corners, in a strongly curved
//!   lens) the solid has no thickness, as in the model.
//! - **The cone**: glass of the cone's index from just under the lens's inner surface to
//!   [`CONE_BELOW`] spacings past the back focal plane, so that the rhabdom disk and the pigment
//!   shell at that plane lie inside it. Its top is glass; its walls and floor are the screening
//!   pigment (a mesh of their own, in the pigment's material), as the renderers model the cone:
//!   light in it ends on its own lens's rhabdom plane, the rhabdom or the pigment, never in a
//!   neighbour's cone. (Walls of glass against air reflected the light that grazed them totally,
//!   a light guide the model does not have: in Cycles the bee's eye seen head-on came out
//!   mottled away from the pupil.) Its walls follow the eye's axes as they converge inward
//!   (a field blended from the lenses' own axes, nearly the same at the copies of a vertex that
//!   neighbouring facets share), and its polygon is pulled in by [`CONE_INSET`] spacings: each
//!   facet lies in its own lens's tangent plane, so neighbouring facets cross a little in space,
//!   and glass overlapping glass refracts wrongly in a path tracer, where a film of air between
//!   near-parallel walls changes no direction. (On 800 lenses of the hemisphere, 2 of 15,466
//!   points sampled in the cones lie in two; 1,384 without the inset.) The lenses themselves keep
//!   their facets, as the renderers bound them: there 0.75% of the points lie in two, slivers at
//!   the shared edges.
//!
//! glTF has no nested media: every solid is glass in air. So each cone starts [`CONE_GAP`] under
//! its lens, a film of air that Snell's law crosses without changing the light's direction
//! (n sin θ is kept through parallel surfaces), except past the lens glass's critical angle
//! against air, which light focused by the lens does not reach; Fresnel reflects at two surfaces
//! there instead of one (5.5% at normal incidence with Drosophila's indices, against 0.16%).

use super::shapes::{lens_points, Shape};
use crate::facets::facet_frame;
use crate::grid::PointGrid;
use crate::layout::LensLayout;
use crate::FacetLens;
use glam::{DVec2, DVec3};

/// The air between a lens's inner surface and its cone, in lens spacings.
///
/// Value: 0.001 (thin against a lens, thick against f32's rounding of an eye's coordinates).
pub const CONE_GAP: f64 = 1e-3;

/// How far the cones reach past the back focal plane, in lens spacings: the rhabdom disks (lifted
/// clear of the shell by at most a few hundredths of a radius) and the pigment shell lie inside.
///
/// Value: 0.25.
pub const CONE_BELOW: f64 = 0.25;

/// How far each cone's facet polygon is pulled in toward its centre, in lens spacings.
///
/// Value: 0.03 (what it does measured in the module docs).
pub const CONE_INSET: f64 = 0.03;

/// How far the axes that steer the cones' walls are gathered from, in lens spacings: a facet's
/// vertex and its neighbours' copies of it see the same few lenses.
const AXIS_FIELD_REACH: f64 = 1.5;

/// Every lens's corneal lens, every cone's glass top, and every cone's pigment walls and floor,
/// each as one mesh (relative to the layout's origin; a cone's two close it).
pub struct FacetSolids {
    pub lenses: Shape,
    pub cones: Shape,
    pub cone_walls: Shape,
    /// The lenses built: those with a facet (a lens without one, at a rim the bake could not
    /// close, has no facet lens in the renderers either).
    pub count: usize,
    /// The thickest lens on its axis and the deepest cone, for the materials' volumes.
    pub thickness: f64,
    pub cone_depth: f64,
}

/// A mesh being built: vertices with normals, and triangles, degenerate ones left out.
#[derive(Default)]
struct Builder {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    points: Vec<DVec3>,
}

impl Builder {
    fn vertex(&mut self, p: DVec3, n: DVec3) -> u32 {
        self.positions.push(p.as_vec3().to_array());
        self.normals
            .push(n.normalize_or(DVec3::Z).as_vec3().to_array());
        self.points.push(p);
        self.points.len() as u32 - 1
    }

    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        let [pa, pb, pc] = [a, b, c].map(|i| self.points[i as usize]);
        let scale = (pb - pa).length().max((pc - pa).length());
        if (pb - pa).cross(pc - pa).length() > 1e-9 * scale * scale {
            self.triangles.push([a, b, c]);
        }
    }

    fn finish(self) -> Shape {
        Shape {
            positions: self.positions,
            normals: self.normals,
            triangles: self.triangles,
        }
    }
}

/// A facet polygon's fan grid: the centre, then ring after ring out to the polygon (ring `i` of
/// `rings` holds `K i` points, `i / rings` of the way out along each fan triangle).
struct FanGrid {
    points: Vec<DVec2>,
    sides: usize,
    rings: usize,
}

impl FanGrid {
    fn new(polygon: &[[f32; 2]], rings: usize, inset: f64) -> FanGrid {
        let v: Vec<DVec2> = polygon
            .iter()
            .map(|p| {
                let p = DVec2::from(p.map(f64::from));
                p * (1.0 - inset / p.length().max(inset * 2.0))
            })
            .collect();
        let k = v.len();
        let mut points = vec![DVec2::ZERO];
        for i in 1..=rings {
            for m in 0..k * i {
                let (side, j) = (m / i, m % i);
                let a = j as f64 / i as f64;
                let on_edge = v[side] * (1.0 - a) + v[(side + 1) % k] * a;
                points.push(on_edge * (i as f64 / rings as f64));
            }
        }
        FanGrid {
            points,
            sides: k,
            rings,
        }
    }

    /// Index of point `m` of ring `i` (wrapping round the ring).
    fn at(&self, i: usize, m: usize) -> usize {
        if i == 0 {
            return 0;
        }
        1 + self.sides * i * (i - 1) / 2 + m % (self.sides * i)
    }

    /// Triangles counter-clockwise about the axis, as grid indices.
    fn triangles(&self) -> Vec<[usize; 3]> {
        let mut out = Vec::new();
        for side in 0..self.sides {
            for i in 0..self.rings {
                let outer = |j: usize| self.at(i + 1, side * (i + 1) + j);
                let inner = |j: usize| self.at(i, side * i + j);
                for j in 0..=i {
                    out.push([outer(j), outer(j + 1), inner(j)]);
                }
                for j in 0..i {
                    out.push([inner(j), outer(j + 1), inner(j + 1)]);
                }
            }
        }
        out
    }

    /// The outermost ring's grid indices, counter-clockwise.
    fn rim(&self) -> Vec<usize> {
        (0..self.sides * self.rings)
            .map(|m| self.at(self.rings, m))
            .collect()
    }
}

/// Adds a cap over `grid`: `place` gives each grid point's position and outward normal; `up`
/// says whether the outward side is the axis's (the triangles then wind counter-clockwise).
fn cap(
    out: &mut Builder,
    grid: &FanGrid,
    up: bool,
    place: impl Fn(DVec2) -> (DVec3, DVec3),
) -> Vec<u32> {
    let ids: Vec<u32> = grid
        .points
        .iter()
        .map(|&q| {
            let (p, n) = place(q);
            out.vertex(p, n)
        })
        .collect();
    for [a, b, c] in grid.triangles() {
        let [a, b, c] = [a, b, c].map(|g| ids[g]);
        if up {
            out.triangle(a, b, c);
        } else {
            out.triangle(a, c, b);
        }
    }
    ids
}

/// Adds the walls between rim loops `top` and `bottom` (counter-clockwise about the axis, point
/// for point), flat-shaded and facing outward.
fn walls(out: &mut Builder, top: &[DVec3], bottom: &[DVec3]) {
    let n = top.len();
    for m in 0..n {
        let (a, b) = (top[m], top[(m + 1) % n]);
        let (c, d) = (bottom[(m + 1) % n], bottom[m]);
        let normal = (b - a)
            .cross(d - a)
            .try_normalize()
            .or((c - d).cross(a - d).try_normalize())
            .unwrap_or(DVec3::Z);
        let ids = [a, b, c, d].map(|p| out.vertex(p, -normal));
        out.triangle(ids[0], ids[3], ids[1]);
        out.triangle(ids[1], ids[3], ids[2]);
    }
}

/// The lens and cone solids of every lens of `layout` with facets, `model` scaled to each
/// ([`FacetLens::scaled`]), each fan triangle of a cap cut in `rings` rows.
pub fn facet_solids(layout: &LensLayout, model: &FacetLens, rings: u32) -> FacetSolids {
    let rings = rings.max(1) as usize;
    let (centres, axes, spacing) = lens_points(layout);
    let grid = PointGrid::new(&centres, spacing);
    // The eye's axes at a point: the lenses' near it, weighted by nearness.
    let axis_at = |p: DVec3, own: DVec3, reach: f64| {
        let mut sum = DVec3::ZERO;
        grid.for_each_within(&centres, p, reach, |i, d| {
            let w = 1.0 - d / reach;
            sum += axes[i as usize] * w * w;
        });
        sum.try_normalize()
            .filter(|a| a.dot(own) > 0.0)
            .unwrap_or(own)
    };
    let (mut lenses, mut cones, mut walls_of_cones) =
        (Builder::default(), Builder::default(), Builder::default());
    let (mut thickness, mut cone_depth, mut count) = (0.0f64, 0.0f64, 0);
    let facets = layout.facets();
    for (i, lens) in layout.lenses.iter().enumerate() {
        let polygon = facets.polygon(i);
        if polygon.len() < 3 {
            continue;
        }
        let (apex, axis) = (centres[i], axes[i]);
        let (t1, t2) = facet_frame(axis);
        let lens_spacing = lens.spacing as f64;
        let s = model.scaled(lens_spacing, facets.ranges[i].reach as f64);
        let (r1, r2, t) = (s.outer_radius, s.inner_radius, s.thickness);
        let outer_centre = apex - axis * r1;
        let inner_centre = apex - axis * (t - r2);
        let outer_z = |rho: f64| -(r1 - (r1 * r1 - rho * rho).max(0.0).sqrt());
        let inner_z = |rho: f64| {
            let z = if rho < r2 {
                -t + r2 - (r2 * r2 - rho * rho).sqrt()
            } else {
                f64::INFINITY
            };
            z.min(outer_z(rho))
        };
        let at = |q: DVec2, z: f64| apex + t1 * q.x + t2 * q.y + axis * z;
        let fan = FanGrid::new(polygon, rings, 0.0);
        let cone_fan = FanGrid::new(polygon, rings, CONE_INSET * lens_spacing);
        let rim = fan.rim();

        // The lens: outer cap, inner cap, walls along the axis.
        let outer = cap(&mut lenses, &fan, true, |q| {
            let p = at(q, outer_z(q.length()));
            (p, p - outer_centre)
        });
        let inner = cap(&mut lenses, &fan, false, |q| {
            let p = at(q, inner_z(q.length()));
            (p, p - inner_centre)
        });
        let loop_of = |out: &Builder, ids: &[u32]| -> Vec<DVec3> {
            rim.iter().map(|&g| out.points[ids[g] as usize]).collect()
        };
        let (top, bottom) = (loop_of(&lenses, &outer), loop_of(&lenses, &inner));
        walls(&mut lenses, &top, &bottom);
        thickness = thickness.max(t);

        // The cone: from a film of air under the lens to past the back focal plane.
        let gap = CONE_GAP * lens_spacing;
        let floor = s.rhabdom_depth + CONE_BELOW * lens_spacing;
        let top_ids = cap(&mut cones, &cone_fan, true, |q| {
            let p = at(q, inner_z(q.length()) - gap);
            (p, inner_centre - p)
        });
        let top = loop_of(&cones, &top_ids);
        let down_to_floor = |p: DVec3| {
            let d = axis_at(p, axis, AXIS_FIELD_REACH * lens_spacing);
            let depth = floor + (p - apex).dot(axis);
            p - d * (depth / d.dot(axis))
        };
        let bottom: Vec<DVec3> = top.iter().map(|&p| down_to_floor(p)).collect();
        let pigment = &mut walls_of_cones;
        walls(pigment, &top, &bottom);
        let centre = down_to_floor(at(DVec2::ZERO, -t - gap));
        let c = pigment.vertex(centre, -axis);
        let ring: Vec<u32> = bottom.iter().map(|&p| pigment.vertex(p, -axis)).collect();
        for m in 0..ring.len() {
            pigment.triangle(c, ring[(m + 1) % ring.len()], ring[m]);
        }
        cone_depth = cone_depth.max(floor - t);
        count += 1;
    }
    FacetSolids {
        lenses: lenses.finish(),
        cones: cones.finish(),
        cone_walls: walls_of_cones.finish(),
        thickness,
        cone_depth,
        count,
    }
}
