//! Quality measures against closed forms: the regular tet, a known sliver, invariance
//! under similarity transforms, and the K <= 5 dihedral bound (a property test).

mod common;

use common::Rng;
use nalgebra::{Matrix3, Rotation3, Vector3};
use tetbound::measure::quality::{
    aspect_ratio_distortion, dihedral_angles, regular_edges, regular_edges_inverse, tet_quality,
};
use tetbound::mesh::Point;

/// The tet with corners 0 and the columns of `m` (so its edge matrix is `m`).
fn tet_from_edges(m: &Matrix3<f64>) -> [Point; 4] {
    let c = |j: usize| [m[(0, j)], m[(1, j)], m[(2, j)]];
    [[0.0; 3], c(0), c(1), c(2)]
}

/// A uniformly random rotation (from a random unit quaternion).
fn random_rotation(rng: &mut Rng) -> Matrix3<f64> {
    let axis = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
    let angle = rng.range(0.0, std::f64::consts::PI);
    *Rotation3::from_scaled_axis(axis.normalize() * angle).matrix()
}

#[test]
fn regular_tet_has_k_one_and_all_dihedrals_acos_one_third() {
    // an independent regular tet: alternate corners of a cube
    let p = [[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]];
    let q = tet_quality(&p, &regular_edges_inverse());
    let expected = (1.0f64 / 3.0).acos().to_degrees();
    assert!((expected - 70.5288).abs() < 1e-4);
    assert!((q.k - 1.0).abs() < 1e-12, "K = {}", q.k);
    for d in dihedral_angles(&p) {
        assert!((d - expected).abs() < 1e-9, "dihedral {} vs {}", d, expected);
    }
    assert!((q.volume.abs() - 8.0 / 3.0).abs() < 1e-12);
}

#[test]
fn classic_sliver_matches_closed_form_dihedrals_and_k() {
    // corners (+-1, 0, h), (0, +-1, -h): the two "diagonal" edges carry the largest
    // dihedral, acos((4h^2 - 1) / (4h^2 + 1)), and the four others the smallest.
    for &h in &[0.5, 0.1, 1e-3, 1e-6] {
        let p = [[1.0, 0.0, h], [-1.0, 0.0, h], [0.0, 1.0, -h], [0.0, -1.0, -h]];
        let d = dihedral_angles(&p);
        let big = ((4.0 * h * h - 1.0) / (4.0 * h * h + 1.0)).acos().to_degrees();
        let at_big = d.iter().filter(|&&a| (a - big).abs() < 1e-6).count();
        assert_eq!(at_big, 2, "h={} two diagonal edges carry {}: {:?}", h, big, d);
        let others: Vec<f64> = d.iter().cloned().filter(|&a| (a - big).abs() >= 1e-6).collect();
        assert!(others.iter().all(|&a| (a - others[0]).abs() < 1e-9 && a < big), "h={} {:?}", h, d);
        // K is the condition number of P R^-1; compare with the singular values of that
        // matrix from nalgebra's SVD where it is accurate (h not tiny)
        if h >= 1e-3 {
            let pm = Matrix3::from_columns(&[
                Vector3::new(-2.0, 0.0, 0.0),
                Vector3::new(-1.0, 1.0, -2.0 * h),
                Vector3::new(-1.0, -1.0, -2.0 * h),
            ]);
            let s = (pm * regular_edges_inverse()).singular_values();
            let kref = s.max() / s.min();
            let k = aspect_ratio_distortion(&p, &regular_edges_inverse());
            assert!((k - kref).abs() < 1e-12 * kref, "h={} K {} vs {}", h, k, kref);
        }
    }
}

#[test]
fn k_of_a_tet_with_known_singular_values_is_exact_even_for_slivers() {
    let mut rng = Rng(7);
    for &s3 in &[0.5, 0.2, 1e-4, 1e-8, 1e-12] {
        let (u, v) = (random_rotation(&mut rng), random_rotation(&mut rng));
        let a = u * Matrix3::from_diagonal(&Vector3::new(1.0, 0.5, s3)) * v.transpose();
        let p = tet_from_edges(&(a * regular_edges()));
        let k = aspect_ratio_distortion(&p, &regular_edges_inverse());
        let exact = 1.0 / s3;
        // storing A in f64 already moves sigma_3 by ~1e-16 ||A||, so the attainable
        // relative accuracy is ~1e-15 / s3
        let tol = 1e-12f64.max(1e-15 / s3);
        assert!((k - exact).abs() < tol * exact, "s3={} K={} exact={}", s3, k, exact);
    }
}

#[test]
fn degenerate_tets_have_infinite_k_not_nan() {
    let r = regular_edges_inverse();
    let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    let repeated = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let point = [[2.0, 2.0, 2.0]; 4];
    for p in [flat, repeated, point] {
        let q = tet_quality(&p, &r);
        assert!(q.k.is_infinite() && q.k > 0.0, "K = {}", q.k);
        assert!(q.inverted());
        assert!(!q.dihedral_min.is_nan() && !q.dihedral_max.is_nan());
    }
}

#[test]
fn similarity_transforms_keep_k_and_dihedrals() {
    let mut rng = Rng(11);
    let r = regular_edges_inverse();
    for _ in 0..500 {
        let p: [Point; 4] = std::array::from_fn(|_| [rng.uniform(), rng.uniform(), rng.uniform()]);
        let q0 = tet_quality(&p, &r);
        if !(q0.k < 1e6) {
            continue;
        }
        let rot = random_rotation(&mut rng);
        let scale = 10f64.powf(rng.range(-3.0, 3.0));
        let shift = Vector3::new(rng.range(-100.0, 100.0), rng.range(-100.0, 100.0), rng.range(-100.0, 100.0));
        let moved = p.map(|x| {
            let y = rot * Vector3::new(x[0], x[1], x[2]) * scale + shift;
            [y[0], y[1], y[2]]
        });
        let q1 = tet_quality(&moved, &r);
        assert!((q1.k - q0.k).abs() < 1e-7 * q0.k, "K {} vs {}", q1.k, q0.k);
        assert!((q1.dihedral_min - q0.dihedral_min).abs() < 1e-6);
        assert!((q1.dihedral_max - q0.dihedral_max).abs() < 1e-6);
        assert_eq!(q1.volume > 0.0, q0.volume > 0.0);
    }
}

/// The extreme dihedral angles of tets with K <= 5, from an independent pattern search
/// (tests/data/dihedral_extremes.py): 16.0989 and 148.4137 degrees. The paper's
/// Table 1 quotes them rounded, as [16.1, 148.4].
const K5_DIHEDRAL_MIN: f64 = 16.098933951056782;
const K5_DIHEDRAL_MAX: f64 = 148.4136619034721;

#[test]
fn k_at_most_5_implies_dihedrals_within_16_1_and_148_4_degrees() {
    let mut rng = Rng(2013);
    let (mut lo, mut hi) = (180.0f64, 0.0f64);
    for i in 0..200_000 {
        // singular values with s1 / s3 <= 5, biased towards the extremes of the bound
        let s1 = 1.0;
        let s3 = if i % 4 == 0 { 0.2 } else { rng.range(0.2, 1.0) };
        let s2 = match i % 3 {
            0 => s1,
            1 => s3,
            _ => rng.range(s3, s1),
        };
        let (u, v) = (random_rotation(&mut rng), random_rotation(&mut rng));
        let a = u * Matrix3::from_diagonal(&Vector3::new(s1, s2, s3)) * v.transpose();
        let p = tet_from_edges(&(a * regular_edges()));
        let k = aspect_ratio_distortion(&p, &regular_edges_inverse());
        assert!((k - 1.0 / s3).abs() <= 1e-12 / s3, "constructed K {} vs {}", k, 1.0 / s3);
        for d in dihedral_angles(&p) {
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    assert!(lo >= K5_DIHEDRAL_MIN - 1e-9 && hi <= K5_DIHEDRAL_MAX + 1e-9, "dihedral range [{}, {}]", lo, hi);
    // the paper's rounded [16.1, 148.4] holds to within 0.0011 and 0.014 degrees
    assert!(lo > 16.1 - 0.0011 && hi < 148.4 + 0.014);
    // the bound is nearly tight: the sampled extremes come close to it
    assert!(lo < 16.2 && hi > 148.0, "sampled range [{}, {}] suspiciously narrow", lo, hi);
}
