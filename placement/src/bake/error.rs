//! What can go wrong in a bake.

use super::eyes::EyeChoice;
use crate::layout::LayoutError;
use crate::mesh::MeshError;
use crate::reconstruct::ReconstructError;
use crate::sample::ImportError;
use std::path::PathBuf;

/// What went wrong in a bake; every message names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error(transparent)]
    Import(#[from] ImportError),
    #[error(transparent)]
    Layout(#[from] LayoutError),
    /// The options cannot be honoured for this mesh.
    #[error("{path}: {detail}")]
    Options { path: PathBuf, detail: String },
    /// Two imported lenses at one position.
    #[error("{}: line {line}: this lens has the same position as the one on line {first_line}", path.display())]
    DuplicateLens {
        path: PathBuf,
        line: usize,
        first_line: usize,
    },
    /// A file of several eyes without a choice, or a choice of side that needs two eyes.
    #[error("{}: {}", path.display(), which_eye(*wanted, *eyes, found))]
    WhichEye {
        path: PathBuf,
        wanted: EyeChoice,
        /// How many eyes the file holds.
        eyes: usize,
        /// Each eye: its lenses, first line and centroid.
        found: String,
    },
    /// Imported lenses that make no eye surface.
    #[error("{}: {}{source}", path.display(), line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Eye {
        path: PathBuf,
        line: Option<usize>,
        source: ReconstructError,
    },
}

fn which_eye(wanted: EyeChoice, eyes: usize, found: &str) -> String {
    match wanted {
        EyeChoice::Only => format!("the file holds {eyes} eyes ({found}): choose one, or all"),
        side => format!(
            "the {} eye needs a file of two eyes; this one holds {eyes} ({found})",
            side.name()
        ),
    }
}
