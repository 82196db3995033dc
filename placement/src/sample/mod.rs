//! Lens-centre samplers. All are UV-independent and deterministic for a seed.

mod cvt;
mod directions;
mod grow;
mod hex;
mod import;
mod poisson;
mod spread;

#[cfg(test)]
mod tests;

pub use directions::{place_by_directions, place_stretched};
pub use grow::grow_lattice;
pub use hex::{lloyd, relax_hex, HexOptions, HexStats};
pub use import::{is_eye_file, parse_lenses, read_lenses, ImportError, ImportedLens};
pub use poisson::{eliminate, PoissonOptions};
pub use spread::spread;
