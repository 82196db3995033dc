//! Edge flips toward the smoothest triangulation of the centres (a data-dependent triangulation,
//! Dyn, Levin & Rippa 1990): the chart's Delaunay triangles are the best shapes in the chart, but
//! measured centres are not smooth in depth, and across a non-planar quad one diagonal makes a
//! valley where the other makes a ridge. An interior edge is flipped when that lowers the largest
//! angle between neighbouring faces' normals over the quad's five edges, and only where the quad is
//! convex in the chart, so the surface stays a one-to-one image of the chart (no fold), and never
//! into a sliver.

use glam::{DVec2, DVec3};
use std::collections::HashMap;

/// At most this many sweeps over the edges; each flip strictly lowers a local maximum, so this
/// bounds only pathological inputs.
const MAX_SWEEPS: usize = 32;

type Edge = (u32, u32);

fn key(a: u32, b: u32) -> Edge {
    (a.min(b), a.max(b))
}

struct Mesh<'a> {
    positions: &'a [DVec3],
    chart: &'a [DVec2],
    triangles: Vec<[u32; 3]>,
    faces: HashMap<Edge, [usize; 2]>,
    sliver: f64,
}

const NONE: usize = usize::MAX;

impl Mesh<'_> {
    fn normal(&self, t: [u32; 3]) -> DVec3 {
        let [a, b, c] = t.map(|v| self.positions[v as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    }

    fn chart_area(&self, t: [u32; 3]) -> f64 {
        let [a, b, c] = t.map(|v| self.chart[v as usize]);
        (b - a).perp_dot(c - a)
    }

    /// The face across edge `e` from face `from` (NONE at the boundary).
    fn across(&self, e: Edge, from: usize) -> usize {
        self.faces
            .get(&e)
            .map_or(NONE, |f| if f[0] == from { f[1] } else { f[0] })
    }

    /// Angle between the normal `n` and that of face `other` (0 when there is none).
    fn angle(&self, n: DVec3, other: usize) -> f64 {
        if other == NONE {
            return 0.0;
        }
        n.dot(self.normal(self.triangles[other]))
            .clamp(-1.0, 1.0)
            .acos()
    }

    /// `t` rotated so that it starts `a, b`.
    fn starting(t: [u32; 3], a: u32, b: u32) -> Option<[u32; 3]> {
        (0..3)
            .map(|k| [t[k], t[(k + 1) % 3], t[(k + 2) % 3]])
            .find(|r| r[0] == a && r[1] == b)
    }

    fn replace(&mut self, e: Edge, old: usize, new: usize) {
        if let Some(f) = self.faces.get_mut(&e) {
            for slot in f.iter_mut() {
                if *slot == old {
                    *slot = new;
                    return;
                }
            }
        }
    }

    /// Flips edge `e` if that lowers the largest fold over its quad; returns whether it did.
    fn try_flip(&mut self, e: Edge) -> bool {
        let Some(&[f, g]) = self.faces.get(&e) else {
            return false;
        };
        if g == NONE || f == NONE {
            return false;
        }
        let (a, b) = e;
        // Orient so that f runs a→b→c and g runs b→a→d.
        let tf = self.triangles[f];
        let (f, g, a, b) = match Self::starting(tf, a, b) {
            Some(_) => (f, g, a, b),
            None => (f, g, b, a),
        };
        let (Some([_, _, c]), Some([_, _, d])) = (
            Self::starting(self.triangles[f], a, b),
            Self::starting(self.triangles[g], b, a),
        ) else {
            return false;
        };
        let (new_f, new_g) = ([c, a, d], [d, b, c]);
        let sign = self.chart_area(self.triangles[f]).signum();
        if self.chart_area(new_f) * sign <= 0.0 || self.chart_area(new_g) * sign <= 0.0 {
            return false;
        }
        // Smoothness bought with slivers is no gain: a sliver's normal is noise.
        let worst = shape(self.positions, new_f).min(shape(self.positions, new_g));
        if worst
            < self
                .sliver
                .min(shape(self.positions, tf).min(shape(self.positions, self.triangles[g])))
        {
            return false;
        }
        let (nf, ng) = (
            self.normal(self.triangles[f]),
            self.normal(self.triangles[g]),
        );
        let outer = [
            (key(b, c), f),
            (key(c, a), f),
            (key(a, d), g),
            (key(d, b), g),
        ];
        let before = outer
            .iter()
            .map(|&(edge, face)| {
                let n = if face == f { nf } else { ng };
                self.angle(n, self.across(edge, face))
            })
            .fold(nf.dot(ng).clamp(-1.0, 1.0).acos(), f64::max);
        let (mf, mg) = (self.normal(new_f), self.normal(new_g));
        let after = [
            (key(c, a), f, mf),
            (key(a, d), g, mf),
            (key(d, b), g, mg),
            (key(b, c), f, mg),
        ]
        .iter()
        .map(|&(edge, face, n)| self.angle(n, self.across(edge, face)))
        .fold(mf.dot(mg).clamp(-1.0, 1.0).acos(), f64::max);
        if after >= before - 1e-12 {
            return false;
        }
        // new_f takes f's slot, new_g takes g's; edges a-d and b-c change faces.
        self.triangles[f] = new_f;
        self.triangles[g] = new_g;
        self.faces.remove(&e);
        self.faces.insert(key(c, d), [f, g]);
        self.replace(key(a, d), g, f);
        self.replace(key(b, c), f, g);
        true
    }
}

/// Flips interior edges of `triangles` (over `positions`, planar in `chart`) toward the smoothest
/// surface; deterministic for its input.
pub(super) fn smoothest(
    positions: &[DVec3],
    chart: &[DVec2],
    triangles: Vec<[u32; 3]>,
    sliver: f64,
) -> Vec<[u32; 3]> {
    let mut faces: HashMap<Edge, [usize; 2]> = HashMap::new();
    for (i, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let slot = faces.entry(key(t[k], t[(k + 1) % 3])).or_insert([NONE; 2]);
            if slot[0] == NONE {
                slot[0] = i;
            } else {
                slot[1] = i;
            }
        }
    }
    let mut mesh = Mesh {
        positions,
        chart,
        triangles,
        faces,
        sliver,
    };
    for _ in 0..MAX_SWEEPS {
        let mut edges: Vec<Edge> = mesh
            .faces
            .iter()
            .filter(|(_, f)| f[1] != NONE)
            .map(|(e, _)| *e)
            .collect();
        edges.sort_unstable();
        let flips = edges.into_iter().filter(|&e| mesh.try_flip(e)).count();
        if flips == 0 {
            break;
        }
    }
    mesh.triangles
}

/// Twice a triangle's area over its longest edge squared: 0.87 equilateral, near 0 a sliver.
pub(super) fn shape(positions: &[DVec3], t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|v| positions[v as usize]);
    let longest = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    (b - a).cross(c - a).length() / longest.max(f64::MIN_POSITIVE)
}

/// Peels slivers (shape below `sliver`) off the rim: a rim triangle with one boundary edge whose
/// third corner is interior can go without taking a lens off the surface or cutting the disc
/// (its corner joins the rim). Such slivers are the hull's reach across a gap between rim lenses.
pub(super) fn peel_rim(
    positions: &[DVec3],
    mut triangles: Vec<[u32; 3]>,
    sliver: f64,
) -> Vec<[u32; 3]> {
    loop {
        let mut uses: HashMap<Edge, usize> = HashMap::new();
        for t in &triangles {
            for k in 0..3 {
                *uses.entry(key(t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        let mut on_rim = vec![false; positions.len()];
        for (&(a, b), &n) in &uses {
            if n == 1 {
                on_rim[a as usize] = true;
                on_rim[b as usize] = true;
            }
        }
        let peel: Vec<bool> = triangles
            .iter()
            .map(|t| {
                let open: Vec<usize> = (0..3)
                    .filter(|&k| uses[&key(t[k], t[(k + 1) % 3])] == 1)
                    .collect();
                open.len() == 1
                    && !on_rim[t[(open[0] + 2) % 3] as usize]
                    && shape(positions, *t) < sliver
            })
            .collect();
        // One sliver per corner a sweep: two peeled at once could both bring the same corner to the rim.
        let mut corner_taken = vec![false; positions.len()];
        let mut any = false;
        let mut keep = Vec::with_capacity(triangles.len());
        for (t, p) in triangles.iter().zip(&peel) {
            let apex = (0..3)
                .find(|&k| uses[&key(t[k], t[(k + 1) % 3])] == 1)
                .map(|k| t[(k + 2) % 3] as usize);
            match apex {
                Some(v) if *p && !corner_taken[v] => {
                    corner_taken[v] = true;
                    any = true;
                }
                _ => keep.push(*t),
            }
        }
        triangles = keep;
        if !any {
            return triangles;
        }
    }
}
