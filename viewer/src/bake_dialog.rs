//! Baking a mesh from the viewer: what to bake (lens count, method, which side of a closed mesh),
//! asked in a dialog when a mesh is opened, and the `bake` command that makes the same layout,
//! which the panel prints before its `render` command so that the pair runs as printed.

use crate::command::shell_word;
use placement::{BakeOptions, Placement, Target};
use std::path::{Path, PathBuf};

/// How the lenses are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Hex,
    Poisson,
}

/// Which faces of the mesh get lenses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Side {
    /// A closed mesh keeps its outer side ([`placement::Surface::outer_faces`]); an open one all.
    Outer,
    /// Every face, both sides of a closed mesh.
    Whole,
    /// The faces whose normal lies within 90° of this direction (`bake --facing`).
    Facing([f64; 3]),
}

/// A bake the viewer runs in the background.
#[derive(Clone, Debug, PartialEq)]
pub struct BakeRequest {
    pub mesh: PathBuf,
    /// Default value: 5000, `bake`'s own.
    pub count: usize,
    /// Default value: [`Method::Hex`].
    pub method: Method,
    /// Default value: [`Side::Outer`].
    pub side: Side,
}

impl BakeRequest {
    /// `bake`'s defaults for `mesh`.
    pub fn new(mesh: PathBuf) -> BakeRequest {
        let count = match BakeOptions::DEFAULT.target {
            Target::Count(n) => n,
            Target::Spacing(_) => 5000,
        };
        BakeRequest {
            mesh,
            count,
            method: Method::Hex,
            side: Side::Outer,
        }
    }

    pub fn options(&self) -> BakeOptions {
        let mut options =
            BakeOptions::DEFAULT
                .with_count(self.count)
                .with_placement(match self.method {
                    Method::Hex => Placement::Hex,
                    Method::Poisson => Placement::Poisson,
                });
        match self.side {
            Side::Outer => {}
            Side::Whole => options.outer_side = None,
            Side::Facing(d) => options.facing = Some((glam::DVec3::from(d), 0.0)),
        }
        options
    }

    /// Where the printed `bake` command writes its layout: the mesh's name with `.lens`, in the
    /// working directory.
    pub fn layout_path(&self) -> PathBuf {
        let stem = self.mesh.file_stem().unwrap_or("eye".as_ref());
        Path::new(stem).with_extension("lens")
    }

    /// The `bake` command line that makes this request's layout at [`Self::layout_path`].
    pub fn command(&self) -> String {
        let mut cmd = format!(
            "bake {} -o {} --count {} --method {}",
            shell_word(&self.mesh.display().to_string()),
            shell_word(&self.layout_path().display().to_string()),
            self.count,
            match self.method {
                Method::Hex => "hex",
                Method::Poisson => "poisson",
            }
        );
        match self.side {
            Side::Outer => {}
            Side::Whole => cmd += " --whole-mesh",
            Side::Facing([x, y, z]) => cmd += &format!(" --facing {x},{y},{z}"),
        }
        cmd
    }
}

/// What the dialog decided.
pub enum Outcome {
    Bake(BakeRequest),
    Cancel,
}

/// The dialog shown when a mesh is opened.
pub struct BakeDialog {
    request: BakeRequest,
    /// The facing direction as typed, kept while the side is not `Facing`.
    facing: [f64; 3],
}

impl BakeDialog {
    pub fn new(mesh: PathBuf) -> BakeDialog {
        BakeDialog {
            request: BakeRequest::new(mesh),
            facing: [0.0, 0.0, 1.0],
        }
    }

    /// Draws the dialog; returns the decision once one is made.
    pub fn show(&mut self, ctx: &egui::Context) -> Option<Outcome> {
        let mut outcome = None;
        let r = &mut self.request;
        egui::Window::new("Bake a mesh")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label(r.mesh.display().to_string());
                ui.add(
                    egui::DragValue::new(&mut r.count)
                        .range(1..=2_000_000)
                        .prefix("lenses "),
                );
                ui.horizontal(|ui| {
                    ui.label("method");
                    ui.selectable_value(&mut r.method, Method::Hex, "hex")
                        .on_hover_text("near-hexagonal, like a real eye");
                    ui.selectable_value(&mut r.method, Method::Poisson, "poisson");
                });
                ui.label("side");
                ui.radio_value(&mut r.side, Side::Outer, "outer side (closed meshes)")
                    .on_hover_text(
                        "a closed mesh (a micro-CT eye) keeps the faces seen from outside on the \
                         eye's side; an open one keeps every face",
                    );
                ui.radio_value(&mut r.side, Side::Whole, "every face");
                ui.horizontal(|ui| {
                    let facing = matches!(r.side, Side::Facing(_));
                    if ui.radio(facing, "facing").clicked() {
                        r.side = Side::Facing(self.facing);
                    }
                    for v in &mut self.facing {
                        ui.add(egui::DragValue::new(v).speed(0.05).range(-1.0..=1.0));
                    }
                    if let Side::Facing(d) = &mut r.side {
                        *d = self.facing;
                    }
                });
                ui.horizontal(|ui| {
                    let valid = !matches!(r.side, Side::Facing(d) if d == [0.0; 3]);
                    if ui.add_enabled(valid, egui::Button::new("bake")).clicked() {
                        outcome = Some(Outcome::Bake(r.clone()));
                    }
                    if ui.button("cancel").clicked() {
                        outcome = Some(Outcome::Cancel);
                    }
                });
            });
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_maps_to_bake_options_and_the_same_command_line() {
        let mut r = BakeRequest::new("meshes/LEye.STL".into());
        assert_eq!(r.options(), BakeOptions::DEFAULT);
        assert_eq!(
            r.command(),
            "bake meshes/LEye.STL -o LEye.lens --count 5000 --method hex"
        );
        r.count = 750;
        r.method = Method::Poisson;
        r.side = Side::Whole;
        let o = r.options();
        assert_eq!(o.target, Target::Count(750));
        assert_eq!(o.placement, Placement::Poisson);
        assert_eq!(o.outer_side, None);
        assert!(r
            .command()
            .ends_with("--count 750 --method poisson --whole-mesh"));
        r.side = Side::Facing([0.0, 1.0, 0.0]);
        assert_eq!(r.options().facing, Some((glam::DVec3::Y, 0.0)));
        assert!(r.command().ends_with("--facing 0,1,0"));
    }

    #[test]
    fn the_dialog_draws_and_waits_for_a_decision() {
        let ctx = egui::Context::default();
        let mut dialog = BakeDialog::new("eye.stl".into());
        for _ in 0..2 {
            let mut decided = None;
            let output = ctx.run_ui(egui::RawInput::default(), |ui| {
                decided = dialog.show(ui.ctx());
            });
            assert!(decided.is_none());
            assert!(!output.shapes.is_empty(), "the dialog draws");
        }
    }

    #[test]
    fn paths_are_quoted_for_the_shell() {
        let r = BakeRequest::new("my eyes/it's.obj".into());
        assert_eq!(
            r.command(),
            "bake 'my eyes/it'\\''s.obj' -o 'it'\\''s.lens' --count 5000 --method hex"
        );
    }
}
