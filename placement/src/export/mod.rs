//! A baked eye out to the tools people use: CompoundRay `.eye` files (what the insect sees) and
//! binary glTF (Blender, three.js, path tracers).

mod compound_ray;
mod gltf;

pub use compound_ray::{compound_ray_eye, EyeExportOptions};
pub use gltf::{gltf_eye, GltfError, GltfOptions, Instancing, Layers};
