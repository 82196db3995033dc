//! The lens spacing of a point set and its split into eyes.

use super::ReconstructError;
use crate::grid::PointGrid;
use glam::DVec3;

/// The median distance from each centre to its nearest other centre (0 for fewer than 2).
pub fn median_spacing(positions: &[DVec3]) -> f64 {
    if positions.len() < 2 {
        return 0.0;
    }
    let (lo, hi) = bounds(positions);
    let extent = (hi - lo).length();
    // A cell about the spacing of a uniform set over the bounding box's largest face.
    let cell = (extent * extent / positions.len() as f64)
        .sqrt()
        .max(extent * 1e-6);
    let grid = PointGrid::new(positions, cell);
    let mut nearest: Vec<f64> = (0..positions.len())
        .map(|i| {
            grid.nearest(positions, positions[i], None, Some(i as u32), extent)
                .map_or(extent, |(_, d)| d)
        })
        .collect();
    nearest.sort_by(f64::total_cmp);
    nearest[nearest.len() / 2]
}

pub(super) fn bounds(positions: &[DVec3]) -> (DVec3, DVec3) {
    positions
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        })
}

/// The first pair of coincident centres (closer than 1e-9 of the spacing), as (earlier, later).
pub(super) fn duplicate(positions: &[DVec3], spacing: f64) -> Option<(usize, usize)> {
    let tolerance = (spacing * 1e-9).max(f64::MIN_POSITIVE);
    let grid = PointGrid::new(positions, spacing.max(tolerance));
    let mut found: Option<(usize, usize)> = None;
    for (i, p) in positions.iter().enumerate() {
        grid.for_each_within(positions, *p, tolerance, |j, _| {
            let j = j as usize;
            if j < i && found.is_none_or(|(_, s)| i < s) {
                found = Some((j, i));
            }
        });
    }
    found
}

/// Splits `positions` into eyes: the connected components of the graph joining centres closer than
/// `link × spacing`, each in file order, the eyes ordered by their first lens.
pub fn split_eyes(
    positions: &[DVec3],
    spacing: f64,
    link: f64,
) -> Result<Vec<Vec<usize>>, ReconstructError> {
    if let Some((first, second)) = duplicate(positions, spacing) {
        return Err(ReconstructError::Duplicate { first, second });
    }
    let reach = link * spacing;
    let grid = PointGrid::new(positions, reach.max(f64::MIN_POSITIVE));
    let mut parent: Vec<usize> = (0..positions.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, p) in positions.iter().enumerate() {
        grid.for_each_within(positions, *p, reach, |j, _| {
            let (a, b) = (root(&mut parent, i), root(&mut parent, j as usize));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        });
    }
    let mut eyes: Vec<Vec<usize>> = Vec::new();
    let mut eye_of_root = std::collections::HashMap::new();
    for i in 0..positions.len() {
        let r = root(&mut parent, i);
        let e = *eye_of_root.entry(r).or_insert_with(|| {
            eyes.push(Vec::new());
            eyes.len() - 1
        });
        eyes[e].push(i);
    }
    Ok(eyes)
}
