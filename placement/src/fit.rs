//! Least-squares fits shared by the stages that need a shape's overall curvature: the mesh-free
//! import's chart, the outer side of a closed eye mesh, and the smooth eye that directions-only
//! maps are placed through.

use glam::{DMat3, DVec3};

/// Solves the normal equations `Σ rowᵀ row · x = Σ rowᵀ rhs` over `rows` (Gauss–Jordan with
/// partial pivoting), or `None` when they are singular to working precision.
fn least_squares<const N: usize>(rows: impl Iterator<Item = ([f64; N], f64)>) -> Option<[f64; N]> {
    let mut m = [[0.0f64; N]; N];
    let mut b = [0.0f64; N];
    for (row, rhs) in rows {
        for i in 0..N {
            for j in 0..N {
                m[i][j] += row[i] * row[j];
            }
            b[i] += row[i] * rhs;
        }
    }
    let scale = (0..N)
        .map(|i| m[i][i].abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    for col in 0..N {
        let pivot = (col..N).max_by(|&a, &c| m[a][col].abs().total_cmp(&m[c][col].abs()))?;
        if m[pivot][col].abs() < 1e-12 * scale {
            return None;
        }
        m.swap(col, pivot);
        b.swap(col, pivot);
        let (pivot_row, pivot_b) = (m[col], b[col]);
        for (row, b_row) in m
            .iter_mut()
            .zip(b.iter_mut())
            .enumerate()
            .filter(|(r, _)| *r != col)
            .map(|(_, x)| x)
        {
            let f = row[col] / pivot_row[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            *b_row -= f * pivot_b;
        }
    }
    Some(std::array::from_fn(|i| b[i] / m[i][i]))
}

/// Least-squares sphere `|p − c|² = r²` (algebraic fit, linear in `c` and `r² − |c|²`), or `None`
/// when the points do not determine one (coplanar or collinear).
pub(crate) fn fit_sphere(points: &[DVec3]) -> Option<(DVec3, f64)> {
    let x = least_squares(
        points
            .iter()
            .map(|p| ([2.0 * p.x, 2.0 * p.y, 2.0 * p.z, 1.0], p.length_squared())),
    )?;
    let centre = DVec3::new(x[0], x[1], x[2]);
    let r2 = x[3] + centre.length_squared();
    (r2 > 0.0 && centre.is_finite()).then(|| (centre, r2.sqrt()))
}

/// An ellipsoid `(p − centre)ᵀ M (p − centre) = 1`, `M` symmetric positive definite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    pub centre: DVec3,
    pub m: DMat3,
}

impl Ellipsoid {
    /// The point whose outward normal is `d`: the normal at `p` runs along `M (p − centre)`, so
    /// `p − centre = M⁻¹ d / √(dᵀ M⁻¹ d)`.
    pub fn point_facing(&self, d: DVec3) -> DVec3 {
        let w = self.m.inverse() * d;
        self.centre + w / d.dot(w).sqrt()
    }
}

/// Least-squares ellipsoid through `points`: the quadric `pᵀ Q p + 2 gᵀ p = 1` (nine unknowns,
/// algebraic fit, on points centred and scaled for conditioning), or `None` when the best quadric
/// is not an ellipsoid (a saddle, a cylinder, a flat patch).
pub(crate) fn fit_ellipsoid(points: &[DVec3]) -> Option<Ellipsoid> {
    let n = points.len().max(1) as f64;
    let mean = points.iter().sum::<DVec3>() / n;
    let scale = (points.iter().map(|p| p.distance_squared(mean)).sum::<f64>() / n).sqrt();
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    let x = least_squares(points.iter().map(|p| {
        let q = (*p - mean) / scale;
        (
            [
                q.x * q.x,
                q.y * q.y,
                q.z * q.z,
                2.0 * q.x * q.y,
                2.0 * q.x * q.z,
                2.0 * q.y * q.z,
                2.0 * q.x,
                2.0 * q.y,
                2.0 * q.z,
            ],
            1.0,
        )
    }))?;
    let q = DMat3::from_cols_array(&[x[0], x[3], x[4], x[3], x[1], x[5], x[4], x[5], x[2]]);
    let g = DVec3::new(x[6], x[7], x[8]);
    if q.determinant().abs() < 1e-12 {
        return None;
    }
    let centre = -(q.inverse() * g);
    let k = 1.0 + g.dot(q.inverse() * g);
    let m = q / k;
    // Positive definite: every leading principal minor positive (Sylvester).
    let minors = [
        m.x_axis.x,
        m.x_axis.x * m.y_axis.y - m.x_axis.y * m.y_axis.x,
        m.determinant(),
    ];
    if !(k > 0.0 && minors.iter().all(|&v| v > 0.0)) {
        return None;
    }
    Some(Ellipsoid {
        centre: mean + centre * scale,
        m: m / (scale * scale),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ellipsoid_cap_is_fitted_exactly_and_faces_each_direction_where_its_normal_does() {
        let (radii, centre) = (DVec3::new(2.0, 1.0, 0.5), DVec3::new(3.0, -1.0, 7.0));
        // The z > 0 half only, as an eye is.
        let points: Vec<DVec3> = (0..400)
            .map(|i| {
                let (polar, azimuth) = (1.4 * (i % 20) as f64 / 19.0, 0.31 * i as f64);
                centre
                    + radii
                        * DVec3::new(
                            polar.sin() * azimuth.cos(),
                            polar.sin() * azimuth.sin(),
                            polar.cos(),
                        )
            })
            .collect();
        let e = fit_ellipsoid(&points).unwrap();
        assert!(e.centre.distance(centre) < 1e-9, "{}", e.centre);
        let expected = DMat3::from_diagonal(1.0 / (radii * radii));
        assert!((e.m - expected)
            .to_cols_array()
            .iter()
            .all(|v| v.abs() < 1e-9));
        for d in [DVec3::Z, DVec3::new(0.3, -0.2, 0.9).normalize()] {
            let p = e.point_facing(d);
            let normal = (e.m * (p - e.centre)).normalize();
            assert!(normal.distance(d) < 1e-12);
            assert!((((p - e.centre) / radii).length() - 1.0).abs() < 1e-12);
        }
        let sphere = fit_sphere(
            &points
                .iter()
                .map(|p| (*p - centre) / radii)
                .collect::<Vec<_>>(),
        );
        let (c, r) = sphere.unwrap();
        assert!(c.length() < 1e-9 && (r - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_saddle_is_no_ellipsoid() {
        let points: Vec<DVec3> = (0..100)
            .map(|i| {
                let (x, y) = ((i % 10) as f64 - 4.5, (i / 10) as f64 - 4.5);
                DVec3::new(x, y, 0.1 * (x * x - y * y))
            })
            .collect();
        assert!(fit_ellipsoid(&points).is_none());
    }
}
