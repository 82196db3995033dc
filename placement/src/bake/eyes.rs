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

/// The chosen eyes' lenses, each eye in file order.
pub(super) struct Chosen {
    pub eyes: Vec<(String, Vec<ImportedLens>)>,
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
    let pick = |g: &[usize]| g.iter().map(|&i| lenses[i]).collect::<Vec<_>>();
    let options_error = |detail: String| BakeError::Options {
        path: path.into(),
        detail,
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
    let eyes = match choice {
        EyeChoice::Only if groups.len() == 1 => vec![(named(0), pick(&groups[0]))],
        EyeChoice::Only => {
            return Err(options_error(format!(
                "the file holds {} eyes ({}): choose with --eye left|right|all",
                groups.len(),
                describe()
            )))
        }
        EyeChoice::All => {
            let all: Vec<ImportedLens> = lenses.to_vec();
            if groups.len() == 1 {
                vec![(named(0), all)]
            } else {
                // One layout in file order; the eyes are reported apart.
                return Ok(Chosen {
                    eyes: groups
                        .iter()
                        .enumerate()
                        .map(|(k, g)| (named(k), pick(g)))
                        .collect(),
                });
            }
        }
        EyeChoice::Left | EyeChoice::Right => {
            let Some(s) = sides else {
                return Err(options_error(format!(
                    "--eye {} needs a file of two eyes; this one holds {} ({})",
                    choice.name(),
                    groups.len(),
                    describe()
                )));
            };
            let k = s.iter().position(|n| *n == choice.name()).unwrap_or(0);
            vec![(named(k), pick(&groups[k]))]
        }
    };
    Ok(Chosen { eyes })
}

impl Chosen {
    /// Every chosen lens, eye after eye (file order for `all`: eyes in a file are whole groups
    /// or interleaved, and either way the layout keeps the file's order).
    pub fn lenses(&self) -> Vec<ImportedLens> {
        let mut all: Vec<ImportedLens> = self.eyes.iter().flat_map(|(_, l)| l.clone()).collect();
        all.sort_by_key(|l| l.line);
        all
    }

    /// Each eye's name and its lenses' indices into [`Chosen::lenses`].
    pub fn indices(&self) -> Vec<(String, Vec<usize>)> {
        let lenses = self.lenses();
        let index_of_line: std::collections::HashMap<usize, usize> = lenses
            .iter()
            .enumerate()
            .map(|(i, l)| (l.line, i))
            .collect();
        self.eyes
            .iter()
            .map(|(name, eye)| {
                (
                    name.clone(),
                    eye.iter().map(|l| index_of_line[&l.line]).collect(),
                )
            })
            .collect()
    }

    /// The corneal surface of every chosen eye, rebuilt from its centres: one mesh (vertices in
    /// [`Chosen::lenses`] order), a part per eye, and each eye's topology.
    pub fn rebuild(
        &self,
        path: &Path,
        options: &ReconstructOptions,
    ) -> Result<(Mesh, Vec<Topology>), BakeError> {
        let lenses = self.lenses();
        let vertex_of_line: std::collections::HashMap<usize, u32> = lenses
            .iter()
            .enumerate()
            .map(|(i, l)| (l.line, i as u32))
            .collect();
        let mut mesh = Mesh {
            path: path.into(),
            positions: lenses.iter().map(|l| l.position).collect(),
            units: if crate::sample::is_eye_file(path) {
                Units::Millimetre
            } else {
                Units::Unspecified
            },
            ..Mesh::default()
        };
        let mut reports = Vec::new();
        for (name, eye) in &self.eyes {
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
            let spacing = median_spacing(&positions);
            let triangles = triangulate_eye(&positions, &axes, spacing, options)
                .map_err(|e| error_at(path, eye, e))?;
            let first = mesh.indices.len();
            mesh.indices.extend(
                triangles
                    .iter()
                    .map(|t| t.map(|v| vertex_of_line[&eye[v as usize].line])),
            );
            mesh.parts.push(Part {
                name: format!("{name} eye").replace("eye eye", "eye"),
                faces: first..mesh.indices.len(),
            });
            reports.push(topology(&positions, &triangles, options.sliver));
        }
        Ok((mesh, reports))
    }
}

/// Each eye's report over its lenses as built (`centres`, `axes`: the whole layout's), neighbours
/// joined by the chart triangulation of its centres.
pub(super) fn eye_reports(
    eyes: &[(String, Vec<usize>)],
    centres: &[DVec3],
    axes: &[DVec3],
    topologies: Option<&[Topology]>,
    options: &ReconstructOptions,
) -> Vec<EyeReport> {
    eyes.iter()
        .enumerate()
        .map(|(k, (name, indices))| {
            let positions: Vec<DVec3> = indices.iter().map(|&i| centres[i]).collect();
            let axes: Vec<DVec3> = indices.iter().map(|&i| axes[i]).collect();
            let triangles = triangulate_eye(&positions, &axes, median_spacing(&positions), options)
                .unwrap_or_default();
            EyeReport {
                name: name.clone(),
                stats: eye_stats(&positions, &axes, &triangles),
                topology: topologies.map(|t| t[k]),
            }
        })
        .collect()
}
