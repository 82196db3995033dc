//! A baked eye as binary glTF 2.0 (`.glb`), for Blender, three.js and path tracers: the scene this
//! project's renderers draw, in materials a path tracer turns into the same optics.
//!
//! - **Lenses**: one unit icosphere, instanced per lens at its centre, scaled to its radius.
//!   Glass: `KHR_materials_transmission` 1, `KHR_materials_ior` (the model's index, 1.491 by
//!   default), `KHR_materials_volume` with the ball's diameter as thickness, roughness 0.
//! - **Rhabdoms**: one unit disk, instanced per lens at the foot of its axis on the pigment layer
//!   (`depth` radii behind the centre), facing along the axis, scaled to the rhabdom's radius
//!   (rhabdom fraction × the lens's spacing); near-black. Where the shell rises above the
//!   disk (an axis skewed from the shell, a lens smaller than its neighbours), the disk is lifted
//!   along its axis by the least amount that keeps its centre and rim 1% of a radius in front of the
//!   shell, found by rays against the shell, so the shell never cuts it.
//! - **Pigment shell**: the eye mesh moved inward to the pigment layer (see
//!   [`shapes::pigment_shell`]); the pigment colour. The renderers see the pigment and rhabdoms in
//!   their own colours whatever lights them, so by default both are emissive in those colours
//!   (black base colour) and a path tracer draws the same model; [`Layers::Diffuse`] makes them
//!   diffuse instead, lit by the scene.
//! - **Cornea envelope**: the eye mesh itself, the surface the lenses sit on, for reference
//!   (modelling a corneal coat, snapping, measuring); its material is clear with index 1
//!   (transmission 1, `ior` 1), so it neither refracts nor reflects and does not change the optics.
//! - **Facet lenses** ([`GltfOptions::facet_lens`]) instead of spheres: each lens's corneal lens
//!   over its facet polygon and its crystalline cone, closed solids in one mesh each, glass of the
//!   lens's and the cone's index ([`facet_solids`]); the rhabdoms and the shell at the back focal
//!   plane. The layout must hold facets (every layout `bake` writes does).
//!
//! Instances use `EXT_mesh_gpu_instancing` (marked required: a viewer without it would show one lens)
//! or, with [`Instancing::Nodes`], one plain node per lens for tools that lack the extension.
//! glTF's unit is the metre: a root node scales the layout's unit to metres (an unspecified unit is
//! written as metres) and carries the layout's origin, so every array keeps the layout's f32
//! precision. The scene's `extras.compound_eye` records the model (lens count, index, depth,
//! rhabdom fraction, unit) for scripts that check an import.

mod facet_solids;
mod glb;
mod placements;
mod shapes;

use crate::layout::LensLayout;
use crate::optics::{Ommatidium, PIGMENT_COLOR, RHABDOM_COLOR};
use crate::FacetLens;
use facet_solids::{facet_solids, FacetSolids};
use glb::{Glb, Use};
use placements::{pigment_depths, placements};
use serde_json::{json, Value};

/// How the per-lens instances are written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Instancing {
    /// `EXT_mesh_gpu_instancing`: one node for all lenses, one for all rhabdoms.
    #[default]
    Gpu,
    /// One node per lens and per rhabdom, no extension.
    Nodes,
}

/// How the pigment shell and the rhabdoms are shaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Layers {
    /// Emissive in their colours, black otherwise: seen in their own colour whatever lights them,
    /// as the renderers shade them, so a path tracer draws this project's model.
    #[default]
    Emissive,
    /// Diffuse in their colours: lit by the scene, through the lenses (darker, and the pupil's
    /// contrast depends on the lighting).
    Diffuse,
}

/// What [`gltf_eye`] writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GltfOptions {
    /// Default value: [`Ommatidium::DEFAULT`].
    pub optics: Ommatidium,
    /// Linear RGB. Default value: [`PIGMENT_COLOR`].
    pub pigment: [f32; 3],
    /// Linear RGB. Default value: [`RHABDOM_COLOR`].
    pub rhabdom_color: [f32; 3],
    /// Default value: [`Instancing::Gpu`].
    pub instancing: Instancing,
    /// Default value: [`Layers::Emissive`].
    pub layers: Layers,
    /// Subdivisions of the icosahedron that makes the lens sphere: 3 gives 1,280 faces, whose
    /// flat facets lie within 0.3% of a radius of the true sphere (smooth normals do the rest).
    /// Default value: `3`.
    pub sphere_subdivisions: u32,
    /// Sides of the rhabdom disk. Default value: `32`.
    pub disk_segments: u32,
    /// Facet lenses instead of glass spheres: this model scaled to each lens, over the layout's
    /// facets ([`FacetLens::scaled`]); its indices and rhabdom replace `optics`'s. Default value:
    /// `None` (spheres).
    pub facet_lens: Option<FacetLens>,
    /// Rows each triangle of a facet's fan is cut in, on each surface of its lens: the flat
    /// triangles cut inside the curved surfaces, and hold 97.5% of the model's glass at 4, 99.9%
    /// at 16 (Drosophila on the hemisphere; the shortfall falls as 1 / rings²). Default value: `4`.
    pub facet_rings: u32,
}

impl GltfOptions {
    pub const DEFAULT: GltfOptions = GltfOptions {
        optics: Ommatidium::DEFAULT,
        pigment: PIGMENT_COLOR,
        rhabdom_color: RHABDOM_COLOR,
        instancing: Instancing::Gpu,
        layers: Layers::Emissive,
        sphere_subdivisions: 3,
        disk_segments: 32,
        facet_lens: None,
        facet_rings: 4,
    };
}

impl Default for GltfOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why an eye cannot be written as glTF.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum GltfError {
    #[error("the layout has no eye mesh, so there is no pigment shell to export")]
    NoMesh,
    #[error("the layout has no lenses")]
    NoLenses,
    #[error("the layout holds no facets, so there are no facet lenses to export (bake it again)")]
    NoFacets,
    #[error("the export would take {bytes} bytes; a .glb holds at most 4 GiB (try fewer lenses)")]
    TooLarge { bytes: u64 },
}

/// A mesh of one primitive a shape, each in its material.
fn push_mesh(glb: &mut Glb, parts: &[(&shapes::Shape, usize)], name: &str) -> Value {
    let primitives: Vec<Value> = parts
        .iter()
        .map(|&(shape, material)| {
            let position = glb.floats(&shape.positions, Use::Vertex, true);
            let normal = glb.floats(&shape.normals, Use::Vertex, false);
            let indices = glb.indices(&shape.triangles);
            json!({
                "attributes": {"POSITION": position, "NORMAL": normal},
                "indices": indices,
                "material": material,
            })
        })
        .collect();
    json!({"name": name, "primitives": primitives})
}

/// The materials: lens glass, pigment, rhabdom, the envelope, and with facet lenses the cone's
/// glass. A volume's thickness is the solid's own (a unit sphere's diameter; the thickest facet
/// lens and the deepest cone).
fn materials(options: &GltfOptions, solids: Option<&FacetSolids>) -> Value {
    let opaque = |name: &str, rgb: [f32; 3]| {
        let (base, emissive) = match options.layers {
            Layers::Emissive => ([0.0; 3], rgb),
            Layers::Diffuse => (rgb, [0.0; 3]),
        };
        json!({
            "name": name,
            "doubleSided": true,
            "pbrMetallicRoughness": {
                "baseColorFactor": [base[0], base[1], base[2], 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 1.0,
            },
            "emissiveFactor": emissive,
        })
    };
    let clear = |name: &str, ior: f64, volume: Option<f64>| {
        let mut extensions = json!({
            "KHR_materials_transmission": {"transmissionFactor": 1.0},
            "KHR_materials_ior": {"ior": ior},
        });
        if let Some(thickness) = volume {
            extensions["KHR_materials_volume"] = json!({"thicknessFactor": thickness});
        }
        json!({
            "name": name,
            "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 0.0,
            },
            "extensions": extensions,
        })
    };
    let lens = match (options.facet_lens, solids) {
        (Some(model), Some(solids)) => clear("facet lens glass", model.ior, Some(solids.thickness)),
        // The unit sphere's thickness is its diameter, in its own (instance-scaled) space.
        _ => clear("lens glass", options.optics.ior, Some(2.0)),
    };
    let mut all = vec![
        lens,
        opaque("pigment", options.pigment),
        opaque("rhabdom", options.rhabdom_color),
        clear("cornea envelope (reference)", 1.0, None),
    ];
    if let (Some(model), Some(solids)) = (options.facet_lens, solids) {
        all.push(clear(
            "crystalline cone",
            model.cone_ior,
            Some(solids.cone_depth),
        ));
    }
    Value::Array(all)
}

/// What the scene's `extras.compound_eye` records: the lens model, for scripts that check an
/// import.
fn extras(
    layout: &LensLayout,
    options: &GltfOptions,
    solids: Option<&FacetSolids>,
    metres: f64,
) -> Value {
    let mut extras = json!({
        "lenses": layout.lenses.len(),
        "units": layout.units.name(),
        "metres_per_unit": metres,
    });
    match options.facet_lens {
        None => {
            extras["lens_model"] = json!("sphere");
            extras["ior"] = json!(options.optics.ior);
            extras["pigment_depth_radii"] = json!(options.optics.depth_in_radii());
            extras["rhabdom_fraction"] = json!(options.optics.rhabdom);
        }
        Some(model) => {
            // Micrometres as published, over a facet of `diameter`: each lens scales them by
            // its spacing over it.
            extras["lens_model"] = json!("facet");
            extras["ior"] = json!(model.ior);
            extras["rhabdom_fraction"] = json!(model.rhabdom_fraction());
            extras["facet_lens"] = json!({
                "name": model.name,
                "diameter": model.diameter,
                "r1": model.r1,
                "r2": model.r2,
                "thickness": model.thickness,
                "ior": model.ior,
                "cone_ior": model.cone_ior,
                "rhabdom": model.rhabdom,
                "rhabdom_depth": model.rhabdom_depth(),
                // The lenses with a facet, which the export built.
                "lenses": solids.map_or(0, |s| s.count),
            });
        }
    }
    extras
}

/// The eye as `.glb` bytes; see the module docs for what it holds.
pub fn gltf_eye(layout: &LensLayout, options: &GltfOptions) -> Result<Vec<u8>, GltfError> {
    if layout.lenses.is_empty() {
        return Err(GltfError::NoLenses);
    }
    if layout.mesh.indices.is_empty() {
        return Err(GltfError::NoMesh);
    }
    let facets = &layout.facets().ranges;
    if options.facet_lens.is_some()
        && (facets.len() != layout.lenses.len() || facets.iter().all(|r| r.count < 3))
    {
        return Err(GltfError::NoFacets);
    }
    let solids = options
        .facet_lens
        .map(|model| facet_solids(layout, &model, options.facet_rings));
    let (depths, rhabdom) = pigment_depths(layout, options);
    let shell = shapes::pigment_shell(layout, &depths);
    let at = placements(layout, &depths, rhabdom, &shell);
    let envelope = shapes::Shape {
        positions: layout.mesh.positions.clone(),
        normals: shell.normals.clone(),
        triangles: layout.mesh.indices.clone(),
    };
    let sphere = shapes::icosphere(options.sphere_subdivisions);
    let disk = shapes::disk(options.disk_segments.max(3));

    let mut glb = Glb::default();
    let mut meshes = vec![
        match &solids {
            Some(solids) => push_mesh(&mut glb, &[(&solids.lenses, 0)], "facet lenses"),
            None => push_mesh(&mut glb, &[(&sphere, 0)], "lens sphere"),
        },
        push_mesh(&mut glb, &[(&shell, 1)], "pigment shell"),
        push_mesh(&mut glb, &[(&disk, 2)], "rhabdom disk"),
        push_mesh(&mut glb, &[(&envelope, 3)], "cornea envelope"),
    ];
    if let Some(solids) = &solids {
        // The cones' glass tops, and their walls and floors in the screening pigment.
        let parts = [(&solids.cones, 4), (&solids.cone_walls, 1)];
        meshes.push(push_mesh(&mut glb, &parts, "crystalline cones"));
    }
    let (lens_mesh, shell_mesh, disk_mesh, envelope_mesh, cone_mesh) = (0, 1, 2, 3, 4);

    // Node 0 is the root; its children follow.
    let mut nodes = vec![Value::Null];
    let mut children = Vec::new();
    let push = |nodes: &mut Vec<Value>, node: Value| {
        nodes.push(node);
        nodes.len() - 1
    };
    // Facet lenses differ lens to lens: one mesh of all of them, and one of their cones.
    let spheres = solids.is_none();
    if !spheres {
        for (name, mesh) in [("lenses", lens_mesh), ("cones", cone_mesh)] {
            children.push(push(&mut nodes, json!({"name": name, "mesh": mesh})));
        }
    }
    match options.instancing {
        Instancing::Gpu => {
            // A node drawing `mesh` once per instance, at the accessors' transforms.
            let instanced = |name: &str, mesh: usize, attributes: Value| {
                json!({
                    "name": name,
                    "mesh": mesh,
                    "extensions": {"EXT_mesh_gpu_instancing": {"attributes": attributes}},
                })
            };
            if spheres {
                let attributes = json!({
                    "TRANSLATION": glb.floats(&at.lens_translation, Use::Instance, false),
                    "SCALE": glb.floats(&at.lens_scale, Use::Instance, false),
                });
                let node = instanced("lenses", lens_mesh, attributes);
                children.push(push(&mut nodes, node));
            }
            let attributes = json!({
                "TRANSLATION": glb.floats(&at.rhabdom_translation, Use::Instance, false),
                "ROTATION": glb.floats(&at.rhabdom_rotation, Use::Instance, false),
                "SCALE": glb.floats(&at.rhabdom_scale, Use::Instance, false),
            });
            let node = instanced("rhabdoms", disk_mesh, attributes);
            children.push(push(&mut nodes, node));
        }
        Instancing::Nodes => {
            let n = layout.lenses.len();
            // The group nodes come first, then their children: the lenses' (spheres only), then
            // the rhabdoms'.
            let groups = if spheres { 2 } else { 1 };
            let first = nodes.len() + groups;
            let rhabdoms_from = if spheres { first + n } else { first };
            if spheres {
                children.push(push(
                    &mut nodes,
                    json!({
                        "name": "lenses", "children": (first..first + n).collect::<Vec<_>>(),
                    }),
                ));
            }
            children.push(push(
                &mut nodes,
                json!({
                    "name": "rhabdoms",
                    "children": (rhabdoms_from..rhabdoms_from + n).collect::<Vec<_>>(),
                }),
            ));
            if spheres {
                for i in 0..n {
                    push(
                        &mut nodes,
                        json!({
                            "name": format!("lens {i}"), "mesh": lens_mesh,
                            "translation": at.lens_translation[i], "scale": at.lens_scale[i],
                        }),
                    );
                }
            }
            for i in 0..n {
                push(
                    &mut nodes,
                    json!({
                        "name": format!("rhabdom {i}"), "mesh": disk_mesh,
                        "translation": at.rhabdom_translation[i],
                        "rotation": at.rhabdom_rotation[i], "scale": at.rhabdom_scale[i],
                    }),
                );
            }
        }
    }
    for (name, mesh) in [
        ("pigment shell", shell_mesh),
        ("cornea envelope", envelope_mesh),
    ] {
        children.push(push(&mut nodes, json!({"name": name, "mesh": mesh})));
    }
    let metres = layout.units.metres().unwrap_or(1.0);
    nodes[0] = json!({
        "name": "compound eye",
        "translation": (layout.origin * metres).to_array(),
        "scale": [metres, metres, metres],
        "children": children,
    });

    let mut used = vec![
        "KHR_materials_transmission",
        "KHR_materials_ior",
        "KHR_materials_volume",
    ];
    let mut required = Vec::new();
    if options.instancing == Instancing::Gpu {
        used.push("EXT_mesh_gpu_instancing");
        required.push("EXT_mesh_gpu_instancing");
    }
    let mut document = json!({
        "asset": {"version": "2.0", "generator": concat!("compound-eye ", env!("CARGO_PKG_VERSION"))},
        "extensionsUsed": used,
        "scene": 0,
        "scenes": [{
            "name": "compound eye",
            "nodes": [0],
            "extras": {"compound_eye": extras(layout, options, solids.as_ref(), metres)},
        }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials(options, solids.as_ref()),
    });
    if !required.is_empty() {
        document["extensionsRequired"] = json!(required);
    }
    glb.finish(document)
}

#[cfg(test)]
mod facet_tests;
#[cfg(test)]
mod tests;
