//! The projection loop: Algorithm 1 of Aigerman & Lipman (2013) with the single
//! constraint of Section 4.5, applied to mesh improvement as in Section 5.3.
//!
//! Each iteration: the signed SVD of every differential B_j^n = U_j S_j V_j^T; one convex
//! QP for the closest map in Dist subject to the linear rows on diag(U_j^T B_j(w) V_j)
//! (`qp`, `solver`); the new map's certificate (`certificate`). The loop ends when the
//! map is certified (every K(B_j) <= K, none inverted, measured independently) and
//! Dist(Psi^{n+1}, Psi^n) is negligible, or when it can tell it will not get there.
//!
//! Internally each QP aims at K' = K (1 - margin) so the certificate at K holds strictly.
//! The gauge (the objective is translation invariant) is fixed by eliminating one vertex
//! per connected component that has no pinned vertex; with a free boundary the result
//! is then translated so the vertex centroid stays where it was.

pub mod certificate;
pub mod ending;
pub mod fast;
pub mod ipm;
mod part;
pub mod qp;
pub mod reference;
pub mod solver;

pub use part::Part;

use clarabel::algebra::CscMatrix;
use nalgebra::{Matrix3, Matrix4x3};
use rayon::prelude::*;
use std::time::Instant;

use crate::linalg::bounded::Measure;
use crate::linalg::ssvd::ssvd_all;
use crate::mesh::Point;
use certificate::{certify_with, Certificate};
pub use ending::{Ending, Frozen, Last, StopReason};
use qp::{Constraints, Unknowns};
use reference::Reference;
use solver::{QpSettings, QpStatus};

/// Settings of one projection.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The bound K on every tet's distortion.
    pub k: f64,
    /// Relative margin: each QP aims at K (1 - margin).
    pub margin: f64,
    /// Stop once certified and Dist(Psi^{n+1}, Psi^n) is below this.
    pub dist_tolerance: f64,
    /// Give up after this many QPs.
    pub max_iterations: usize,
    /// Which inequalities each tet contributes.
    pub constraints: Constraints,
    /// QP solver settings.
    pub qp: QpSettings,
    /// Tets with K(B_j) below screen x K' get no row unless the solution violates it
    /// (0 = rows for every tet, as in the paper).
    pub screen: f64,
    /// The set projected onto: K(B_j) <= k (the default), or bounded isometric distortion
    /// (every sigma in [1/k, k], Section 4.4), which only the fast method supports (its
    /// local step is Theorem 1's recipe for either set; Algorithm 1's rows are for K).
    pub measure: Measure,
    /// Step control (`controlled_step`): when a QP's full step leaves more tets inverted,
    /// or a max K over the bound and higher, than the map it started from, the half or the
    /// quarter step is taken instead where it is better. Never with a sliding boundary,
    /// whose sets a partial step would leave. Algorithm 1 as printed takes every full step;
    /// on the paper's Table-2 map its max K then oscillates from QP to QP (benchmarks/
    /// results/tuning.md). The fast method's local finish turns it off.
    pub step_control: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            k: 5.0,
            margin: 0.005,
            dist_tolerance: 1e-4,
            max_iterations: 30,
            constraints: Constraints::Single,
            qp: QpSettings::default(),
            screen: 0.5,
            measure: Measure::Distortion,
            step_control: true,
        }
    }
}

/// One line of progress: what the loop measured after an iteration.
#[derive(Clone, Debug)]
pub struct Iteration {
    /// 1-based iteration number.
    pub n: usize,
    /// Dist(Psi^{n}, Psi^{n-1}) (volume-normalised).
    pub dist: f64,
    /// The certificate of Psi^n.
    pub certificate: Certificate,
    /// Seconds spent in the SSVD, the QP assembly and the solver, and in all.
    pub ssvd_seconds: f64,
    pub assembly_seconds: f64,
    pub solve_seconds: f64,
    pub seconds: f64,
    /// Solver status and interior-point iterations.
    pub qp_status: QpStatus,
    pub qp_iterations: u32,
    /// QP size: unknowns and constraint rows.
    pub qp_unknowns: usize,
    pub qp_rows: usize,
    /// Sliding boundary: how far the farthest sliding vertex of Psi^n lies outside its
    /// admissible set (beyond the deviation bound, off its plane or line); 0 otherwise.
    pub slide_excess: f64,
    /// The fraction of the QP's step that was taken: 1 (the full step), or 0.5 or 0.25
    /// under `Settings::step_control`. 1 for the fast method.
    pub step: f64,
}

/// The result of a projection.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub ending: Ending,
    /// The final map's vertex positions (certified when `ending` is Certified).
    pub vertices: Vec<Point>,
    /// The flip-free iterate with the smallest max K (or the last one), for users who
    /// ask for it explicitly when the bound was not reached.
    pub best: Vec<Point>,
    pub best_certificate: Certificate,
    /// Per-iteration measurements.
    pub history: Vec<Iteration>,
    /// Dist from the final map to the source map Psi^0.
    pub dist_to_source: f64,
}

/// The problem the loop works on: a connectivity, reference frames and which vertices
/// may move.
pub struct Problem<'a> {
    pub tets: &'a [[u32; 4]],
    pub reference: &'a Reference,
    /// Vertices that keep their positions bit for bit.
    pub pinned: &'a [bool],
    /// A sliding boundary: its vertices stay in their admissible sets.
    pub slide: Option<&'a crate::boundary::slide::Slide>,
}

/// Projects the map given by `source` vertex positions onto the K-bounded-distortion
/// maps (Algorithm 1), or with `settings.measure` Isometric onto the maps with every
/// sigma in [1/S, S] (Section 4.4: the cone D_K replaced by the cube). `progress` is
/// called after every iteration.
pub fn project(
    problem: &Problem,
    source: &[Point],
    settings: &Settings,
    mut progress: impl FnMut(&Iteration),
) -> Outcome {
    let grads: Vec<Matrix4x3<f64>> = problem.reference.r_inv.par_iter().map(qp::gradient_operator).collect();
    let unknowns = unknowns(problem);
    let scale = (problem.reference.weight.iter().sum::<f64>() / problem.tets.len().max(1) as f64).cbrt();
    let hessian = qp::hessian(problem.tets, &grads, &problem.reference.weight, &unknowns, scale);
    let free_gauge = free_gauge(problem);
    let aim = settings.measure.aimed(settings.k, 1.0 - settings.margin);
    let mut state =
        LoopState::new(source, certify_with(source, problem.tets, problem.reference, settings.k, settings.measure));
    for n in 1..=settings.max_iterations {
        let start = Instant::now();
        let b = differentials(&state.current, problem.tets, &grads);
        let svd = ssvd_all(&b);
        let ssvd_seconds = start.elapsed().as_secs_f64();
        let step =
            Step { problem, grads: &grads, svd: &svd, unknowns: &unknowns, hessian: &hessian, aim, scale, free_gauge };
        let (sol, next, rows, assembly_seconds) = step.solve(&state.current, settings);
        let mut report = Iteration {
            n,
            dist: f64::NAN,
            certificate: state.certificate,
            ssvd_seconds,
            assembly_seconds,
            solve_seconds: sol.seconds,
            seconds: 0.0,
            qp_status: sol.status.clone(),
            qp_iterations: sol.iterations,
            qp_unknowns: 3 * unknowns.count,
            qp_rows: rows,
            slide_excess: 0.0,
            step: 1.0,
        };
        if !sol.status.usable() {
            report.seconds = start.elapsed().as_secs_f64();
            progress(&report);
            state.history.push(report);
            let why = match sol.status {
                QpStatus::Infeasible => StopReason::Infeasible { iteration: n, k: settings.k },
                other => StopReason::SolverFailed { iteration: n, status: format!("{:?}", other) },
            };
            return state.finish(Ending::NotReached(why), problem, source, &grads);
        }
        let (next, certificate, step) = controlled_step(problem, &state, next, settings);
        report.dist = dist(&state.current, &next, problem.tets, &grads, &problem.reference.weight);
        report.certificate = certificate;
        report.step = step;
        report.slide_excess = slide_excess(problem, &next);
        report.seconds = start.elapsed().as_secs_f64();
        progress(&report);
        state.advance(next, report);
        if let Some(ending) = state.verdict(settings) {
            return state.finish(ending, problem, source, &grads);
        }
    }
    let last = state.certificate;
    let why = StopReason::OutOfIterations { iterations: settings.max_iterations, last: Last::from(&last) };
    let ending = if last.holds() { Ending::Certified } else { Ending::NotReached(why) };
    state.finish(ending, problem, source, &grads)
}

/// What one QP of Algorithm 1 needs besides the current map.
struct Step<'a> {
    problem: &'a Problem<'a>,
    grads: &'a [Matrix4x3<f64>],
    svd: &'a [crate::linalg::ssvd::Ssvd],
    unknowns: &'a Unknowns,
    hessian: &'a clarabel::algebra::CscMatrix<f64>,
    aim: f64,
    scale: f64,
    free_gauge: bool,
}

impl Step<'_> {
    /// Solves the QP from `current` with rows only for the screened tets, adding the rows
    /// of any other tet the solution violates and solving again (at most 4 rounds).
    /// Returns the solution, the map it gives, the row count and the assembly seconds.
    fn solve(&self, current: &[Point], settings: &Settings) -> (solver::QpSolution, Vec<Point>, usize, f64) {
        let tets = self.problem.tets;
        let cone = qp::Cone { bound: self.aim, measure: settings.measure, which: settings.constraints };
        let mut active = qp::screened_tets(tets, self.svd, self.unknowns, &cone, settings.screen);
        let mut assembly = 0.0;
        let mut solve_seconds = 0.0;
        let mut round = 0;
        loop {
            let t = Instant::now();
            let (a, rhs, _) = qp::constraints(tets, self.grads, self.svd, self.unknowns, &cone, self.scale, &active);
            let (a, rhs, equalities) = with_slide_rows(self.problem, a, rhs, current, self.unknowns, self.scale);
            assembly += t.elapsed().as_secs_f64();
            let mut sol = solver::solve(self.hessian, &[], &a, &rhs, equalities, &settings.qp);
            solve_seconds += sol.seconds;
            sol.seconds = solve_seconds;
            let next = apply(current, &sol.x, self.unknowns, self.scale, self.free_gauge);
            let missed = if sol.status.usable() && round < 3 {
                qp::violated(&next, tets, self.grads, self.svd, &active, &cone)
            } else {
                Vec::new()
            };
            if missed.is_empty() {
                return (sol, next, rhs.len(), assembly);
            }
            active.extend(missed);
            active.sort_unstable();
            round += 1;
        }
    }
}

/// The map an iteration ends with, from the QP's `full` step, its certificate and the
/// fraction of the step taken. With `Settings::step_control` (and no sliding boundary),
/// when the full step leaves more tets inverted than the current map, or a max K over the
/// bound and higher than the current one, the half and the quarter step are tried, and the
/// best of the three (fewest inverted, then lowest max K) is taken. Near convergence every
/// tet is within the bound after the full step, which is then always taken: the stopping
/// rule, Algorithm 1's fixed point and its quadratic convergence are unchanged.
fn controlled_step(
    problem: &Problem,
    state: &LoopState,
    full: Vec<Point>,
    settings: &Settings,
) -> (Vec<Point>, Certificate, f64) {
    let certify = |w: &[Point]| certify_with(w, problem.tets, problem.reference, settings.k, settings.measure);
    let c = certify(&full);
    let now = state.certificate;
    let worse = c.inverted > now.inverted || (c.max_k > settings.k && c.max_k > now.max_k);
    if !settings.step_control || problem.slide.is_some() || !worse {
        return (full, c, 1.0);
    }
    let mut best = (full.clone(), c, 1.0);
    for alpha in [0.5, 0.25] {
        let w: Vec<Point> = state
            .current
            .iter()
            .zip(&full)
            .map(|(a, b)| std::array::from_fn(|i| a[i] + alpha * (b[i] - a[i])))
            .collect();
        let c = certify(&w);
        if (c.inverted, c.max_k) < (best.1.inverted, best.1.max_k) {
            best = (w, c, alpha);
        }
    }
    best
}

/// What the loop carries from one iteration to the next.
struct LoopState {
    current: Vec<Point>,
    certificate: Certificate,
    best: Vec<Point>,
    best_certificate: Certificate,
    history: Vec<Iteration>,
    /// The source map's volume ratio, against which collapse is judged.
    source_volume: f64,
}

impl LoopState {
    fn new(source: &[Point], c: Certificate) -> LoopState {
        LoopState {
            current: source.to_vec(),
            certificate: c,
            best: source.to_vec(),
            best_certificate: c,
            history: Vec::new(),
            source_volume: c.volume_ratio.abs().max(f64::MIN_POSITIVE),
        }
    }

    /// Makes `next` the current map and remembers the best flip-free iterate.
    fn advance(&mut self, next: Vec<Point>, report: Iteration) {
        let c = report.certificate;
        let better = (c.inverted, c.max_k) < (self.best_certificate.inverted, self.best_certificate.max_k)
            || (c.inverted == self.best_certificate.inverted && c.max_k <= self.best_certificate.max_k);
        if better {
            self.best = next.clone();
            self.best_certificate = c;
        }
        self.current = next;
        self.certificate = c;
        self.history.push(report);
    }

    /// Success, a detected failure, or None to go on.
    fn verdict(&self, s: &Settings) -> Option<Ending> {
        let h = &self.history;
        let last = h.last()?;
        if last.certificate.holds() && last.dist < s.dist_tolerance {
            return Some(Ending::Certified);
        }
        let v = last.certificate.volume_ratio / self.source_volume;
        if !last.certificate.max_k.is_finite() || v < 0.01 {
            return Some(Ending::NotReached(StopReason::Collapsing {
                iteration: last.n,
                volume: v,
                max_k: last.certificate.max_k,
            }));
        }
        const PATIENCE: usize = 6;
        if h.len() >= PATIENCE {
            let recent = &h[h.len() - PATIENCE..];
            let flips_stay = recent.iter().all(|r| r.certificate.inverted > 0)
                && recent.last().map(|r| r.certificate.inverted) >= recent.first().map(|r| r.certificate.inverted);
            if flips_stay {
                return Some(Ending::NotReached(StopReason::FlipsPersist {
                    inverted: last.certificate.inverted,
                    iterations: last.n,
                }));
            }
            // stalled: Dist shrinks only linearly and the count of tets over the bound
            // has not reached a new low for PATIENCE iterations
            let linear = recent.windows(2).all(|w| w[1].dist > 0.5 * w[0].dist);
            let best_before =
                h[..h.len() - PATIENCE].iter().map(|r| r.certificate.over_bound).min().unwrap_or(usize::MAX);
            let no_new_low = recent.iter().all(|r| r.certificate.over_bound >= best_before);
            if linear && no_new_low && !last.certificate.holds() {
                return Some(Ending::NotReached(StopReason::Stalled {
                    dist: last.dist,
                    patience: PATIENCE,
                    iterations: last.n,
                    last: Last::from(&last.certificate),
                }));
            }
        }
        None
    }

    /// Packs the outcome.
    fn finish(self, ending: Ending, problem: &Problem, source: &[Point], grads: &[Matrix4x3<f64>]) -> Outcome {
        let (vertices, ending) = match ending {
            Ending::Certified if self.certificate.holds() => (self.current, Ending::Certified),
            Ending::Certified => (self.current, Ending::NotReached(StopReason::FinalCheckFailed)),
            other => (self.current, other),
        };
        let dist_to_source = dist(source, &vertices, problem.tets, grads, &problem.reference.weight);
        // the fast loop chose its best iterate on its own estimates: measure it independently
        let best_certificate = if self.best_certificate.is_independent() {
            self.best_certificate
        } else {
            certify_with(
                &self.best,
                problem.tets,
                problem.reference,
                self.best_certificate.bound,
                self.best_certificate.measure(),
            )
        };
        Outcome { ending, vertices, best: self.best, best_certificate, history: self.history, dist_to_source }
    }
}

/// The QPs keep sliding vertices inside their band narrowed to this fraction of the
/// deviation bound (the rows are linearised, so the band needs slack).
pub(crate) const SLIDE_BAND: f64 = 0.9;

/// The QP rows A, b with a sliding boundary's rows appended (linearised at `current`),
/// and how many of the last rows are equalities.
fn with_slide_rows(
    problem: &Problem,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    current: &[Point],
    u: &Unknowns,
    scale: f64,
) -> (CscMatrix<f64>, Vec<f64>, usize) {
    match problem.slide {
        Some(slide) => qp::with_slide_rows(a, b, slide, current, u, scale, SLIDE_BAND),
        None => (a, b, 0),
    }
}

/// How far the farthest sliding vertex of `w` lies outside its admissible set.
fn slide_excess(problem: &Problem, w: &[Point]) -> f64 {
    let Some(slide) = problem.slide else { return 0.0 };
    w.par_iter().enumerate().map(|(v, p)| slide.aim(v, p, 1.0).1).reduce(|| 0.0, f64::max)
}

/// True when nothing holds the map in place, so results are recentred on the source.
fn free_gauge(problem: &Problem) -> bool {
    !problem.pinned.iter().any(|&p| p) && problem.slide.is_none()
}

/// The unknowns: the vertices that are not pinned, minus one gauge vertex per connected
/// component; with a sliding boundary its rows (or terms) already fix the gauge.
fn unknowns(problem: &Problem) -> Unknowns {
    match problem.slide {
        None => Unknowns::new(&gauge(problem.tets, problem.pinned)),
        Some(slide) => {
            let sliding = slide.sliding();
            let anchors: Vec<bool> = problem.pinned.iter().zip(&sliding).map(|(&p, &s)| p || s).collect();
            let fixed: Vec<bool> = gauge(problem.tets, &anchors).iter().zip(&sliding).map(|(&f, &s)| f && !s).collect();
            Unknowns::new(&fixed)
        }
    }
}

/// Fixed vertices: the pinned ones plus, in every connected component with no pinned
/// vertex, its lowest-numbered vertex (the gauge).
fn gauge(tets: &[[u32; 4]], pinned: &[bool]) -> Vec<bool> {
    let mut sets = crate::geom::union_find::UnionFind::new(pinned.len());
    for t in tets {
        for &v in &t[1..] {
            sets.union(t[0] as usize, v as usize);
        }
    }
    let mut fixed = pinned.to_vec();
    let mut anchored = vec![false; pinned.len()];
    for (v, &p) in pinned.iter().enumerate() {
        let r = sets.find(v);
        anchored[r] |= p;
    }
    let used: Vec<bool> = {
        let mut u = vec![false; pinned.len()];
        tets.iter().flatten().for_each(|&v| u[v as usize] = true);
        u
    };
    for v in 0..pinned.len() {
        let r = sets.find(v);
        if !anchored[r] && used[v] {
            fixed[v] = true;
            anchored[r] = true;
        }
        if !used[v] {
            fixed[v] = true;
        }
    }
    fixed
}

/// B_j = P_j R_j^-1 = [w_a w_b w_c w_d] G_j for every tet.
pub fn differentials(w: &[Point], tets: &[[u32; 4]], grads: &[Matrix4x3<f64>]) -> Vec<Matrix3<f64>> {
    tets.par_iter()
        .zip(grads.par_iter())
        .map(|(t, g)| {
            let m = nalgebra::Matrix3x4::from_fn(|k, c| w[t[c] as usize][k]);
            m * g
        })
        .collect()
}

/// Dist(Psi, Phi) = sqrt( sum_j |t_j| ||B_j(Psi) - B_j(Phi)||_F^2 / sum_j |t_j| ).
pub fn dist(a: &[Point], b: &[Point], tets: &[[u32; 4]], grads: &[Matrix4x3<f64>], weight: &[f64]) -> f64 {
    let terms: Vec<f64> = tets
        .par_iter()
        .enumerate()
        .map(|(j, t)| {
            let d = nalgebra::Matrix3x4::from_fn(|k, c| a[t[c] as usize][k] - b[t[c] as usize][k]);
            weight[j] * (d * grads[j]).norm_squared()
        })
        .collect();
    (terms.iter().sum::<f64>() / weight.iter().sum::<f64>()).sqrt()
}

/// The next map: current positions plus the solved displacements (unknowns are d / s).
/// Eliminated vertices keep their positions exactly; with `recentre`, the whole map is
/// then translated so the vertex centroid does not move.
fn apply(current: &[Point], x: &[f64], u: &Unknowns, s: f64, recentre: bool) -> Vec<Point> {
    let n = u.count;
    let mut next: Vec<Point> = current
        .iter()
        .zip(&u.index)
        .map(|(p, i)| match i {
            Some(i) => std::array::from_fn(|k| p[k] + s * x[k * n + *i as usize]),
            None => *p,
        })
        .collect();
    if recentre {
        next = self::recentre(current, next);
    }
    next
}

/// `w` translated so that its vertex centroid equals that of `reference`.
fn recentre(reference: &[Point], mut w: Vec<Point>) -> Vec<Point> {
    let mut shift = [0.0; 3];
    for (p, q) in reference.iter().zip(&w) {
        for k in 0..3 {
            shift[k] += q[k] - p[k];
        }
    }
    let m = w.len().max(1) as f64;
    for p in w.iter_mut() {
        for k in 0..3 {
            p[k] -= shift[k] / m;
        }
    }
    w
}

/// The first step of the "finish" of a fast result (Section 5.5's remedy for
/// alternating projection straying from the source): one QP whose objective is Dist to
/// the source map rather than to the current one, with Algorithm 1's rows linearised at
/// the current (certified) map. The step is long, so its result is near the bound but
/// not certified: Algorithm 1 (`project`) from it finishes the job. None when the
/// solver fails.
pub(crate) fn pull_back(
    problem: &Problem,
    source: &[Point],
    current: &[Point],
    settings: &Settings,
) -> Option<Vec<Point>> {
    let grads: Vec<Matrix4x3<f64>> = problem.reference.r_inv.par_iter().map(qp::gradient_operator).collect();
    let unknowns = unknowns(problem);
    let scale = (problem.reference.weight.iter().sum::<f64>() / problem.tets.len().max(1) as f64).cbrt();
    let hessian = qp::hessian(problem.tets, &grads, &problem.reference.weight, &unknowns, scale);
    let q = qp::linear_term(problem.tets, &grads, &problem.reference.weight, &unknowns, scale, source, current);
    let svd = ssvd_all(&differentials(current, problem.tets, &grads));
    let cone = qp::Cone {
        bound: settings.measure.aimed(settings.k, 1.0 - settings.margin),
        measure: settings.measure,
        which: settings.constraints,
    };
    let all = qp::screened_tets(problem.tets, &svd, &unknowns, &cone, 0.0);
    let (a, rhs, _) = qp::constraints(problem.tets, &grads, &svd, &unknowns, &cone, scale, &all);
    let (a, rhs, equalities) = with_slide_rows(problem, a, rhs, current, &unknowns, scale);
    let sol = solver::solve(&hessian, &q, &a, &rhs, equalities, &settings.qp);
    if !sol.status.usable() {
        return None;
    }
    let mut next = apply(current, &sol.x, &unknowns, scale, false);
    if free_gauge(problem) {
        next = recentre(source, next);
    }
    Some(next)
}

/// Dist between two maps of the same problem (volume-normalised, paper Section 3).
pub(crate) fn map_dist(problem: &Problem, a: &[Point], b: &[Point]) -> f64 {
    let grads: Vec<Matrix4x3<f64>> = problem.reference.r_inv.par_iter().map(qp::gradient_operator).collect();
    dist(a, b, problem.tets, &grads, &problem.reference.weight)
}

#[cfg(test)]
#[path = "mod_tests.rs"]
mod tests;
