//! Points on a surface with their normals and a grid over them: what every stage that looks at a
//! point's neighbours starts from (growth, relaxation, lens radii, metrics). It sits above the grid
//! (the neighbour queries) and the Voronoi cells (the tangent-plane cells), which know nothing of
//! each other or of it.

use crate::grid::PointGrid;
use crate::surface::{BoundaryIndex, Surface, SurfacePoint};
use crate::voronoi::{tangent_cell, Neighbours, TangentCell};
use glam::DVec3;
use rayon::prelude::*;
use std::sync::OnceLock;

/// Points on a surface with their normals and a grid over them for facing queries: what every
/// stage that looks at a point's neighbours starts from.
pub(crate) struct Sites {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub grid: PointGrid,
}

impl Sites {
    /// Distance from site `i` to its nearest facing neighbour, searching out to `reach`.
    pub fn nearest(&self, i: usize, reach: f64) -> Option<f64> {
        self.grid
            .nearest(
                &self.positions,
                self.positions[i],
                Some(self.normals[i]),
                Some(i as u32),
                reach,
            )
            .map(|(_, d)| d)
    }

    /// The tangent-plane Voronoi cell of site `i`, searching from `search` out to four times it.
    pub fn cell(&self, i: usize, boundary: Option<&BoundaryIndex>, search: f64) -> TangentCell {
        tangent_cell(
            i as u32,
            &self.positions,
            self.normals[i],
            &self.grid,
            boundary,
            search,
            4.0 * search,
        )
    }

    pub fn new(surface: &Surface, points: &[SurfacePoint], cell: f64) -> Sites {
        let positions: Vec<DVec3> = points.iter().map(|p| p.position).collect();
        let normals = surface.normals_at(points);
        let grid = PointGrid::new(&positions, cell).with_normals(normals.clone());
        Sites {
            positions,
            normals,
            grid,
        }
    }
}

/// What both the lens stage and the packing metrics read of each site of a final set: its nearest
/// facing neighbour and its cell, found once for the two.
pub(crate) struct SiteCells<'a> {
    pub sites: Sites,
    /// The boundary that clipped the cells.
    pub boundary: Option<&'a BoundaryIndex>,
    /// The lattice spacing of this many sites, and the cell search (2.5 spacings).
    pub spacing: f64,
    pub search: f64,
    /// Distance to each site's nearest facing neighbour, if any.
    pub nearest: Vec<Option<f64>>,
    /// Each site's cell, clipped by `boundary`.
    pub cells: Vec<TangentCell>,
}

impl<'a> SiteCells<'a> {
    pub fn new(
        surface: &Surface,
        boundary: Option<&'a BoundaryIndex>,
        points: &[SurfacePoint],
    ) -> SiteCells<'a> {
        let spacing = surface.hex_spacing(points.len());
        let search = 2.5 * spacing;
        let sites = Sites::new(surface, points, search);
        let extent = surface.diagonal().max(search);
        let (nearest, cells) = (0..points.len())
            .into_par_iter()
            .map(|i| (sites.nearest(i, extent), sites.cell(i, boundary, search)))
            .unzip();
        SiteCells {
            sites,
            boundary,
            spacing,
            search,
            nearest,
            cells,
        }
    }
}

/// Verlet lists (the molecular-dynamics device): each site's neighbours within `search + skin` of
/// where the sites stood when the lists were built. A pair of sites that have each moved at most
/// `skin / 2` since, and are now within `search`, is in them; the few sites that moved farther
/// (a relaxation's steps are a fraction of a spacing, but not for every site) find their
/// neighbours in the grid the lists were built from, so the lists last many steps instead of one.
pub(crate) struct NeighbourLists {
    built_at: Vec<DVec3>,
    /// The grid over `built_at` (cells of `search + skin`).
    grid: PointGrid,
    offsets: Vec<u32>,
    ids: Vec<u32>,
    search: f64,
    skin: f64,
}

/// The share of sites that may have moved more than half the skin before the lists are rebuilt.
const MAX_MOVERS: f64 = 0.02;

/// Sites whose lists are gathered together: each chunk's lists are two vectors, not one a site.
const LIST_CHUNK: usize = 4096;

impl NeighbourLists {
    pub fn new(positions: &[DVec3], search: f64, skin: f64) -> NeighbourLists {
        let reach = search + skin;
        let grid = PointGrid::new(positions, reach);
        let chunks: Vec<(Vec<u32>, Vec<u32>)> = (0..positions.len())
            .into_par_iter()
            .step_by(LIST_CHUNK)
            .map(|start| {
                let end = (start + LIST_CHUNK).min(positions.len());
                let mut lengths = Vec::with_capacity(end - start);
                let mut ids = Vec::with_capacity(24 * (end - start));
                for i in start..end {
                    let before = ids.len();
                    grid.for_each_within(positions, positions[i], reach, |j, _| {
                        if j as usize != i {
                            ids.push(j);
                        }
                    });
                    lengths.push((ids.len() - before) as u32);
                }
                (lengths, ids)
            })
            .collect();
        let mut offsets = Vec::with_capacity(positions.len() + 1);
        offsets.push(0);
        let mut ids = Vec::with_capacity(chunks.iter().map(|c| c.1.len()).sum());
        for (lengths, chunk) in chunks {
            for l in lengths {
                offsets.push(offsets.last().expect("starts with 0") + l);
            }
            ids.extend(chunk);
        }
        NeighbourLists {
            built_at: positions.to_vec(),
            grid,
            offsets,
            ids,
            search,
            skin,
        }
    }

    /// The sites of `positions` (the same sites, moved) that have moved more than half the skin,
    /// or `None` where too many have (or the sites are not the same) and the lists are stale.
    pub fn movers(&self, positions: &[DVec3]) -> Option<Vec<u32>> {
        if positions.len() != self.built_at.len() {
            return None;
        }
        let half = 0.5 * self.skin;
        let movers: Vec<u32> = (0..positions.len() as u32)
            .into_par_iter()
            .filter(|&i| positions[i as usize].distance(self.built_at[i as usize]) > half)
            .collect();
        (movers.len() as f64 <= MAX_MOVERS * positions.len() as f64).then_some(movers)
    }

    /// Calls `f(i)` for every site `i` that stood within `radius` of `p` when the lists were built.
    pub fn for_each_built_within(&self, p: DVec3, radius: f64, mut f: impl FnMut(u32)) {
        self.grid
            .for_each_within(&self.built_at, p, radius, |i, _| f(i));
    }

    /// Calls `f(j)` for every site `j` (the movers among them too) that might lie within
    /// `radius` (at most the search radius) of `p`, where every site but the movers has moved at
    /// most half the skin since the lists were built.
    fn for_each_candidate(&self, p: DVec3, radius: f64, f: impl FnMut(u32)) {
        self.grid.for_each_candidate(p, radius + 0.5 * self.skin, f);
    }
}

/// Neighbour queries on moved sites, within the lists' search radius: a site that has not moved
/// far reads its list and the movers that found it; a mover asks the lists' grid and the
/// movers' own. Beyond that radius, a grid of all the sites, built the first time one asks.
pub(crate) struct Listed<'a> {
    lists: &'a NeighbourLists,
    normals: &'a [DVec3],
    movers: Vec<u32>,
    is_mover: Vec<bool>,
    /// A grid of the movers (indices into `movers`).
    mover_grid: PointGrid,
    /// The movers within the search radius of each site that is not one, as offsets into
    /// `nearby_movers` (empty where there are no movers).
    mover_offsets: Vec<u32>,
    nearby_movers: Vec<u32>,
    grid: OnceLock<PointGrid>,
}

impl<'a> Listed<'a> {
    /// `movers` is what [`NeighbourLists::movers`] said of `positions`.
    pub fn new(
        lists: &'a NeighbourLists,
        positions: &[DVec3],
        normals: &'a [DVec3],
        movers: Vec<u32>,
    ) -> Listed<'a> {
        let mut is_mover = vec![false; positions.len()];
        for &m in &movers {
            is_mover[m as usize] = true;
        }
        let mover_positions: Vec<DVec3> = movers.iter().map(|&m| positions[m as usize]).collect();
        let mover_grid = PointGrid::new(&mover_positions, lists.search);
        // Each mover finds the sites within the search radius of it (the relation is
        // symmetric), so that those sites need not search the movers' grid themselves.
        let (mut mover_offsets, mut nearby_movers) = (Vec::new(), Vec::new());
        if !movers.is_empty() {
            let r2 = lists.search * lists.search;
            let mut pairs: Vec<(u32, u32)> = movers
                .par_iter()
                .flat_map_iter(|&m| {
                    let p = positions[m as usize];
                    let mut near = Vec::new();
                    lists.for_each_candidate(p, lists.search, |i| {
                        if !is_mover[i as usize] && positions[i as usize].distance_squared(p) < r2 {
                            near.push((i, m));
                        }
                    });
                    near
                })
                .collect();
            pairs.par_sort_unstable();
            mover_offsets = vec![0u32; positions.len() + 1];
            for &(i, _) in &pairs {
                mover_offsets[i as usize + 1] += 1;
            }
            for k in 1..mover_offsets.len() {
                mover_offsets[k] += mover_offsets[k - 1];
            }
            nearby_movers = pairs.into_iter().map(|(_, m)| m).collect();
        }
        Listed {
            lists,
            normals,
            movers,
            is_mover,
            mover_grid,
            mover_offsets,
            nearby_movers,
            grid: OnceLock::new(),
        }
    }

    /// Whether site `i` has moved more than half the skin since the lists were built.
    pub fn is_mover(&self, i: usize) -> bool {
        self.is_mover[i]
    }
}

impl Neighbours for Listed<'_> {
    fn each_facing(
        &self,
        sites: &[DVec3],
        i: u32,
        normal: DVec3,
        radius: f64,
        f: &mut dyn FnMut(u32, f64),
    ) {
        if radius > self.lists.search {
            let grid = self.grid.get_or_init(|| {
                PointGrid::new(sites, self.lists.search).with_normals(self.normals.to_vec())
            });
            return grid.each_facing(sites, i, normal, radius, f);
        }
        let p = sites[i as usize];
        let mut near = |j: u32, mover: bool| {
            let d2 = sites[j as usize].distance_squared(p);
            if self.is_mover[j as usize] == mover
                && d2 < radius * radius
                && self.normals[j as usize].dot(normal) > 0.0
            {
                f(j, d2.sqrt());
            }
        };
        if self.is_mover[i as usize] {
            self.lists.for_each_candidate(p, radius, |j| near(j, false));
            self.mover_grid
                .for_each_candidate(p, radius, |k| near(self.movers[k as usize], true));
        } else {
            let (s, e) = (
                self.lists.offsets[i as usize] as usize,
                self.lists.offsets[i as usize + 1] as usize,
            );
            self.lists.ids[s..e].iter().for_each(|&j| near(j, false));
            if let Some(&s) = self.mover_offsets.get(i as usize) {
                let e = self.mover_offsets[i as usize + 1];
                self.nearby_movers[s as usize..e as usize]
                    .iter()
                    .for_each(|&m| near(m, true));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn listed_neighbours_are_a_grid_of_the_moved_sites() {
        // Sites on the unit sphere, a twentieth of them facing inward (a thin shell's far sheet).
        let n = 3000;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let built: Vec<DVec3> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let phi = golden * i as f64;
                DVec3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect();
        let spacing = (8.0 * std::f64::consts::PI / (3f64.sqrt() * n as f64)).sqrt();
        let (search, skin) = (1.6 * spacing, 0.4 * spacing);
        let lists = NeighbourLists::new(&built, search, skin);
        // Every site moves up to just under half the skin; one in a hundred moves a spacing and a half.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(18);
        let moved: Vec<DVec3> = built
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let reach = if i % 100 == 7 {
                    1.5 * spacing
                } else {
                    0.49 * skin
                };
                let d = DVec3::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                );
                *p + d.normalize_or(DVec3::X) * reach * rng.random::<f64>()
            })
            .collect();
        let normals: Vec<DVec3> = moved
            .iter()
            .enumerate()
            .map(|(i, p)| p.normalize() * if i % 20 == 3 { -1.0 } else { 1.0 })
            .collect();
        let movers = lists.movers(&moved).expect("few enough movers");
        assert!(!movers.is_empty());
        let listed = Listed::new(&lists, &moved, &normals, movers);
        let grid = PointGrid::new(&moved, search).with_normals(normals.clone());
        let found = |near: &dyn Neighbours, i: u32, radius: f64| {
            let mut all = Vec::new();
            // (The trait lets a query report `i` itself.)
            near.each_facing(&moved, i, normals[i as usize], radius, &mut |j, d| {
                if j != i {
                    all.push((j, d))
                }
            });
            all.sort_by_key(|a| a.0);
            all
        };
        for i in 0..n as u32 {
            for radius in [0.7 * search, search, 2.5 * search] {
                assert_eq!(
                    found(&listed, i, radius),
                    found(&grid, i, radius),
                    "site {i}, radius {radius}"
                );
            }
        }
    }
}
