//! Placement never looks at UVs: scrambled, seamed or absent UVs bake byte-identical lenses.

use placement::{bake, bake_mesh, procedural, BakeOptions, LensLayout, Mesh, Section};

const LENS_SECTIONS: [Section; 4] = [
    Section::Lenses,
    Section::Grid,
    Section::HashSlots,
    Section::HashIds,
];

fn lens_bytes(layout: &LensLayout) -> Vec<Vec<u8>> {
    LENS_SECTIONS
        .iter()
        .map(|&s| layout.section_bytes(s).to_vec())
        .collect()
}

fn scrambled(mesh: &Mesh) -> Mesh {
    let mut m = mesh.clone();
    let uvs = m.uvs.as_mut().unwrap();
    for (i, uv) in uvs.iter_mut().enumerate() {
        let h = (i as u32).wrapping_mul(2_654_435_761);
        *uv = [
            (h % 1000) as f32 / 1000.0,
            ((h >> 10) % 1000) as f32 / 1000.0,
        ];
    }
    m
}

#[test]
fn scrambled_and_absent_uvs_bake_identical_lens_sections() {
    let options = BakeOptions::DEFAULT.with_count(1500);
    for mesh in [
        procedural::uv_sphere(1.0, 24, 48),
        procedural::ellipsoid_cap(glam::DVec3::new(1.0, 0.7, 0.5), 24, 48),
    ] {
        let clean = bake_mesh(&mesh, &options, &mut |_| {}).unwrap().layout;
        let mixed = bake_mesh(&scrambled(&mesh), &options, &mut |_| {})
            .unwrap()
            .layout;
        let mut bare = mesh.clone();
        bare.uvs = None;
        let bare = bake_mesh(&bare, &options, &mut |_| {}).unwrap().layout;
        assert_eq!(lens_bytes(&clean), lens_bytes(&mixed));
        assert_eq!(lens_bytes(&clean), lens_bytes(&bare));
        assert!(
            clean.mesh().uvs.is_some() && bare.mesh().uvs.is_none(),
            "the stored mesh keeps whatever UVs it had"
        );
    }
}

#[test]
fn an_obj_without_uvs_bakes_the_same_lenses_as_with_them() {
    // On disk, the UV seams split vertices in the file; the weld must undo that.
    let dir = tempfile::tempdir().unwrap();
    let mesh = procedural::uv_sphere(1.0, 24, 48);
    let (with, without) = (dir.path().join("with.obj"), dir.path().join("without.obj"));
    mesh.write(&with).unwrap();
    let mut bare = mesh.clone();
    bare.uvs = None;
    bare.write(&without).unwrap();
    let options = BakeOptions::DEFAULT.with_count(1000);
    let a = bake(&with, &options, &mut |_| {}).unwrap().layout;
    let b = bake(&without, &options, &mut |_| {}).unwrap().layout;
    assert_eq!(lens_bytes(&a), lens_bytes(&b));
}
