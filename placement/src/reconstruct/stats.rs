//! The figures of one eye a biologist reads: lens count, spacing, interommatidial angle, facet
//! diameters.

use glam::DVec3;

/// Ring neighbours of a lens: its triangulation neighbours no farther than this many times its
/// nearest one (a hexagonal lattice's six; not the long diagonals of a square resample or a rim).
pub const RING: f64 = 1.3;

/// Measurements of one eye. A lens's *ring* is its triangulation neighbours within `RING` (1.3) × its
/// nearest neighbour's distance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EyeStats {
    pub lenses: usize,
    /// Median nearest-neighbour distance (in the file's units).
    pub spacing: f64,
    /// The interommatidial angle Δφ: the median angle between the axes of ring neighbours, in degrees.
    pub delta_phi_degrees: f64,
    /// Facet diameter (a lens's mean distance to its ring, the flat-to-flat width of a hexagonal
    /// facet): smallest, median and largest.
    pub facet_diameter: [f64; 3],
}

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Measures an eye whose lenses are at `positions` with `axes`, neighbours joined by `triangles`.
pub fn eye_stats(positions: &[DVec3], axes: &[DVec3], triangles: &[[u32; 3]]) -> EyeStats {
    let mut edges: Vec<(u32, u32)> = triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]))))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let length = |(a, b): (u32, u32)| positions[a as usize].distance(positions[b as usize]);
    let mut nearest = vec![f64::INFINITY; positions.len()];
    for &e in &edges {
        let d = length(e);
        nearest[e.0 as usize] = nearest[e.0 as usize].min(d);
        nearest[e.1 as usize] = nearest[e.1 as usize].min(d);
    }
    let mut angles = Vec::with_capacity(edges.len());
    let mut ring = vec![(0.0, 0usize); positions.len()];
    for &(a, b) in &edges {
        let d = length((a, b));
        for (v, w) in [(a as usize, b as usize), (b as usize, a as usize)] {
            if d <= RING * nearest[v] {
                ring[v].0 += d;
                ring[v].1 += 1;
                angles.push(axes[v].dot(axes[w]).clamp(-1.0, 1.0).acos().to_degrees());
            }
        }
    }
    let mut diameters: Vec<f64> = ring
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(sum, n)| sum / *n as f64)
        .collect();
    let median_diameter = median(&mut diameters);
    let mut nearest: Vec<f64> = nearest.into_iter().filter(|d| d.is_finite()).collect();
    EyeStats {
        lenses: positions.len(),
        spacing: median(&mut nearest),
        delta_phi_degrees: median(&mut angles),
        facet_diameter: [
            diameters.first().copied().unwrap_or(0.0),
            median_diameter,
            diameters.last().copied().unwrap_or(0.0),
        ],
    }
}
