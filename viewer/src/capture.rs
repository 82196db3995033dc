//! `--capture-window`: the whole window's pixels (panel included), copied out of the surface
//! texture after the frame is drawn and written as a PNG.

use crate::options::ViewerError;
use std::path::Path;

/// The window's pixels, copied into a mappable buffer (rows padded to wgpu's alignment).
pub struct WindowReadback {
    buffer: wgpu::Buffer,
    row: u32,
    width: u32,
    height: u32,
    bgra: bool,
}

impl WindowReadback {
    /// Records the copy of `texture` (the surface's, `format`) into `encoder`.
    pub fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        format: wgpu::TextureFormat,
    ) -> WindowReadback {
        let (width, height) = (texture.width(), texture.height());
        let row = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("window capture"),
            size: (row * height) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(height),
                },
            },
            texture.size(),
        );
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        WindowReadback {
            buffer,
            row,
            width,
            height,
            bgra,
        }
    }

    /// Once the copy is submitted: waits for it and writes the pixels to `path` as a PNG.
    pub fn save(self, device: &wgpu::Device, path: &Path) -> Result<(), ViewerError> {
        let fail = |source: Box<dyn std::error::Error + Send + Sync>| ViewerError::Capture {
            path: path.to_owned(),
            source,
        };
        let slice = self.buffer.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| fail(e.into()))?;
        let mapped = slice.get_mapped_range().map_err(|e| fail(e.into()))?;
        let mut rgba = Vec::with_capacity((4 * self.width * self.height) as usize);
        for y in 0..self.height as usize {
            let at = y * self.row as usize;
            for px in mapped[at..at + 4 * self.width as usize].chunks_exact(4) {
                let [a, b, c] = [px[0], px[1], px[2]];
                rgba.extend(if self.bgra {
                    [c, b, a, 255]
                } else {
                    [a, b, c, 255]
                });
            }
        }
        let image =
            image::RgbaImage::from_raw(self.width, self.height, rgba).expect("sized to the window");
        Ok(renderer::write_png(path, &image)?)
    }
}
