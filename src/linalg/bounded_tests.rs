//! Tests of `bounded`.

use super::*;

#[test]
fn the_isometric_projection_is_the_nearest_point_of_its_set() {
    // the variational inequality (sigma - x) . (y - x) <= 0 for every y in the set
    // characterises the nearest point x of a convex set
    let mut rng = Rng::new(7);
    for _ in 0..2000 {
        let s = 1.0 + 4.0 * rng.uniform();
        let sigma = random_sigma(&mut rng) * (3.0 * rng.uniform());
        let x = project_to_isometric(&sigma, s);
        assert!(x[0] <= s && x[2] >= 1.0 / s && x[0] >= x[1] && x[1] >= x[2], "{x} for S {s}");
        assert!(Measure::Isometric.of_sigma(&x) <= s * (1.0 + 1e-15));
        for _ in 0..20 {
            let mut y = [0; 3].map(|_| 1.0 / s + (s - 1.0 / s) * rng.uniform());
            y.sort_by(|a, b| b.total_cmp(a));
            let y = Vector3::from(y);
            assert!((sigma - x).dot(&(y - x)) <= 1e-12 * (1.0 + sigma.norm_squared()), "{sigma} -> {x}, {y}");
        }
    }
    assert_eq!(Measure::Isometric.aimed(3.0, 0.5), 2.0);
    assert_eq!(Measure::Isometric.of_sigma(&Vector3::new(2.0, 1.0, 0.25)), 4.0);
    assert_eq!(Measure::Distortion.of_sigma(&Vector3::new(2.0, 1.0, -0.25)), f64::INFINITY);
}
use crate::linalg::test_util::Rng;

const KS: [f64; 6] = [1.0, 1.1, 2.0, 3.0, 10.0, 50.0];

/// A random sorted signed-singular-value vector; varied shapes, about half inverted.
fn random_sigma(rng: &mut Rng) -> Vector3<f64> {
    let mut v = [0; 3].map(|_| rng.uniform().powi(1 + (rng.next_u64() % 4) as i32));
    v.sort_by(|a, b| b.total_cmp(a));
    let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
    let s = Vector3::new(v[0], v[1], sign * v[2]) * 10f64.powf(rng.range(-3.0, 3.0));
    match rng.next_u64() % 8 {
        0 => Vector3::new(s[0], s[0], s[2]),
        1 => Vector3::new(s[0], s[1], -s[1]),
        2 => Vector3::new(s[0], s[1], s[1]),
        _ => s,
    }
}

/// A random matrix with uniform entries; alternately det < 0 (inverted) and det > 0.
fn random_matrix(rng: &mut Rng) -> Matrix3<f64> {
    let mut a = rng.matrix();
    let want_inverted = rng.uniform() < 0.5;
    if (a.determinant() < 0.0) != want_inverted {
        a.row_mut(2).neg_mut();
    }
    a
}

/// Is y in the closure of T_K, up to `tol` (relative to |y|)?
fn in_tk(y: &Vector3<f64>, k: f64, tol: f64) -> bool {
    let t = tol * y.norm();
    y[1] <= y[0] + t && y[2] <= y[1] + t && y[0] <= k * y[2] + t && y[2] >= -t
}

/// Exhaustive reference: project sigma onto the span of every face of the closed cone
/// (all subsets of the facet normals, including y_3 >= 0), keep feasible candidates,
/// return the nearest. Exact for a polyhedral cone.
fn project_by_face_enumeration(sigma: &Vector3<f64>, k: f64) -> Vector3<f64> {
    let normals = [
        Vector3::new(-1.0, 1.0, 0.0),
        Vector3::new(0.0, -1.0, 1.0),
        Vector3::new(1.0, 0.0, -k),
        Vector3::new(0.0, 0.0, -1.0),
    ];
    let mut best = Vector3::zeros();
    for mask in 0u32..16 {
        let n: Vec<_> = (0..4).filter(|i| mask >> i & 1 == 1).map(|i| normals[i]).collect();
        let Some(y) = project_onto_complement(sigma, &n) else { continue };
        if in_tk(&y, k, 1e-13) && (y - sigma).norm() < (best - sigma).norm() {
            best = y;
        }
    }
    best
}

/// sigma minus its orthogonal projection onto span(n); None if the normals are dependent.
fn project_onto_complement(sigma: &Vector3<f64>, n: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    if n.is_empty() {
        return Some(*sigma);
    }
    let m = nalgebra::DMatrix::from_fn(3, n.len(), |i, j| n[j][i]);
    let gram = m.transpose() * &m;
    if gram.determinant().abs() < 1e-9 {
        return None;
    }
    let lambda = gram.try_inverse()? * (m.transpose() * nalgebra::DVector::from_column_slice(sigma.as_slice()));
    let y = sigma - Vector3::from_column_slice((m * lambda).as_slice());
    Some(y)
}

/// Brute force nearest point of T_K: grid over the edge-ray coefficients
/// x = a (1,1,1) + b (K,K,1) + c (K,1,1), a,b,c in [0, |sigma|], then compass search
/// (coordinate steps, halving) in (a, b, c) >= 0. Independent of the closed form.
fn project_by_brute_force(sigma: &Vector3<f64>, k: f64) -> Vector3<f64> {
    let e = Matrix3::from_columns(&[Vector3::new(1.0, 1.0, 1.0), Vector3::new(k, k, 1.0), Vector3::new(k, 1.0, 1.0)]);
    let f = |l: &Vector3<f64>| (e * l - sigma).norm_squared();
    let big = sigma.norm();
    let n = 16;
    let mut best = Vector3::zeros();
    for (i, j, m) in (0..=n).flat_map(|i| (0..=n).flat_map(move |j| (0..=n).map(move |m| (i, j, m)))) {
        let l = Vector3::new(i as f64, j as f64, m as f64) * (big / n as f64);
        if f(&l) < f(&best) {
            best = l;
        }
    }
    e * compass_search(best, big / n as f64, 1e-14 * big, f)
}

/// Compass search on the non-negative orthant: try +-h along each axis (clamped at 0),
/// move on improvement, halve h when no axis improves, stop below `h_min`.
fn compass_search(mut l: Vector3<f64>, mut h: f64, h_min: f64, f: impl Fn(&Vector3<f64>) -> f64) -> Vector3<f64> {
    let mut fl = f(&l);
    while h > h_min {
        let mut moved = false;
        for (axis, dir) in (0..3).flat_map(|a| [(a, 1.0), (a, -1.0)]) {
            let mut t = l;
            t[axis] = (t[axis] + dir * h).max(0.0);
            let ft = f(&t);
            if ft < fl {
                (l, fl, moved) = (t, ft, true);
            }
        }
        if !moved {
            h *= 0.5;
        }
    }
    l
}

#[test]
fn distortion_values() {
    assert_eq!(distortion(&Vector3::new(4.0, 2.0, 1.0)), 4.0);
    assert_eq!(distortion(&Vector3::new(1.0, 1.0, 1.0)), 1.0);
    assert_eq!(distortion(&Vector3::new(4.0, 2.0, 0.0)), f64::INFINITY);
    assert_eq!(distortion(&Vector3::new(4.0, 2.0, -1.0)), f64::INFINITY);
    assert_eq!(distortion(&Vector3::zeros()), f64::INFINITY);
}

#[test]
fn feasible_sigma_and_bounded_matrices_unchanged() {
    let mut rng = Rng::new(10);
    let mut worst = 0.0f64;
    for i in 0..5000 {
        let k = KS[1 + i % 5];
        let s3 = rng.range(0.1, 2.0);
        let s1 = s3 * rng.range(1.0, k);
        let sigma = Vector3::new(s1, rng.range(s3, s1), s3);
        assert_eq!(project_to_tk(&sigma, k), sigma);
        let a = rng.rotation() * Matrix3::from_diagonal(&sigma) * rng.rotation().transpose();
        worst = worst.max((closest_bounded(&a, k) - a).norm() / a.norm());
    }
    eprintln!("bounded input: worst relative change {worst:.3e}");
    assert!(worst < 4e-15, "{worst}");
}

#[test]
fn result_is_k_bounded_and_oriented() {
    let mut rng = Rng::new(11);
    let mut worst = 0.0f64;
    for i in 0..20000 {
        let k = KS[i % KS.len()];
        let a = random_matrix(&mut rng) * 10f64.powf(rng.range(-5.0, 5.0));
        let b = closest_bounded(&a, k);
        let sb = ssvd(&b).sigma;
        assert!(b.determinant() > 0.0, "{a} -> {b}");
        let excess = distortion(&sb) / k - 1.0;
        worst = worst.max(excess);
        assert!(excess <= 1e-12, "K {} > {k} for {a}", distortion(&sb));
        let x = project_to_tk(&ssvd(&a).sigma, k);
        assert!(x[0] <= k * x[2] * (1.0 + 1e-15) && x[2] > 0.0, "{x}");
    }
    eprintln!("closest_bounded: worst (K(Pr A) / K - 1) = {worst:.3e}");
}

#[test]
fn nonzero_input_gives_nonzero_output() {
    // Lemma 2, including the extreme sorted inputs.
    let cases = [[1.0, 0.0, 0.0], [1.0, 1.0, -1.0], [1.0, 1.0, 0.0], [3.0, 1.0, -1.0], [1.0, 1e-300, -1e-300]];
    for k in KS {
        for c in cases {
            let x = project_to_tk(&Vector3::from(c), k);
            assert!(x[2] > 0.0 && x[0] <= k * x[2] * (1.0 + 1e-15), "{c:?} K={k}: {x}");
        }
    }
    assert_eq!(project_to_tk(&Vector3::zeros(), 2.0), Vector3::zeros());
    assert_eq!(closest_bounded(&Matrix3::zeros(), 2.0), Matrix3::zeros());
}

#[test]
fn k_equal_one_gives_scaled_rotation() {
    let mut rng = Rng::new(12);
    for _ in 0..1000 {
        let a = random_matrix(&mut rng);
        let s = ssvd(&a);
        let t = s.sigma.sum() / 3.0;
        let expect = s.u * s.v.transpose() * t;
        assert!((closest_bounded(&a, 1.0) - expect).norm() < 1e-14 * a.norm());
    }
}

#[test]
fn closed_form_matches_face_enumeration() {
    let mut rng = Rng::new(13);
    let mut worst = 0.0f64;
    for i in 0..50000 {
        let k = if i % 7 == 6 { rng.range(1.0, 100.0) } else { KS[i % KS.len()] };
        let sigma = random_sigma(&mut rng);
        let x = project_to_tk(&sigma, k);
        let r = project_by_face_enumeration(&sigma, k);
        let err = (x - r).norm() / sigma.norm();
        worst = worst.max(err);
        assert!(err < 1e-12, "sigma {sigma} K={k}: closed {x} vs enumeration {r}");
    }
    eprintln!("closed form vs face enumeration: worst relative difference {worst:.3e}");
}

#[test]
fn closed_form_is_nearest_point_of_tk_by_brute_force() {
    let mut rng = Rng::new(14);
    let (mut worst_gap, mut worst_point) = (f64::NEG_INFINITY, 0.0f64);
    for i in 0..600 {
        let k = KS[i % KS.len()];
        let sigma = random_sigma(&mut rng);
        let x = project_to_tk(&sigma, k);
        let y = project_by_brute_force(&sigma, k);
        assert!(in_tk(&y, k, 1e-15));
        let gap = ((x - sigma).norm() - (y - sigma).norm()) / sigma.norm();
        worst_gap = worst_gap.max(gap);
        worst_point = worst_point.max((x - y).norm() / sigma.norm());
        assert!(gap < 1e-12, "sigma {sigma} K={k}: brute force {y} beats closed form {x}");
    }
    eprintln!("brute force over T_K: worst (closed - brute)/|sigma| = {worst_gap:.3e}, worst |x - y|/|sigma| = {worst_point:.3e}");
    assert!(worst_point < 1e-6);
}

/// Rotation by angle |w| about w (Rodrigues), for perturbing the SSVD frames.
fn small_rotation(rng: &mut Rng, max_angle: f64) -> Matrix3<f64> {
    let w = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * max_angle;
    *nalgebra::Rotation3::new(w).matrix()
}

#[test]
fn closest_bounded_beats_sampling_in_perturbed_frames() {
    // Candidates B = U R1 diag(x) R2^T V^T with x on a grid of T_K and R1, R2 identity,
    // small or arbitrary rotations: all lie in M_K; none may be closer to A than Pr(A).
    let mut rng = Rng::new(15);
    let mut worst = f64::NEG_INFINITY;
    for i in 0..120 {
        let k = KS[1 + i % 5];
        let a = random_matrix(&mut rng);
        let s = ssvd(&a);
        let d0 = (a - closest_bounded(&a, k)).norm();
        let edges = [Vector3::new(1.0, 1.0, 1.0), Vector3::new(k, k, 1.0), Vector3::new(k, 1.0, 1.0)];
        let h = s.sigma[0] / 8.0;
        for (p, q, r) in (0..=8).flat_map(|p| (0..=8).flat_map(move |q| (0..=8).map(move |r| (p, q, r)))) {
            if p + q + r == 0 {
                continue;
            }
            let x = (edges[0] * p as f64 + edges[1] * q as f64 + edges[2] * r as f64) * h;
            let angle = [0.0, 0.05, 0.5, 3.0][(p + q + r) % 4];
            let (r1, r2) = (small_rotation(&mut rng, angle), small_rotation(&mut rng, angle));
            let b = s.u * r1 * Matrix3::from_diagonal(&x) * r2.transpose() * s.v.transpose();
            worst = worst.max((d0 - (a - b).norm()) / a.norm());
        }
    }
    eprintln!("frame sampling: worst (d0 - |A - B|)/|A| = {worst:.3e} (must be <= 0)");
    assert!(worst < 1e-13, "{worst}");
}

/// Membership in M_K tested independently of our SSVD: nalgebra's general (Golub-Kahan)
/// SVD on a dynamic matrix, and the plain determinant. (nalgebra's special 3x3 path,
/// `Matrix3::singular_values`, is not used: it was seen to be off by 3e-3 relative when
/// sigma_1 ~ sigma_2, which let this search accept matrices with K = 3.001 > 3.)
fn in_mk(b: &Matrix3<f64>, k: f64) -> bool {
    let sv = nalgebra::DMatrix::from_column_slice(3, 3, b.as_slice()).singular_values();
    b.determinant() > 0.0 && sv.max() <= k * sv.min()
}

/// Random local search over all 9 entries of B in M_K, from `start`, minimising |A - B|.
fn local_search(a: &Matrix3<f64>, k: f64, start: Matrix3<f64>, rng: &mut Rng) -> f64 {
    let (mut b, mut h, mut fails) = (start, 0.3 * a.norm(), 0);
    let mut fb = (a - b).norm();
    while h > 1e-9 * a.norm() {
        let dir = rng.matrix();
        let c = b + dir * (h / dir.norm());
        let fc = (a - c).norm();
        if fc < fb && in_mk(&c, k) {
            (b, fb, fails) = (c, fc, 0);
        } else {
            fails += 1;
            if fails > 40 {
                (h, fails) = (h * 0.5, 0);
            }
        }
    }
    fb
}

/// B(p) = R1 diag(x) R2^T with R1 = R1_0 exp(w1), R2 = R2_0 exp(w2), x = E lambda,
/// p = (w1, w2, lambda): covers all of M_K (every B in M_K has such an SSVD), without
/// assuming, as Theorem 1 concludes, that the optimal frames are those of A.
fn frame_param(r: &(Matrix3<f64>, Matrix3<f64>), k: f64, p: &[f64; 9]) -> Matrix3<f64> {
    let rot = |o: usize| *nalgebra::Rotation3::new(Vector3::new(p[o], p[o + 1], p[o + 2])).matrix();
    let e = Matrix3::from_columns(&[Vector3::new(1.0, 1.0, 1.0), Vector3::new(k, k, 1.0), Vector3::new(k, 1.0, 1.0)]);
    let x = e * Vector3::new(p[6], p[7], p[8]);
    r.0 * rot(0) * Matrix3::from_diagonal(&x) * (r.1 * rot(3)).transpose()
}

/// Compass search over the 9 parameters of `frame_param` (lambda clamped at >= 0),
/// re-centring the frames after each accepted move; returns min |A - B| found.
fn frame_search(a: &Matrix3<f64>, k: f64, mut r: (Matrix3<f64>, Matrix3<f64>), mut lambda: [f64; 3]) -> f64 {
    let f = |r: &(Matrix3<f64>, Matrix3<f64>), p: &[f64; 9]| (a - frame_param(r, k, p)).norm();
    let pack = |l: &[f64; 3]| [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, l[0], l[1], l[2]];
    let (mut h, mut fb) = (0.5, f(&r, &pack(&lambda)));
    while h > 1e-11 {
        let mut moved = false;
        for (i, dir) in (0..9).flat_map(|i| [(i, 1.0), (i, -1.0)]) {
            let mut p = pack(&lambda);
            p[i] = if i >= 6 { (p[i] + dir * h * a.norm()).max(0.0) } else { p[i] + dir * h };
            let fp = f(&r, &p);
            if fp < fb {
                let rot = |o: usize| *nalgebra::Rotation3::new(Vector3::new(p[o], p[o + 1], p[o + 2])).matrix();
                (r, lambda, fb, moved) = ((r.0 * rot(0), r.1 * rot(3)), [p[6], p[7], p[8]], fp, true);
            }
        }
        if !moved {
            h *= 0.5;
        }
    }
    fb
}

#[test]
fn closest_bounded_beats_search_over_all_frames() {
    let mut rng = Rng::new(17);
    let (mut worst, mut reached, mut best_gap) = (f64::NEG_INFINITY, 0, 0.0f64);
    let n = 150;
    for i in 0..n {
        let k = KS[1 + i % 5];
        let a = random_matrix(&mut rng);
        let d0 = (a - closest_bounded(&a, k)).norm();
        let best = (0..6)
            .map(|_| {
                let l = [0; 3].map(|_| rng.uniform() * a.norm() / (3.0 * k));
                frame_search(&a, k, (rng.rotation(), rng.rotation()), l)
            })
            .fold(f64::INFINITY, f64::min);
        worst = worst.max((d0 - best) / a.norm());
        best_gap = best_gap.max((best - d0) / a.norm());
        reached += usize::from(best < d0 + 1e-9 * a.norm());
    }
    eprintln!(
        "search over all frames: worst (d0 - best)/|A| = {worst:.3e} (must be <= ~0); \
         best of 6 random starts reached d0 within 1e-9 |A| in {reached}/{n} (worst miss {best_gap:.3e})"
    );
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn closest_bounded_beats_free_local_search() {
    let mut rng = Rng::new(16);
    let (mut worst, mut reached) = (f64::NEG_INFINITY, 0);
    let n = 90;
    for i in 0..n {
        let k = KS[1 + i % 5];
        let a = random_matrix(&mut rng);
        let pr = closest_bounded(&a, k);
        let d0 = (a - pr).norm();
        let t = a.norm() / 3f64.sqrt();
        let s = ssvd(&a);
        let others = [rng.rotation() * t, rng.rotation() * t * 0.2, s.u * s.v.transpose() * t];
        let best_other = others.iter().map(|&b| local_search(&a, k, b, &mut rng)).fold(f64::INFINITY, f64::min);
        let best = best_other.min(local_search(&a, k, pr, &mut rng));
        worst = worst.max((d0 - best) / a.norm());
        reached += usize::from(best_other < d0 + 1e-4 * a.norm());
    }
    eprintln!("free local search: worst (d0 - best)/|A| = {worst:.3e} (must be <= 0); searches from other starts reached d0 + 1e-4 |A| in {reached}/{n}");
    assert!(worst < 1e-12, "{worst}");
}
