//! Writing what a render makes: whole files or nothing (a temporary file renamed into place), and
//! PNGs encoded first, so a failure leaves any earlier file as it was.

use std::path::{Path, PathBuf};

/// An output that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// An image that could not be encoded.
    #[error("{}: cannot encode: {source}", path.display())]
    Encode {
        path: PathBuf,
        source: image::ImageError,
    },
    /// A file (or folder) that could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Writes `bytes` to `path` whole or not at all.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    placement::write_atomically(path, bytes).map_err(|source| OutputError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Writes `image` to `path` as a PNG, whole or not at all.
pub fn write_png(path: &Path, image: &image::RgbaImage) -> Result<(), OutputError> {
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|source| OutputError::Encode {
            path: path.to_owned(),
            source,
        })?;
    write_file(path, &png)
}
