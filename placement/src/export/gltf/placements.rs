//! Where the export puts each lens's instances: the lens spheres at their centres, the rhabdom
//! disks at the foot of each axis on the pigment layer, lifted clear of the shell where it rises
//! above them.

use super::shapes;
use super::GltfOptions;
use crate::layout::LensLayout;
use crate::surface::TriangleRays;
use glam::{DQuat, DVec3, Vec3};

/// Each lens's pigment depth behind its centre (a length) and the rhabdom's radius over the
/// spacing: the spheres' `depth` radii and rhabdom fraction, or the facet lens's back focal plane
/// and rhabdom.
pub(super) fn pigment_depths(layout: &LensLayout, options: &GltfOptions) -> (Vec<f64>, f64) {
    match options.facet_lens {
        None => {
            let depth = options.optics.depth_in_radii();
            let depths = layout.lenses.iter().map(|l| depth * l.radius as f64);
            (depths.collect(), options.optics.rhabdom)
        }
        Some(model) => {
            let ranges = &layout.facets().ranges;
            let depths = layout
                .lenses
                .iter()
                .zip(ranges)
                .map(|(l, r)| model.scaled(l.spacing as f64, r.reach as f64).rhabdom_depth);
            (depths.collect(), model.rhabdom_fraction())
        }
    }
}

/// Where each lens's instances go.
pub(super) struct Placements {
    pub lens_translation: Vec<[f32; 3]>,
    pub lens_scale: Vec<[f32; 3]>,
    pub rhabdom_translation: Vec<[f32; 3]>,
    pub rhabdom_rotation: Vec<[f32; 4]>,
    pub rhabdom_scale: Vec<[f32; 3]>,
}

/// Rim points of a rhabdom disk sampled when lifting it clear of the shell.
const LIFT_SAMPLES: usize = 16;

/// How far a rhabdom disk of radius `rho` at `foot`, `depth` behind its lens's centre and facing
/// `axis`, must move along its axis for its centre and rim to lie 1% of a lens radius in front of
/// the shell (`rays` over the shell): the shell is found under each sample point along the axis,
/// from as high as the lens centre.
pub(super) fn rhabdom_lift(
    rays: &TriangleRays,
    foot: DVec3,
    axis: DVec3,
    rho: f64,
    radius: f64,
    depth: f64,
) -> f64 {
    let (u, v) = axis.any_orthonormal_pair();
    let above = depth;
    let clearance = 0.01 * radius;
    (0..=LIFT_SAMPLES)
        .filter_map(|k| {
            let a = std::f64::consts::TAU * k as f64 / LIFT_SAMPLES as f64;
            let point = if k == LIFT_SAMPLES {
                foot
            } else {
                foot + (u * a.cos() + v * a.sin()) * rho
            };
            let (t, _) = rays.first_hit(point + axis * above, -axis, 0.0, 2.0 * above)?;
            // The shell lies `above - t` in front of the sample point.
            Some(above - t + clearance)
        })
        .fold(0.0, f64::max)
}

/// Where every lens's instances go; `depths` is each lens's pigment depth behind its centre (a
/// length), `rhabdom` the rhabdom's radius over the spacing.
pub(super) fn placements(
    layout: &LensLayout,
    depths: &[f64],
    rhabdom: f64,
    shell: &shapes::Shape,
) -> Placements {
    let shell_points: Vec<DVec3> = shell
        .positions
        .iter()
        .map(|p| Vec3::from(*p).as_dvec3())
        .collect();
    let rays = TriangleRays::new(&shell_points, &shell.triangles);
    let mut out = Placements {
        lens_translation: Vec::with_capacity(layout.lenses.len()),
        lens_scale: Vec::with_capacity(layout.lenses.len()),
        rhabdom_translation: Vec::with_capacity(layout.lenses.len()),
        rhabdom_rotation: Vec::with_capacity(layout.lenses.len()),
        rhabdom_scale: Vec::with_capacity(layout.lenses.len()),
    };
    for (lens, &depth) in layout.lenses.iter().zip(depths) {
        let centre = Vec3::from(lens.center).as_dvec3();
        let axis = Vec3::from(lens.axis).as_dvec3().normalize_or(DVec3::Z);
        let radius = lens.radius as f64;
        let foot = centre - axis * depth;
        let rhabdom_radius = rhabdom * lens.spacing as f64;
        let lift = rhabdom_lift(&rays, foot, axis, rhabdom_radius, radius, depth);
        out.lens_translation.push(lens.center);
        out.lens_scale.push([lens.radius; 3]);
        out.rhabdom_translation
            .push((foot + axis * lift).as_vec3().to_array());
        out.rhabdom_rotation.push(
            DQuat::from_rotation_arc(DVec3::Z, axis)
                .as_quat()
                .normalize()
                .to_array(),
        );
        out.rhabdom_scale.push([rhabdom_radius as f32; 3]);
    }
    out
}
