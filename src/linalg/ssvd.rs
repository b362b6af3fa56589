//! The signed singular value decomposition (SSVD) of 3x3 matrices (paper Section 3).
//!
//! A = U diag(sigma) V^T with U, V proper rotations (det +1) and
//! sigma_1 >= sigma_2 >= |sigma_3|, where sigma_3 = sign(det A) * (smallest singular value).
//!
//! Method. nalgebra's special 3x3 SVD (eigen-decomposition of A^T A, then QR) is not
//! backward stable: for sigma = (1, 1e-3, 1e-12) its factors reproduce A only to ~2e-13
//! relative, and its singular values were seen off by 3e-3 relative when sigma_1 ~ sigma_2.
//! We therefore run one-sided (Hestenes) Jacobi on A itself, which gives V, sigma_1, sigma_2,
//! u_1, u_2 to working accuracy; complete the frames by u_3 = u_1 x u_2, v_3 = v_1 x v_2 (so
//! det U = det V = +1); and recover the signed sigma_3 = det(A) / (sigma_1 sigma_2), which is
//! Section 3's "modify U, Sigma, V according to sign(det A)". det(A) is evaluated in
//! double-double arithmetic so that sigma_3 keeps small *relative* error even when
//! sigma_3 / sigma_1 ~ 1e-12, where plain cofactor expansion cancels catastrophically.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// The signed SVD A = U diag(sigma) V^T of a 3x3 matrix (paper Section 3).
///
/// Invariants: U and V are proper rotations, sigma_1 >= sigma_2 >= |sigma_3|, and
/// sigma_3 < 0 exactly when det A < 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ssvd {
    /// Left rotation U (det +1).
    pub u: Matrix3<f64>,
    /// Signed singular values (sigma_1, sigma_2, sigma_3).
    pub sigma: Vector3<f64>,
    /// Right rotation V (det +1).
    pub v: Matrix3<f64>,
}

impl Ssvd {
    /// U diag(x) V^T: a matrix with the same rotations and new diagonal x. Theorem 1
    /// writes the projection as Pr(A) = U X V^T with X = diag(x); this forms it.
    pub(crate) fn compose(&self, x: &Vector3<f64>) -> Matrix3<f64> {
        self.u * Matrix3::from_diagonal(x) * self.v.transpose()
    }

    /// U diag(sigma) V^T, which reproduces A up to rounding (Section 3).
    pub fn reconstruct(&self) -> Matrix3<f64> {
        self.compose(&self.sigma)
    }
}

/// Upper bound on one-sided Jacobi sweeps; 3x3 inputs converge in about 4-6.
const MAX_SWEEPS: usize = 40;

/// Column pairs rotated in each Jacobi sweep.
const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// The signed SVD of a 3x3 matrix A (paper Section 3): U, V proper rotations,
/// sigma_1 >= sigma_2 >= |sigma_3|, sign(sigma_3) = sign(det A).
///
/// Accuracy: U diag(sigma) V^T reproduces A to a few ulps of ||A||; sigma_3 is
/// det(A) / (sigma_1 sigma_2) with an accurate det(A), so its relative error stays small
/// on near-singular A (relative to the matrix as stored). The zero matrix gives sigma = 0,
/// U = V = I; rank-deficient matrices give sigma_3 (and, for rank 1, sigma_2) at rounding
/// level or exactly 0, never NaN. Non-finite input gives sigma = NaN with U = V = I.
/// Cost: about 4-5 Jacobi sweeps, ~0.45 us per matrix on the development machine.
pub fn ssvd(a: &Matrix3<f64>) -> Ssvd {
    if !a.iter().all(|x| x.is_finite()) {
        return identity_frames(Vector3::repeat(f64::NAN));
    }
    let amax = a.amax();
    if amax == 0.0 {
        return identity_frames(Vector3::zeros());
    }
    let (scale, unscale) = pow2_scaling(amax);
    let b = a * scale; // exact: scaling by a power of two
    let (w, v) = sorted_columns(one_sided_jacobi(b));
    let s1 = w.column(0).norm();
    let (s2, s3) = small_pair(det_dd(&b), s1, w.column(1).norm());
    Ssvd { u: left_rotation(&w, s1), sigma: Vector3::new(s1, s2, s3) * unscale, v: complete_rotation(&v) }
}

/// The signed SVD of every matrix in `a`, in parallel (rayon); the output order matches
/// the input order, and each entry equals `ssvd(&a[i])` bit for bit. Algorithm 1 needs the
/// SSVD of every tet's differential B_j at each iteration.
pub(crate) fn ssvd_all(a: &[Matrix3<f64>]) -> Vec<Ssvd> {
    a.par_iter().map(ssvd).collect()
}

/// An SSVD with U = V = I and the given sigma (zero and non-finite inputs).
fn identity_frames(sigma: Vector3<f64>) -> Ssvd {
    Ssvd { u: Matrix3::identity(), sigma, v: Matrix3::identity() }
}

/// A power of two `s` with s * amax in [1, 2), and its inverse. Scaling by it is exact and
/// keeps the squared column norms in the Jacobi iteration far from overflow/underflow.
fn pow2_scaling(amax: f64) -> (f64, f64) {
    let e = (amax.log2().floor() as i32).clamp(-1000, 1000);
    let pow2 = |k: i32| f64::from_bits(((1023 + k) as u64) << 52);
    (pow2(-e), pow2(e))
}

/// One-sided (Hestenes) Jacobi: rotates the columns of W = A V until they are mutually
/// orthogonal, so W = U diag(sigma) up to column signs. Returns (W, V). Works on A, not
/// A^T A, hence backward stable: W = A V to working precision.
fn one_sided_jacobi(mut w: Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
    let mut v = Matrix3::identity();
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for &(p, q) in &PAIRS {
            rotated |= jacobi_rotate(&mut w, &mut v, p, q);
        }
        if !rotated {
            break;
        }
    }
    (w, v)
}

/// One Jacobi rotation of columns p, q of W (and V) that makes w_p, w_q orthogonal.
/// Returns false (and does nothing) when they are already orthogonal to working precision.
fn jacobi_rotate(w: &mut Matrix3<f64>, v: &mut Matrix3<f64>, p: usize, q: usize) -> bool {
    let alpha = w.column(p).norm_squared();
    let beta = w.column(q).norm_squared();
    let gamma = w.column(p).dot(&w.column(q));
    if gamma.abs() <= f64::EPSILON * alpha.sqrt() * beta.sqrt() {
        return false;
    }
    let zeta = (beta - alpha) / (2.0 * gamma);
    // tan of the rotation angle, the smaller root of t^2 + 2 zeta t - 1 = 0 (|t| <= 1).
    let t = if zeta.abs() < 1e150 { zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt()) } else { 0.5 / zeta };
    let c = 1.0 / (1.0 + t * t).sqrt();
    let s = c * t;
    rotate_columns(w, p, q, c, s);
    rotate_columns(v, p, q, c, s);
    true
}

/// Applies the plane rotation (x_p, x_q) <- (c x_p - s x_q, s x_p + c x_q) to columns of M.
fn rotate_columns(m: &mut Matrix3<f64>, p: usize, q: usize, c: f64, s: f64) {
    for i in 0..3 {
        let (xp, xq) = (m[(i, p)], m[(i, q)]);
        m[(i, p)] = c * xp - s * xq;
        m[(i, q)] = s * xp + c * xq;
    }
}

/// Reorders the columns of W (and V alike) by decreasing norm, so sigma_1 >= sigma_2 >= sigma_3.
fn sorted_columns((w, v): (Matrix3<f64>, Matrix3<f64>)) -> (Matrix3<f64>, Matrix3<f64>) {
    let norms = [0, 1, 2].map(|j| w.column(j).norm_squared());
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let pick = |m: &Matrix3<f64>| Matrix3::from_columns(&order.map(|j| m.column(j).into_owned()));
    (pick(&w), pick(&v))
}

/// U = [u_1, u_2, u_1 x u_2] from the orthogonalised columns W (sigma_1 = |w_1| > 0):
/// u_1 = w_1 / sigma_1, u_2 = w_2 made orthonormal to u_1 (any unit normal when w_2 ~ 0).
/// Taking u_3 = u_1 x u_2 makes U a proper rotation; the sign of sigma_3 then carries det A.
fn left_rotation(w: &Matrix3<f64>, s1: f64) -> Matrix3<f64> {
    let u1 = w.column(0) / s1;
    let w2 = w.column(1).into_owned();
    let g = w2 - u1 * u1.dot(&w2);
    let r = g.norm();
    let u2 = if r > 1e-290 { g / r } else { unit_normal(&u1) };
    Matrix3::from_columns(&[u1, u2, u1.cross(&u2)])
}

/// V with its third column replaced by v_1 x v_2, making it a proper rotation (Jacobi
/// rotations keep V orthogonal; the sort may have made det V = -1).
fn complete_rotation(v: &Matrix3<f64>) -> Matrix3<f64> {
    let (v1, v2) = (v.column(0).into_owned(), v.column(1).into_owned());
    Matrix3::from_columns(&[v1, v2, v1.cross(&v2)])
}

/// Some unit vector orthogonal to the unit vector u (for rank-1 completion of U).
fn unit_normal(u: &Vector3<f64>) -> Vector3<f64> {
    let i = u.iamin();
    let e = Vector3::ith(i, 1.0);
    let g = e - u * u[i];
    g / g.norm()
}

/// (sigma_2, sigma_3) with the signed sigma_3 = det(A) / (sigma_1 sigma_2) (Section 3:
/// sigma_3 is sign(det A) times the smallest singular value, |det A| = sigma_1 sigma_2 |sigma_3|).
/// If rounding would break |sigma_3| <= sigma_2 (sigma_2 ~ |sigma_3|, or sigma_2 = 0 at the
/// rounding level while det A != 0), both become sqrt(|det A| / sigma_1) (at most sigma_1),
/// which keeps the ordering, the sign and, up to rounding, the product |det A|; the change
/// is at the rounding level of A.
fn small_pair(det: f64, s1: f64, s2: f64) -> (f64, f64) {
    if det.abs() <= s1 * s2 * s2 {
        (s2, if det == 0.0 { 0.0 } else { det / (s1 * s2) })
    } else {
        let r = (det.abs() / s1).sqrt().min(s1);
        (r, r.copysign(det))
    }
}

/// det(A) by cofactor expansion along the first row, in double-double arithmetic (error-free
/// products via FMA): relative error ~1e-16 even when det A is 1e-15 of the size of the
/// products it is made of, where plain evaluation cancels. Inputs are first scaled by a power
/// of two, so no intermediate overflows; the result over/underflows only if det A does.
/// Gives the sign (orientation, eq. 3) and the value of sigma_3 (Section 3).
pub fn det_accurate(a: &Matrix3<f64>) -> f64 {
    let amax = a.amax();
    if amax == 0.0 || !amax.is_finite() {
        return a.determinant();
    }
    let (scale, unscale) = pow2_scaling(amax);
    det_dd(&(a * scale)) * unscale * unscale * unscale
}

/// The double-double cofactor expansion behind [`det_accurate`], for entries of moderate size.
fn det_dd(a: &Matrix3<f64>) -> f64 {
    let m0 = dd_minor(a[(1, 1)], a[(1, 2)], a[(2, 1)], a[(2, 2)]);
    let m1 = dd_minor(a[(1, 0)], a[(1, 2)], a[(2, 0)], a[(2, 2)]);
    let m2 = dd_minor(a[(1, 0)], a[(1, 1)], a[(2, 0)], a[(2, 1)]);
    let t0 = dd_mul(m0, a[(0, 0)]);
    let t1 = dd_mul(m1, -a[(0, 1)]);
    let t2 = dd_mul(m2, a[(0, 2)]);
    let d = dd_add(dd_add(t0, t1), t2);
    d.0 + d.1
}

/// A double-double number hi + lo with |lo| <= ulp(hi) / 2.
type Dd = (f64, f64);

/// Error-free product: a * b = p + e exactly.
fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// Error-free sum (Knuth): a + b = s + e exactly.
fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Renormalises s + e (|e| small against s) into a double-double.
fn quick_two_sum(s: f64, e: f64) -> Dd {
    let h = s + e;
    (h, e - (h - s))
}

/// The 2x2 determinant a d - b c as a double-double (exact up to ~2^-106 relative).
fn dd_minor(a: f64, b: f64, c: f64, d: f64) -> Dd {
    let (p1, e1) = two_prod(a, d);
    let (p2, e2) = two_prod(b, c);
    let (s, t) = two_sum(p1, -p2);
    quick_two_sum(s, t + (e1 - e2))
}

/// Double-double times double.
fn dd_mul(x: Dd, b: f64) -> Dd {
    let (p, e) = two_prod(x.0, b);
    quick_two_sum(p, e + x.1 * b)
}

/// Double-double plus double-double.
fn dd_add(x: Dd, y: Dd) -> Dd {
    let (s, e) = two_sum(x.0, y.0);
    quick_two_sum(s, e + (x.1 + y.1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::test_util::{orthogonality_error, Rng};

    /// ||A - U diag(sigma) V^T||_F / ||A||_F.
    /// (Both sides are scaled by 1/max|a_ij| first, so tiny matrices do not underflow.)
    fn reconstruction_error(a: &Matrix3<f64>, s: &Ssvd) -> f64 {
        let m = a.amax();
        (a / m - s.reconstruct() / m).norm() / (a / m).norm()
    }

    /// Asserts the SSVD invariants of Section 3 and returns the reconstruction error.
    fn check_invariants(a: &Matrix3<f64>, s: &Ssvd) -> f64 {
        assert!(s.u.iter().chain(s.v.iter()).chain(s.sigma.iter()).all(|x| x.is_finite()), "{a}");
        for r in [&s.u, &s.v] {
            assert!(orthogonality_error(r) < 1e-14, "not orthogonal: {r}");
            assert!((r.determinant() - 1.0).abs() < 1e-14, "not proper: {r}");
        }
        let sg = s.sigma;
        assert!(sg[0] >= sg[1] && sg[1] >= sg[2].abs(), "ordering {sg}");
        let det = det_accurate(&(a * pow2_scaling(a.amax()).0)); // exact scaling: det A may underflow
        assert_eq!(sg[2] < 0.0, det < 0.0, "sign of sigma_3 {sg} vs det {det}");
        reconstruction_error(a, s)
    }

    #[test]
    fn random_matrices_proper_ordered_reconstructed() {
        let mut rng = Rng::new(1);
        let mut worst = 0.0f64;
        for i in 0..20000 {
            let scale = [1.0, 1e-150, 1e150, 3.7][i % 4];
            let a = rng.matrix() * scale;
            worst = worst.max(check_invariants(&a, &ssvd(&a)));
        }
        eprintln!("random: worst relative reconstruction error {worst:.3e}");
        assert!(worst < 4e-15, "{worst}");
    }

    #[test]
    fn negative_determinant_matrices() {
        let mut rng = Rng::new(2);
        let mut worst = 0.0f64;
        for _ in 0..5000 {
            let mut a = rng.matrix();
            if a.determinant() > 0.0 {
                a.row_mut(0).neg_mut();
            }
            let s = ssvd(&a);
            assert!(s.sigma[2] < 0.0);
            worst = worst.max(check_invariants(&a, &s));
        }
        eprintln!("det<0: worst relative reconstruction error {worst:.3e}");
        assert!(worst < 4e-15);
        for d in [[1.0, 1.0, -1.0], [-1.0, 1.0, 1.0], [1.0, -1.0, 1.0], [-2.0, -3.0, -5.0]] {
            let a = Matrix3::from_diagonal(&Vector3::from(d));
            let s = ssvd(&a);
            check_invariants(&a, &s);
            let mut abs = d.map(f64::abs);
            abs.sort_by(|x, y| y.total_cmp(x));
            assert_eq!(s.sigma, Vector3::new(abs[0], abs[1], -abs[2]), "{d:?}");
            assert!(reconstruction_error(&a, &s) < 1e-15);
        }
    }

    /// Double-double times double times double (for the exact construction below).
    fn dd3(x: f64, y: f64, z: f64) -> Dd {
        dd_mul(two_prod(x, y), z)
    }

    /// A = U0 diag(s) V0^T rounded to f64, and the singular values of that *stored* A to
    /// ~1e-16 relative accuracy: the product is formed in double-double, so the rounding
    /// perturbation dA = A - U0 diag(s) V0^T is known, and by first-order perturbation theory
    /// sigma_i(A) = s_i + u_i^T dA v_i (second order ~ |dA|^2 / gap ~ 1e-29, negligible).
    fn graded_matrix(u0: &Matrix3<f64>, s: [f64; 3], v0: &Matrix3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
        let mut hi = Matrix3::zeros();
        let mut lo = Matrix3::zeros();
        for (i, j) in (0..3).flat_map(|i| (0..3).map(move |j| (i, j))) {
            let mut acc: Dd = (0.0, 0.0);
            for k in 0..3 {
                acc = dd_add(acc, dd3(u0[(i, k)], v0[(j, k)], s[k]));
            }
            (hi[(i, j)], lo[(i, j)]) = acc;
        }
        let exact = Vector3::from_fn(|i, _| s[i] - (u0.column(i).transpose() * lo * v0.column(i))[0]);
        (hi, exact)
    }

    #[test]
    fn near_degenerate_sigma3_relative_accuracy() {
        let mut rng = Rng::new(3);
        let (mut worst3, mut worst3_nominal, mut worst12, mut worst_rec) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for i in 0..4000 {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let (u0, v0) = (rng.rotation(), rng.rotation());
            let nominal = [1.0, 1e-3, sign * 1e-12];
            let (a, exact) = graded_matrix(&u0, nominal, &v0);
            let s = ssvd(&a);
            worst_rec = worst_rec.max(check_invariants(&a, &s));
            assert_eq!(s.sigma[2] < 0.0, sign < 0.0);
            worst3 = worst3.max(((s.sigma[2] - exact[2]) / exact[2]).abs());
            worst3_nominal = worst3_nominal.max(((s.sigma[2] - nominal[2]) / nominal[2]).abs());
            for j in 0..2 {
                worst12 = worst12.max(((s.sigma[j] - exact[j]) / exact[j]).abs());
            }
        }
        eprintln!(
            "near-degenerate (1, 1e-3, +-1e-12): sigma_3 rel err {worst3:.3e} (vs stored A), \
             {worst3_nominal:.3e} (vs nominal 1e-12, includes rounding of A), \
             sigma_1,2 rel err {worst12:.3e}, reconstruction {worst_rec:.3e}"
        );
        assert!(worst3 < 1e-6, "{worst3}");
        // Against the nominal 1e-12 the error is bounded by the rounding of A's entries,
        // |dsigma_3| <= |dA|_F <= eps/2 |A|_F ~ 1.1e-16, i.e. ~1e-4 relative: no f64 algorithm
        // can do better from the stored matrix.
        assert!(worst3_nominal < 2e-4, "{worst3_nominal}");
        assert!(worst12 < 1e-12, "{worst12}");
        assert!(worst_rec < 4e-15, "{worst_rec}");
    }

    #[test]
    fn other_graded_spectra() {
        let mut rng = Rng::new(4);
        let spectra = [[1.0, 1.0, 1e-12], [1.0, 1e-6, -1e-14], [1e3, 1.0, 1.0], [1.0, 1.0, -1.0], [2.0, 2.0, 2.0]];
        for s0 in spectra {
            let mut worst = 0.0f64;
            for _ in 0..500 {
                let (a, exact) = graded_matrix(&rng.rotation(), s0, &rng.rotation());
                let s = ssvd(&a);
                check_invariants(&a, &s);
                worst = worst.max(((s.sigma - exact).component_div(&exact)).amax());
            }
            eprintln!("spectrum {s0:?}: worst relative sigma error {worst:.3e}");
            assert!(worst < 1e-6, "{s0:?}: {worst}");
        }
    }

    #[test]
    fn zero_matrix() {
        let s = ssvd(&Matrix3::zeros());
        assert_eq!(s.sigma, Vector3::zeros());
        assert_eq!(s.u, Matrix3::identity());
        assert_eq!(s.v, Matrix3::identity());
    }

    #[test]
    fn non_finite_input_terminates() {
        for bad in [f64::NAN, f64::INFINITY] {
            let mut a = Matrix3::identity();
            a[(1, 2)] = bad;
            let s = ssvd(&a);
            assert!(s.sigma.iter().all(|x| x.is_nan()));
            assert_eq!((s.u, s.v), (Matrix3::identity(), Matrix3::identity()));
        }
    }

    #[test]
    fn rank_deficient_matrices() {
        let mut rng = Rng::new(5);
        let x = Vector3::new(1.0, -2.0, 0.5);
        let y = Vector3::new(0.3, 0.0, 4.0);
        let mut cases = vec![
            x * y.transpose(),
            Matrix3::from_diagonal(&Vector3::new(0.0, 3.0, 0.0)),
            Matrix3::from_columns(&[x, x, y]),
            Matrix3::from_columns(&[x, Vector3::zeros(), Vector3::zeros()]),
            Matrix3::from_rows(&[x.transpose(), (x * 2.0).transpose(), (-x).transpose()]),
            Matrix3::new(0.0, 0.0, 1e-300, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ];
        for _ in 0..200 {
            let (u0, v0) = (rng.rotation(), rng.rotation());
            cases.push(u0 * Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 0.0)) * v0.transpose());
            cases.push(u0 * Matrix3::from_diagonal(&Vector3::new(2.0, 0.0, 0.0)) * v0.transpose());
        }
        for a in &cases {
            let s = ssvd(a);
            let rec = check_invariants(a, &s);
            assert!(rec < 4e-15, "{a} {rec}");
            assert!(s.sigma[2].abs() <= 1e-15 * s.sigma[0], "{a} {}", s.sigma);
        }
    }

    #[test]
    fn ssvd_all_matches_ssvd_in_order() {
        let mut rng = Rng::new(6);
        let a: Vec<_> = (0..3000).map(|_| rng.matrix()).collect();
        let all = ssvd_all(&a);
        assert_eq!(all.len(), a.len());
        for (m, s) in a.iter().zip(&all) {
            assert_eq!(*s, ssvd(m));
        }
    }

    #[test]
    fn det_accurate_on_cancelling_matrix() {
        // An exactly singular integer matrix plus d = 2^-50 in one entry: det = d * (5*9 - 6*8).
        let d = 2f64.powi(-50);
        let a = Matrix3::new(1.0 + d, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        assert_eq!(det_accurate(&a), -3.0 * d);
        assert_eq!(det_accurate(&Matrix3::new(2.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, -4.0)), -24.0);
    }
}
