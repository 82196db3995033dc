//! What the viewer writes from its view: a screenshot (exactly the image `render` writes for the
//! same camera) and a turntable (PNG frames orbiting the eye once, and an animated GIF).

use crate::options::ViewerError;
use crate::orbit::Orbit;
use renderer::{write_file, write_png, Camera, Frame, OutputError, RenderError};
use std::path::Path;

/// Delay between a turntable GIF's frames.
const TURNTABLE_FRAME_MS: u32 = 80;

/// Draws the view from `camera` and writes it to `path`.
pub fn screenshot(
    path: &Path,
    camera: &Camera,
    draw: impl Fn(&Camera) -> Result<Frame, RenderError>,
) -> Result<(), ViewerError> {
    Ok(write_png(path, &draw(camera)?.to_image())?)
}

/// `n` (at least 2) frames orbiting the eye once about `orbit`'s up axis, into `dir`:
/// `frame_000.png`… and `turntable.gif`, whose path it returns.
pub fn turntable(
    dir: &Path,
    orbit: &Orbit,
    n: u32,
    draw: impl Fn(&Camera) -> Result<Frame, RenderError>,
) -> Result<std::path::PathBuf, ViewerError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Write {
        path: dir.to_owned(),
        source,
    })?;
    let n = n.max(2);
    let mut gif_frames = Vec::new();
    for k in 0..n {
        let mut turned = *orbit;
        turned.rotate(std::f64::consts::TAU * k as f64 / n as f64, 0.0);
        let image = draw(&turned.camera())?.to_image();
        write_png(&dir.join(format!("frame_{k:03}.png")), &image)?;
        gif_frames.push(image::Frame::from_parts(
            image,
            0,
            0,
            image::Delay::from_numer_denom_ms(TURNTABLE_FRAME_MS, 1),
        ));
    }
    let gif_path = dir.join("turntable.gif");
    let mut bytes = Vec::new();
    {
        let mut encoder = image::codecs::gif::GifEncoder::new(&mut bytes);
        encoder
            .set_repeat(image::codecs::gif::Repeat::Infinite)
            .and_then(|_| encoder.encode_frames(gif_frames))
            .map_err(|source| OutputError::Encode {
                path: gif_path.clone(),
                source,
            })?;
    }
    write_file(&gif_path, &bytes)?;
    Ok(gif_path)
}
