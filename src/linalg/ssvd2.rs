//! The 2D case of the paper's machinery (Section 5.4, and Lipman 2012 for the plane):
//! the signed SVD of a 2x2 matrix in closed form, and Theorem 1's projection onto the
//! K-bounded (or isometric-bounded) 2x2 matrices.
//!
//! `A = [[a, b], [c, d]] = R(phi) diag(s1, s2) R(theta)` with rotations R, s1 >= |s2| and
//! s2 < 0 exactly when det A < 0: writing
//! `A = E [[1,0],[0,1]] + F [[1,0],[0,-1]] + G [[0,1],[1,0]] + H [[0,-1],[1,0]]`
//! (E, H the conformal part, F, G the anti-conformal part), s1 = Q + R and s2 = Q - R
//! with Q = |(E, H)| and R = |(F, G)|.

use nalgebra::{Matrix2, Vector2};

use super::bounded::Measure;

/// A signed SVD A = U diag(sigma) V^T with U, V rotations.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ssvd2 {
    pub u: Matrix2<f64>,
    /// (sigma_1, sigma_2), sigma_1 >= |sigma_2|; sigma_2 < 0 when A reverses orientation.
    pub sigma: Vector2<f64>,
    pub v: Matrix2<f64>,
}

fn rotation(angle: f64) -> Matrix2<f64> {
    let (s, c) = angle.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// The signed SVD of a 2x2 matrix, in closed form.
pub(crate) fn ssvd2(a: &Matrix2<f64>) -> Ssvd2 {
    let e = (a[(0, 0)] + a[(1, 1)]) / 2.0;
    let f = (a[(0, 0)] - a[(1, 1)]) / 2.0;
    let g = (a[(1, 0)] + a[(0, 1)]) / 2.0;
    let h = (a[(1, 0)] - a[(0, 1)]) / 2.0;
    let q = e.hypot(h);
    let r = f.hypot(g);
    let a1 = g.atan2(f);
    let a2 = h.atan2(e);
    let theta = (a2 - a1) / 2.0;
    let phi = (a2 + a1) / 2.0;
    Ssvd2 { u: rotation(phi), sigma: Vector2::new(q + r, q - r), v: rotation(-theta) }
}

impl Ssvd2 {
    /// U diag(x) V^T.
    pub(crate) fn compose(&self, x: &Vector2<f64>) -> Matrix2<f64> {
        self.u * Matrix2::from_diagonal(x) * self.v.transpose()
    }
}

/// The nearest point of T_K = { y : y_1 >= y_2 > 0, y_1 <= K y_2 } (closure) to a sorted
/// signed pair sigma (sigma_1 >= |sigma_2|): sigma itself when inside; otherwise its
/// projection onto the ray t (K, 1), t = (K sigma_1 + sigma_2) / (K^2 + 1) >= 0 (the
/// facet y_1 = y_2 cannot be active: sigma_1 >= sigma_2 already). Panics unless K >= 1.
pub(crate) fn project_to_tk2(sigma: &Vector2<f64>, k: f64) -> Vector2<f64> {
    assert!(k >= 1.0, "distortion bound K must be >= 1, got {k}");
    if sigma[0] <= k * sigma[1] {
        return *sigma;
    }
    let t = ((k * sigma[0] + sigma[1]) / (k * k + 1.0)).max(0.0);
    Vector2::new(k * t, t)
}

/// The measure of a signed pair: sigma_1 / sigma_2 (K) or max(sigma_1, 1 / sigma_2);
/// infinity when sigma_2 <= 0.
pub(crate) fn measure2(measure: Measure, sigma: &Vector2<f64>) -> f64 {
    if !(sigma[1] > 0.0) {
        return f64::INFINITY;
    }
    match measure {
        Measure::Distortion => sigma[0] / sigma[1],
        Measure::Isometric => sigma[0].max(1.0 / sigma[1]),
    }
}

/// The nearest point of the bounded set of `measure` to sigma.
pub(crate) fn project2(measure: Measure, sigma: &Vector2<f64>, bound: f64) -> Vector2<f64> {
    match measure {
        Measure::Distortion => project_to_tk2(sigma, bound),
        Measure::Isometric => sigma.map(|x| x.clamp(1.0 / bound, bound)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::test_util::Rng;

    #[test]
    fn the_signed_svd_reconstructs_and_signs_the_orientation() {
        let mut rng = Rng::new(3);
        for _ in 0..5000 {
            let a = Matrix2::from_fn(|_, _| rng.range(-2.0, 2.0));
            let s = ssvd2(&a);
            assert!((s.compose(&s.sigma) - a).norm() <= 1e-13 * (1.0 + a.norm()), "{a}");
            assert!((s.u.determinant() - 1.0).abs() < 1e-14 && (s.v.determinant() - 1.0).abs() < 1e-14);
            assert!(s.sigma[0] >= s.sigma[1].abs());
            assert_eq!(s.sigma[1] < 0.0, a.determinant() < 0.0, "{a}");
            // singular values as the square roots of A^T A's eigenvalues (independent)
            let ev = (a.transpose() * a).symmetric_eigenvalues();
            let (hi, lo) = (ev.max().sqrt(), ev.min().max(0.0).sqrt());
            assert!(
                (s.sigma[0] - hi).abs() <= 1e-12 * (1.0 + hi) && (s.sigma[1].abs() - lo).abs() <= 1e-12 * (1.0 + hi)
            );
        }
    }

    #[test]
    fn the_projection_is_the_nearest_point_of_the_cone() {
        // brute force: the nearest of many feasible points is never nearer than ours
        let mut rng = Rng::new(5);
        for _ in 0..500 {
            let k = 1.0 + 6.0 * rng.uniform();
            let s1 = rng.range(0.0, 3.0);
            let sigma = Vector2::new(s1, rng.range(-s1, s1));
            let x = project_to_tk2(&sigma, k);
            assert!(x[0] <= k * x[1] * (1.0 + 1e-14) && x[1] >= 0.0 && x[0] >= x[1]);
            let d = (sigma - x).norm();
            for _ in 0..200 {
                let y2 = rng.range(0.0, 4.0);
                let y = Vector2::new(y2 * rng.range(1.0, k), y2);
                assert!((sigma - y).norm() >= d - 1e-12, "{sigma} -> {x}, but {y} is nearer");
            }
        }
    }
}
