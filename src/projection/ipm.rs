//! A small primal-dual interior-point method for the QPs of Algorithm 1 and of the
//! fast method's local finish: min 1/2 x^T P x + q^T x  s.t.  A x <= b, with P positive
//! definite (pinned and gauge vertices are eliminated from the unknowns).
//!
//! Why not clarabel alone: clarabel factors the quasi-definite KKT matrix, and on these
//! 3D problems its faer backend picks the simplicial LDL, which was 29% of all CPU time
//! of the 83K-tet Table-2 run. Here each Newton system is reduced to the normal
//! equations (P + A^T W A) dx = r, W = diag(z / s): positive definite, with the sparsity
//! of the mesh's vertex graph (3 unknowns per vertex), one symbolic analysis per QP and
//! faer's supernodal Cholesky at every iteration. Mehrotra's predictor-corrector chooses
//! the centring. The reduction squares the conditioning near the end: where rounding
//! stops the residual from shrinking (the dual residual grows as W spans more orders of
//! magnitude), the best iterate is polished by its active set (the equality-constrained
//! minimiser, by the method of multipliers, which makes complementarity exact). If the
//! polish fails, the best iterate is returned as AlmostSolved if its relative residual
//! is below 1e-9, and as failed otherwise, for clarabel to take over (`solver::solve`).

use clarabel::algebra::CscMatrix;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};
use std::time::Instant;

use super::solver::{QpSolution, QpStatus};

/// The matrix P + A^T W A: its lower-triangle pattern (CSC) and, for every entry of P
/// and every pair of entries in a row of A, where it adds into the values.
struct Normal {
    colptr: Vec<usize>,
    rowind: Vec<usize>,
    /// Per entry of P (in P's CSC order), its value slot.
    p_slot: Vec<usize>,
    /// Per row of A: its entries (column, value) and the slots of their pairs (k <= l).
    rows: Vec<Vec<(usize, f64)>>,
    pair_slot: Vec<Vec<usize>>,
    /// The value slots of the diagonal.
    diagonal: Vec<usize>,
}

impl Normal {
    /// The pattern of P + A^T A (P upper triangular CSC, A m x n CSC).
    fn new(p: &CscMatrix<f64>, a: &CscMatrix<f64>) -> Normal {
        let n = p.n;
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); a.m];
        for c in 0..a.n {
            for k in a.colptr[c]..a.colptr[c + 1] {
                rows[a.rowval[k]].push((c, a.nzval[k]));
            }
        }
        // lower-triangle entries (row >= column), as (column, row); the whole diagonal is in
        // the pattern even where P and A leave it empty (an unknown no tet uses), so that
        // such a matrix fails to factor instead of missing a slot
        let mut entries: Vec<(usize, usize)> = (0..n).map(|c| (c, c)).collect();
        for c in 0..p.n {
            for k in p.colptr[c]..p.colptr[c + 1] {
                let r = p.rowval[k];
                entries.push((r.min(c), r.max(c)));
            }
        }
        for row in &rows {
            for (k, &(ck, _)) in row.iter().enumerate() {
                for &(cl, _) in &row[k..] {
                    entries.push((ck.min(cl), ck.max(cl)));
                }
            }
        }
        entries.sort_unstable();
        entries.dedup();
        let mut colptr = vec![0usize; n + 1];
        for &(c, _) in &entries {
            colptr[c + 1] += 1;
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        let rowind: Vec<usize> = entries.iter().map(|&(_, r)| r).collect();
        let slot = |c: usize, r: usize| {
            colptr[c] + rowind[colptr[c]..colptr[c + 1]].binary_search(&r).expect("entry in the pattern")
        };
        let mut p_slot = Vec::with_capacity(p.nzval.len());
        for c in 0..p.n {
            for k in p.colptr[c]..p.colptr[c + 1] {
                let r = p.rowval[k];
                p_slot.push(slot(r.min(c), r.max(c)));
            }
        }
        let pair_slot = rows
            .iter()
            .map(|row| {
                let mut s = Vec::with_capacity(row.len() * (row.len() + 1) / 2);
                for (k, &(ck, _)) in row.iter().enumerate() {
                    for &(cl, _) in &row[k..] {
                        s.push(slot(ck.min(cl), ck.max(cl)));
                    }
                }
                s
            })
            .collect();
        let diagonal = (0..n).map(|c| slot(c, c)).collect();
        Normal { colptr, rowind, p_slot, rows, pair_slot, diagonal }
    }

    /// The values of P + A^T diag(w) A in the pattern's order.
    fn values(&self, p: &CscMatrix<f64>, w: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.rowind.len()];
        for (&s, &x) in self.p_slot.iter().zip(&p.nzval) {
            v[s] += x;
        }
        for ((row, slots), &wi) in self.rows.iter().zip(&self.pair_slot).zip(w) {
            let mut s = slots.iter();
            for (k, &(_, vk)) in row.iter().enumerate() {
                for &(_, vl) in &row[k..] {
                    v[*s.next().expect("one slot per pair")] += wi * vk * vl;
                }
            }
        }
        v
    }
}

/// A x.
fn a_times(a: &CscMatrix<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.m];
    for (c, &xc) in x.iter().enumerate().take(a.n) {
        for k in a.colptr[c]..a.colptr[c + 1] {
            y[a.rowval[k]] += a.nzval[k] * xc;
        }
    }
    y
}

/// A^T y.
fn at_times(a: &CscMatrix<f64>, y: &[f64]) -> Vec<f64> {
    (0..a.n).map(|c| (a.colptr[c]..a.colptr[c + 1]).map(|k| a.nzval[k] * y[a.rowval[k]]).sum()).collect()
}

/// P x with P given by its upper triangle.
fn p_times(p: &CscMatrix<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; p.n];
    for c in 0..p.n {
        for k in p.colptr[c]..p.colptr[c + 1] {
            let r = p.rowval[k];
            y[r] += p.nzval[k] * x[c];
            if r != c {
                y[c] += p.nzval[k] * x[r];
            }
        }
    }
    y
}

/// The largest absolute entry of v (0 for none).
fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The largest step in (0, 1] keeping v + step dv positive, times 0.99 when it binds.
fn step_to_boundary(v: &[f64], dv: &[f64]) -> f64 {
    let mut alpha: f64 = 1.0;
    for (&x, &d) in v.iter().zip(dv) {
        if d < 0.0 {
            alpha = alpha.min(-0.99 * x / d);
        }
    }
    alpha
}

/// The QP min 1/2 x^T P x + q^T x s.t. A x <= b, with the scales its residuals are
/// measured against.
struct Qp<'a> {
    p: &'a CscMatrix<f64>,
    q: Vec<f64>,
    a: &'a CscMatrix<f64>,
    b: &'a [f64],
    b_scale: f64,
    q_scale: f64,
}

/// A primal-dual point: x, the slacks s of A x + s = b and the multipliers z (s, z > 0).
#[derive(Clone)]
struct Point {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
}

/// How far a point is from optimal: the dual residual r_d = P x + q + A^T z, the primal
/// residual r_p = A x + s - b, the complementarity mu = s^T z / m, and one relative
/// figure that reaches `tolerance` when all three are small enough.
struct Residuals {
    r_d: Vec<f64>,
    r_p: Vec<f64>,
    mu: f64,
    residual: f64,
}

impl<'a> Qp<'a> {
    fn new(p: &'a CscMatrix<f64>, q: &[f64], a: &'a CscMatrix<f64>, b: &'a [f64]) -> Qp<'a> {
        let q: Vec<f64> = if q.is_empty() { vec![0.0; p.n] } else { q.to_vec() };
        let (b_scale, q_scale) = (1.0 + norm_inf(b), 1.0 + norm_inf(&q));
        Qp { p, q, a, b, b_scale, q_scale }
    }

    /// The starting point: x = 0, s = max(b, 1), z = 1.
    fn start(&self) -> Point {
        Point { x: vec![0.0; self.p.n], s: self.b.iter().map(|&bi| bi.max(1.0)).collect(), z: vec![1.0; self.b.len()] }
    }

    /// The residuals at `pt`; mu counts against `gap`, the others against `tolerance`.
    fn residuals(&self, pt: &Point, tolerance: f64, gap: f64) -> Residuals {
        let (n, m) = (self.p.n, self.b.len());
        let px = p_times(self.p, &pt.x);
        let atz = at_times(self.a, &pt.z);
        let r_d: Vec<f64> = (0..n).map(|i| px[i] + self.q[i] + atz[i]).collect();
        let ax = a_times(self.a, &pt.x);
        let r_p: Vec<f64> = (0..m).map(|i| ax[i] + pt.s[i] - self.b[i]).collect();
        let mu = pt.s.iter().zip(&pt.z).map(|(a, b)| a * b).sum::<f64>() / m.max(1) as f64;
        let d_scale = self.q_scale.max(1.0 + norm_inf(&px)).max(1.0 + norm_inf(&atz));
        let residual = (norm_inf(&r_p) / self.b_scale).max(norm_inf(&r_d) / d_scale).max(mu * tolerance / gap);
        Residuals { r_d, r_p, mu, residual }
    }
}

/// The Newton systems' matrix P + A^T W A (W = diag(z / s)): its pattern and symbolic
/// Cholesky, analysed once per QP, and the numeric factor at the current point.
struct NewtonMatrix {
    normal: Normal,
    pattern: SymbolicSparseColMat<usize>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    scratch: MemBuffer,
    w: Vec<f64>,
}

impl NewtonMatrix {
    /// The symbolic analysis (AMD ordering, supernodal) of P + A^T A's pattern.
    fn analyse(p: &CscMatrix<f64>, a: &CscMatrix<f64>) -> Result<NewtonMatrix, String> {
        let n = p.n;
        let normal = Normal::new(p, a);
        let pattern = SymbolicSparseColMat::new_checked(n, n, normal.colptr.clone(), None, normal.rowind.clone());
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, SymmetricOrdering::Amd, params)
            .map_err(|e| format!("symbolic analysis failed: {:?}", e))?;
        let factor = vec![0.0; symbolic.len_val()];
        let scratch = MemBuffer::new(faer::dyn_stack::StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]));
        Ok(NewtonMatrix { normal, pattern, symbolic, factor, scratch, w: Vec::new() })
    }

    /// Factors P + A^T diag(w) A. Near the end of the interior-point method W spans many
    /// orders of magnitude and rounding can cost the matrix its definiteness: then the
    /// diagonal is shifted by a growing fraction of its largest entry (an inexact Newton
    /// step) and the factorisation tried again. False if every try fails.
    fn factor(&mut self, p: &CscMatrix<f64>, w: Vec<f64>) -> bool {
        self.w = w;
        let mut values = self.normal.values(p, &self.w);
        let largest = self.normal.diagonal.iter().map(|&d| values[d]).fold(0.0, f64::max);
        for shift in [0.0, 1e-14, 1e-12, 1e-10] {
            for &d in &self.normal.diagonal {
                values[d] += shift * largest;
            }
            let matrix = SparseColMatRef::new(self.pattern.as_ref(), &values);
            let stack = MemStack::new(&mut self.scratch);
            if self
                .symbolic
                .factorize_numeric_llt(
                    &mut self.factor,
                    matrix,
                    Side::Lower,
                    LltRegularization::default(),
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .is_ok()
            {
                return true;
            }
        }
        false
    }

    /// Overwrites `v` with the factored matrix's inverse times `v`.
    fn solve_in_place(&mut self, v: &mut [f64]) {
        let n = v.len();
        let stack = MemStack::new(&mut self.scratch);
        LltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(v, n, 1),
            Par::Seq,
            stack,
        );
    }

    /// The Newton direction (dx, ds, dz) at `pt` towards the complementarity target
    /// s o z = s o z - r_c, with the matrix factored at `pt`.
    fn direction(&mut self, qp: &Qp, pt: &Point, res: &Residuals, r_c: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (n, m) = (qp.p.n, qp.b.len());
        // W (r_p - Z^-1 r_c)
        let t: Vec<f64> = (0..m).map(|i| self.w[i] * (res.r_p[i] - r_c[i] / pt.z[i])).collect();
        let att = at_times(qp.a, &t);
        let mut dx: Vec<f64> = (0..n).map(|i| -res.r_d[i] - att[i]).collect();
        self.solve_in_place(&mut dx);
        let adx = a_times(qp.a, &dx);
        let dz: Vec<f64> = (0..m).map(|i| self.w[i] * (adx[i] + res.r_p[i] - r_c[i] / pt.z[i])).collect();
        let ds: Vec<f64> = (0..m).map(|i| -(r_c[i] + pt.s[i] * dz[i]) / pt.z[i]).collect();
        (dx, ds, dz)
    }
}

/// One step of Mehrotra's predictor-corrector from `pt`, with the Newton matrix factored
/// there: the affine-scaling direction predicts how far mu can fall, which sets the
/// centring; the corrector adds the predictor's second-order term.
fn mehrotra_step(qp: &Qp, pt: &mut Point, res: &Residuals, newton: &mut NewtonMatrix) {
    let m = qp.b.len();
    let (s, z) = (&pt.s, &pt.z);
    let r_aff: Vec<f64> = (0..m).map(|i| s[i] * z[i]).collect();
    let (_, ds_a, dz_a) = newton.direction(qp, pt, res, &r_aff);
    let alpha_a = step_to_boundary(s, &ds_a).min(step_to_boundary(z, &dz_a));
    let mu_a = (0..m).map(|i| (s[i] + alpha_a * ds_a[i]) * (z[i] + alpha_a * dz_a[i])).sum::<f64>() / m.max(1) as f64;
    let sigma = (mu_a / res.mu).powi(3).min(1.0);
    let r_c: Vec<f64> = (0..m).map(|i| s[i] * z[i] + ds_a[i] * dz_a[i] - sigma * res.mu).collect();
    let (dx, ds, dz) = newton.direction(qp, pt, res, &r_c);
    let alpha = step_to_boundary(&pt.s, &ds).min(step_to_boundary(&pt.z, &dz));
    for (x, d) in pt.x.iter_mut().zip(&dx) {
        *x += alpha * d;
    }
    for i in 0..m {
        pt.s[i] += alpha * ds[i];
        pt.z[i] += alpha * dz[i];
    }
}

/// Rounds of the method of multipliers in `polish`, per guess of the active set.
const POLISH_ROUNDS: u32 = 10;

/// Guesses of the active set in `polish`.
const ACTIVE_GUESSES: u32 = 4;

/// The penalty on an active row in `polish`, relative to P's largest diagonal entry
/// (per unit squared row norm).
const PENALTY: f64 = 1e4;

/// Polishes a stalled interior-point point by its active set: the minimiser with the
/// active rows held as equalities, by the method of multipliers (P + A^T R A, R a large
/// penalty on the active rows, factored once per guess), started from the point's
/// multipliers. Where the interior-point method can only approach complementarity (a
/// slack of about mu / z stays on rows with tiny z), this makes it exact. The first
/// guess is the rows whose multiplier exceeds their slack; rows the result violates join
/// it and rows whose multiplier turns negative leave it. None unless a result passes the
/// residual test with every row satisfied and every multiplier non-negative.
fn polish(qp: &Qp, pt: &Point, newton: &mut NewtonMatrix, tolerance: f64) -> Option<Vec<f64>> {
    let (n, m) = (qp.p.n, qp.b.len());
    let p_diag = (0..n)
        .map(|c| {
            (qp.p.colptr[c]..qp.p.colptr[c + 1]).filter(|&k| qp.p.rowval[k] == c).map(|k| qp.p.nzval[k]).sum::<f64>()
        })
        .fold(0.0, f64::max);
    let penalty: Vec<f64> = newton
        .normal
        .rows
        .iter()
        .map(|row| {
            let norm2: f64 = row.iter().map(|&(_, v)| v * v).sum();
            if norm2 > 0.0 {
                PENALTY * p_diag / norm2
            } else {
                0.0
            }
        })
        .collect();
    let mut active: Vec<bool> = (0..m).map(|i| pt.z[i] > pt.s[i]).collect();
    let mut y: Vec<f64> = (0..m).map(|i| if active[i] { pt.z[i] } else { 0.0 }).collect();
    for _ in 0..ACTIVE_GUESSES {
        let r = (0..m).map(|i| if active[i] { penalty[i] } else { 0.0 }).collect();
        let (polished, residual) = multiplier_rounds(qp, &active, r, &mut y, newton, tolerance)?;
        let feasible = polished.s.iter().all(|&si| si >= -tolerance * qp.b_scale) && y.iter().all(|&yi| yi >= 0.0);
        if feasible && residual <= tolerance {
            return Some(polished.x);
        }
        let mut changed = false;
        for i in 0..m {
            let flip = if active[i] { y[i] < 0.0 } else { polished.s[i] < -tolerance * qp.b_scale };
            if flip {
                active[i] = !active[i];
                y[i] = 0.0;
                changed = true;
            }
        }
        if !changed {
            return None;
        }
    }
    None
}

/// The method of multipliers for the QP with the `active` rows as equalities (penalty
/// `r`, zero on the other rows), from and into the multipliers `y`: the last iterate as a
/// point with the active rows tight (s = 0) and the others at their own slack with no
/// multiplier, and its residual. None if the penalised matrix does not factor.
fn multiplier_rounds(
    qp: &Qp,
    active: &[bool],
    r: Vec<f64>,
    y: &mut [f64],
    newton: &mut NewtonMatrix,
    tolerance: f64,
) -> Option<(Point, f64)> {
    let (n, m) = (qp.p.n, qp.b.len());
    if !newton.factor(qp.p, r.clone()) {
        return None;
    }
    let mut last = (Point { x: vec![0.0; n], s: vec![0.0; m], z: vec![0.0; m] }, f64::INFINITY);
    for _ in 0..POLISH_ROUNDS {
        // the minimiser of the augmented Lagrangian: (P + A^T R A) x = -q - A^T (y - R b)
        let t: Vec<f64> = (0..m).map(|i| y[i] - r[i] * qp.b[i]).collect();
        let att = at_times(qp.a, &t);
        let rhs: Vec<f64> = (0..n).map(|i| -qp.q[i] - att[i]).collect();
        let x = refined_solve(qp, &r, newton, &rhs);
        let ax = a_times(qp.a, &x);
        for i in 0..m {
            y[i] += r[i] * (ax[i] - qp.b[i]);
        }
        let pt = Point { x, s: (0..m).map(|i| if active[i] { 0.0 } else { qp.b[i] - ax[i] }).collect(), z: y.to_vec() };
        let residual = qp.residuals(&pt, tolerance, tolerance).residual;
        last = (pt, residual);
        if residual <= tolerance {
            break;
        }
    }
    Some(last)
}

/// (P + A^T R A)^-1 rhs by the factor in `newton`, with one step of iterative refinement
/// against the matrix applied from P and A directly.
fn refined_solve(qp: &Qp, r: &[f64], newton: &mut NewtonMatrix, rhs: &[f64]) -> Vec<f64> {
    let mut x = rhs.to_vec();
    newton.solve_in_place(&mut x);
    let ax = a_times(qp.a, &x);
    let rax: Vec<f64> = ax.iter().zip(r).map(|(a, r)| a * r).collect();
    let (px, atrax) = (p_times(qp.p, &x), at_times(qp.a, &rax));
    let mut d: Vec<f64> = (0..x.len()).map(|i| rhs[i] - px[i] - atrax[i]).collect();
    newton.solve_in_place(&mut d);
    x.iter().zip(&d).map(|(x, d)| x + d).collect()
}

/// Iterations without a smaller residual after which the method stops.
const STALL: u32 = 4;

/// A stalled run whose best residual is below this counts as AlmostSolved (clarabel's
/// reduced tolerances are looser still: 5e-5 on the gap).
const ALMOST: f64 = 1e-9;

/// Solves min 1/2 x^T P x + q^T x subject to A x <= b (P upper triangular CSC, positive
/// definite; q empty for zero): relative feasibility residuals below `tolerance` and the
/// complementarity mu below `gap`, in at most `max_iterations` Newton steps. A run that
/// stalls first is polished by its active set (exact complementarity, `polish`) and is
/// then Solved if the polished point passes the same residual test.
pub fn solve(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    tolerance: f64,
    gap: f64,
    max_iterations: u32,
) -> QpSolution {
    let start = Instant::now();
    let done = |x: Vec<f64>, status: QpStatus, iterations: u32| QpSolution {
        x,
        status,
        iterations,
        seconds: start.elapsed().as_secs_f64(),
    };
    let fail = |why: String, iterations: u32| done(vec![0.0; p.n], QpStatus::Failed(why), iterations);
    let qp = Qp::new(p, q, a, b);
    let mut newton = match NewtonMatrix::analyse(p, a) {
        Ok(newton) => newton,
        Err(why) => return fail(why, 0),
    };
    let mut pt = qp.start();
    let mut best = (f64::INFINITY, 0, pt.clone());
    for it in 0..max_iterations {
        let res = qp.residuals(&pt, tolerance, gap);
        if res.residual <= tolerance {
            return done(pt.x, QpStatus::Solved, it);
        }
        if res.residual < best.0 {
            best = (res.residual, it, pt.clone());
        } else if it >= best.1 + STALL {
            // the normal equations have lost the accuracy to go further
            if let Some(x) = polish(&qp, &best.2, &mut newton, tolerance) {
                return done(x, QpStatus::Solved, it);
            }
            let status = if best.0 <= ALMOST {
                QpStatus::AlmostSolved
            } else {
                QpStatus::Failed(format!("stalled at residual {:.1e}", best.0))
            };
            return done(best.2.x, status, it);
        }
        if !newton.factor(p, pt.s.iter().zip(&pt.z).map(|(s, z)| z / s).collect()) {
            return fail("the normal equations are not positive definite".into(), it);
        }
        mehrotra_step(&qp, &mut pt, &res, &mut newton);
        if !pt.x.iter().all(|v| v.is_finite()) {
            return fail("the iterates are not finite".into(), it + 1);
        }
    }
    fail(format!("{} interior-point iterations without convergence", max_iterations), max_iterations)
}

#[cfg(test)]
#[path = "ipm_tests.rs"]
mod tests;
