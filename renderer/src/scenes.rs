//! The standard scenes every preset is measured on (`tradeoff`, the accuracy tests): a hemisphere
//! head-on and 40° oblique, an ellipsoid cap, and the left eye of the insect head, each a hex
//! layout baked from the procedural meshes of `placement`.

use crate::camera::Camera;
use glam::DVec3;
use placement::{bake_mesh, procedural, BakeError, BakeOptions, LensLayout};

/// One scene: a layout and the view of it.
pub struct StandardScene {
    pub name: &'static str,
    pub layout: LensLayout,
    pub camera: Camera,
}

/// Lenses per standard layout: about 8 pixels a lens across at 256 x 256.
///
/// Default value for [`standard_scenes`]: `1200`.
pub const STANDARD_LENSES: usize = 1200;

/// The same view as `camera`, turned `degrees` about the y axis through what it looks at.
fn oblique(camera: Camera, degrees: f64) -> Camera {
    let (s, c) = degrees.to_radians().sin_cos();
    let d = camera.from - camera.at;
    Camera {
        from: camera.at + DVec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z),
        ..camera
    }
}

/// Bakes the standard scenes with `lenses` lenses each (deterministic: same layouts every call).
pub fn standard_scenes(lenses: usize) -> Result<Vec<StandardScene>, BakeError> {
    let options = BakeOptions::DEFAULT.with_count(lenses);
    let bake = |mesh, options: &BakeOptions| {
        bake_mesh(&mesh, options, &mut |_| {}).map(|baked| baked.layout)
    };
    let hemisphere = bake(procedural::hemisphere(1.0, 48, 96), &options)?;
    let cap = bake(
        procedural::ellipsoid_cap(DVec3::new(1.0, 0.7, 0.5), 64, 128),
        &options,
    )?;
    let head = bake(
        procedural::insect_head(48, 96),
        &options.clone().with_select(Some("left_eye".into())),
    )?;
    let framed = |layout: &LensLayout| Camera::framing(layout, Camera::DEFAULT_FOV);
    Ok(vec![
        StandardScene {
            name: "hemisphere head-on",
            camera: framed(&hemisphere),
            layout: hemisphere.clone(),
        },
        StandardScene {
            name: "hemisphere 40deg",
            camera: oblique(framed(&hemisphere), 40.0),
            layout: hemisphere,
        },
        StandardScene {
            name: "ellipsoid cap",
            camera: framed(&cap),
            layout: cap,
        },
        StandardScene {
            name: "insect head",
            camera: framed(&head),
            layout: head,
        },
    ])
}
