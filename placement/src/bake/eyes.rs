//! Imported lenses as eyes: a file's lenses split into its eyes, the eye chosen, and for a
//! mesh-free bake the corneal surface rebuilt from them (see [`crate::reconstruct`]).

use super::BakeError;
use crate::mesh::{Mesh, Part, Units};
use crate::reconstruct::{
    eye_stats, median_spacing, split_eyes, topology, triangulate_eye, EyeStats, ReconstructError,
    ReconstructOptions, Topology,
};
use crate::sample::ImportedLens;
use glam::DVec3;
use std::path::Path;

/// One eye's triangles, over its own lenses.
type EyeTriangles = Vec<[u32; 3]>;

/// Which eye of a lens file to bake.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EyeChoice {
    /// The file's only eye; a file with several is refused, naming them.
    #[default]
    Only,
    /// Of a file with two eyes, the one at smaller x (CompoundRay's head frame: −z forward, +y up,
    /// so +x is the animal's right).
    Left,
    /// Of a file with two eyes, the one at larger x.
    Right,
    /// Every eye, in one layout.
    All,
}

impl EyeChoice {
    pub fn name(self) -> &'static str {
        match self {
            EyeChoice::Only => "only",
            EyeChoice::Left => "left",
            EyeChoice::Right => "right",
            EyeChoice::All => "all",
        }
    }
}

/// One eye of a bake: where it came from and what it measures.
#[derive(Clone, Debug, PartialEq)]
pub struct EyeReport {
    /// `left` or `right` for a file of two eyes, else `eye N` (file order).
    pub name: String,
    pub stats: EyeStats,
    /// The rebuilt surface's topology (mesh-free bakes only).
    pub topology: Option<Topology>,
}

/// The chosen eyes: their lenses in file order (the layout's order), and each eye's name and its
/// lenses' indices into them.
pub(super) struct Chosen {
    pub lenses: Vec<ImportedLens>,
    pub eyes: Vec<(String, Vec<usize>)>,
}

fn error_at(path: &Path, lenses: &[ImportedLens], source: ReconstructError) -> BakeError {
    if let ReconstructError::Duplicate { first, second } = source {
        return BakeError::DuplicateLens {
            path: path.into(),
            line: lenses[second].line,
            first_line: lenses[first].line,
        };
    }
    BakeError::Eye {
        path: path.into(),
        line: source.lens().map(|i| lenses[i].line),
        source,
    }
}

/// Splits `lenses` into eyes and keeps those `choice` asks for.
pub(super) fn choose(
    path: &Path,
    lenses: &[ImportedLens],
    choice: EyeChoice,
    options: &ReconstructOptions,
) -> Result<Chosen, BakeError> {
    let positions: Vec<DVec3> = lenses.iter().map(|l| l.position).collect();
    let spacing = median_spacing(&positions);
    let groups =
        split_eyes(&positions, spacing, options.link).map_err(|e| error_at(path, lenses, e))?;
    let centroid = |g: &[usize]| g.iter().map(|&i| positions[i]).sum::<DVec3>() / g.len() as f64;
    let describe = || {
        groups
            .iter()
            .map(|g| {
                let c = centroid(g);
                format!(
                    "{} lenses from line {} at x = {:.4}",
                    g.len(),
                    lenses[g[0]].line,
                    c.x
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let two = groups.len() == 2;
    let sides = two.then(|| {
        if centroid(&groups[0]).x <= centroid(&groups[1]).x {
            ["left", "right"]
        } else {
            ["right", "left"]
        }
    });
    let named = |k: usize| match sides {
        Some(s) => s[k].to_string(),
        None => format!("eye {}", k + 1),
    };
    let picked: Vec<usize> = match choice {
        EyeChoice::Only if groups.len() == 1 => vec![0],
        EyeChoice::Only => {
            return Err(BakeError::WhichEye {
                path: path.into(),
                wanted: choice,
                eyes: groups.len(),
                found: describe(),
            })
        }
        EyeChoice::All => (0..groups.len()).collect(),
        EyeChoice::Left | EyeChoice::Right => {
            let Some(s) = sides else {
                return Err(BakeError::WhichEye {
                    path: path.into(),
                    wanted: choice,
                    eyes: groups.len(),
                    found: describe(),
                });
            };
            vec![s.iter().position(|n| *n == choice.name()).unwrap_or(0)]
        }
    };
    // The layout keeps the file's order, whether a file's eyes are whole blocks or interleaved.
    let mut kept: Vec<usize> = picked.iter().flat_map(|&k| groups[k].clone()).collect();
    kept.sort_unstable();
    let mut index = vec![usize::MAX; lenses.len()];
    kept.iter().enumerate().for_each(|(i, &l)| index[l] = i);
    Ok(Chosen {
        lenses: kept.iter().map(|&l| lenses[l]).collect(),
        eyes: picked
            .iter()
            .map(|&k| (named(k), groups[k].iter().map(|&l| index[l]).collect()))
            .collect(),
    })
}

impl Chosen {
    /// The corneal surface of every chosen eye, rebuilt from its centres: one mesh (vertices in
    /// [`Chosen::lenses`] order, a part per eye) and each eye's triangles over its own lenses.
    pub fn rebuild(
        &self,
        path: &Path,
        options: &ReconstructOptions,
    ) -> Result<(Mesh, Vec<EyeTriangles>), BakeError> {
        let mut mesh = Mesh {
            path: path.into(),
            positions: self.lenses.iter().map(|l| l.position).collect(),
            units: if crate::sample::is_eye_file(path) {
                Units::Millimetre
            } else {
                Units::Unspecified
            },
            ..Mesh::default()
        };
        let mut eye_triangles = Vec::new();
        for (name, indices) in &self.eyes {
            let eye: Vec<ImportedLens> = indices.iter().map(|&i| self.lenses[i]).collect();
            let positions: Vec<DVec3> = eye.iter().map(|l| l.position).collect();
            let Some(axes) = eye.iter().map(|l| l.axis).collect::<Option<Vec<DVec3>>>() else {
                let line = eye.iter().find(|l| l.axis.is_none()).map(|l| l.line);
                return Err(BakeError::Options {
                    path: path.into(),
                    detail: format!(
                        "line {}: a mesh-free import needs every lens's axis (nx,ny,nz); give a mesh to take the surface normal instead",
                        line.unwrap_or(0)
                    ),
                });
            };
            let triangles = triangulate_eye(&positions, &axes, median_spacing(&positions), options)
                .map_err(|e| error_at(path, &eye, e))?;
            let first = mesh.indices.len();
            mesh.indices.extend(
                triangles
                    .iter()
                    .map(|t| t.map(|v| indices[v as usize] as u32)),
            );
            mesh.parts.push(Part {
                name: if name.starts_with("eye") {
                    name.clone()
                } else {
                    format!("{name} eye")
                },
                faces: first..mesh.indices.len(),
            });
            eye_triangles.push(triangles);
        }
        Ok((mesh, eye_triangles))
    }
}

/// Each eye's report over its lenses as built (`centres`, `axes`: the whole layout's). Neighbours
/// are joined by the rebuilt surface's triangles where the bake rebuilt one (which also gives the
/// topology), else by the chart triangulation of the centres.
pub(super) fn eye_reports(
    eyes: &[(String, Vec<usize>)],
    centres: &[DVec3],
    axes: &[DVec3],
    rebuilt: Option<&[Vec<[u32; 3]>]>,
    options: &ReconstructOptions,
) -> Vec<EyeReport> {
    eyes.iter()
        .enumerate()
        .map(|(k, (name, indices))| {
            let positions: Vec<DVec3> = indices.iter().map(|&i| centres[i]).collect();
            let axes: Vec<DVec3> = indices.iter().map(|&i| axes[i]).collect();
            let triangles = match rebuilt {
                Some(t) => t[k].clone(),
                None => triangulate_eye(&positions, &axes, median_spacing(&positions), options)
                    .unwrap_or_default(),
            };
            EyeReport {
                name: name.clone(),
                stats: eye_stats(&positions, &axes, &triangles),
                topology: rebuilt.map(|_| topology(&positions, &triangles, options.sliver)),
            }
        })
        .collect()
}
