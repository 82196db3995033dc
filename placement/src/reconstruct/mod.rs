//! Mesh-free import: eyes as the field records them, point sets of lens centres with their own
//! optical axes (CompoundRay `.eye`, CSV), with no mesh.
//!
//! - [`median_spacing`] measures the lens spacing `a`: the median nearest-neighbour distance.
//! - [`split_eyes`] splits a file holding several eyes (a bee `.eye` holds both) into the connected
//!   components of its spacing graph: lenses closer than [`ReconstructOptions::link`] `× a` are in
//!   the same eye.
//! - [`triangulate_eye`] rebuilds one eye's corneal surface from its centres: the centres are
//!   fitted with a sphere and projected stereographically from the point of that sphere opposite the
//!   eye (a conformal chart of any cap short of the whole sphere, which maps circles to circles, so
//!   the chart's Delaunay triangulation is the sphere's); a flat eye uses its best-fit plane. The
//!   chart's Delaunay triangles with an edge longer than [`ReconstructOptions::max_edge`] `× a` in
//!   3D are dropped, so the rim and real holes stay open instead of being spanned by the convex
//!   hull, and the triangles are wound so that their normals agree with the lens axes. Every centre
//!   is a vertex: the lenses lie on the surface exactly.
//! - [`topology`] measures what makes the result a surface a renderer can trust: one boundary loop,
//!   Euler characteristic 1 (a disc), manifold edges and vertices, and the largest angle between
//!   neighbouring triangles' normals (a fold shows as a large one).
//! - [`eye_stats`]: per eye the figures a biologist reads: spacing, interommatidial angle Δφ,
//!   facet diameters.

pub(crate) mod flip;
mod split;
mod stats;
mod topology;
mod triangulate;

pub use split::{median_spacing, split_eyes};
pub use stats::{eye_stats, EyeStats};
pub use topology::{topology, Topology};
pub use triangulate::triangulate_eye;

/// Options for rebuilding eyes from their lens centres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReconstructOptions {
    /// Triangles with an edge longer than this many spacings are dropped (the rim's hull triangles,
    /// holes). A hexagonal lattice's edges are 1 spacing; a rim's gaps between rows are under 2.
    ///
    /// Default value: `2.0`.
    pub max_edge: f64,
    /// Lenses closer than this many spacings belong to the same eye. Two eyes of one head are
    /// tens of spacings apart (bees: about 130).
    ///
    /// Default value: `3.0`.
    pub link: f64,
    /// A triangle flatter than this is a sliver (twice the area over the longest edge squared: 0.87
    /// for an equilateral triangle), whose normal is noise: edge flips never make one, and rim
    /// slivers are peeled off where that leaves every lens on the surface (they are the hull
    /// reaching across a gap between rim lenses, and stand at any angle to the surface).
    ///
    /// Default value: `0.2`.
    pub sliver: f64,
}

impl ReconstructOptions {
    pub const DEFAULT: ReconstructOptions = ReconstructOptions {
        max_edge: 2.0,
        link: 3.0,
        sliver: 0.2,
    };
}

impl Default for ReconstructOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why a set of lens centres gives no surface. Indices are into the slice given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReconstructError {
    #[error("an eye needs at least 3 lenses to make a surface, this one has {count}")]
    TooFew { count: usize },
    #[error("lens {second} has the same position as lens {first}")]
    Duplicate { first: usize, second: usize },
    #[error("the lens centres are collinear: they span no surface")]
    Collinear,
    #[error(
        "lens {lens} is {distance:.1} spacings from its nearest neighbour: too sparse to triangulate \
         (triangles longer than {max_edge} spacings are left open)"
    )]
    Sparse {
        lens: usize,
        distance: f64,
        max_edge: f64,
    },
    #[error("the lens centres fold over: {folded} triangles face against the lens axes")]
    Folded { folded: usize },
}

impl ReconstructError {
    /// The lens the error is about, if one.
    pub fn lens(&self) -> Option<usize> {
        match self {
            ReconstructError::Duplicate { second, .. } => Some(*second),
            ReconstructError::Sparse { lens, .. } => Some(*lens),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests;
