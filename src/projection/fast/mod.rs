//! The prefactored, accelerated alternating projection: a fast alternative to the QPs of
//! Algorithm 1 for large meshes.
//!
//! The paper (Section 5.5) describes plain alternating projection (AP): per tet the
//! closest K-bounded matrix T_j = Pr(B_j) by Theorem 1 (local step), then the map whose
//! differentials are closest to the T_j (global step: a Poisson solve with the
//! volume-weighted Laplacian L, the same for x, y and z, so it is factored once). Plain
//! AP converges linearly and stalls just outside the bound. Two changes make it useful:
//! - the local step projects onto a slightly stricter cone (K_aim = aim x K), so the
//!   iterates enter the K cone instead of creeping towards it;
//! - the fixed-point iteration w -> G(w) is accelerated (Anderson mixing over the last
//!   few steps), safeguarded by the AP energy E(w) = sum_j |t_j| ||B_j - Pr(B_j)||^2,
//!   which plain AP never increases: an accelerated step that raises E is rejected, the
//!   plain step taken instead, and the history cleared.
//!
//! Two remedies for the few tets that stay outside the bound: every 10 iterations their
//! aim shrinks by 3% (a per-tet continuation), and every 50 iterations, when few remain,
//! Algorithm 1 runs on their neighbourhood alone, one run per connected cluster of it
//! (small QPs, quadratic convergence, clusters in parallel); a cluster where the fast map
//! folded gets a second run from a fresh start, closest to the source map, one still folded
//! is tried again at once with a ring more around it (the others' new positions kept), and
//! each finish that fails widens the next one's first neighbourhood by a ring.
//! The loop stops as soon as the independent certificate holds at K, or, stuck, when
//! every cluster a local finish could not certify holds a tet around an interior edge
//! shared by three tets (`Resisted::stuck`), which vertex motion alone rarely fixes.
//!
//! Files: `global` (the local and global steps), `anderson` (the mixing), `finish` (the
//! local finish by Algorithm 1 and the snap); this file holds the loop.
//!
//! Only tets outside the aim cone contribute to the right-hand side of the global step
//! (Pr(B_j) = B_j inside it), and a cheap Frobenius bound on K spares most tets the SSVD.

pub(crate) mod anderson;
mod faces;
mod finish;
mod global;

pub(crate) use finish::moving_vertices;
pub use finish::{finish_clusters, Finished};

use crate::linalg::cholesky::Precision;
use anderson::*;
use finish::*;
use global::*;
use nalgebra::Matrix4x3;
use rayon::prelude::*;
use std::time::Instant;

use super::certificate::{certify_with, Certificate};
use super::solver::QpStatus;
use super::{dist, Ending, Iteration, Last, LoopState, Outcome, Problem, Settings, StopReason};
use crate::mesh::Point;

/// Knobs of the accelerated alternating projection.
#[derive(Clone, Debug)]
pub struct FastSettings {
    /// The local step projects onto K_aim = aim x K; None is `DEFAULT_AIM`. Closer to 1
    /// ends closer to the input at a few more iterations; lower helps maps with many tets
    /// far outside the bound. `ImproveOptions` picks 0.99 for a free or pinned boundary
    /// and leaves a sliding one at the default, whose final snap needs the room.
    pub aim: Option<f64>,
    /// Anderson window (0 = plain alternating projection).
    pub window: usize,
    /// Give up after this many global solves.
    pub max_iterations: usize,
    /// End the run at this many local finishes that fail, stuck or not (None: only a
    /// stuck one ends it). A first try that a try with connectivity help follows stops at
    /// the first: regions that resist a finish are most often what the help is for, and
    /// later finishes on a large mesh cost more than the second try. That second try
    /// stops at the third: in the corpus every second try that certified did so without a
    /// failed finish, and those that failed crept on, each finish wider and dearer, until
    /// the timeout (benchmarks/results/tuning.md). With a limit, a folded cluster that
    /// resists a finish is not retried wider at once (`finish::finish_locally`).
    pub resisted_finishes: Option<usize>,
    /// `Some((n, fraction))`: end the run at iteration n unless its count of tets over the
    /// bound or inverted has fallen to at most `fraction` of its count at iteration 1. For
    /// the tries of a held boundary (`improve::options::TRY_PACE`), whose hopeless runs
    /// fall slowly from thousands (benchmarks/results/tuning.md).
    pub pace: Option<(usize, f64)>,
}

/// The aim that works for every boundary mode and for maps with many tets far outside the
/// bound (the paper's Table-2 deformation).
pub const DEFAULT_AIM: f64 = 0.95;

impl Default for FastSettings {
    fn default() -> Self {
        FastSettings { aim: None, window: 5, max_iterations: 3000, resisted_finishes: None, pace: None }
    }
}

/// How often a map with every tet inside the bound is snapped and certified although a
/// sliding vertex lies outside its set by more than SNAP_TOLERANCE.
const SNAP_EVERY: usize = 10;

/// A sliding vertex may be this far outside its exact set (relative to the deviation
/// bound) when the map is snapped and certified.
const SNAP_TOLERANCE: f64 = 1e-3;

/// Every this many iterations, when few tets remain over the bound, try to finish with
/// Algorithm 1 restricted to their neighbourhood.
const FINISH_EVERY: usize = 50;

/// Every this many iterations, tets still over the bound get a stricter aim.
const TIGHTEN_EVERY: usize = 10;

/// A run stops, stalled, when the count of tets over the bound or inverted has not fallen
/// 1% below its lowest for this many iterations. Certified runs reach a new low every few
/// iterations until they finish (the longest stretch measured without one is about half of
/// this, on the paper's Table-2 map); failures creep for hundreds of iterations, each
/// window of this length holds at least one local finish (`FINISH_EVERY`), and a shorter
/// wait makes an honest failure, or the second try that follows it with a held boundary,
/// come sooner (benchmarks/results/tuning.md).
const LOW_PATIENCE: usize = 80;

/// Continuation for the few tets that stay outside the bound: their aim shrinks by 3%
/// (down to 0.5 K). Returns whether any aim changed.
fn tighten(aim: &mut [f64], stubborn: &[bool]) -> bool {
    let mut changed = false;
    for (a, &s) in aim.iter_mut().zip(stubborn) {
        if s && *a > 0.5 {
            *a = (*a * 0.97).max(0.5);
            changed = true;
        }
    }
    changed
}

/// Projects `source` onto the K-bounded maps by accelerated alternating projection.
/// Same contract as `project`: the ending is Certified only if the independent
/// certificate holds at `settings.k` on the returned vertices.
pub fn project_fast(
    problem: &Problem,
    source: &[Point],
    settings: &Settings,
    fast: &FastSettings,
    mut progress: impl FnMut(&Iteration),
) -> Outcome {
    let setup = Instant::now();
    let grads: Vec<Matrix4x3<f64>> = problem.reference.r_inv.par_iter().map(super::qp::gradient_operator).collect();
    let unknowns = super::unknowns(problem);
    let free_gauge = super::free_gauge(problem);
    let snap_tolerance = problem.slide.map_or(0.0, |s| SNAP_TOLERANCE * s.delta);
    let k = settings.k;
    let mut aim = vec![fast.aim.unwrap_or(DEFAULT_AIM).clamp(0.5, 1.0); problem.tets.len()];
    let mut state = LoopState::new(source, certify_with(source, problem.tets, problem.reference, k, settings.measure));
    let global = match Global::new(
        problem,
        grads.clone(),
        unknowns.clone(),
        source,
        settings.measure,
        true,
        Precision::Single,
    ) {
        Ok(g) => g,
        Err(e) => {
            return state.finish(Ending::NotReached(StopReason::Factorisation(e.to_string())), problem, source, &grads)
        }
    };
    let setup_seconds = setup.elapsed().as_secs_f64();
    let mut anderson = Anderson::new(fast.window);
    let mut w = source.to_vec();
    let mut local = global.local(&w, k, &aim);
    let mut accepted_energy = local.energy;
    let mut best_energy = f64::INFINITY;
    let mut since_progress = 0;
    let (mut low, mut low_at) = (usize::MAX, 0);
    // per tet, whether it lies around an interior edge shared by three tets (when needed)
    let mut around: Option<Vec<bool>> = None;
    let mut rings = FINISH_RINGS;
    let mut resisted_finishes = 0;
    // a folded cluster is retried wider at once (`finish_locally`), unless the run ends at
    // its n-th failed finish: those runs have a second try with connectivity help behind
    // them, and on the corpus's sliding runs the retries certified nothing and cost time
    // (benchmarks/results/tuning.md)
    let widest = |rings: usize| if fast.resisted_finishes.is_none() { MAX_FINISH_RINGS } else { rings };
    let mut first_bad = 0;
    for n in 1..=fast.max_iterations {
        let start = Instant::now();
        // a sliding boundary may settle slightly outside its sets while every tet is inside
        // the bound: try the snapped map now and then anyway
        let ready = local.over == 0 && (local.slide_excess <= snap_tolerance || n % SNAP_EVERY == 0);
        let few = local.over > 0 && local.over <= finish_limit(problem.tets.len()) && n % FINISH_EVERY == 0;
        if ready || few {
            match settle(problem, &global, &w, source, &aim, rings..=widest(rings), settings) {
                Settled::Certified(done) => {
                    let done = if free_gauge { super::recentre(source, done) } else { done };
                    let c = certify_with(&done, problem.tets, problem.reference, k, settings.measure);
                    if c.holds() {
                        // the certified map is the best iterate too, with its certificate
                        // (which `finish` would otherwise compute again for the best)
                        state.best = done.clone();
                        state.best_certificate = c;
                        state.certificate = c;
                        state.current = done;
                        return state.finish(Ending::Certified, problem, source, &grads);
                    }
                }
                Settled::Resisted(resisted) => {
                    let around = around.get_or_insert_with(|| crate::remesh::flip::around_valence3(problem.tets, &[]));
                    let valence3 = resisted.stuck(around);
                    resisted_finishes += 1;
                    if valence3 || fast.resisted_finishes.is_some_and(|most| resisted_finishes >= most) {
                        let c = state.certificate;
                        let why = StopReason::Resisting {
                            iteration: n,
                            regions: resisted.regions.len(),
                            tets: resisted.tets(),
                            valence3,
                            finishes: resisted_finishes,
                            last: Last::from(&c),
                        };
                        return state.finish(Ending::NotReached(why), problem, source, &grads);
                    }
                    // the next finish gets a wider neighbourhood
                    rings = (rings + 1).min(MAX_FINISH_RINGS);
                }
                Settled::Unsettled => {}
            }
        }
        let t = Instant::now();
        let plain = global.step(&w, local.rhs);
        let solve_seconds = t.elapsed().as_secs_f64();
        let mixed = unflatten(&w, &anderson.mix(flatten(&w, &unknowns), flatten(&plain, &unknowns)), &unknowns);
        let mut next_local = global.local(&mixed, k, &aim);
        let mut next = mixed;
        if next_local.energy > accepted_energy {
            anderson.clear();
            next_local = global.local(&plain, k, &aim);
            next = plain;
        }
        accepted_energy = next_local.energy;
        let measured =
            Certificate::estimate(next_local.max_k, next_local.over, next_local.inverted, k, settings.measure);
        let report = Iteration {
            n,
            dist: dist(&w, &next, problem.tets, &grads, &problem.reference.weight),
            certificate: measured,
            ssvd_seconds: 0.0,
            assembly_seconds: if n == 1 { setup_seconds } else { 0.0 },
            solve_seconds,
            seconds: start.elapsed().as_secs_f64() + if n == 1 { setup_seconds } else { 0.0 },
            qp_status: QpStatus::Solved,
            qp_iterations: 0,
            qp_unknowns: 3 * unknowns.count,
            qp_rows: next_local.projected,
            slide_excess: next_local.slide_excess,
            step: 1.0,
        };
        progress(&report);
        state.advance(next.clone(), report);
        w = next;
        local = next_local;
        if local.energy < 0.999 * best_energy {
            best_energy = local.energy;
            since_progress = 0;
        } else {
            since_progress += 1;
        }
        if n % TIGHTEN_EVERY == 0 && tighten(&mut aim, &local.stubborn) {
            // a new target map: the old history and energy no longer apply
            anderson.clear();
            local = global.local(&w, k, &aim);
            accepted_energy = local.energy;
            best_energy = local.energy;
            since_progress = 0;
        }
        if local.volume < 0.01 * state.source_volume {
            let (c, v) = (state.certificate, local.volume / state.source_volume);
            return state.finish(
                Ending::NotReached(StopReason::CollapsingFast { iteration: n, volume: v, last: Last::from(&c) }),
                problem,
                source,
                &grads,
            );
        }
        let bad = local.over + local.inverted;
        if n == 1 {
            first_bad = bad;
        }
        if let Some((at, fraction)) = fast.pace {
            if n == at && bad as f64 > fraction * first_bad as f64 {
                let c = state.certificate;
                let why =
                    StopReason::SlowPace { iteration: n, start: first_bad, now: bad, fraction, last: Last::from(&c) };
                return state.finish(Ending::NotReached(why), problem, source, &grads);
            }
        }
        if bad + (low / 100).max(1) <= low {
            (low, low_at) = (bad, n);
        } else if n - low_at >= LOW_PATIENCE {
            let c = state.certificate;
            let why = StopReason::NoNewLow { iterations: n, patience: LOW_PATIENCE, low, low_at, last: Last::from(&c) };
            return state.finish(Ending::NotReached(why), problem, source, &grads);
        }
        if since_progress >= 200 {
            let c = state.certificate;
            return state.finish(
                Ending::NotReached(StopReason::StalledFast { iterations: n, last: Last::from(&c) }),
                problem,
                source,
                &grads,
            );
        }
    }
    let c = state.certificate;
    let why = StopReason::OutOfIterations { iterations: fast.max_iterations, last: Last::from(&c) };
    state.finish(Ending::NotReached(why), problem, source, &grads)
}
