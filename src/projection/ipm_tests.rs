//! Tests of `ipm`.

use super::solve;
use crate::linalg::test_util::Rng;
use crate::projection::solver::{self, QpMethod, QpSettings, QpStatus};
use clarabel::algebra::CscMatrix;

/// Column-compressed form of a dense matrix (only the upper triangle when `upper`).
fn csc(dense: &[Vec<f64>], upper: bool) -> CscMatrix<f64> {
    let (m, n) = (dense.len(), dense[0].len());
    let (mut colptr, mut rowval, mut nzval) = (vec![0], vec![], vec![]);
    for c in 0..n {
        for (r, row) in dense.iter().enumerate() {
            if row[c] != 0.0 && (!upper || r <= c) {
                rowval.push(r);
                nzval.push(row[c]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

/// A QP like the finish's: P = M^T M + I with M sparse, A with 4 entries per row, b
/// such that a random point satisfies every row with slack and the unconstrained
/// minimiser violates some rows (so some are active at the solution).
/// Dense P, q, A, b.
type DenseQp = (Vec<Vec<f64>>, Vec<f64>, Vec<Vec<f64>>, Vec<f64>);

fn random_qp(rng: &mut Rng, n: usize, m: usize) -> DenseQp {
    let mut mm = vec![vec![0.0; n]; n];
    for (i, row) in mm.iter_mut().enumerate() {
        row[i] = rng.range(0.5, 2.0);
        row[(i + 1) % n] = rng.range(-1.0, 1.0);
    }
    let p: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n).map(|j| (0..n).map(|k| mm[k][i] * mm[k][j]).sum::<f64>() + if i == j { 1.0 } else { 0.0 }).collect()
        })
        .collect();
    let q: Vec<f64> = (0..n).map(|_| rng.range(-5.0, 5.0)).collect();
    let x0: Vec<f64> = (0..n).map(|_| rng.range(-0.1, 0.1)).collect();
    let mut a = vec![vec![0.0; n]; m];
    for row in a.iter_mut() {
        for _ in 0..4 {
            row[(rng.uniform() * n as f64) as usize] = rng.range(-1.0, 1.0);
        }
    }
    let b: Vec<f64> =
        a.iter().map(|row| row.iter().zip(&x0).map(|(a, x)| a * x).sum::<f64>() + rng.range(0.01, 0.5)).collect();
    (p, q, a, b)
}

fn objective(p: &[Vec<f64>], q: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    (0..n).map(|i| 0.5 * x[i] * (0..n).map(|j| p[i][j] * x[j]).sum::<f64>() + q[i] * x[i]).sum()
}

/// Against clarabel (an independent solver) on random QPs: the same minimiser and
/// objective, every row satisfied, and some rows active; and the method solves most of
/// them itself, without clarabel's fallback.
#[test]
fn agrees_with_clarabel_on_random_qps() {
    let mut rng = Rng::new(11);
    let mut own = 0;
    for _ in 0..20 {
        let (n, m) = (30, 60);
        let (p, q, a, b) = random_qp(&mut rng, n, m);
        let (pc, ac) = (csc(&p, true), csc(&a, false));
        own += solve(&pc, &q, &ac, &b, 1e-12, 1e-20, 200).status.usable() as usize;
        let ours =
            solver::solve(&pc, &q, &ac, &b, 0, &QpSettings { method: QpMethod::NormalEquations, ..Default::default() });
        assert!(ours.status.usable(), "{:?}", ours.status);
        let theirs =
            solver::solve(&pc, &q, &ac, &b, 0, &QpSettings { method: QpMethod::Clarabel, ..Default::default() });
        assert!(theirs.status.usable());
        let gap = ours.x.iter().zip(&theirs.x).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-5, "minimisers differ by {:e}", gap);
        let (fo, ft) = (objective(&p, &q, &ours.x), objective(&p, &q, &theirs.x));
        assert!((fo - ft).abs() <= 1e-9 * (1.0 + ft.abs()), "objectives {} vs {}", fo, ft);
        let rows: Vec<f64> =
            a.iter().zip(&b).map(|(row, bi)| row.iter().zip(&ours.x).map(|(a, x)| a * x).sum::<f64>() - bi).collect();
        assert!(
            rows.iter().all(|&r| r <= 1e-9),
            "a row is violated by {:e}",
            rows.iter().cloned().fold(f64::MIN, f64::max)
        );
        assert!(rows.iter().any(|&r| r > -1e-7), "no row is active: the test QP is too easy");
    }
    // 19 of 20 measured (16 before the polish): the others stall short of the gap
    // tolerance, their polish fails, and they fall back
    assert!(own >= 18, "only {} of 20 solved without the fallback", own);
}

/// The polish against the closed form of min 1/2 |x - c|^2 s.t. x <= 0, which is
/// min(c, 0), from a point that misjudges two rows as a stalled run can: one whose
/// bound binds (c > 0) looks inactive (z < s) and one that does not (c < 0) looks
/// active. The active set must be corrected, and the result exact.
#[test]
fn polish_finds_the_active_set_and_the_exact_minimiser() {
    let c: [f64; 6] = [1.5, -0.7, 0.3, -2.0, 0.9, -0.1];
    let n = c.len();
    let eye: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| (i == j) as u8 as f64).collect()).collect();
    let (p, a) = (csc(&eye, true), csc(&eye, false));
    let (q, b): (Vec<f64>, Vec<f64>) = (c.iter().map(|v| -v).collect(), vec![0.0; n]);
    let qp = super::Qp::new(&p, &q, &a, &b);
    let exact: Vec<f64> = c.iter().map(|&v| v.min(0.0)).collect();
    // near the optimum: slack -x, multiplier max(c, 0); rows 2 and 5 misjudged
    let mut pt = super::Point {
        x: exact.iter().map(|v| v - 1e-7).collect(),
        s: exact.iter().map(|v| 1e-7 - v).collect(),
        z: c.iter().map(|&v| v.max(1e-9)).collect(),
    };
    pt.s[2] = 1e-3;
    pt.z[2] = 1e-6;
    pt.z[5] = 1.0;
    let mut newton = super::NewtonMatrix::analyse(&p, &a).expect("analysed");
    let x = super::polish(&qp, &pt, &mut newton, 1e-12).expect("polished");
    let gap = x.iter().zip(&exact).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max);
    assert!(gap < 1e-12, "polished minimiser off by {:e}: {:?}", gap, x);
}

/// Rows that cannot all hold (x_0 <= -1 and -x_0 <= -1): not solved, so the caller
/// falls back to clarabel, which reports the infeasibility.
#[test]
fn infeasible_rows_are_not_reported_solved() {
    let p = csc(&[vec![1.0, 0.0], vec![0.0, 1.0]], true);
    let a = csc(&[vec![1.0, 0.0], vec![-1.0, 0.0]], false);
    let b = [-1.0, -1.0];
    assert!(!solve(&p, &[], &a, &b, 1e-12, 1e-20, 200).status.usable());
    let fallback =
        solver::solve(&p, &[], &a, &b, 0, &QpSettings { method: QpMethod::NormalEquations, ..Default::default() });
    assert_eq!(fallback.status, QpStatus::Infeasible);
}
