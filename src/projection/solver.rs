//! The QP solver behind one small interface: min 1/2 x^T P x + q^T x  s.t.  A x <= b
//! (the last rows optionally equalities), solved by
//! the normal-equations interior-point method of [`super::ipm`], with clarabel's
//! interior-point method (faer sparse factorisation) as the fallback where it fails and
//! for QPs with equality rows (a sliding boundary).
//!
//! Settings that matter here (measured): tolerances near 1e-12 (the default 1e-8 leaves
//! Dist stuck, 1e-14 stalls), banner off, one solver thread so the result is the same
//! bit for bit whatever the thread count of the rest of tetbound.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT};
use std::time::Instant;

/// Solver knobs exposed to the projection loop.
#[derive(Clone, Debug)]
pub struct QpSettings {
    /// Gap and feasibility tolerance.
    pub tolerance: f64,
    /// The normal-equations method's bound on the complementarity mu (clarabel uses
    /// `tolerance` for its gap). A row active with a tiny multiplier z keeps a slack of
    /// about mu / z, and over the QPs of Algorithm 1 such slacks add up to a drift: with
    /// mu below 1e-12 only, Dist crept down linearly (1.5e-5, 9.2e-6, 6.8e-6, ...) on the
    /// TetGen hand, where clarabel's run converges quadratically, and screening changed
    /// the result by 1e-4 instead of 1e-6. The local finish, which needs any certified
    /// map, sets it to `tolerance`.
    pub gap_tolerance: f64,
    /// Interior-point iteration limit.
    pub max_iterations: u32,
    /// Which interior-point method solves the QP.
    pub method: QpMethod,
}

/// The interior-point method behind `solve`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpMethod {
    /// clarabel on the KKT system.
    Clarabel,
    /// The normal-equations method of [`super::ipm`] for QPs with inequality rows only,
    /// with clarabel as the fallback where it fails or there are equality rows (the
    /// default: P is positive definite, as pinned and gauge vertices are eliminated).
    NormalEquations,
}

impl Default for QpSettings {
    fn default() -> Self {
        QpSettings { tolerance: 1e-12, gap_tolerance: 1e-20, max_iterations: 200, method: QpMethod::NormalEquations }
    }
}

/// How the solve ended, as far as the projection loop cares.
#[derive(Clone, Debug, PartialEq)]
pub enum QpStatus {
    /// Solved to tolerance (clarabel's Solved).
    Solved,
    /// Solved to clarabel's reduced tolerances (AlmostSolved).
    AlmostSolved,
    /// The constraints cannot all hold.
    Infeasible,
    /// Anything else (iteration limit, numerical trouble): the iterate is not usable.
    Failed(String),
}

impl QpStatus {
    /// True when the solution may become the next map.
    pub fn usable(&self) -> bool {
        matches!(self, QpStatus::Solved | QpStatus::AlmostSolved)
    }
}

/// The solver's answer.
#[derive(Clone, Debug)]
pub struct QpSolution {
    pub x: Vec<f64>,
    pub status: QpStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of setup (symbolic + first numeric factorisation) and solve, seconds.
    pub seconds: f64,
}

/// Solves min 1/2 x^T P x + q^T x subject to A x <= b, with the last `equalities` rows
/// of A x = b instead (P upper triangular CSC; q empty for zero).
pub fn solve(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    equalities: usize,
    s: &QpSettings,
) -> QpSolution {
    let mut spent = 0.0;
    if s.method == QpMethod::NormalEquations && equalities == 0 {
        let sol = super::ipm::solve(p, q, a, b, s.tolerance, s.gap_tolerance, s.max_iterations);
        if sol.status.usable() {
            return sol;
        }
        spent = sol.seconds;
    }
    // the time of a failed first attempt counts, so the phase timings stay whole
    let mut sol = clarabel_solve(p, q, a, b, equalities, s);
    sol.seconds += spent;
    sol
}

/// `solve` by clarabel.
fn clarabel_solve(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    equalities: usize,
    s: &QpSettings,
) -> QpSolution {
    let start = Instant::now();
    let n = p.n;
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .direct_solve_method("faer".to_string())
        .max_threads(1)
        .presolve_enable(false)
        .max_iter(s.max_iterations)
        .tol_gap_abs(s.tolerance)
        .tol_gap_rel(s.tolerance)
        .tol_feas(s.tolerance)
        .tol_ktratio(s.tolerance.max(1e-10))
        .build();
    let settings = match settings {
        Ok(x) => x,
        Err(e) => return failed(n, format!("solver settings rejected: {}", e), start),
    };
    let zeros;
    let q = if q.is_empty() {
        zeros = vec![0.0; n];
        &zeros[..]
    } else {
        q
    };
    let inequalities = b.len().saturating_sub(equalities);
    let mut cones = Vec::with_capacity(2);
    if inequalities > 0 {
        cones.push(NonnegativeConeT(inequalities));
    }
    if equalities > 0 {
        cones.push(ZeroConeT(equalities));
    }
    let mut solver = match DefaultSolver::new(p, q, a, b, &cones, settings) {
        Ok(x) => x,
        Err(e) => return failed(n, format!("solver setup failed: {:?}", e), start),
    };
    solver.solve();
    let status = match solver.solution.status {
        SolverStatus::Solved => QpStatus::Solved,
        SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => QpStatus::Infeasible,
        other => QpStatus::Failed(format!("{:?}", other)),
    };
    QpSolution {
        x: solver.solution.x.clone(),
        status,
        iterations: solver.solution.iterations,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// A failed solution carrying `why`.
fn failed(n: usize, why: String, start: Instant) -> QpSolution {
    QpSolution { x: vec![0.0; n], status: QpStatus::Failed(why), iterations: 0, seconds: start.elapsed().as_secs_f64() }
}
