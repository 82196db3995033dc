//! Triangle meshes as loaded from files, before welding.
//!
//! A [`Mesh`] keeps the file's own vertex split (UV and normal seams stay split, since the UV-grid
//! baseline renderer needs them) and its named parts. [`crate::Surface`] welds it for placement.

mod load_gltf;
mod load_obj;
mod load_stl;
mod write;

use glam::DVec3;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// What went wrong reading or selecting a mesh. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read.
    /// (`cause` is in the message, so it is not a `source`: a chain would print it twice.)
    #[error("{path}: cannot read: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// The extension is none of `.obj`, `.gltf`, `.glb`, `.stl`.
    #[error("{path}: unknown mesh format (expected .obj, .gltf, .glb or .stl)")]
    UnknownFormat { path: PathBuf },
    /// The file's contents do not parse as its format.
    #[error("{path}: not a valid {format} file: {detail}")]
    Parse {
        path: PathBuf,
        format: &'static str,
        detail: String,
    },
    /// A coordinate is NaN or infinite.
    #[error("{path}: vertex {vertex} has a non-finite coordinate")]
    NonFinite { path: PathBuf, vertex: usize },
    /// The mesh (or the selected part) has no triangles of non-zero area.
    #[error("{path}: {what}")]
    NoFaces { path: PathBuf, what: String },
    /// `--select` matched no part.
    #[error("{path}: no object, group or material named '{name}' (the mesh has: {available})")]
    NoSuchPart {
        path: PathBuf,
        name: String,
        available: String,
    },
}

/// A named set of faces: an OBJ object/group or material, a glTF node, mesh or material, an STL solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub name: String,
    /// Faces `faces.start..faces.end` of [`Mesh::indices`].
    pub faces: Range<usize>,
}

/// A triangulated mesh in the file's own units and vertex split.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Where it came from, for error messages.
    pub path: PathBuf,
    pub positions: Vec<DVec3>,
    /// Per-vertex normals from the file, when it has them (may be invalid; they are checked later).
    pub normals: Option<Vec<DVec3>>,
    /// Per-vertex texture coordinates, when the file has them. Never used for placement.
    pub uvs: Option<Vec<[f32; 2]>>,
    pub indices: Vec<[u32; 3]>,
    /// Named parts; several parts may cover the same faces (an object and its material).
    pub parts: Vec<Part>,
    /// The unit the format defines (glTF: metres), if any.
    pub units: Units,
}

/// Length unit of a mesh's coordinates, recorded in the layout header.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u32)]
pub enum Units {
    /// The format does not say (OBJ, STL).
    #[default]
    Unspecified = 0,
    Metre = 1,
    Millimetre = 2,
    Micrometre = 3,
}

impl Units {
    pub fn from_code(code: u32) -> Option<Units> {
        [
            Units::Unspecified,
            Units::Metre,
            Units::Millimetre,
            Units::Micrometre,
        ]
        .into_iter()
        .find(|u| *u as u32 == code)
    }

    pub fn name(self) -> &'static str {
        match self {
            Units::Unspecified => "unspecified",
            Units::Metre => "m",
            Units::Millimetre => "mm",
            Units::Micrometre => "um",
        }
    }

    /// Metres in one unit; `None` when unspecified.
    pub fn metres(self) -> Option<f64> {
        match self {
            Units::Unspecified => None,
            Units::Metre => Some(1.0),
            Units::Millimetre => Some(1e-3),
            Units::Micrometre => Some(1e-6),
        }
    }

    pub fn from_name(name: &str) -> Option<Units> {
        [
            Units::Unspecified,
            Units::Metre,
            Units::Millimetre,
            Units::Micrometre,
        ]
        .into_iter()
        .find(|u| u.name() == name)
    }
}

/// Runs `f`, turning a panic inside it into its message, with the panic report silenced: the
/// format crates panic on some malformed files (found by fuzzing: gltf indexes out of bounds in its
/// validation and fails an assertion reading accessors; tobj overflows an index where overflow is
/// checked), and a bad file must get one error line, not a crash.
pub(super) fn without_panics<T>(
    f: impl FnOnce() -> T + std::panic::UnwindSafe,
) -> Result<T, String> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(f);
    std::panic::set_hook(hook);
    result.map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "the glTF reader failed".into())
    })
}

impl Mesh {
    /// Loads an OBJ, glTF/GLB or STL (binary or ASCII) file, triangulated.
    pub fn load(path: impl AsRef<Path>) -> Result<Mesh, MeshError> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let mesh = match ext.as_str() {
            "obj" => load_obj::load(path)?,
            "gltf" | "glb" => load_gltf::load(path)?,
            "stl" => {
                let bytes = std::fs::read(path).map_err(|cause| MeshError::Io {
                    path: path.into(),
                    cause,
                })?;
                load_stl::parse(path, &bytes)?
            }
            _ => return Err(MeshError::UnknownFormat { path: path.into() }),
        };
        mesh.check()?;
        Ok(mesh)
    }

    /// Rejects what no repair can fix: non-finite coordinates, out-of-range indices, no faces.
    pub fn check(&self) -> Result<(), MeshError> {
        if let Some(vertex) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinite {
                path: self.path.clone(),
                vertex,
            });
        }
        let n = self.positions.len() as u32;
        if let Some(face) = self.indices.iter().position(|t| t.iter().any(|&i| i >= n)) {
            return Err(self.parse_error(format!(
                "face {face} refers to a vertex that does not exist"
            )));
        }
        if self.indices.is_empty() {
            return Err(MeshError::NoFaces {
                path: self.path.clone(),
                what: "the mesh has no faces".into(),
            });
        }
        Ok(())
    }

    fn parse_error(&self, detail: String) -> MeshError {
        MeshError::Parse {
            path: self.path.clone(),
            format: "mesh",
            detail,
        }
    }

    /// The distinct part names, in file order.
    pub fn part_names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for part in &self.parts {
            if !names.contains(&part.name.as_str()) {
                names.push(&part.name);
            }
        }
        names
    }

    /// Keeps only the faces of the parts named `name` (vertices compacted, file order kept).
    pub fn select(&self, name: &str) -> Result<Mesh, MeshError> {
        let mut keep = vec![false; self.indices.len()];
        let mut found = false;
        for part in self.parts.iter().filter(|p| p.name == name) {
            found = true;
            keep[part.faces.clone()].iter_mut().for_each(|k| *k = true);
        }
        if !found {
            let names = self.part_names();
            let available = if names.is_empty() {
                "no named parts".to_string()
            } else {
                names.join(", ")
            };
            return Err(MeshError::NoSuchPart {
                path: self.path.clone(),
                name: name.into(),
                available,
            });
        }
        Ok(self.filtered(&keep, name))
    }

    /// The faces flagged in `keep`, vertices compacted, as one part called `name`.
    pub(crate) fn filtered(&self, keep: &[bool], name: &str) -> Mesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut out = Mesh {
            path: self.path.clone(),
            normals: self.normals.as_ref().map(|_| Vec::new()),
            uvs: self.uvs.as_ref().map(|_| Vec::new()),
            units: self.units,
            ..Mesh::default()
        };
        for (face, _) in self.indices.iter().zip(keep).filter(|(_, k)| **k) {
            let tri = face.map(|v| {
                let v = v as usize;
                if remap[v] == u32::MAX {
                    remap[v] = out.positions.len() as u32;
                    out.positions.push(self.positions[v]);
                    if let (Some(dst), Some(src)) = (out.normals.as_mut(), self.normals.as_ref()) {
                        dst.push(src[v]);
                    }
                    if let (Some(dst), Some(src)) = (out.uvs.as_mut(), self.uvs.as_ref()) {
                        dst.push(src[v]);
                    }
                }
                remap[v]
            });
            out.indices.push(tri);
        }
        out.parts.push(Part {
            name: name.into(),
            faces: 0..out.indices.len(),
        });
        out
    }

    /// Keeps only the faces whose normal (by winding) lies within `acos(min_cos)` of `direction`:
    /// the outward side of a closed eye mesh, where the facets are.
    pub fn facing(&self, direction: DVec3, min_cos: f64) -> Result<Mesh, MeshError> {
        let dir = direction.normalize_or_zero();
        let keep: Vec<bool> = self
            .indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| self.positions[v as usize]);
                (b - a).cross(c - a).normalize_or_zero().dot(dir) >= min_cos
            })
            .collect();
        if dir == DVec3::ZERO || !keep.contains(&true) {
            return Err(MeshError::NoFaces {
                path: self.path.clone(),
                what: format!("no face faces direction {direction} (within acos({min_cos}))"),
            });
        }
        Ok(self.filtered(&keep, "facing"))
    }

    /// Appends another mesh's geometry (used by the loaders to merge primitives).
    pub(crate) fn append(
        &mut self,
        positions: Vec<DVec3>,
        normals: Option<Vec<DVec3>>,
        uvs: Option<Vec<[f32; 2]>>,
        indices: impl IntoIterator<Item = [u32; 3]>,
        names: &[String],
    ) {
        let base = self.positions.len() as u32;
        let count = positions.len();
        let had_vertices = base > 0;
        // An attribute survives only if every primitive has it.
        merge_attribute(
            &mut self.normals,
            normals,
            base as usize,
            count,
            had_vertices,
        );
        merge_attribute(&mut self.uvs, uvs, base as usize, count, had_vertices);
        self.positions.extend(positions);
        let first = self.indices.len();
        self.indices
            .extend(indices.into_iter().map(|t| t.map(|i| i + base)));
        for name in names.iter().filter(|n| !n.is_empty()) {
            self.parts.push(Part {
                name: name.clone(),
                faces: first..self.indices.len(),
            });
        }
    }
}

fn merge_attribute<T>(
    dst: &mut Option<Vec<T>>,
    src: Option<Vec<T>>,
    base: usize,
    count: usize,
    had_vertices: bool,
) {
    match (dst.as_mut(), src) {
        (Some(d), Some(s)) if s.len() == count && d.len() == base => d.extend(s),
        (None, Some(s)) if !had_vertices && s.len() == count => *dst = Some(s),
        _ => *dst = None,
    }
}

#[cfg(test)]
mod tests;
