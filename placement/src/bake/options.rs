//! What a bake is asked for: how many lenses, placed how, on which side, with which directions.

use super::eyes::EyeChoice;
use crate::hash::HashOptions;
use crate::lens::RadiusMode;
use crate::mesh::Units;
use crate::reconstruct::ReconstructOptions;
use crate::sample::{HexOptions, PoissonOptions};
use crate::surface::{OuterOptions, SurfaceOptions};
use glam::DVec3;
use std::path::PathBuf;

/// How many lenses to place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// Exactly this many.
    Count(usize),
    /// As many as a hexagonal lattice of this spacing needs on the surface: `2A / (sqrt(3) s^2)`.
    Spacing(f64),
}

/// Where lens centres come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    Poisson,
    Hex,
    /// Measured ommatidia from a CSV or CompoundRay `.eye` file, projected onto the mesh.
    Import(PathBuf),
    /// Measured optical axes only (a CSV of x,y,z directions): one lens per direction, where the
    /// mesh's normal equals it ([`crate::place_by_directions`]), the direction its axis.
    Directions(PathBuf),
}

/// How a directions-only map finds its lenses' places.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DirectionMap {
    /// Where the mesh's own smooth normal equals each direction ([`crate::place_by_directions`]):
    /// for meshes smooth at the lens scale whose normals reach every direction.
    #[default]
    Exact,
    /// The map's field of view stretched over the eye's, rim to rim, through a fitted ellipsoid
    /// ([`crate::place_stretched`]): for scans.
    Stretched,
}

/// Everything a bake needs besides the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct BakeOptions {
    /// Default value: [`Placement::Hex`].
    pub placement: Placement,
    /// Ignored by `Import`. Default value: `Target::Count(5000)`.
    pub target: Target,
    /// Default value: `1`.
    pub seed: u64,
    /// Place on the faces of this object, group or material only. Default value: `None` (all faces).
    pub select: Option<String>,
    /// Keep only faces whose normal is within `acos(cos)` of this direction, as `(direction, cos)`;
    /// overrides `outer_side`. Default value: `None` (all faces).
    pub facing: Option<(DVec3, f64)>,
    /// On a closed mesh, keep only its outer side ([`crate::Surface::outer_faces`]); `None` bakes every
    /// face. Default value: `Some(OuterOptions::DEFAULT)`.
    pub outer_side: Option<OuterOptions>,
    /// Default value: [`RadiusMode::HalfNearest`].
    pub radius: RadiusMode,
    /// Override the mesh's units. Default value: `None` (glTF: metres; OBJ, STL: unspecified).
    pub units: Option<Units>,
    /// Counts above this are refused rather than attempted. Default value: `10_000_000`.
    pub max_lenses: usize,
    /// Which eye of an imported file with several. Default value: [`EyeChoice::Only`].
    pub eye: EyeChoice,
    /// `Directions` refuses a direction whose nearest surface normal is farther than this, in
    /// degrees (a direction the surface reaches has 0). Default value: `1.0`.
    pub direction_tolerance: f64,
    /// Default value: [`DirectionMap::Exact`].
    pub direction_map: DirectionMap,
    pub poisson: PoissonOptions,
    pub hex: HexOptions,
    pub surface: SurfaceOptions,
    pub hash: HashOptions,
    /// How imported lenses are split into eyes and, without a mesh, rebuilt into a surface.
    pub reconstruct: ReconstructOptions,
    /// The normal of the eye's equator, the plane through its centre across which each lens's
    /// rhabdomere pattern is mirrored ([`crate::orientations`]). Default value: `None`: +z, or +y
    /// where the eye looks within about 25° of ±z ([`crate::default_equator`]).
    pub equator: Option<DVec3>,
}

impl BakeOptions {
    pub const DEFAULT: BakeOptions = BakeOptions {
        placement: Placement::Hex,
        target: Target::Count(5000),
        seed: 1,
        select: None,
        facing: None,
        outer_side: Some(OuterOptions::DEFAULT),
        radius: RadiusMode::HalfNearest,
        units: None,
        max_lenses: 10_000_000,
        eye: EyeChoice::Only,
        direction_tolerance: 1.0,
        direction_map: DirectionMap::Exact,
        poisson: PoissonOptions::DEFAULT,
        hex: HexOptions::DEFAULT,
        surface: SurfaceOptions::DEFAULT,
        hash: HashOptions::DEFAULT,
        reconstruct: ReconstructOptions::DEFAULT,
        equator: None,
    };

    pub fn with_placement(mut self, placement: Placement) -> Self {
        self.placement = placement;
        self
    }
    pub fn with_target(mut self, target: Target) -> Self {
        self.target = target;
        self
    }
    pub fn with_count(self, count: usize) -> Self {
        self.with_target(Target::Count(count))
    }
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    pub fn with_select(mut self, select: Option<String>) -> Self {
        self.select = select;
        self
    }
    pub fn with_radius(mut self, radius: RadiusMode) -> Self {
        self.radius = radius;
        self
    }
    pub fn with_hex(mut self, hex: HexOptions) -> Self {
        self.hex = hex;
        self
    }
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}
