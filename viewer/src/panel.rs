//! The side panel: every parameter live, the read-outs, the actions they ask for, and its font.

use crate::microscope::{self, Microscope};
use crate::overlay::DebugView;
use placement::FacetLens;
use renderer::optics::Light;
use renderer::LensModel;
use renderer::{Optics, Preset, Quality};
use std::sync::Arc;

/// Everything the panel edits.
#[derive(Clone, Debug)]
pub struct Settings {
    pub uv_grid: bool,
    pub preset: Preset,
    pub optics: Optics,
    pub quality: Quality,
    /// Lens radii are multiplied by this (the hash is rebuilt to match).
    pub radius_scale: f32,
    pub debug: DebugView,
    pub vsync: bool,
    /// The camera as text, in `render`'s terms: look-from, look-at, up, fov.
    pub camera_text: [String; 4],
    pub open_path: String,
    /// The File > Open browser: shown, and the folder it lists.
    pub browsing: bool,
    pub browse_dir: std::path::PathBuf,
    /// An equirectangular environment image to load (PNG, z up).
    pub environment_path: String,
    pub turntable_frames: u32,
    pub microscope: Microscope,
    pub light: Light,
    /// The deepest focus the microscope offers (layout units).
    pub deepest_focus: f64,
}

impl Settings {
    pub fn new(preset: Preset, vsync: bool) -> Settings {
        Settings {
            uv_grid: false,
            preset,
            optics: Optics::DEFAULT,
            quality: preset.quality(),
            radius_scale: 1.0,
            debug: DebugView::Eye,
            vsync,
            camera_text: Default::default(),
            open_path: String::new(),
            browsing: false,
            browse_dir: std::env::current_dir().unwrap_or_default(),
            environment_path: String::new(),
            turntable_frames: 36,
            microscope: Microscope::DEFAULT,
            light: Light::Ortho,
            deepest_focus: 2.0,
        }
    }
}

/// What the panel asks the viewer to do.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    ResetView,
    FrameEye,
    ApplyCamera,
    Screenshot,
    Turntable,
    Open(std::path::PathBuf),
    RadiusScaled,
    VsyncToggled,
    /// Load `Settings::environment_path` as the environment map (empty: constant colour).
    LoadEnvironment,
}

/// What the panel shows.
#[derive(Clone, Debug, Default)]
pub struct Readout {
    pub adapter: String,
    pub layout: String,
    pub lenses: usize,
    pub fps: f64,
    pub frame_ms: f64,
    pub view_size: (u32, u32),
    pub dark_lenses: usize,
    pub pupil_angle: Option<f64>,
    pub side_pupil: renderer::SidePupil,
    /// [`crate::eye::PupilReading::incomplete_pixels`].
    pub incomplete_pixels: usize,
    pub command: String,
    pub status: String,
    /// A bake in progress: what it is doing and how far (0-1).
    pub baking: Option<(String, f32)>,
    /// The last bake's warnings, one line each.
    pub warnings: Vec<String>,
    pub scale_top: Option<f64>,
}

fn color_edit(ui: &mut egui::Ui, label: &str, rgb: &mut [f32; 3]) -> bool {
    ui.horizontal(|ui| {
        let changed = ui.color_edit_button_rgb(rgb).changed();
        ui.label(label);
        changed
    })
    .inner
}

pub fn side_panel(ui: &mut egui::Ui, s: &mut Settings, r: &Readout) -> Vec<Action> {
    let mut actions = Vec::new();
    ui.heading("compound-eye");
    ui.label(format!("{} — {} lenses", r.layout, r.lenses));
    ui.label(&r.adapter);
    ui.label(format!(
        "{:.1} fps, {:.1} ms a frame, view {}x{}",
        r.fps, r.frame_ms, r.view_size.0, r.view_size.1
    ));
    match r.pupil_angle {
        Some(a) => ui.label(format!(
            "pupil: {} dark lenses, {a:.1}° from the view direction",
            r.dark_lenses
        )),
        None => ui.label("pupil: none found"),
    };
    let side = &r.side_pupil;
    if let (Some(angle), Some(facing), Some(between)) =
        (side.predicted_angle, side.facing, side.between)
    {
        ui.label(format!(
            "side pupils at {angle:.0}°: lenses facing a neighbour {facing:.3}, between {between:.3}"
        ))
        .on_hover_text(
            "mean brightness of the lenses seen about the side-pupil angle off their axes whose \
             view leans toward a neighbour (whose rhabdom the image reaches) or between two",
        );
    }
    if r.incomplete_pixels > 0 {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!(
                "warning: {} pixels incomplete: the driver's loop limit (llvmpipe) cut their \
                 samples short; fewer samples draw them whole, as render does",
                r.incomplete_pixels
            ),
        );
    }
    if let Some((stage, fraction)) = &r.baking {
        ui.add(egui::ProgressBar::new(*fraction).text(stage.as_str()));
    }
    if !r.status.is_empty() {
        ui.label(&r.status);
    }
    for warning in &r.warnings {
        ui.colored_label(ui.visuals().warn_fg_color, format!("warning: {warning}"));
    }
    ui.separator();
    ui.horizontal(|ui| {
        ui.label("method");
        ui.selectable_value(&mut s.uv_grid, false, "hashed");
        ui.selectable_value(&mut s.uv_grid, true, "uv-grid");
    });
    egui::ComboBox::from_label("preset")
        .selected_text(s.preset.name())
        .show_ui(ui, |ui| {
            // The exact preset is the CPU tracer: far too slow to orbit with.
            for p in [Preset::Fast, Preset::Balanced, Preset::High] {
                if ui.selectable_value(&mut s.preset, p, p.name()).changed() {
                    s.quality = p.quality();
                }
            }
        });
    let o = &mut s.optics;
    // The UV-grid baseline draws the paper's spheres only.
    if s.uv_grid {
        o.lens = LensModel::Sphere;
    }
    ui.add_enabled_ui(!s.uv_grid, |ui| {
        ui.horizontal(|ui| {
            ui.label("lens");
            if ui
                .selectable_label(o.lens == LensModel::Sphere, "sphere")
                .clicked()
                && o.lens != LensModel::Sphere
            {
                o.lens = LensModel::Sphere;
                o.rhabdom = Optics::DEFAULT.rhabdom;
            }
            for lens in FacetLens::ALL {
                let chosen = o.lens == LensModel::Facet(lens);
                if ui.selectable_label(chosen, lens.name).clicked() && !chosen {
                    *o = o.clone().with_facet_lens(lens);
                }
            }
        });
    });
    if let Some(lens) = o.lens.facet() {
        ui.label(format!(
            "facet lens: f {:.1} µm, rhabdom {:.1} µm deep (facet {} µm)",
            lens.focal_length(),
            lens.rhabdom_depth(),
            lens.diameter
        ));
    } else {
        ui.add(egui::Slider::new(&mut o.ior, 1.01..=2.5).text("ior"));
        let mut auto_depth = o.depth.is_none();
        ui.horizontal(|ui| {
            ui.checkbox(&mut auto_depth, "focal depth");
            let mut depth = o.depth_in_radii();
            if !auto_depth {
                ui.add(egui::Slider::new(&mut depth, 0.5..=4.0).text("depth (radii)"));
            }
            o.depth = (!auto_depth).then_some(depth);
        });
    }
    ui.add(egui::Slider::new(&mut o.rhabdom, 0.0..=0.6).text("rhabdom (spacings)"));
    color_edit(ui, "pigment", &mut o.pigment);
    color_edit(ui, "environment", &mut o.environment);
    ui.horizontal(|ui| {
        ui.label("environment image");
        ui.text_edit_singleline(&mut s.environment_path);
        if ui.button("load").clicked() {
            actions.push(Action::LoadEnvironment);
        }
    });
    ui.separator();
    microscope::panel(
        ui,
        &mut s.microscope,
        &mut s.optics,
        &mut s.light,
        &mut s.quality.spp,
        s.deepest_focus,
    );
    ui.separator();
    let q = &mut s.quality;
    ui.add(egui::Slider::new(&mut q.max_events, 1..=16).text("max events"));
    ui.add(egui::Slider::new(&mut q.spp, 1..=64).text("samples / pixel"));
    ui.checkbox(&mut q.fresnel, "Fresnel");
    ui.checkbox(&mut q.shortcuts, "shortcuts");
    if ui
        .add(egui::Slider::new(&mut s.radius_scale, 0.5..=1.5).text("lens radius scale"))
        .drag_stopped()
    {
        actions.push(Action::RadiusScaled);
    }
    egui::ComboBox::from_label("debug view")
        .selected_text(s.debug.name())
        .show_ui(ui, |ui| {
            for d in DebugView::ALL {
                ui.selectable_value(&mut s.debug, d, d.name());
            }
        });
    if let Some(top) = r.scale_top {
        ui.label(format!("heat map: blue 0 … red {top:.0}"));
    }
    if ui.checkbox(&mut s.vsync, "vsync").changed() {
        actions.push(Action::VsyncToggled);
    }
    ui.separator();
    ui.label("camera (as render takes it)");
    for (text, label) in s
        .camera_text
        .iter_mut()
        .zip(["look-from", "look-at", "up", "fov"])
    {
        ui.horizontal(|ui| {
            ui.label(label);
            ui.text_edit_singleline(text);
        });
    }
    ui.horizontal(|ui| {
        if ui.button("apply").clicked() {
            actions.push(Action::ApplyCamera);
        }
        if ui.button("reset (R)").clicked() {
            actions.push(Action::ResetView);
        }
        if ui.button("frame (F)").clicked() {
            actions.push(Action::FrameEye);
        }
    });
    ui.label("the same view from the command line:");
    let mut command = r.command.clone();
    ui.add(egui::TextEdit::multiline(&mut command).desired_rows(3));
    if ui.button("copy render command").clicked() {
        ui.ctx().copy_text(r.command.clone());
    }
    if s.radius_scale != 1.0 {
        ui.label("(the lens radius scale is the viewer's own: render draws the baked radii)");
    }
    ui.separator();
    ui.horizontal(|ui| {
        if ui.button("screenshot (P)").clicked() {
            actions.push(Action::Screenshot);
        }
        if ui.button("turntable (T)").clicked() {
            actions.push(Action::Turntable);
        }
        ui.add(egui::DragValue::new(&mut s.turntable_frames).range(2..=360));
        ui.label("frames");
    });
    ui.horizontal(|ui| {
        if ui.button("File > Open…").clicked() {
            s.browsing = true;
        }
        ui.text_edit_singleline(&mut s.open_path);
        if ui.button("open").clicked() && !s.open_path.is_empty() {
            actions.push(Action::Open(s.open_path.clone().into()));
        }
    });
    ui.label("or drop a .lens layout or a mesh (OBJ, glTF, GLB, STL) on the window; a mesh asks how to bake it");
    if s.browsing {
        if let Some(path) = browser(ui.ctx(), s) {
            actions.push(Action::Open(path));
        }
    }
    actions
}

/// Files the viewer opens (by extension, any case): layouts, and meshes it bakes.
pub const OPENABLE: [&str; 5] = ["lens", "obj", "gltf", "glb", "stl"];

/// The sub-folders of `dir` and the files in it the viewer opens, each sorted by name; empty where
/// `dir` cannot be read.
pub fn openable_entries(
    dir: &std::path::Path,
) -> (Vec<std::path::PathBuf>, Vec<std::path::PathBuf>) {
    let mut entries: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    entries.sort();
    let openable = |p: &std::path::Path| {
        p.extension()
            .is_some_and(|e| OPENABLE.contains(&e.to_ascii_lowercase().to_string_lossy().as_ref()))
    };
    let (folders, files): (Vec<_>, Vec<_>) = entries.into_iter().partition(|p| p.is_dir());
    (folders, files.into_iter().filter(|p| openable(p)).collect())
}

/// The File > Open window: folders to walk into and the openable files of the current one.
fn browser(ctx: &egui::Context, s: &mut Settings) -> Option<std::path::PathBuf> {
    let mut chosen = None;
    let mut open = true;
    let mut next_dir = None;
    egui::Window::new("Open a layout or a mesh")
        .open(&mut open)
        .default_height(400.0)
        .show(ctx, |ui| {
            ui.label(s.browse_dir.display().to_string());
            if let Some(parent) = s.browse_dir.parent() {
                if ui.button("⬆ ..").clicked() {
                    next_dir = Some(parent.to_path_buf());
                }
            }
            let (folders, files) = openable_entries(&s.browse_dir);
            let name = |path: &std::path::Path| {
                path.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            };
            egui::ScrollArea::vertical().show(ui, |ui| {
                for path in folders {
                    if ui.button(format!("📁 {}", name(&path))).clicked() {
                        next_dir = Some(path);
                    }
                }
                for path in files {
                    if ui.button(name(&path)).clicked() {
                        chosen = Some(path);
                    }
                }
            });
        });
    if let Some(dir) = next_dir {
        s.browse_dir = dir;
    }
    s.browsing = open && chosen.is_none();
    chosen
}

/// The panel's font: egui's own fonts are not in this build's registry, so DejaVu Sans (in
/// `assets/fonts`, licence beside it) is compiled in for every text style.
pub fn fonts() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "DejaVuSans".into(),
        Arc::new(egui::FontData::from_static(include_bytes!(
            "../../assets/fonts/DejaVuSans.ttf"
        ))),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts
            .families
            .entry(family)
            .or_default()
            .push("DejaVuSans".into());
    }
    fonts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_open_browser_lists_folders_then_layouts_and_meshes_in_any_case() {
        let dir = tempfile::tempdir().unwrap();
        for name in [
            "b.lens",
            "a.OBJ",
            "head.glb",
            "eye.gltf",
            "LEye.STL",
            "notes.txt",
            "image.png",
        ] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        std::fs::create_dir(dir.path().join("meshes")).unwrap();
        let (folders, files) = openable_entries(dir.path());
        let names = |v: &[std::path::PathBuf]| -> Vec<String> {
            v.iter()
                .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
                .collect()
        };
        assert_eq!(names(&folders), ["meshes"]);
        assert_eq!(
            names(&files),
            ["LEye.STL", "a.OBJ", "b.lens", "eye.gltf", "head.glb"]
        );
        assert_eq!(
            openable_entries(&dir.path().join("missing")),
            (vec![], vec![])
        );
    }
}
