//! The welded surface that lenses are placed on.
//!
//! [`Surface::new`] welds a [`Mesh`] by position (so UV and normal seams do not split it), drops
//! zero-area and duplicate faces, computes angle-weighted smooth normals where the file has none or
//! invalid ones, orients the normals outward and finds the boundary. UVs play no part in anything
//! here. Every repair is listed in [`Surface::repairs`]: zero-area faces, duplicate faces, inward
//! winding, invalid file normals, non-manifold edges.

mod boundary;
mod closest;
mod outer;
mod rays;
mod sample;
mod weld;

pub use boundary::BoundaryIndex;
pub use closest::ClosestPoint;
pub use outer::OuterOptions;
pub use rays::TriangleRays;
pub use sample::SurfacePoint;

use crate::mesh::{Mesh, MeshError, Units};
use glam::DVec3;
use rayon::prelude::*;
use std::path::PathBuf;

/// Options for building a [`Surface`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceOptions {
    /// Vertices closer than this fraction of the bounding-box diagonal are welded into one.
    ///
    /// Default value: `1e-6`.
    pub weld_tolerance: f64,
    /// Flip the faces when they are wound inward on balance (away from the area-weighted centroid).
    /// Off for surfaces wound by something that knows better: a mesh-free import winds each face
    /// along its lenses' axes, and a nearly flat eye has no inward to judge by.
    ///
    /// Default value: `true`.
    pub orient_outward: bool,
}

impl SurfaceOptions {
    pub const DEFAULT: SurfaceOptions = SurfaceOptions {
        weld_tolerance: 1e-6,
        orient_outward: true,
    };

    pub fn with_weld_tolerance(mut self, tolerance: f64) -> Self {
        self.weld_tolerance = tolerance;
        self
    }
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The mesh as the renderer draws it: the file's vertex split, with smooth normals from the weld.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderMesh {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub uvs: Option<Vec<[f32; 2]>>,
    pub indices: Vec<[u32; 3]>,
}

/// A welded, oriented triangle surface with smooth normals.
#[derive(Clone, Debug)]
pub struct Surface {
    pub path: PathBuf,
    pub units: Units,
    /// Welded vertex positions.
    pub positions: Vec<DVec3>,
    /// Unit outward normals per welded vertex.
    pub normals: Vec<DVec3>,
    /// Faces over welded vertices, zero-area and duplicate faces removed, wound so that face normals
    /// point outward.
    pub triangles: Vec<[u32; 3]>,
    /// Face areas.
    pub areas: Vec<f64>,
    pub total_area: f64,
    /// Edges used by exactly one face.
    pub boundary_edges: Vec<[u32; 2]>,
    /// The file's mesh with the same faces, for display.
    pub render: RenderMesh,
    /// The mesh face each triangle came from.
    pub faces: Vec<u32>,
    /// Repairs made while building, one line each (shown to the user as warnings).
    pub repairs: Vec<String>,
}

impl Surface {
    pub fn new(mesh: &Mesh, options: &SurfaceOptions) -> Result<Surface, MeshError> {
        mesh.check()?;
        weld::build(mesh, options)
    }

    /// Smallest box holding every vertex.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        self.positions
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            })
    }

    /// The corners of face `face`.
    pub fn corners(&self, face: usize) -> [DVec3; 3] {
        self.triangles[face].map(|v| self.positions[v as usize])
    }

    /// Interpolated unit smooth normal at barycentric `bary` of `face`.
    pub fn normal_at(&self, face: usize, bary: [f64; 3]) -> DVec3 {
        let [a, b, c] = self.triangles[face].map(|v| self.normals[v as usize]);
        let n = a * bary[0] + b * bary[1] + c * bary[2];
        let len = n.length();
        if len > 1e-12 {
            n / len
        } else {
            let [p, q, r] = self.corners(face);
            (q - p).cross(r - p).normalize_or_zero()
        }
    }

    /// The smooth normal at each point.
    pub fn normals_at(&self, points: &[SurfacePoint]) -> Vec<DVec3> {
        points
            .par_iter()
            .map(|p| self.normal_at(p.face as usize, p.bary))
            .collect()
    }

    /// Length of the bounding-box diagonal: no neighbour search need reach farther.
    pub fn diagonal(&self) -> f64 {
        let (lo, hi) = self.bounds();
        (hi - lo).length()
    }

    /// Hexagonal-lattice spacing for `count` points on this surface: sqrt(2A / (sqrt(3) N)).
    pub fn hex_spacing(&self, count: usize) -> f64 {
        (2.0 * self.total_area / (3f64.sqrt() * count.max(1) as f64)).sqrt()
    }
}

#[cfg(test)]
mod tests;
