//! # placement
//!
//! Places the lenses of a compound eye on any triangle mesh from its geometry alone — never from
//! its UVs — and bakes them, with a spatial hash and the eye mesh, into a `.lens` layout file whose
//! sections are exactly the renderer's GPU buffers.
//!
//! The pipeline, one module a stage:
//!
//! 1. [`Mesh::load`]: OBJ (tobj), glTF/GLB (gltf) or STL, triangulated; [`Mesh::select`] keeps one
//!    named part.
//! 2. [`Surface::new`]: welded by position (UV/normal seams do not split it), zero-area faces
//!    dropped, angle-weighted smooth normals, outward orientation, boundary edges.
//! 3. Lens centres: [`eliminate`] (Poisson-disk by weighted sample elimination, exact count),
//!    [`relax_hex`] (the centroidal Voronoi tessellation by L-BFGS: a near-hexagonal packing), or [`read_lenses`] (measured
//!    ommatidia, projected onto the mesh).
//! 4. [`build_lenses`]: outward axis, radius ([`RadiusMode`]) and local spacing per lens.
//! 5. [`measure_packing`]: the packing metrics (see [`Packing`] and the `metrics` module docs below).
//! 6. [`LensHash`]: the uniform-grid hash the shader walks; [`LensHash::validate`] proves it.
//! 7. [`LensLayout`]: the file format, written atomically and read behind full validation.
//!
//! [`bake`] runs them all; the `bake` binary is a thin command line over it.
//!
//! ## Packing metrics
//!
#![doc = include_str!("../METRICS.md")]
//!
//! ## Naming
//!
//! World-space quantities are `f64` ([`glam::DVec3`]); anything headed for the GPU is `f32`, relative
//! to the layout's origin, in a `*Raw` `#[repr(C)]` struct.

mod bake;
mod export;
mod facet_lens;
mod facets;
mod fit;
mod grid;
mod hash;
mod layout;
mod lens;
mod mesh;
mod metrics;
pub mod optics;
mod orient;
pub mod procedural;
mod reconstruct;
mod sample;
mod seams;
mod sites;
mod surface;
mod voronoi;

pub use bake::{
    bake, bake_mesh, bake_points, BakeError, BakeOptions, BakeReport, Baked, DirectionMap,
    EyeChoice, EyeReport, OuterSideReport, Placement, Progress, Target,
};
pub use export::{
    compound_ray_eye, gltf_eye, EyeExportOptions, GltfError, GltfOptions, Instancing, Layers,
};
pub use facet_lens::{FacetLens, ScaledFacetLens, FACET_COVER};
pub use facets::{
    facet_frame, facets_of_raw, FacetRaw, Facets, FACET_REACH, MAX_FACET_VERTICES, OPEN_FACET_REACH,
};
pub use grid::PointGrid;
pub use hash::{
    cell_hash, CellSlot, GridRaw, HashError, HashMode, HashOptions, LensHash, EMPTY_KEY,
};
pub use layout::{
    write_atomically, BakeParamsRaw, HeaderRaw, LayoutError, LayoutMesh, LayoutParts, LensLayout,
    LensRaw, Method, OrientationRaw, Section, SectionRaw, FLAG_HAS_UVS, FORMAT_VERSION, MAGIC,
    SECTION_ALIGN, SECTION_COUNT,
};
pub use lens::{build_lenses, Lens, RadiusMode};
pub use mesh::{Mesh, MeshError, Part, Units};
pub use metrics::{lens_valences, measure_packing, Packing};
pub use orient::{default_equator, orientations, orientations_of_raw};
pub use reconstruct::{
    eye_stats, median_spacing, split_eyes, topology, triangulate_eye, EyeStats, ReconstructError,
    ReconstructOptions, Topology,
};
pub use sample::{
    eliminate, grow_lattice, is_eye_file, lloyd, parse_lenses, place_by_directions,
    place_stretched, read_lenses, relax_hex, spread, HexOptions, HexStats, ImportError,
    ImportedLens, PoissonOptions,
};
pub use seams::{
    seam_score, uv_distorted_vertices, uv_seam_edges, SeamScore, UvFeatures, DISTORTION,
};
pub use surface::{
    BoundaryIndex, ClosestPoint, OuterOptions, RenderMesh, Surface, SurfaceOptions, SurfacePoint,
    TriangleRays,
};
