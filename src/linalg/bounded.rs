//! Theorem 1 of the paper (Section 4.1, proof in Appendix A): the closest
//! K-bounded-distortion matrix Pr(A) to a non-zero 3x3 matrix A, in closed form.
//!
//! M_K is the set of matrices with sigma_1 / sigma_3 <= K (eq. 2) and sigma_3 > 0 (eq. 3).
//! Theorem 1: Pr(A) = argmin_{B in M_K} ||A - B||_F = U diag(x) V^T, where A = U Sigma V^T
//! is the SSVD and x is the Euclidean projection of sigma(A) onto the polyhedron (eq. 8)
//!
//!   T_K = { y in R^3 : y_1 <= K y_3,  y_1 >= y_2 >= y_3 > 0 }.
//!
//! Its closure is the pointed cone with facets y_1 = y_2, y_2 = y_3, y_1 = K y_3 and edges
//! (1,1,1), (K,K,1), (K,1,1). Since sigma is sorted it already satisfies the first two facet
//! inequalities, so only three outcomes are possible (derived from the KKT conditions; see
//! [`project_to_tk`]). T_K is the sorted part of the diagonals of D_K (eq. 10).

use nalgebra::{Matrix3, Vector3};

use super::ssvd::{ssvd, Ssvd};

/// The aspect-ratio distortion sigma_1 / sigma_3 of a signed-singular-value vector (eq. 2,
/// with the orientation condition eq. 3 folded in): infinity when sigma_3 <= 0, i.e. when the
/// map is flat or inverted, so `distortion(sigma) <= K` exactly when the matrix is in M_K.
pub fn distortion(sigma: &Vector3<f64>) -> f64 {
    if sigma[2] > 0.0 {
        sigma[0] / sigma[2]
    } else {
        f64::INFINITY
    }
}

/// The nearest point x of T_K (eq. 8) to a sorted signed-singular-value vector sigma
/// (sigma_1 >= sigma_2 >= |sigma_3|, sigma_3 may be negative): the minimiser in eq. (7) of
/// Theorem 1. Panics unless K >= 1 (for K < 1, T_K is empty).
///
/// Closed form, by the KKT conditions of the projection onto the closed cone:
/// 1. sigma_1 <= K sigma_3: sigma is already in T_K; x = sigma.
/// 2. otherwise project onto the facet y_1 = K y_3, giving p = (K p_3, sigma_2, p_3) with
///    p_3 = (sigma_3 + K sigma_1) / (1 + K^2) >= 0 (its multiplier is positive). If
///    p_1 >= sigma_2 >= p_3 that is x.
/// 3. if p_1 < sigma_2, x is on the edge y_1 = y_2 = K y_3: x = t (K, K, 1);
///    if sigma_2 < p_3, x is on the edge y_2 = y_3, y_1 = K y_3: x = t (K, 1, 1);
///    t = <sigma, d> / <d, d> (at most one of the two can happen, and both edge multipliers
///    are then positive).
///
/// For sigma != 0 the result has x_3 > 0 (Lemma 2: Pr(A) is non-zero); sigma = 0 (A = 0,
/// excluded by Theorem 1, where no minimiser exists) returns 0.
pub fn project_to_tk(sigma: &Vector3<f64>, k: f64) -> Vector3<f64> {
    assert!(k >= 1.0, "distortion bound K must be >= 1, got {k}");
    let (s1, s2, s3) = (sigma[0], sigma[1], sigma[2]);
    debug_assert!(!(s1 < s2 || s2 < s3.abs()), "sigma must be sorted: {sigma}"); // NaN passes through
    if s1 <= k * s3 {
        return *sigma;
    }
    let p3 = (s3 + k * s1) / (1.0 + k * k);
    let p1 = k * p3;
    if p1 < s2 {
        onto_ray(sigma, &Vector3::new(k, k, 1.0))
    } else if s2 < p3 {
        onto_ray(sigma, &Vector3::new(k, 1.0, 1.0))
    } else {
        Vector3::new(p1, s2, p3)
    }
}

/// The nearest point of the ray { t d : t >= 0 } to sigma (an edge of the closure of T_K).
fn onto_ray(sigma: &Vector3<f64>, d: &Vector3<f64>) -> Vector3<f64> {
    d * (sigma.dot(d) / d.norm_squared()).max(0.0)
}

/// Theorem 1 applied to a precomputed SSVD A = U diag(sigma) V^T: U diag(x) V^T with
/// x = project_to_tk(sigma, K). Lets callers that already need the SSVD (Algorithm 1)
/// avoid a second decomposition.
pub(crate) fn project_ssvd(s: &Ssvd, k: f64) -> Matrix3<f64> {
    s.compose(&project_to_tk(&s.sigma, k))
}

/// Pr(A): the closest K-bounded-distortion matrix to A in the Frobenius norm (Theorem 1,
/// Section 4.1 / Appendix A), U diag(x) V^T with x the projection of sigma(A) onto T_K.
/// For non-zero A the result has sigma_1 / sigma_3 <= K and det > 0; A = 0 returns 0.
/// Panics unless K >= 1.
pub fn closest_bounded(a: &Matrix3<f64>, k: f64) -> Matrix3<f64> {
    project_ssvd(&ssvd(a), k)
}

/// Which bounded-distortion set maps are projected onto. Both are orthogonally invariant
/// (they depend on the singular values alone), so Theorem 1's recipe applies to each:
/// Pr(A) = U diag(x) V^T with x the projection of the signed singular values onto the set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Measure {
    /// K(A) = sigma_1 / sigma_3 <= bound, det A > 0 (eqs. 2-3): the paper's bounded
    /// distortion, scale free.
    #[default]
    Distortion,
    /// Bounded isometric distortion (Section 4.4): every singular value in [1/S, S] and
    /// det A > 0, the bound being S. It implies K <= S^2.
    Isometric,
}

impl Measure {
    /// The measure of a sorted signed-singular-value vector: sigma_1 / sigma_3, or
    /// max(sigma_1, 1 / sigma_3); infinity when sigma_3 <= 0 (flat or inverted).
    pub(crate) fn of_sigma(self, sigma: &Vector3<f64>) -> f64 {
        if !(sigma[2] > 0.0) {
            return f64::INFINITY;
        }
        match self {
            Measure::Distortion => sigma[0] / sigma[2],
            Measure::Isometric => sigma[0].max(1.0 / sigma[2]),
        }
    }

    /// The nearest point of the set to sigma (sorted, sigma_3 may be negative).
    pub fn project(self, sigma: &Vector3<f64>, bound: f64) -> Vector3<f64> {
        match self {
            Measure::Distortion => project_to_tk(sigma, bound),
            Measure::Isometric => project_to_isometric(sigma, bound),
        }
    }

    /// A stricter bound a fraction `aim` (in (0, 1]) of the way from the identity's
    /// measure (1) to `bound`: aim x K for K (K >= 1 keeps it >= 1 for aim >= 1/K);
    /// 1 + aim (S - 1) for S, which stays >= 1 for any aim.
    pub(crate) fn aimed(self, bound: f64, aim: f64) -> f64 {
        match self {
            Measure::Distortion => aim * bound,
            Measure::Isometric => 1.0 + aim * (bound - 1.0),
        }
    }
}

/// The nearest point to a sorted signed-singular-value vector sigma of
/// I_S = { y : S >= y_1 >= y_2 >= y_3 >= 1/S } (Section 4.4). Clamping each entry to
/// [1/S, S] is the nearest point of the box, and clamping keeps the order, so the result
/// lies in I_S, which is inside the box: it is the nearest point of I_S. Panics unless
/// S >= 1 (for S < 1 the set is empty).
pub(crate) fn project_to_isometric(sigma: &Vector3<f64>, s: f64) -> Vector3<f64> {
    assert!(s >= 1.0, "isometric bound S must be >= 1, got {s}");
    sigma.map(|x| x.clamp(1.0 / s, s))
}

#[cfg(test)]
#[path = "bounded_tests.rs"]
mod tests;
