//! The pupil is where the *axes* face the camera, for imported axes that are not the surface
//! normals: a hemisphere whose axes are all tilted 10°, and the left eye of a real honeybee
//! (`AM_60185`, Taylor's µCT scan via CompoundRay, CC BY 4.0: see assets/real/bees/SOURCE.md).
//! Needs an adapter (llvmpipe will do).

use glam::{DQuat, DVec3, Vec3};
use placement::{bake_points, BakeOptions, EyeChoice, LensLayout};
use renderer::{jaccard, lens_stats, predicted_pupil, pupil, pupil_shape, Camera, Optics, Quality};
mod common;

use common::gpu;
use std::path::PathBuf;

const SIZE: u32 = 512;

/// The rendered pupil's dark lenses, the axes' predicted ones, and the rendered pupil's mean centre.
fn pupils(layout: &LensLayout, camera: &Camera) -> (Vec<u32>, Vec<u32>, DVec3) {
    let (gpu, hashed) = gpu();
    let optics = Optics::DEFAULT;
    // The axes predict the lenses' imaging; Fresnel glints on top would brighten the pupil's rim.
    let quality = Quality::DEFAULT.with_fresnel(false);
    let frame = hashed
        .render(gpu, layout, "eye", camera, &optics, &quality, SIZE, SIZE)
        .unwrap();
    let stats = lens_stats(&frame, layout, camera);
    let off_rhabdom = hashed
        .render(
            gpu,
            layout,
            "eye",
            camera,
            &optics.without_rhabdoms(),
            &quality,
            SIZE,
            SIZE,
        )
        .unwrap();
    let off_rhabdom = lens_stats(&off_rhabdom, layout, camera);
    let rendered = pupil(&stats, &off_rhabdom, layout, camera).dark_lenses;
    let predicted = predicted_pupil(&stats, layout, camera, &optics);
    let centre = rendered
        .iter()
        .map(|&i| layout.world_center(i as usize))
        .sum::<DVec3>()
        / rendered.len().max(1) as f64;
    (rendered, predicted, centre)
}

fn mean_axis(layout: &LensLayout) -> DVec3 {
    layout
        .lenses()
        .iter()
        .map(|l| Vec3::from(l.axis).as_dvec3())
        .sum::<DVec3>()
        .normalize()
}

#[test]
fn a_hemisphere_with_tilted_axes_shows_its_pupil_where_the_axes_face_the_camera() {
    // The default eye's lens centres and normals, written out with every axis turned 10° about y.
    let eye =
        LensLayout::read(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/default.lens"))
            .unwrap();
    let tilt = DQuat::from_rotation_y(10f64.to_radians());
    let mut csv = String::from("x,y,z,nx,ny,nz\n");
    for i in 0..eye.lenses().len() {
        let c = eye.world_center(i);
        let a = tilt * c.normalize();
        csv += &format!("{},{},{},{},{},{}\n", c.x, c.y, c.z, a.x, a.y, a.z);
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tilted.csv");
    std::fs::write(&path, csv).unwrap();
    let layout = bake_points(&path, &BakeOptions::DEFAULT, &mut |_| {})
        .unwrap()
        .layout;
    let delta_phi = layout.bake_params().spacing.to_degrees(); // on the unit hemisphere
    for d in [
        DVec3::Z,
        DVec3::new(0.3, 0.2, 1.0),
        DVec3::new(-0.4, -0.3, 1.0),
    ] {
        let camera = Camera::toward(DVec3::ZERO, d, 6.0, 24.0);
        let (rendered, predicted, centre) = pupils(&layout, &camera);
        let j = jaccard(&rendered, &predicted);
        // The lens whose axis faces d sits where the normal is d turned back by 10°.
        let expected = tilt.inverse() * d.normalize();
        let normal_there = d.normalize();
        let shift = centre.normalize().angle_between(normal_there).to_degrees();
        let error = centre.normalize().angle_between(expected).to_degrees();
        eprintln!(
            "toward {d}: {} dark lenses, {} predicted, Jaccard {j:.2}; pupil {shift:.1}° from where the normals face the camera, {error:.1}° from where the axes do (Δφ {delta_phi:.1}°)",
            rendered.len(),
            predicted.len()
        );
        assert!(
            (shift - 10.0).abs() < delta_phi,
            "toward {d}: moved {shift:.1}°"
        );
        assert!(
            error < delta_phi,
            "toward {d}: {error:.1}° from the axes' prediction"
        );
        assert!(j >= 0.8, "toward {d}: Jaccard {j:.2}");
    }
}

#[test]
fn a_honeybee_eye_shows_its_pupil_where_its_measured_axes_predict() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/real/bees/AM_60185-real.eye");
    let options = BakeOptions {
        eye: EyeChoice::Left,
        ..BakeOptions::DEFAULT
    };
    let layout = bake_points(&path, &options, &mut |_| {}).unwrap().layout;
    let axis = mean_axis(&layout);
    let centre = (0..layout.lenses().len())
        .map(|i| layout.world_center(i))
        .sum::<DVec3>()
        / layout.lenses().len() as f64;
    // The mean axis, and three views 15–25° off it toward the eye's ends and edge.
    let (long, short) = renderer::eye_axes(&layout);
    let views = [
        axis,
        (axis + 0.35 * long).normalize(),
        (axis - 0.45 * long).normalize(),
        (axis + 0.3 * short).normalize(),
    ];
    for d in views {
        let camera = Camera::toward(centre, d, 12.0, 14.0);
        let (rendered, predicted, _) = pupils(&layout, &camera);
        let j = jaccard(&rendered, &predicted);
        let shape = |ids: &[u32]| pupil_shape(&layout, ids).map_or(0.0, |s| s.elongation());
        eprintln!(
            "view {:.0}° off the mean axis: {} dark lenses, {} predicted by the axes, Jaccard {j:.2}; elongation {:.2} rendered, {:.2} predicted",
            d.angle_between(axis).to_degrees(),
            rendered.len(),
            predicted.len(),
            shape(&rendered),
            shape(&predicted)
        );
        assert!(j >= 0.8, "view {d}: Jaccard {j:.2}");
    }
}
