//! The whole bake: mesh → surface → lens centres → lenses → hash → layout, with a report; or, for
//! measured lenses without a mesh, lenses → eyes → rebuilt surface → the same. (Past 500 lines:
//! `bake_with` is the one pipeline, stage by stage in the order they run, each stage a call into
//! the module that does it; what a bake is asked, fails with and reports are `options.rs`,
//! `error.rs` and `report.rs`.)

mod error;
mod eyes;
mod options;
mod report;

pub use error::BakeError;
pub use eyes::{EyeChoice, EyeReport};
pub use options::{BakeOptions, DirectionMap, Placement, Target};
pub use report::{BakeReport, OuterSideReport};

use crate::hash::LensHash;
use crate::layout::{BakeParamsRaw, LayoutError, LayoutMesh, LensLayout, LensRaw, Method};
use crate::lens::{lenses_of, Lens, RadiusMode};
use crate::mesh::Mesh;
use crate::metrics::packing_of;
use crate::sample::{eliminate, grow_lattice, lloyd, read_lenses, relax_hex, spread, ImportedLens};
use crate::sites::SiteCells;
use crate::surface::{BoundaryIndex, ClosestPoint, Surface, SurfacePoint};
use glam::DVec3;
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

/// Progress of a long stage, for a progress bar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Progress {
    Stage(&'static str),
    /// The hex relaxation's iteration `iteration` of at most `max` has ended.
    Relax {
        iteration: usize,
        max: usize,
        /// RMS distance of the lenses to their cells' centroids, over the spacing.
        rms: f64,
    },
}

/// The result of a bake and how it went.
#[derive(Clone, Debug)]
pub struct Baked {
    pub layout: LensLayout,
    pub report: BakeReport,
    /// For imports, the lenses as read, in layout order (what an export gives back).
    pub imported: Vec<ImportedLens>,
}

/// The baked orientations, with each imported lens's own where its file gives one (brought across
/// the lens's final axis; imported lenses are the layout's lenses in order).
fn file_orientations(
    mut baked: Vec<crate::OrientationRaw>,
    lenses: &[Lens],
    imported: &[ImportedLens],
) -> Vec<crate::OrientationRaw> {
    for ((o, lens), file) in baked.iter_mut().zip(lenses).zip(imported) {
        if let Some((x, mirror)) = file.orientation {
            let across = x - lens.axis * lens.axis.dot(x);
            if let Some(x) = across.try_normalize() {
                *o = crate::OrientationRaw {
                    x: x.as_vec3().to_array(),
                    mirror: mirror as f32,
                };
            }
        }
    }
    baked
}

/// What [`drop_coincident`] keeps: the points, their axes and radii where given, and how many went.
type Kept<A, R> = (Vec<SurfacePoint>, Option<Vec<A>>, Option<Vec<R>>, usize);

/// Drops the points within `tolerance` of an earlier one (with their axes and radii, where given):
/// relaxation can bring two lenses onto one point of a sharp fold, and a lens of radius zero is
/// no lens. Returns what is left and how many went.
fn drop_coincident<A, R>(
    points: Vec<SurfacePoint>,
    axes: Option<Vec<A>>,
    radii: Option<Vec<R>>,
    tolerance: f64,
) -> Kept<A, R> {
    let positions: Vec<DVec3> = points.iter().map(|p| p.position).collect();
    let grid = crate::grid::PointGrid::new(&positions, tolerance.max(f64::MIN_POSITIVE) * 1e3);
    let keep: Vec<bool> = (0..positions.len())
        .into_par_iter()
        .map(|i| {
            let mut first = true;
            grid.for_each_within(&positions, positions[i], tolerance, |j, _| {
                first &= j as usize >= i;
            });
            first
        })
        .collect();
    let dropped = keep.iter().filter(|k| !**k).count();
    if dropped == 0 {
        return (points, axes, radii, 0);
    }
    fn kept<T>(values: Vec<T>, keep: &[bool]) -> Vec<T> {
        values
            .into_iter()
            .zip(keep)
            .filter(|(_, k)| **k)
            .map(|(v, _)| v)
            .collect()
    }
    (
        kept(points, &keep),
        axes.map(|a| kept(a, &keep)),
        radii.map(|r| kept(r, &keep)),
        dropped,
    )
}

/// Loads `mesh_path` and bakes it.
pub fn bake(
    mesh_path: &Path,
    options: &BakeOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Baked, BakeError> {
    progress(Progress::Stage("loading mesh"));
    let start = Instant::now();
    let mesh = Mesh::load(mesh_path)?;
    let load_seconds = start.elapsed().as_secs_f64();
    let mut baked = bake_mesh(&mesh, options, progress)?;
    baked.report.seconds.insert(0, ("load", load_seconds));
    Ok(baked)
}

/// Bakes measured lenses with no mesh (`options.placement` is ignored): the lenses of the eye
/// `options.eye` chooses, on the corneal surface rebuilt from their centres.
pub fn bake_points(
    lenses_path: &Path,
    options: &BakeOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Baked, BakeError> {
    progress(Progress::Stage("reading lenses"));
    let start = Instant::now();
    let lenses = read_lenses(lenses_path)?;
    let read_seconds = start.elapsed().as_secs_f64();
    progress(Progress::Stage("rebuilding the surface"));
    let start = Instant::now();
    let chosen = eyes::choose(lenses_path, &lenses, options.eye, &options.reconstruct)?;
    let (mesh, triangles) = chosen.rebuild(lenses_path, &options.reconstruct)?;
    let rebuild_seconds = start.elapsed().as_secs_f64();
    let mut options = options.clone();
    options.placement = Placement::Import(lenses_path.into());
    options.select = None;
    options.facing = None;
    options.surface.orient_outward = false;
    let imported = Imported {
        chosen,
        rebuilt: Some(triangles),
    };
    let mut baked = bake_with(&mesh, Some(imported), &options, progress)?;
    baked
        .report
        .seconds
        .splice(0..0, [("read", read_seconds), ("rebuild", rebuild_seconds)]);
    Ok(baked)
}

/// A directions file's unit directions with their lines.
fn read_directions(path: &Path) -> Result<Vec<(usize, DVec3)>, BakeError> {
    read_lenses(path)?
        .into_iter()
        .map(|l| {
            let d = l.position.normalize_or_zero();
            if d == DVec3::ZERO {
                return Err(BakeError::Options {
                    path: path.into(),
                    detail: format!("line {}: the direction has zero length", l.line),
                });
            }
            Ok((l.line, d))
        })
        .collect()
}

/// Imported lenses as a bake takes them, with each eye's rebuilt triangles for a mesh-free bake.
struct Imported {
    chosen: eyes::Chosen,
    rebuilt: Option<Vec<Vec<[u32; 3]>>>,
}

/// Bakes a mesh already in memory.
pub fn bake_mesh(
    mesh: &Mesh,
    options: &BakeOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Baked, BakeError> {
    let imported = match &options.placement {
        Placement::Import(path) => {
            let lenses = read_lenses(path)?;
            Some(Imported {
                chosen: eyes::choose(path, &lenses, options.eye, &options.reconstruct)?,
                rebuilt: None,
            })
        }
        _ => None,
    };
    bake_with(mesh, imported, options, progress)
}

fn bake_with(
    mesh: &Mesh,
    imported: Option<Imported>,
    options: &BakeOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Baked, BakeError> {
    let mut seconds = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, seconds: &mut Vec<(&'static str, f64)>| {
        seconds.push((name, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };
    let options_error = |detail: String| BakeError::Options {
        path: mesh.path.clone(),
        detail,
    };
    let selected;
    let mesh = match &options.select {
        Some(name) => {
            selected = mesh.select(name)?;
            &selected
        }
        None => mesh,
    };
    let facing_mesh;
    let mesh = match options.facing {
        Some((direction, min_cos)) => {
            facing_mesh = mesh.facing(direction, min_cos)?;
            &facing_mesh
        }
        None => mesh,
    };
    progress(Progress::Stage("welding"));
    let mut surface = Surface::new(mesh, &options.surface)?;
    lap("weld", &mut seconds);
    let mut outer_side = None;
    if let (None, Some(outer)) = (options.facing, &options.outer_side) {
        progress(Progress::Stage("finding the outer side"));
        if let Some(kept) = surface.outer_faces(outer).filter(|k| k.contains(&false)) {
            let mut faces = vec![false; mesh.indices.len()];
            for (t, &keep) in kept.iter().enumerate() {
                faces[surface.faces[t] as usize] = keep;
            }
            let report = OuterSideReport {
                faces: surface.triangles.len(),
                kept: kept.iter().filter(|&&k| k).count(),
                area_kept: kept
                    .iter()
                    .zip(&surface.areas)
                    .filter(|(k, _)| **k)
                    .map(|(_, a)| a)
                    .sum::<f64>()
                    / surface.total_area,
            };
            let repairs = std::mem::take(&mut surface.repairs);
            surface = Surface::new(&mesh.filtered(&faces, "outer side"), &options.surface)?;
            surface.repairs = repairs;
            outer_side = Some(report);
        }
        lap("outer side", &mut seconds);
    }

    let directions = match &options.placement {
        Placement::Directions(path) => Some(read_directions(path)?),
        _ => None,
    };
    let count = match (&imported, options.target) {
        (Some(imported), _) => imported.chosen.lenses.len(),
        (None, _) if directions.is_some() => directions.as_ref().map_or(0, |d| d.len()),
        (None, Target::Count(n)) => n,
        (None, Target::Spacing(s)) if s.is_finite() && s > 0.0 => {
            (2.0 * surface.total_area / (3f64.sqrt() * s * s)).round() as usize
        }
        (None, Target::Spacing(s)) => {
            return Err(options_error(format!(
                "the spacing must be a positive number, not {s}"
            )))
        }
    };
    if count == 0 {
        return Err(options_error("the lens count must be at least 1".into()));
    }
    if count > options.max_lenses {
        return Err(options_error(format!(
            "{count} lenses is more than the limit of {} (raise max_lenses if you mean it)",
            options.max_lenses
        )));
    }
    if let RadiusMode::Fixed(r) = options.radius {
        if !(r.is_finite() && r > 0.0) {
            return Err(options_error(format!(
                "the radius must be a positive number, not {r}"
            )));
        }
    }
    let spacing = surface.hex_spacing(count);
    let boundary = (!surface.boundary_edges.is_empty())
        .then(|| BoundaryIndex::new(&surface, 0.25 * spacing, 2.5 * spacing));
    let boundary = boundary.as_ref();

    let mut hex_stats = None;
    let mut axes = None;
    let mut radii = None;
    let mut import_max_projection = None;
    let mut direction_max_degrees = None;
    let mut direction_median_degrees = None;
    let points: Vec<SurfacePoint> = match &options.placement {
        Placement::Poisson | Placement::Hex => {
            progress(Progress::Stage("sampling"));
            let closest = ClosestPoint::new(&surface);
            lap("bvh", &mut seconds);
            if options.placement == Placement::Poisson {
                let points = eliminate(&surface, count, options.seed, &options.poisson);
                lap("eliminate", &mut seconds);
                let points = lloyd(
                    &surface,
                    &closest,
                    boundary,
                    points,
                    options.poisson.lloyd_iterations,
                );
                lap("lloyd", &mut seconds);
                let points = spread(
                    &surface,
                    &closest,
                    points,
                    options.poisson.spread_radius,
                    options.poisson.spread_iterations,
                );
                lap("settle", &mut seconds);
                points
            } else {
                let points = grow_lattice(
                    &surface,
                    &closest,
                    count,
                    options.seed,
                    options.hex.growth_separation,
                );
                lap("grow", &mut seconds);
                let max = options.hex.max_iterations;
                let (relaxed, stats) = relax_hex(
                    &surface,
                    &closest,
                    boundary,
                    points,
                    &options.hex,
                    &mut |iteration, rms| {
                        progress(Progress::Relax {
                            iteration,
                            max,
                            rms,
                        })
                    },
                );
                hex_stats = Some(stats);
                lap("relax", &mut seconds);
                let relaxed = spread(
                    &surface,
                    &closest,
                    relaxed,
                    options.hex.spread_radius,
                    options.hex.spread_iterations,
                );
                lap("settle", &mut seconds);
                relaxed
            }
        }
        Placement::Directions(path) => {
            progress(Progress::Stage("inverting the Gauss map"));
            let dirs = directions.as_deref().unwrap_or_default();
            let axes_of: Vec<DVec3> = dirs.iter().map(|(_, d)| *d).collect();
            let placed: Vec<(SurfacePoint, f64)> = match options.direction_map {
                DirectionMap::Exact => {
                    let placed = crate::sample::place_by_directions(&surface, &axes_of);
                    let misses: Vec<(usize, f64)> = placed
                        .iter()
                        .zip(dirs)
                        .filter(|((_, angle), _)| *angle > options.direction_tolerance)
                        .map(|((_, angle), (line, _))| (*line, *angle))
                        .collect();
                    if let Some(&(line, worst)) =
                        misses.iter().max_by(|a, b| a.1.total_cmp(&b.1))
                    {
                        return Err(BakeError::Options {
                            path: path.clone(),
                            detail: format!(
                                "{} of {} directions are not covered by the normals of {} (the worst, line {line}, is {worst:.1}° from the nearest normal)",
                                misses.len(),
                                dirs.len(),
                                mesh.path.display()
                            ),
                        });
                    }
                    placed
                }
                DirectionMap::Stretched => crate::sample::place_stretched(&surface, &axes_of)
                    .ok_or_else(|| {
                        options_error(
                            "no ellipsoid around which the eye is star-shaped fits this surface, so the map cannot be stretched over it; place the directions exactly".into(),
                        )
                    })?,
            };
            direction_max_degrees = Some(placed.iter().map(|p| p.1).fold(0.0, f64::max));
            let mut angles: Vec<f64> = placed.iter().map(|p| p.1).collect();
            angles.sort_by(f64::total_cmp);
            direction_median_degrees = angles.get(angles.len() / 2).copied();
            axes = Some(axes_of.into_iter().map(Some).collect::<Vec<_>>());
            lap("directions", &mut seconds);
            placed.into_iter().map(|p| p.0).collect()
        }
        Placement::Import(_) => {
            progress(Progress::Stage("projecting"));
            let lenses = imported.as_ref().map_or(&[][..], |i| &i.chosen.lenses[..]);
            let closest = ClosestPoint::new(&surface);
            let points: Vec<SurfacePoint> = lenses
                .iter()
                .map(|l| closest.query(&surface, l.position, None))
                .collect();
            import_max_projection = Some(
                points
                    .iter()
                    .zip(lenses)
                    .map(|(p, l)| p.position.distance(l.position))
                    .fold(0.0, f64::max)
                    / spacing,
            );
            axes = Some(lenses.iter().map(|l| l.axis).collect::<Vec<_>>());
            radii = Some(lenses.iter().map(|l| l.radius).collect::<Vec<_>>());
            lap("project", &mut seconds);
            points
        }
    };

    // Only placed lenses may go: an imported or directed lens is the file's, and the layout keeps
    // the file's lenses one for one (a coincident pair is refused by the validation below).
    let placed = matches!(options.placement, Placement::Poisson | Placement::Hex);
    let (points, axes, radii, coincident) = if placed {
        drop_coincident(points, axes, radii, 1e-9 * spacing)
    } else {
        (points, axes, radii, 0)
    };
    if coincident > 0 {
        surface.repairs.push(format!(
            "{coincident} lens(es) came to the same point as another (at a fold of the mesh); dropped them"
        ));
    }
    progress(Progress::Stage("lenses"));
    // The lenses' radii and spacings and the packing metrics read the same cells.
    let cells = SiteCells::new(&surface, boundary, &points);
    let lenses = lenses_of(
        &cells,
        &points,
        axes.as_deref(),
        radii.as_deref(),
        options.radius,
    );
    lap("lenses", &mut seconds);

    let eyes = imported.as_ref().map_or_else(Vec::new, |i| {
        let centres: Vec<DVec3> = lenses.iter().map(|l| l.center).collect();
        let axes: Vec<DVec3> = lenses.iter().map(|l| l.axis).collect();
        eyes::eye_reports(
            &i.chosen.eyes,
            &centres,
            &axes,
            i.rebuilt.as_deref(),
            &options.reconstruct,
        )
    });

    progress(Progress::Stage("hash"));
    let (lo, hi) = lenses
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), l| {
            (lo.min(l.center), hi.max(l.center))
        });
    let origin = (lo + hi) * 0.5;
    let equator = options
        .equator
        .unwrap_or_else(|| crate::default_equator(&lenses));
    let raw: Vec<LensRaw> = lenses
        .iter()
        .map(|l| LensRaw::from_lens(l, origin))
        .collect();
    let hash = LensHash::build(&raw, &options.hash);
    lap("hash", &mut seconds);
    hash.validate(&raw).map_err(|source| LayoutError::Hash {
        path: mesh.path.clone(),
        source,
    })?;
    lap("validate", &mut seconds);

    progress(Progress::Stage("measuring"));
    let packing = packing_of(&cells);
    drop(cells);
    lap("metrics", &mut seconds);

    let method = match options.placement {
        Placement::Poisson => Method::Poisson,
        Placement::Hex => Method::Hex,
        Placement::Import(_) | Placement::Directions(_) => Method::Import,
    };
    let orientations = file_orientations(
        crate::orientations(&lenses, equator),
        &lenses,
        imported.as_ref().map_or(&[][..], |i| &i.chosen.lenses[..]),
    );
    lap("orient", &mut seconds);
    let facets = crate::facets_of_raw(&raw, origin, boundary);
    lap("facets", &mut seconds);
    let render = &surface.render;
    let to_local = |p: &DVec3| (*p - origin).as_vec3().to_array();
    let layout = LensLayout {
        origin,
        units: options.units.unwrap_or(surface.units),
        bake: BakeParamsRaw {
            seed: options.seed,
            spacing,
            radius: if let RadiusMode::Fixed(r) = options.radius {
                r
            } else {
                0.0
            },
            surface_area: surface.total_area,
            oversampling: options.poisson.oversampling,
            hex_tolerance: options.hex.tolerance,
            weld_tolerance: options.surface.weld_tolerance,
            method: method as u32,
            radius_mode: options.radius.code(),
            hex_iterations: hex_stats.map_or(0, |h| h.iterations as u32),
            _pad: 0,
        },
        lenses: raw,
        orientations,
        facets,
        mesh: LayoutMesh {
            positions: render.positions.iter().map(to_local).collect(),
            normals: render
                .normals
                .iter()
                .map(|n| n.as_vec3().to_array())
                .collect(),
            uvs: render.uvs.clone(),
            indices: render.indices.clone(),
        },
        hash,
    };
    // The writer's reader refuses what the shader cannot use: prove the bake never writes one.
    layout.validate().map_err(|e| e.at(&mesh.path))?;
    let report = BakeReport {
        method: if directions.is_some() {
            "directions"
        } else {
            method.name()
        },
        direction_max_degrees,
        direction_median_degrees,
        seed: options.seed,
        packing,
        seconds,
        hex: hex_stats,
        repairs: surface.repairs.clone(),
        outer_side,
        import_max_projection,
        hash_mode: ["dense", "sparse"][layout.hash.grid.mode as usize],
        hash_slots: layout.hash.slots.len(),
        hash_max_cell: layout.hash.grid.max_cell_count,
        eyes,
    };
    Ok(Baked {
        layout,
        report,
        imported: imported.map(|i| i.chosen.lenses).unwrap_or_default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coincident_lenses_are_dropped_with_their_axes_and_radii() {
        let at = |x: f64| SurfacePoint {
            position: DVec3::new(x, 0.0, 0.0),
            face: 0,
            bary: [1.0, 0.0, 0.0],
        };
        let points = vec![at(0.0), at(1.0), at(1.0 + 1e-12), at(2.0), at(0.0)];
        let axes = Some(vec![0, 1, 2, 3, 4]);
        let radii = Some(vec![0.0, 0.1, 0.2, 0.3, 0.4]);
        let (points, axes, radii, dropped) = drop_coincident(points, axes, radii, 1e-9);
        assert_eq!(dropped, 2);
        let xs: Vec<f64> = points.iter().map(|p| p.position.x).collect();
        assert_eq!(xs, [0.0, 1.0, 2.0]);
        assert_eq!(axes.unwrap(), [0, 1, 3]);
        assert_eq!(radii.unwrap(), [0.0, 0.1, 0.3]);
    }
}
