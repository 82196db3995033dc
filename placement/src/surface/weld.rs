//! Welding, degenerate- and duplicate-face removal, smooth normals, orientation and boundary extraction.

use super::{RenderMesh, Surface, SurfaceOptions};
use crate::grid::{WordMap, WordSet};
use crate::mesh::{Mesh, MeshError};
use glam::DVec3;

pub(super) fn build(mesh: &Mesh, options: &SurfaceOptions) -> Result<Surface, MeshError> {
    let (lo, hi) = mesh
        .positions
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    let tolerance = options.weld_tolerance * (hi - lo).length();
    let (render_to_weld, positions) = weld(mesh, tolerance);
    let mut repairs = Vec::new();

    // Faces whose welded corners coincide or whose area vanishes carry no surface.
    let area_floor = 1e-14 * (hi - lo).length_squared();
    let mut kept = Vec::with_capacity(mesh.indices.len());
    // A face over the same welded corners as an earlier one (either winding) would count its area
    // twice.
    let mut corners_seen =
        WordSet::with_capacity_and_hasher(mesh.indices.len(), Default::default());
    let (mut zero_area, mut duplicates) = (0usize, 0usize);
    for (face, tri) in mesh.indices.iter().enumerate() {
        let w = tri.map(|v| render_to_weld[v as usize]);
        let [a, b, c] = w.map(|v| positions[v as usize]);
        if w[0] == w[1]
            || w[1] == w[2]
            || w[0] == w[2]
            || 0.5 * (b - a).cross(c - a).length() <= area_floor
        {
            zero_area += 1;
            continue;
        }
        let mut corners = w;
        corners.sort_unstable();
        if !corners_seen.insert(corners) {
            duplicates += 1;
            continue;
        }
        kept.push(face);
    }
    if kept.is_empty() {
        return Err(MeshError::NoFaces {
            path: mesh.path.clone(),
            what: format!("all {} faces have zero area", mesh.indices.len()),
        });
    }
    if zero_area > 0 {
        repairs.push(format!("dropped {zero_area} zero-area face(s)"));
    }
    if duplicates > 0 {
        repairs.push(format!(
            "dropped {duplicates} duplicate face(s) (the same corners as an earlier face)"
        ));
    }
    let mut triangles: Vec<[u32; 3]> = kept
        .iter()
        .map(|&f| mesh.indices[f].map(|v| render_to_weld[v as usize]))
        .collect();

    // Outward means away from the area-weighted centroid, on balance: right for closed meshes and for
    // eye caps, which are never more than a hemisphere of a convex-ish shape.
    let face_normal = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        (b - a).cross(c - a)
    };
    let centroid = triangles
        .iter()
        .map(|t| {
            t.iter().map(|&v| positions[v as usize]).sum::<DVec3>() / 3.0 * face_normal(t).length()
        })
        .sum::<DVec3>()
        / triangles
            .iter()
            .map(|t| face_normal(t).length())
            .sum::<f64>();
    let outwardness: f64 = triangles
        .iter()
        .map(|t| face_normal(t).dot(positions[t[0] as usize] - centroid))
        .sum();
    let flip = options.orient_outward && outwardness < 0.0;
    if flip {
        triangles.iter_mut().for_each(|t| t.swap(1, 2));
        repairs.push("faces were wound inward; flipped them so that normals point outward".into());
    }

    let computed = angle_weighted_normals(&positions, &triangles);
    let mut normals = computed.clone();
    if let Some(file_normals) = &mesh.normals {
        let mut sum = vec![DVec3::ZERO; positions.len()];
        let mut invalid = 0usize;
        for (v, n) in file_normals.iter().enumerate() {
            let Some(&w) = render_to_weld.get(v).filter(|&&w| w != u32::MAX) else {
                continue;
            };
            let w = w as usize;
            if n.is_finite() && n.length() > 1e-6 {
                sum[w] += n.normalize() * if flip { -1.0 } else { 1.0 };
            } else {
                invalid += 1;
            }
        }
        for (w, s) in sum.iter().enumerate() {
            // A file normal that disagrees with the surface's own side is wrong, not artistic.
            if s.length() > 1e-6 && s.dot(computed[w]) > 0.0 {
                normals[w] = s.normalize();
            }
        }
        if invalid > 0 {
            repairs.push(format!(
                "{invalid} invalid normal(s) in the file replaced by computed ones"
            ));
        }
    }

    let (boundary_edges, non_manifold) = edges(&triangles);
    if non_manifold > 0 {
        repairs.push(format!("{non_manifold} non-manifold edge(s) (used by more than two faces); treated as interior"));
    }

    let areas: Vec<f64> = triangles
        .iter()
        .map(|t| 0.5 * face_normal(t).length())
        .collect();
    let total_area = areas.iter().sum();
    let render = render_mesh(mesh, &kept, &render_to_weld, &normals, flip);
    Ok(Surface {
        path: mesh.path.clone(),
        units: mesh.units,
        positions,
        normals,
        triangles,
        areas,
        total_area,
        boundary_edges,
        render,
        faces: kept.iter().map(|&f| f as u32).collect(),
        repairs,
    })
}

/// Welds vertices within `tolerance`; welded ids follow first use by the faces, so that a mesh with
/// and without UV seams welds to the very same surface.
fn weld(mesh: &Mesh, tolerance: f64) -> (Vec<u32>, Vec<DVec3>) {
    let cell = tolerance.max(f64::MIN_POSITIVE);
    let key = |p: DVec3| (p / cell).floor().as_i64vec3().to_array();
    let mut grid: WordMap<[i64; 3], Vec<u32>> = WordMap::default();
    let mut render_to_weld = vec![u32::MAX; mesh.positions.len()];
    let mut positions: Vec<DVec3> = Vec::new();
    for &v in mesh.indices.iter().flatten() {
        let v = v as usize;
        if render_to_weld[v] != u32::MAX {
            continue;
        }
        let p = mesh.positions[v];
        let k = key(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if let Some(&w) = list.iter().find(|&&w| {
                            positions[w as usize] == p
                                || (positions[w as usize] - p).length() <= tolerance
                        }) {
                            found = Some(w);
                            break 'search;
                        }
                    }
                }
            }
        }
        let w = found.unwrap_or_else(|| {
            let w = positions.len() as u32;
            positions.push(p);
            grid.entry(k).or_default().push(w);
            w
        });
        render_to_weld[v] = w;
    }
    (render_to_weld, positions)
}

/// Normals weighted by each face's corner angle, which makes them independent of the triangulation.
fn angle_weighted_normals(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    let mut normals = vec![DVec3::ZERO; positions.len()];
    for t in triangles {
        let p = t.map(|v| positions[v as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        for k in 0..3 {
            let e1 = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
            let e2 = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
            normals[t[k] as usize] += n * e1.dot(e2).clamp(-1.0, 1.0).acos();
        }
    }
    normals.iter().map(|n| n.normalize_or_zero()).collect()
}

/// Boundary edges (used once) in face order, and the number of non-manifold edges.
fn edges(triangles: &[[u32; 3]]) -> (Vec<[u32; 2]>, usize) {
    let mut uses: WordMap<(u32, u32), (u32, [u32; 2])> = WordMap::default();
    let mut order = Vec::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let entry = uses.entry((a.min(b), a.max(b))).or_insert_with(|| {
                order.push((a.min(b), a.max(b)));
                (0, [a, b])
            });
            entry.0 += 1;
        }
    }
    let boundary = order
        .iter()
        .filter_map(|k| (uses[k].0 == 1).then_some(uses[k].1))
        .collect();
    let non_manifold = uses.values().filter(|u| u.0 > 2).count();
    (boundary, non_manifold)
}

fn render_mesh(
    mesh: &Mesh,
    kept: &[usize],
    render_to_weld: &[u32],
    normals: &[DVec3],
    flip: bool,
) -> RenderMesh {
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    let mut out = RenderMesh {
        uvs: mesh.uvs.as_ref().map(|_| Vec::new()),
        ..RenderMesh::default()
    };
    for &face in kept {
        let mut tri = mesh.indices[face].map(|v| {
            let v = v as usize;
            if remap[v] == u32::MAX {
                remap[v] = out.positions.len() as u32;
                out.positions.push(mesh.positions[v]);
                out.normals.push(normals[render_to_weld[v] as usize]);
                if let (Some(dst), Some(src)) = (out.uvs.as_mut(), mesh.uvs.as_ref()) {
                    dst.push(src[v]);
                }
            }
            remap[v]
        });
        if flip {
            tri.swap(1, 2);
        }
        out.indices.push(tri);
    }
    out
}
