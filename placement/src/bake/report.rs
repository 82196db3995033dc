//! What a bake measured: its packing, its eyes, the outer side it kept, how long each stage took,
//! and the warnings a user should see.

use super::eyes::EyeReport;
use crate::metrics::Packing;
use crate::sample::HexStats;

/// The faces a bake kept of a closed mesh: its outer side.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OuterSideReport {
    /// Faces of the welded surface.
    pub faces: usize,
    /// Of those, the outer side's.
    pub kept: usize,
    /// The outer side's share of the area.
    pub area_kept: f64,
}

/// Measurements of a bake (written with `--report`).
#[derive(Clone, Debug, Default)]
pub struct BakeReport {
    pub method: &'static str,
    pub seed: u64,
    pub packing: Packing,
    /// Wall time per stage.
    pub seconds: Vec<(&'static str, f64)>,
    pub hex: Option<HexStats>,
    /// Repairs made to the mesh.
    pub repairs: Vec<String>,
    /// What keeping a closed mesh's outer side dropped, when it did.
    pub outer_side: Option<OuterSideReport>,
    /// For imports: the largest distance a lens moved onto the mesh, over the spacing `a`.
    pub import_max_projection: Option<f64>,
    /// For directions: the largest angle between a direction and the surface normal at its lens.
    pub direction_max_degrees: Option<f64>,
    /// For directions: the median of those angles.
    pub direction_median_degrees: Option<f64>,
    pub hash_mode: &'static str,
    pub hash_slots: usize,
    pub hash_max_cell: u32,
    /// For imports, each eye baked.
    pub eyes: Vec<EyeReport>,
}

impl BakeReport {
    /// What a user should hear about this bake, one line each: the repairs made to the mesh, the
    /// outer side kept of a closed one, and lenses sitting at a fold sharper than their spacing.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = self.repairs.clone();
        if let Some(o) = self.outer_side {
            out.push(format!(
                "a closed mesh: kept its outer side, the {} of {} faces ({:.0}% of the area) seen from outside on the eye's side",
                o.kept,
                o.faces,
                100.0 * o.area_kept
            ));
        }
        let open = self.packing.open_cells;
        if open > 0 {
            out.push(format!(
                "{open} lens(es) sit at a fold sharper than the lens spacing (the rim of a thin closed shell?)"
            ));
        }
        out
    }

    pub fn to_json(&self) -> serde_json::Value {
        let p = &self.packing;
        let mut seconds = serde_json::Map::new();
        for (stage, s) in &self.seconds {
            seconds.insert(stage.to_string(), serde_json::json!(s));
        }
        serde_json::json!({
            "lenses": p.lenses,
            "interior_lenses": p.interior_lenses,
            "spacing": p.spacing,
            "rho": p.rho,
            "nn_cv": p.nn_cv,
            "coverage": p.coverage,
            "valence6": p.valence6,
            "valence5": p.valence5,
            "valence7": p.valence7,
            "open_cells": p.open_cells,
            "seconds": seconds,
            "method": self.method,
            "seed": self.seed,
            "hex_iterations": self.hex.map(|h| h.iterations),
            "hex_evaluations": self.hex.map(|h| h.evaluations),
            "hex_restarts": self.hex.map(|h| h.restarts),
            "hex_last_rms": self.hex.map(|h| h.last_rms),
            "hex_converged": self.hex.map(|h| h.converged),
            "import_max_projection": self.import_max_projection,
            "direction_max_degrees": self.direction_max_degrees,
            "direction_median_degrees": self.direction_median_degrees,
            "hash": { "mode": self.hash_mode, "slots": self.hash_slots, "max_cell_lenses": self.hash_max_cell },
            "repairs": self.repairs,
            "outer_side": self.outer_side.map(|o| serde_json::json!({
                "faces": o.faces, "kept": o.kept, "area_kept": o.area_kept,
            })),
            "eyes": self.eyes.iter().map(|e| serde_json::json!({
                "eye": e.name,
                "lenses": e.stats.lenses,
                "spacing": e.stats.spacing,
                "delta_phi_degrees": e.stats.delta_phi_degrees,
                "facet_diameter": { "min": e.stats.facet_diameter[0], "median": e.stats.facet_diameter[1], "max": e.stats.facet_diameter[2] },
                "surface": e.topology.map(|t| serde_json::json!({
                    "disc": t.is_disc(),
                    "euler": t.euler,
                    "boundary_loops": t.boundary_loops,
                    "triangles": t.faces,
                    "max_fold_degrees": t.max_fold_degrees,
                    "slivers": t.slivers,
                })),
            })).collect::<Vec<_>>(),
        })
    }

    /// A few lines for a terminal.
    pub fn summary(&self) -> String {
        let p = &self.packing;
        let total: f64 = self.seconds.iter().map(|s| s.1).sum();
        let mut s = format!(
            "{} lenses ({}, seed {}), spacing a = {:.4e}\n  rho {:.3}  nn_cv {:.3}  coverage {:.3}  valence6 {:.3} (of {} interior)\n",
            p.lenses, self.method, self.seed, p.spacing, p.rho, p.nn_cv, p.coverage, p.valence6, p.interior_lenses
        );
        if let Some(h) = self.hex {
            s += &format!(
                "  relaxation: {} iterations ({} evaluations, {} restarts), centroids {:.1e} a away (rms){}\n",
                h.iterations,
                h.evaluations,
                h.restarts,
                h.last_rms,
                if h.converged {
                    " (converged)"
                } else {
                    " (stopped at the iteration limit)"
                }
            );
        }
        if let (Some(max), Some(median)) =
            (self.direction_max_degrees, self.direction_median_degrees)
        {
            s += &format!(
                "  axes from the surface normal at their lenses: median {median:.1}°, largest {max:.1}°\n"
            );
        }
        for e in &self.eyes {
            let d = e.stats.facet_diameter;
            s += &format!(
                "  {}: {} lenses, spacing {:.4e}, median Δφ {:.2}°, facets {:.4e}–{:.4e} across{}\n",
                e.name,
                e.stats.lenses,
                e.stats.spacing,
                e.stats.delta_phi_degrees,
                d[0],
                d[2],
                e.topology
                    .map(|t| format!(
                        "; surface {} ({} triangles, χ = {}, {} boundary loop(s), folds ≤ {:.1}°, {} slivers)",
                        if t.is_disc() { "a disc" } else { "not a disc" },
                        t.faces,
                        t.euler,
                        t.boundary_loops,
                        t.max_fold_degrees,
                        t.slivers
                    ))
                    .unwrap_or_default()
            );
        }
        s += &format!(
            "  hash: {} with {} slots, at most {} lenses a cell; {:.2} s in all",
            self.hash_mode, self.hash_slots, self.hash_max_cell, total
        );
        s
    }
}
