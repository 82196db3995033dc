//! The STL loader on arbitrary bytes: a mesh or an error, never a panic or a hang. Loaders read
//! files (and their neighbours), so each input goes through a file of its own.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = dir.path().join("fuzz.stl");
    std::fs::write(&path, bytes).expect("writable");
    if let Ok(mesh) = placement::Mesh::load(&path) {
        mesh.check().expect("a loaded mesh passes its own checks");
    }
});
