use super::*;
use crate::procedural;
use crate::surface::{Surface, SurfaceOptions};
use std::path::Path;

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn csv_without_header_takes_3_6_or_7_columns() {
    let dir = tempfile::tempdir().unwrap();
    let lenses = read_lenses(&write(
        &dir,
        "a.csv",
        "1,2,3\n4,5,6,0,0,2\n7,8,9,0,3,0,0.5\n",
    ))
    .unwrap();
    assert_eq!(lenses.len(), 3);
    assert_eq!(lenses[0].axis, None);
    assert_eq!(lenses[1].axis, Some(glam::DVec3::Z));
    assert_eq!(lenses[2].radius, Some(0.5));
}

#[test]
fn csv_with_named_columns_in_any_order() {
    let dir = tempfile::tempdir().unwrap();
    let lenses = read_lenses(&write(
        &dir,
        "b.csv",
        "id,r,z,y,x,nz,ny,nx\n0,0.1,3,2,1,1,0,0\n",
    ))
    .unwrap();
    assert_eq!(lenses[0].position, glam::DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(
        lenses[0].axis,
        Some(glam::DVec3::Z),
        "nx, ny, nz are 0, 0, 1 by name"
    );
    assert_eq!(lenses[0].radius, Some(0.1));
}

#[test]
fn compoundray_eye_lines_give_position_and_axis() {
    let dir = tempfile::tempdir().unwrap();
    let lenses = read_lenses(&write(
        &dir,
        "c.eye",
        "1.6 0.07 -0.25 0.548 0.073 -0.833 0.045 0.27\n",
    ))
    .unwrap();
    assert_eq!(lenses[0].position, glam::DVec3::new(1.6, 0.07, -0.25));
    assert!((lenses[0].axis.unwrap().length() - 1.0).abs() < 1e-12);
}

#[test]
fn bad_lens_files_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(&dir, "d.csv", "1,2,3\n4,five,6\n");
    assert_eq!(
        read_lenses(&path).unwrap_err().to_string(),
        format!("{}: line 2: 'five' is not a finite number", path.display())
    );
    let path = write(&dir, "e.csv", "1,2\n");
    assert!(read_lenses(&path)
        .unwrap_err()
        .to_string()
        .contains("line 1: expected 3, 6 or 7 values"));
    let path = write(&dir, "f.csv", "x,y,z\n");
    assert_eq!(
        read_lenses(&path).unwrap_err().to_string(),
        format!("{}: no lenses in the file", path.display())
    );
    let path = write(&dir, "g.eye", "1 2 3 0 0 0 0 0\n");
    assert!(read_lenses(&path)
        .unwrap_err()
        .to_string()
        .contains("zero length"));
    assert!(read_lenses(Path::new("/nonexistent.csv"))
        .unwrap_err()
        .to_string()
        .starts_with("/nonexistent.csv: cannot read"));
}

#[test]
fn elimination_hits_the_exact_count_and_depends_only_on_the_seed() {
    let s = Surface::new(
        &procedural::hemisphere(1.0, 16, 32),
        &SurfaceOptions::DEFAULT,
    )
    .unwrap();
    for count in [1, 2, 17, 500] {
        assert_eq!(
            eliminate(&s, count, 3, &PoissonOptions::DEFAULT).len(),
            count
        );
    }
    let a = eliminate(&s, 300, 3, &PoissonOptions::DEFAULT);
    assert_eq!(a, eliminate(&s, 300, 3, &PoissonOptions::DEFAULT));
    assert_ne!(a, eliminate(&s, 300, 4, &PoissonOptions::DEFAULT));
}
