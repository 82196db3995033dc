//! What makes a rebuilt eye a surface: a disc (one boundary loop, Euler characteristic 1),
//! manifold, with no fold.

use glam::DVec3;
use std::collections::HashMap;

/// The topology and smoothness of a triangle set.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Topology {
    pub vertices: usize,
    pub edges: usize,
    pub faces: usize,
    /// `V − E + F` over the vertices the faces use: 1 for a disc.
    pub euler: i64,
    /// Connected loops of boundary edges (edges of one face): 1 for a disc.
    pub boundary_loops: usize,
    /// Edges of more than two faces.
    pub non_manifold_edges: usize,
    /// Vertices whose faces form more than one fan (two sheets touching at a point).
    pub non_manifold_vertices: usize,
    /// The largest angle between the normals of two faces sharing an edge, in degrees, over faces
    /// that are not slivers (a sliver's three corners are nearly in line, so its normal is noise).
    pub max_fold_degrees: f64,
    /// Faces flatter than the sliver shape (see [`super::ReconstructOptions::sliver`]).
    pub slivers: usize,
}

impl Topology {
    /// One boundary loop, Euler characteristic 1, manifold: a topological disc.
    pub fn is_disc(&self) -> bool {
        self.euler == 1
            && self.boundary_loops == 1
            && self.non_manifold_edges == 0
            && self.non_manifold_vertices == 0
    }
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (a, b) = (find(parent, a), find(parent, b));
    if a != b {
        parent[a.max(b)] = a.min(b);
    }
}

/// Measures `triangles` over `positions`; faces of shape below `sliver` are counted apart (see
/// [`Topology::max_fold_degrees`]).
pub fn topology(positions: &[DVec3], triangles: &[[u32; 3]], sliver: f64) -> Topology {
    let is_sliver: Vec<bool> = triangles
        .iter()
        .map(|t| super::flip::shape(positions, *t) < sliver)
        .collect();
    let mut edge_faces: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (f, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edge_faces.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let mut used = vec![false; positions.len()];
    triangles
        .iter()
        .flatten()
        .for_each(|&v| used[v as usize] = true);
    let vertices = used.iter().filter(|u| **u).count();

    let normal = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let mut boundary = (0..positions.len()).collect::<Vec<_>>();
    let mut boundary_vertices = vec![false; positions.len()];
    let mut max_fold = 0.0f64;
    let mut non_manifold_edges = 0;
    for (&(a, b), faces) in &edge_faces {
        match faces.len() {
            1 => {
                union(&mut boundary, a as usize, b as usize);
                boundary_vertices[a as usize] = true;
                boundary_vertices[b as usize] = true;
            }
            2 if is_sliver[faces[0]] || is_sliver[faces[1]] => {}
            2 => {
                let cos = normal(&triangles[faces[0]]).dot(normal(&triangles[faces[1]]));
                max_fold = max_fold.max(cos.clamp(-1.0, 1.0).acos().to_degrees());
            }
            _ => non_manifold_edges += 1,
        }
    }
    let boundary_loops = (0..positions.len())
        .filter(|&v| boundary_vertices[v] && find(&mut boundary, v) == v)
        .count();

    // A vertex is manifold when its faces are one fan: joined through the edges at the vertex.
    let mut vertex_faces: Vec<Vec<usize>> = vec![Vec::new(); positions.len()];
    for (f, t) in triangles.iter().enumerate() {
        t.iter().for_each(|&v| vertex_faces[v as usize].push(f));
    }
    let non_manifold_vertices = vertex_faces
        .iter()
        .enumerate()
        .filter(|(v, faces)| {
            let mut fan: Vec<usize> = (0..faces.len()).collect();
            for (i, &f) in faces.iter().enumerate() {
                for (j, &g) in faces.iter().enumerate().skip(i + 1) {
                    let shared = triangles[f]
                        .iter()
                        .filter(|&&w| w as usize != *v && triangles[g].contains(&w))
                        .count();
                    if shared > 0 {
                        union(&mut fan, i, j);
                    }
                }
            }
            (0..faces.len()).filter(|&i| find(&mut fan, i) == i).count() > 1
        })
        .count();
    let edges = edge_faces.len();
    Topology {
        vertices,
        edges,
        faces: triangles.len(),
        euler: vertices as i64 - edges as i64 + triangles.len() as i64,
        boundary_loops,
        non_manifold_edges,
        non_manifold_vertices,
        max_fold_degrees: max_fold,
        slivers: is_sliver.iter().filter(|s| **s).count(),
    }
}
