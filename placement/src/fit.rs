//! Least-squares fits shared by the stages that need a shape's overall curvature: the mesh-free
//! import's chart and the outer side of a closed eye mesh.

use glam::DVec3;

/// Least-squares sphere `|p − c|² = r²` (algebraic fit, linear in `c` and `r² − |c|²`), or `None`
/// when the points do not determine one (coplanar or collinear).
pub(crate) fn fit_sphere(points: &[DVec3]) -> Option<(DVec3, f64)> {
    // Normal equations of rows [2x, 2y, 2z, 1] · [c, k] = |p|².
    let mut m = [[0.0f64; 5]; 4];
    for p in points {
        let row = [2.0 * p.x, 2.0 * p.y, 2.0 * p.z, 1.0];
        let rhs = p.length_squared();
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] += row[i] * row[j];
            }
            m[i][4] += row[i] * rhs;
        }
    }
    let scale = m[3][3].max(f64::MIN_POSITIVE);
    for col in 0..4 {
        let pivot = (col..4).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[pivot][col].abs() < 1e-12 * scale {
            return None;
        }
        m.swap(col, pivot);
        for row in 0..4 {
            if row != col {
                let f = m[row][col] / m[col][col];
                for k in col..5 {
                    m[row][k] -= f * m[col][k];
                }
            }
        }
    }
    let centre = DVec3::new(m[0][4] / m[0][0], m[1][4] / m[1][1], m[2][4] / m[2][2]);
    let k = m[3][4] / m[3][3];
    let r2 = k + centre.length_squared();
    (r2 > 0.0 && centre.is_finite()).then(|| (centre, r2.sqrt()))
}
