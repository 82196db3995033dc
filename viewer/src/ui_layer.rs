//! The window's picture kept between frames, so that egui's panels are drawn again only when what
//! they show changed: on a software driver egui's pass over a 1600×1000 window costs about 45 ms,
//! and while the eye changes every frame the panels mostly do not. Each frame the eye is put into
//! its rectangle of the kept picture, which is then copied into the swapchain texture.

use std::hash::{Hash, Hasher};

/// The kept picture (the surface's format, viewable without its sRGB suffix) and what egui drew
/// into it.
pub struct UiLayer {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    drawn: Option<Drawn>,
}

/// What the picture's egui pass drew.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Drawn {
    ui: u64,
    eye: Option<[u32; 4]>,
}

impl UiLayer {
    pub fn new(device: &wgpu::Device, config: &wgpu::SurfaceConfiguration) -> UiLayer {
        let raw = config.format.remove_srgb_suffix();
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("window"),
            size: wgpu::Extent3d {
                width: config.width,
                height: config.height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: config.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[raw],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(raw),
            ..Default::default()
        });
        UiLayer {
            texture,
            view,
            drawn: None,
        }
    }

    /// Whether this picture has `config`'s size.
    pub fn fits(&self, config: &wgpu::SurfaceConfiguration) -> bool {
        (self.texture.width(), self.texture.height()) == (config.width, config.height)
    }

    /// The picture's bytes, to draw into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Whether egui must draw again: its output (`ui`, from [`ui_hash`]) or the eye's rectangle
    /// changed since it last drew, or egui draws over the eye (which is put in first).
    pub fn needs_ui(&self, ui: u64, eye: Option<[u32; 4]>, over_eye: bool) -> bool {
        over_eye || self.drawn != Some(Drawn { ui, eye })
    }

    /// Records that egui drew `ui` around the eye at `eye`.
    pub fn drew_ui(&mut self, ui: u64, eye: Option<[u32; 4]>) {
        self.drawn = Some(Drawn { ui, eye });
    }

    /// Records the copy of the picture into `target` (the swapchain texture, of the same size and
    /// format).
    pub fn copy_to(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::Texture) {
        encoder.copy_texture_to_texture(
            self.texture.as_image_copy(),
            target.as_image_copy(),
            self.texture.size(),
        );
    }
}

/// A hash of what egui draws: every mesh's clip rectangle, texture, vertices and indices, and the
/// screen's size and scale.
pub fn ui_hash(primitives: &[egui::ClippedPrimitive], screen: &egui_wgpu::ScreenDescriptor) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    screen.size_in_pixels.hash(&mut h);
    screen.pixels_per_point.to_bits().hash(&mut h);
    for p in primitives {
        let r = p.clip_rect;
        [r.min.x, r.min.y, r.max.x, r.max.y]
            .map(f32::to_bits)
            .hash(&mut h);
        match &p.primitive {
            egui::epaint::Primitive::Mesh(m) => {
                m.texture_id.hash(&mut h);
                bytemuck::cast_slice::<_, u8>(&m.vertices).hash(&mut h);
                m.indices.hash(&mut h);
            }
            // A paint callback draws whatever it likes: never the same twice.
            egui::epaint::Primitive::Callback(_) => std::time::Instant::now().hash(&mut h),
            egui::epaint::Primitive::Clear(r) => [r.min.x, r.min.y, r.max.x, r.max.y]
                .map(f32::to_bits)
                .hash(&mut h),
        }
    }
    h.finish()
}

/// Whether any of egui's meshes reaches into `eye` (pixels) at `pixels_per_point`, by more than
/// a point (the side panel's edge line straddles the border).
pub fn over_eye(
    primitives: &[egui::ClippedPrimitive],
    eye: [u32; 4],
    pixels_per_point: f32,
) -> bool {
    let [x, y, w, h] = eye.map(|v| v as f32 / pixels_per_point);
    let eye = egui::Rect::from_min_size(egui::pos2(x, y), egui::vec2(w, h));
    let into = |r: egui::Rect| {
        let i = r.intersect(eye);
        i.width() > 1.0 && i.height() > 1.0
    };
    primitives.iter().any(|p| match &p.primitive {
        egui::epaint::Primitive::Mesh(m) => {
            let mut bounds = egui::Rect::NOTHING;
            m.vertices.iter().for_each(|v| bounds.extend_with(v.pos));
            into(bounds.intersect(p.clip_rect))
        }
        egui::epaint::Primitive::Callback(c) => into(c.rect),
        egui::epaint::Primitive::Clear(r) => into(r.intersect(p.clip_rect)),
    })
}
