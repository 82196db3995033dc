//! A baked eye out to the tools people use: CompoundRay `.eye` files (what the insect sees).

mod compound_ray;

pub use compound_ray::{compound_ray_eye, EyeExportOptions};
