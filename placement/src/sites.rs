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
/// (a relaxation's steps are a fraction of a spacing, but not for every site) are found through a
/// small grid of their own, so the lists last many steps instead of one.
pub(crate) struct NeighbourLists {
    built_at: Vec<DVec3>,
    offsets: Vec<u32>,
    ids: Vec<u32>,
    search: f64,
    skin: f64,
}

/// The share of sites that may have moved more than half the skin before the lists are rebuilt.
const MAX_MOVERS: f64 = 0.02;

impl NeighbourLists {
    pub fn new(positions: &[DVec3], search: f64, skin: f64) -> NeighbourLists {
        let reach = search + skin;
        let grid = PointGrid::new(positions, reach);
        let lists: Vec<Vec<u32>> = (0..positions.len())
            .into_par_iter()
            .map(|i| {
                let mut list = Vec::with_capacity(24);
                grid.for_each_within(positions, positions[i], reach, |j, _| {
                    if j as usize != i {
                        list.push(j);
                    }
                });
                list
            })
            .collect();
        let mut offsets = Vec::with_capacity(positions.len() + 1);
        offsets.push(0);
        let mut ids = Vec::with_capacity(lists.iter().map(Vec::len).sum());
        for list in lists {
            ids.extend(list);
            offsets.push(ids.len() as u32);
        }
        NeighbourLists {
            built_at: positions.to_vec(),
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
}

/// Neighbour queries on moved sites: from [`NeighbourLists`] and the movers' grid within the
/// lists' search radius, and beyond it or from a mover from a grid of all the sites, built the
/// first time one asks.
pub(crate) struct Listed<'a> {
    lists: &'a NeighbourLists,
    normals: &'a [DVec3],
    movers: Vec<u32>,
    is_mover: Vec<bool>,
    mover_positions: Vec<DVec3>,
    mover_grid: PointGrid,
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
        let mover_normals = movers.iter().map(|&m| normals[m as usize]).collect();
        let mover_grid = PointGrid::new(&mover_positions, lists.search).with_normals(mover_normals);
        Listed {
            lists,
            normals,
            movers,
            is_mover,
            mover_positions,
            mover_grid,
            grid: OnceLock::new(),
        }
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
        if radius > self.lists.search || self.is_mover[i as usize] {
            let grid = self.grid.get_or_init(|| {
                PointGrid::new(sites, self.lists.search).with_normals(self.normals.to_vec())
            });
            return grid.each_facing(sites, i, normal, radius, f);
        }
        let p = sites[i as usize];
        let (s, e) = (
            self.lists.offsets[i as usize] as usize,
            self.lists.offsets[i as usize + 1] as usize,
        );
        for &j in &self.lists.ids[s..e] {
            let d2 = sites[j as usize].distance_squared(p);
            if !self.is_mover[j as usize]
                && d2 < radius * radius
                && self.normals[j as usize].dot(normal) > 0.0
            {
                f(j, d2.sqrt());
            }
        }
        self.mover_grid
            .for_each_facing(&self.mover_positions, p, normal, radius, |k, d| {
                f(self.movers[k as usize], d)
            });
    }
}
