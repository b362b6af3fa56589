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
//! folded gets a second run from a fresh start, closest to the source map.
//! The loop stops as soon as the independent certificate holds at K.
//!
//! Only tets outside the aim cone contribute to the right-hand side of the global step
//! (Pr(B_j) = B_j inside it), and a cheap Frobenius bound on K spares most tets the SSVD.

use faer::Mat;
use nalgebra::{Matrix3, Matrix4x3};
use rayon::prelude::*;
use std::time::Instant;

use super::certificate::{certify, Certificate};
use super::qp::Unknowns;
use super::solver::{QpSettings, QpStatus};
use super::{dist, Ending, Iteration, Last, LoopState, Outcome, Problem, Settings, StopReason};
use crate::linalg::bounded::project_ssvd;
use crate::linalg::cholesky::Cholesky;
use crate::linalg::ssvd::ssvd;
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
}

/// The aim that works for every boundary mode and for maps with many tets far outside the
/// bound (the paper's Table-2 deformation).
pub const DEFAULT_AIM: f64 = 0.95;

impl Default for FastSettings {
    fn default() -> Self {
        FastSettings { aim: None, window: 5, max_iterations: 3000 }
    }
}

/// The result of one local step on a map.
struct Local {
    /// AP energy E(w), volume-normalised.
    energy: f64,
    /// Per free unknown and coordinate: the global step's right-hand side.
    rhs: Mat<f64>,
    /// Tets projected (outside the aim cone).
    projected: usize,
    /// Tets over K or inverted, by the loop's own SSVD.
    over: usize,
    /// Inverted tets (det B_j <= 0).
    inverted: usize,
    /// Largest K by the loop's SSVD (tets screened by the Frobenius bound count with
    /// that bound): for progress lines, not for the certificate.
    max_k: f64,
    /// Per tet: over K or inverted.
    stubborn: Vec<bool>,
    /// Volume-weighted mean of det B_j: near 0 when the map collapses.
    volume: f64,
    /// Sliding boundary: the largest distance of a sliding vertex outside its exact
    /// admissible set (0 without one).
    slide_excess: f64,
}

/// Per vertex, the (tet, corner) pairs that touch it, in tet order (a fixed order keeps
/// the parallel gather deterministic).
fn incidence(tets: &[[u32; 4]], n: usize) -> (Vec<usize>, Vec<(u32, u8)>) {
    let mut start = vec![0usize; n + 1];
    for t in tets {
        for &v in t {
            start[v as usize + 1] += 1;
        }
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut entries = vec![(0u32, 0u8); start[n]];
    for (j, t) in tets.iter().enumerate() {
        for (c, &v) in t.iter().enumerate() {
            entries[fill[v as usize]] = (j as u32, c as u8);
            fill[v as usize] += 1;
        }
    }
    (start, entries)
}

/// The engine's fixed data: gradient operators, weights, unknowns, the factored L.
struct Global<'a> {
    problem: &'a Problem<'a>,
    grads: Vec<Matrix4x3<f64>>,
    /// |t_j| / sum |t_j|.
    weight: Vec<f64>,
    unknowns: Unknowns,
    /// Length scale: unknowns are displacements / scale.
    scale: f64,
    factor: Cholesky,
    incidence: (Vec<usize>, Vec<(u32, u8)>),
    /// Per vertex: the weight mu_v s^2 of its sliding term mu_v |x_v - P_v(x_v)|^2, in
    /// scaled units (0 for vertices that do not slide).
    mu: Vec<f64>,
}

impl<'a> Global<'a> {
    /// Assembles and factors L_ff = sum_j w_j s^2 G_j G_j^T over the free vertices
    /// (sequentially, so the bits do not depend on the thread count), its fill-reducing
    /// order guided by the vertices' `positions`.
    fn new(
        problem: &'a Problem<'a>,
        grads: Vec<Matrix4x3<f64>>,
        unknowns: Unknowns,
        positions: &[Point],
    ) -> Result<Self, String> {
        let total: f64 = problem.reference.weight.iter().sum();
        let weight: Vec<f64> = problem.reference.weight.iter().map(|w| w / total).collect();
        let scale = (total / problem.tets.len().max(1) as f64).cbrt();
        let c: Vec<f64> = weight.iter().map(|w| w * scale * scale).collect();
        // faer reads the lower triangle: transpose the upper-triangle triplets
        let mut upper = super::qp::laplacian_upper(problem.tets, &grads, &c, &unknowns);
        let mu = sliding_weights(problem, &upper, &unknowns);
        upper.extend(
            unknowns
                .index
                .iter()
                .zip(&mu)
                .filter_map(|(i, &m)| Some((i.as_ref().copied()?, m)))
                .filter(|&(_, m)| m > 0.0)
                .map(|(i, m)| (i, i, m)),
        );
        let mut points = vec![[0.0; 3]; unknowns.count];
        for (p, i) in positions.iter().zip(&unknowns.index) {
            if let Some(i) = i {
                points[*i as usize] = *p;
            }
        }
        let factor = Cholesky::new(&upper, &points).map_err(|e| format!("the Laplacian: {}", e))?;
        let incidence = incidence(problem.tets, problem.pinned.len());
        Ok(Global { problem, grads, weight, unknowns, scale, factor, incidence, mu })
    }

    /// The local step on map `w`: Pr onto each tet's K_aim (`aim[j]` x K) where needed,
    /// the energy, the rhs.
    fn local(&self, w: &[Point], k: f64, aim: &[f64]) -> Local {
        let tets = self.problem.tets;
        // per tet: the correction C_j = T_j - B_j (None inside the aim cone), K estimate, det
        let per_tet: Vec<(Option<Matrix3<f64>>, f64, f64)> = tets
            .par_iter()
            .zip(self.grads.par_iter())
            .zip(aim.par_iter())
            .map(|((t, g), a)| {
                let b = nalgebra::Matrix3x4::from_fn(|r, c| w[t[c] as usize][r]) * g;
                local_projection(&b, a * k)
            })
            .collect();
        let energy: f64 =
            per_tet.iter().zip(&self.weight).map(|((c, _, _), wt)| c.map_or(0.0, |c| wt * c.norm_squared())).sum();
        let projected = per_tet.iter().filter(|p| p.0.is_some()).count();
        let over = per_tet.iter().filter(|p| !(p.2 > 0.0) || !(p.1 <= k)).count();
        let inverted = per_tet.iter().filter(|p| !(p.2 > 0.0)).count();
        let max_k = per_tet.iter().map(|p| p.1).fold(1.0, f64::max);
        let stubborn = per_tet.iter().map(|p| !(p.2 > 0.0) || !(p.1 <= k)).collect();
        let volume = per_tet.iter().zip(&self.weight).map(|(p, w)| w * p.2).sum();
        let mut rhs = self.rhs(&per_tet);
        let (slide_energy, slide_excess) = self.slide_terms(w, &mut rhs);
        Local { energy: energy + slide_energy, rhs, projected, over, inverted, max_k, stubborn, volume, slide_excess }
    }

    /// The sliding boundary's part of the local step: per sliding vertex the correction
    /// e_v = P_v(x_v) - x_v onto its set (band narrowed to BAND_AIM), added to `rhs` as
    /// mu_v s e_v (scaled units); returns its energy mu_v |e_v|^2 and the largest excess
    /// of a vertex over its exact set.
    fn slide_terms(&self, w: &[Point], rhs: &mut Mat<f64>) -> (f64, f64) {
        let Some(slide) = self.problem.slide else { return (0.0, 0.0) };
        let s = self.scale;
        // (mu_v > 0 only for sliding vertices, which are unknowns)
        let terms: Vec<(usize, usize, Point, f64)> = (0..w.len())
            .into_par_iter()
            .filter(|&v| self.mu[v] > 0.0)
            .filter_map(|v| {
                let i = self.unknowns.index[v]? as usize;
                let (target, excess) = slide.aim(v, &w[v], BAND_AIM);
                Some((v, i, crate::boundary::surface::sub(&target, &w[v]), excess))
            })
            .collect();
        let mut energy = 0.0;
        let mut worst = 0.0f64;
        for (v, i, e, excess) in terms {
            let m = self.mu[v];
            for k in 0..3 {
                rhs[(i, k)] += m / s * e[k];
            }
            energy += m / (s * s) * crate::boundary::surface::dot(&e, &e);
            worst = worst.max(excess);
        }
        (energy, worst)
    }

    /// rhs_v,k = sum over tets j at v of w_j s (G_j C_j^T)_{corner(v), k}, gathered in a
    /// fixed order per vertex.
    fn rhs(&self, per_tet: &[(Option<Matrix3<f64>>, f64, f64)]) -> Mat<f64> {
        let (start, entries) = &self.incidence;
        let n = self.unknowns.count;
        let rows: Vec<(usize, [f64; 3])> = (0..self.problem.pinned.len())
            .into_par_iter()
            .filter_map(|v| {
                let i = self.unknowns.index[v]? as usize;
                let mut acc = [0.0; 3];
                for &(j, c) in &entries[start[v]..start[v + 1]] {
                    if let Some(cj) = &per_tet[j as usize].0 {
                        let g = self.grads[j as usize].row(c as usize);
                        let f = self.weight[j as usize] * self.scale;
                        for (k, a) in acc.iter_mut().enumerate() {
                            *a += f * (g * cj.row(k).transpose())[0];
                        }
                    }
                }
                Some((i, acc))
            })
            .collect();
        Mat::from_fn(n, 3, |i, k| rows[i].1[k])
    }

    /// The global step from `w` with right-hand side `rhs`: w + s L^-1 rhs on the free vertices.
    fn step(&self, w: &[Point], mut rhs: Mat<f64>) -> Vec<Point> {
        self.factor.solve_in_place(rhs.as_mut());
        w.iter()
            .zip(&self.unknowns.index)
            .map(|(p, i)| match i {
                Some(i) => std::array::from_fn(|k| p[k] + self.scale * rhs[(*i as usize, k)]),
                None => *p,
            })
            .collect()
    }
}

/// Sliding vertices aim at their band narrowed to this fraction of the deviation bound,
/// so the iterates enter the band instead of creeping towards its edge.
const BAND_AIM: f64 = 0.9;

/// Weight of a sliding vertex's term relative to its row of the Laplacian.
const SLIDE_WEIGHT: f64 = 1.0;

/// Per vertex: mu_v s^2 = SLIDE_WEIGHT x (L_ff)_vv for sliding vertices, 0 for others, so
/// each sliding term weighs about as much as the tets around the vertex.
fn sliding_weights(problem: &Problem, upper: &[(u32, u32, f64)], unknowns: &Unknowns) -> Vec<f64> {
    let n = problem.pinned.len();
    let Some(slide) = problem.slide else { return vec![0.0; n] };
    let mut diagonal = vec![0.0; unknowns.count];
    for &(i, j, v) in upper {
        if i == j {
            diagonal[i as usize] += v;
        }
    }
    let sliding = slide.sliding();
    (0..n)
        .map(|v| match unknowns.index[v] {
            Some(i) if sliding[v] => SLIDE_WEIGHT * diagonal[i as usize],
            _ => 0.0,
        })
        .collect()
}

/// How often a map with every tet inside the bound is snapped and certified although a
/// sliding vertex lies outside its set by more than SNAP_TOLERANCE.
const SNAP_EVERY: usize = 10;

/// The map with every sliding vertex moved onto its exact admissible set (the band kept
/// just inside the deviation bound): the positions that are certified and written.
fn snap(problem: &Problem, w: &[Point]) -> Vec<Point> {
    problem.slide.map_or_else(|| w.to_vec(), |s| s.snap(w, SNAP_BAND))
}

/// The band that `snap` keeps vertices in, as a fraction of the deviation bound.
const SNAP_BAND: f64 = 0.999;

/// A sliding vertex may be this far outside its exact set (relative to the deviation
/// bound) when the map is snapped and certified.
const SNAP_TOLERANCE: f64 = 1e-3;

/// For one differential B: the correction Pr_{K_aim}(B) - B when B lies outside the aim
/// cone (or is inverted), else None; an estimate of K(B) (exact when the SSVD was
/// needed, else an upper bound below K_aim); and det B.
fn local_projection(b: &Matrix3<f64>, k_aim: f64) -> (Option<Matrix3<f64>>, f64, f64) {
    let det = b.determinant();
    if det > 0.0 {
        // K <= ||B||_F ||cof B||_F / det: when this bound is inside the aim cone, so is B
        let cof2 = crate::measure::quality::cofactor(b).norm_squared();
        let bound = b.norm() * cof2.sqrt() / det;
        if bound <= k_aim {
            return (None, bound, det);
        }
        // the closed-form eigenvalues of B^T B: a close estimate of K, trusted with a margin
        let k_est = distortion_estimate(b, det, cof2);
        if k_est <= k_aim * (1.0 - ESTIMATE_MARGIN) {
            return (None, k_est, det);
        }
    }
    let s = ssvd(b);
    let k_b = if s.sigma[2] > 0.0 { s.sigma[0] / s.sigma[2] } else { f64::INFINITY };
    if k_b <= k_aim {
        return (None, k_b, det);
    }
    (Some(project_ssvd(&s, k_aim) - b), k_b, det)
}

/// Relative margin below K_aim within which the closed-form estimate is not trusted.
const ESTIMATE_MARGIN: f64 = 1e-6;

/// K(B) = sqrt(lambda_1 / lambda_3) for the eigenvalues of M = B^T B: lambda_1 in closed
/// form (the trigonometric solution of the characteristic cubic), then lambda_2 and
/// lambda_3 from lambda_2 lambda_3 = det(B)^2 / lambda_1 and lambda_2 + lambda_3 =
/// (||cof B||_F^2 - lambda_2 lambda_3) / lambda_1 (`cof2` = ||cof B||_F^2), sums of squares
/// that keep their relative accuracy on flat tets. Much cheaper than the SSVD; the test
/// below bounds its error.
fn distortion_estimate(b: &Matrix3<f64>, det: f64, cof2: f64) -> f64 {
    let m = b.transpose() * b;
    let q = m.trace() / 3.0;
    let off = m[(0, 1)].powi(2) + m[(0, 2)].powi(2) + m[(1, 2)].powi(2);
    let p2 = (m[(0, 0)] - q).powi(2) + (m[(1, 1)] - q).powi(2) + (m[(2, 2)] - q).powi(2) + 2.0 * off;
    if !(p2 > 0.0) {
        return 1.0;
    }
    let p = (p2 / 6.0).sqrt();
    let r = ((m - Matrix3::identity() * q) / p).determinant() / 2.0;
    let l1 = q + 2.0 * p * (r.clamp(-1.0, 1.0).acos() / 3.0).cos();
    let product = det * det / l1;
    let sum = (cof2 - product) / l1;
    let l2 = 0.5 * (sum + (sum * sum - 4.0 * product).max(0.0).sqrt());
    let l3 = product / l2;
    (l1 / l3).sqrt()
}

/// Anderson mixing over the last `window` fixed-point steps x -> g(x) with residual
/// f = g - x (type II, least squares on residual differences).
struct Anderson {
    window: usize,
    xs: Vec<Vec<f64>>,
    gs: Vec<Vec<f64>>,
}

impl Anderson {
    fn new(window: usize) -> Anderson {
        Anderson { window, xs: Vec::new(), gs: Vec::new() }
    }

    fn clear(&mut self) {
        self.xs.clear();
        self.gs.clear();
    }

    /// Records the step x -> g and returns the mixed next iterate (g itself while the
    /// history is too short).
    fn mix(&mut self, x: Vec<f64>, g: Vec<f64>) -> Vec<f64> {
        self.xs.push(x);
        self.gs.push(g);
        if self.xs.len() > self.window + 1 {
            self.xs.remove(0);
            self.gs.remove(0);
        }
        let m = self.xs.len() - 1;
        let last = self.gs[m].clone();
        if m == 0 {
            return last;
        }
        let f: Vec<Vec<f64>> = (0..=m).map(|i| sub(&self.gs[i], &self.xs[i])).collect();
        let df: Vec<Vec<f64>> = (0..m).map(|i| sub(&f[i + 1], &f[i])).collect();
        let gamma = match least_squares(&df, &f[m]) {
            Some(g) => g,
            None => return last,
        };
        let mut next = last;
        for (i, gi) in gamma.iter().enumerate() {
            for (n, (a, b)) in next.iter_mut().zip(self.gs[i + 1].iter().zip(&self.gs[i])) {
                *n -= gi * (a - b);
            }
        }
        next
    }
}

fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// argmin_gamma || f - sum_i gamma_i df_i || by regularised normal equations (m <= 10).
fn least_squares(df: &[Vec<f64>], f: &[f64]) -> Option<Vec<f64>> {
    let m = df.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut a = nalgebra::DMatrix::<f64>::from_fn(m, m, |i, j| dot(&df[i], &df[j]));
    let trace = a.trace();
    if !(trace > 0.0) {
        return None;
    }
    for i in 0..m {
        a[(i, i)] += 1e-10 * trace;
    }
    let rhs = nalgebra::DVector::<f64>::from_fn(m, |i, _| dot(&df[i], f));
    let sol = a.cholesky()?.solve(&rhs);
    sol.iter().all(|x| x.is_finite()).then(|| sol.iter().copied().collect())
}

/// The free unknowns of a map, flattened (vertex-major, xyz).
fn flatten(w: &[Point], u: &Unknowns) -> Vec<f64> {
    w.iter().zip(&u.index).filter(|(_, i)| i.is_some()).flat_map(|(p, _)| p.iter().copied()).collect()
}

/// A map from `base` with its free vertices replaced by `x`.
fn unflatten(base: &[Point], x: &[f64], u: &Unknowns) -> Vec<Point> {
    let mut next = base.to_vec();
    for (v, i) in u.index.iter().enumerate() {
        if let Some(i) = i {
            let i = *i as usize;
            next[v] = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
        }
    }
    next
}

/// Every this many iterations, when few tets remain over the bound, try to finish with
/// Algorithm 1 restricted to their neighbourhood.
const FINISH_EVERY: usize = 50;

/// "Few tets": at most this many remain over the bound.
fn finish_limit(tets: usize) -> usize {
    (tets / 500).max(50)
}

/// Algorithm 1 on the neighbourhood of the `stubborn` tets (`moving_vertices`; everything
/// else held fixed), from the map `w`, one run per cluster of that neighbourhood. The QPs
/// are small, and they converge where alternating projection creeps. Returns the new map
/// when every cluster is certified and then the whole map is (the certificate covers
/// every tet).
fn finish_locally(
    problem: &Problem,
    w: &[Point],
    source: &[Point],
    stubborn: &[bool],
    settings: &Settings,
) -> Option<Vec<Point>> {
    let mut out = w.to_vec();
    for part in finish_clusters(problem, w, source, stubborn, FINISH_RINGS, settings).moved {
        for (v, p) in part? {
            out[v as usize] = p;
        }
    }
    let snapped = snap(problem, &out);
    certify(&snapped, problem.tets, problem.reference, settings.k).holds().then_some(snapped)
}

/// The local finish cluster by cluster: what `finish_clusters` returns.
pub struct Finished {
    /// Per vertex, the cluster it moves in (None: held fixed).
    pub label: Vec<Option<usize>>,
    /// Per cluster, the new positions of its moving vertices, when its run was certified.
    pub moved: Vec<Option<Vec<(u32, Point)>>>,
}

/// Algorithm 1 on the neighbourhood of the `stubborn` tets (their vertices and `rings`
/// rings of neighbours, unless pinned), one run per cluster, each cluster certified or
/// not on its own. No tet has moving vertices of two clusters, so each runs on its own
/// (in parallel, and a cluster that converges early stops early), and a certified
/// cluster's new positions, put into `w`, leave every tet that touches them within the
/// bound whatever happens elsewhere: callers may keep some clusters and not others
/// (`unflip` does, each cluster holding whole flips). Positions are not snapped onto a
/// sliding boundary's sets (`finish_locally` does that).
pub fn finish_clusters(
    problem: &Problem,
    w: &[Point],
    source: &[Point],
    stubborn: &[bool],
    rings: usize,
    settings: &Settings,
) -> Finished {
    let (label, count) = clusters(problem.tets, &moving_vertices(problem, stubborn, rings));
    // the QPs are small: every tet gets its row (no screening, so no re-solve rounds); and
    // any certified map will do, as the fast map it starts from minimises no Dist either,
    // so neither a tight Dist nor a tight interior-point gap is needed
    let qp = QpSettings { gap_tolerance: settings.qp.tolerance, ..settings.qp.clone() };
    let settings = &Settings { screen: 0.0, dist_tolerance: f64::INFINITY, qp, ..settings.clone() };
    let groups = tets_by_cluster(problem.tets, &label, count);
    // the largest clusters first, one per task, so that the last one left running is small
    let mut by_size: Vec<usize> = (0..count).collect();
    by_size.sort_by_key(|&c| std::cmp::Reverse(groups[c].len()));
    let parts: Vec<Option<Vec<(u32, Point)>>> = by_size
        .par_iter()
        .with_max_len(1)
        .map(|&c| finish_cluster(problem, w, source, &label, c, &groups[c], settings))
        .collect();
    let mut moved = vec![None; count];
    for (c, part) in by_size.into_iter().zip(parts) {
        moved[c] = part;
    }
    Finished { label, moved }
}

/// The vertices the local finish may move: those of the `stubborn` tets and `rings`
/// rings of neighbours, unless pinned.
pub(crate) fn moving_vertices(problem: &Problem, stubborn: &[bool], rings: usize) -> Vec<bool> {
    let mut free = vec![false; problem.pinned.len()];
    for (t, &s) in problem.tets.iter().zip(stubborn) {
        if s {
            t.iter().for_each(|&v| free[v as usize] = true);
        }
    }
    for _ in 0..rings {
        let grow: Vec<bool> = problem.tets.iter().map(|t| t.iter().any(|&v| free[v as usize])).collect();
        for (t, g) in problem.tets.iter().zip(grow) {
            if g {
                t.iter().for_each(|&v| free[v as usize] = true);
            }
        }
    }
    free.iter().zip(problem.pinned).map(|(&f, &p)| f && !p).collect()
}

/// Per vertex, its cluster among the `moving` vertices (None when not moving), and the
/// cluster count. Two moving vertices are in one cluster when a chain of tets, each with
/// moving vertices of the chain, links them, so no tet has moving vertices of two
/// clusters. Clusters are numbered in the order of their smallest vertex.
fn clusters(tets: &[[u32; 4]], moving: &[bool]) -> (Vec<Option<usize>>, usize) {
    fn root(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    let mut parent: Vec<usize> = (0..moving.len()).collect();
    for t in tets {
        let mut first = None;
        for v in t.iter().map(|&v| v as usize).filter(|&v| moving[v]) {
            let r = root(&mut parent, v);
            match first {
                None => first = Some(r),
                Some(f) if f != r => {
                    let (lo, hi) = (f.min(r), f.max(r));
                    parent[hi] = lo;
                    first = Some(lo);
                }
                Some(_) => {}
            }
        }
    }
    let mut number = vec![None; moving.len()];
    let mut label = vec![None; moving.len()];
    let mut count = 0;
    for v in (0..moving.len()).filter(|&v| moving[v]) {
        let r = root(&mut parent, v);
        let c = *number[r].get_or_insert_with(|| {
            count += 1;
            count - 1
        });
        label[v] = Some(c);
    }
    (label, count)
}

/// The tets of each cluster (those with a moving vertex of it), in tet order.
fn tets_by_cluster(tets: &[[u32; 4]], label: &[Option<usize>], count: usize) -> Vec<Vec<usize>> {
    let mut groups = vec![Vec::new(); count];
    for (j, t) in tets.iter().enumerate() {
        if let Some(c) = t.iter().find_map(|&v| label[v as usize]) {
            groups[c].push(j);
        }
    }
    groups
}

/// Algorithm 1 on cluster `c`: its tets `near` as a small mesh of their own vertices, those
/// labelled c moving and the others held, from `w`. Where that fails (typically the fast
/// map folded there and the folded tets stay inverted), a second run starts afresh from
/// the map closest to the `source` map's differentials with the same vertices held. The
/// new positions of the moving vertices when certified.
fn finish_cluster(
    problem: &Problem,
    w: &[Point],
    source: &[Point],
    label: &[Option<usize>],
    c: usize,
    near: &[usize],
    settings: &Settings,
) -> Option<Vec<(u32, Point)>> {
    let part = super::Part::new(problem, near, |v| label[v as usize] == Some(c));
    let sub = part.problem();
    let start = part.positions(w);
    let mut out = super::project(&sub, &start, settings, |_| {});
    if out.ending != Ending::Certified {
        let fresh = closest_to(&sub, &start, &part.positions(source))?;
        out = super::project(&sub, &fresh, settings, |_| {});
    }
    (out.ending == Ending::Certified).then(|| part.moved(&out.vertices))
}

/// The map that agrees with `w` on `problem`'s fixed vertices and whose differentials are
/// closest to those of the map `target` (volume-weighted): one global step, exact, as
/// this is a linear least-squares problem. None if the Laplacian cannot be factored.
fn closest_to(problem: &Problem, w: &[Point], target: &[Point]) -> Option<Vec<Point>> {
    let grads: Vec<Matrix4x3<f64>> = problem.reference.r_inv.iter().map(super::qp::gradient_operator).collect();
    let global = Global::new(problem, grads, super::unknowns(problem), w).ok()?;
    let b = super::differentials(w, problem.tets, &global.grads);
    let b_target = super::differentials(target, problem.tets, &global.grads);
    let correction: Vec<(Option<Matrix3<f64>>, f64, f64)> =
        b.iter().zip(&b_target).map(|(b, t)| (Some(t - b), 0.0, 0.0)).collect();
    Some(global.step(w, global.rhs(&correction)))
}

/// Tries to end the run from map `w`: snaps a sliding boundary onto its exact sets, and
/// when a few tets are then over the bound, runs Algorithm 1 on their neighbourhood
/// (`finish_locally`). Returns a map whose certificate holds, or None.
fn settle(
    problem: &Problem,
    global: &Global,
    w: &[Point],
    source: &[Point],
    aim: &[f64],
    settings: &Settings,
) -> Option<Vec<Point>> {
    let snapped = snap(problem, w);
    let c = certify(&snapped, problem.tets, problem.reference, settings.k);
    if c.holds() {
        return Some(snapped);
    }
    if c.over_bound > finish_limit(problem.tets.len()) {
        return None;
    }
    let local = global.local(&snapped, settings.k, aim);
    finish_locally(problem, &snapped, source, &local.stubborn, settings)
}

/// Rings of neighbours around the stubborn tets that the local finish may move.
const FINISH_RINGS: usize = 2;

/// Every this many iterations, tets still over the bound get a stricter aim.
const TIGHTEN_EVERY: usize = 10;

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
    let mut state = LoopState::new(source, certify(source, problem.tets, problem.reference, k));
    let global = match Global::new(problem, grads.clone(), unknowns.clone(), source) {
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
    for n in 1..=fast.max_iterations {
        let start = Instant::now();
        // a sliding boundary may settle slightly outside its sets while every tet is inside
        // the bound: try the snapped map now and then anyway
        let ready = local.over == 0 && (local.slide_excess <= snap_tolerance || n % SNAP_EVERY == 0);
        let few = local.over > 0 && local.over <= finish_limit(problem.tets.len()) && n % FINISH_EVERY == 0;
        if ready || few {
            if let Some(done) = settle(problem, &global, &w, source, &aim, settings) {
                let done = if free_gauge { super::recentre(source, done) } else { done };
                let c = certify(&done, problem.tets, problem.reference, k);
                if c.holds() {
                    state.certificate = c;
                    state.current = done;
                    return state.finish(Ending::Certified, problem, source, &grads);
                }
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
        let measured = Certificate {
            max_k: next_local.max_k,
            over_bound: next_local.over,
            inverted: next_local.inverted,
            bound: k,
            volume_ratio: f64::NAN,
        };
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

#[cfg(test)]
mod tests {
    use super::clusters;
    use crate::linalg::test_util::Rng;
    use crate::mesh::Mesh;

    /// Connected components of the moving vertices by breadth-first search over "shares a
    /// tet" (an independent count), as sets of vertices.
    fn components_by_search(tets: &[[u32; 4]], moving: &[bool]) -> Vec<Vec<usize>> {
        let n = moving.len();
        let mut seen = vec![false; n];
        let mut out = vec![];
        for s in (0..n).filter(|&v| moving[v]) {
            if seen[s] {
                continue;
            }
            let mut part = vec![s];
            seen[s] = true;
            let mut i = 0;
            while i < part.len() {
                let v = part[i] as u32;
                for t in tets.iter().filter(|t| t.contains(&v)) {
                    for &x in t {
                        let x = x as usize;
                        if moving[x] && !seen[x] {
                            seen[x] = true;
                            part.push(x);
                        }
                    }
                }
                i += 1;
            }
            part.sort_unstable();
            out.push(part);
        }
        out
    }

    /// The closed-form estimate against K from the signed SVD (Jacobi, independent) on
    /// random positive matrices, K from 1.05 to 1e6 with sigma_2 anywhere between. It is
    /// trusted only below K_aim (1 - 1e-6), and K_aim <= K: near such bounds it must
    /// be far more accurate than that margin; far above them it need only stay far above.
    #[test]
    fn distortion_estimate_matches_the_ssvd() {
        let mut rng = Rng::new(11);
        let (mut near, mut far): (f64, f64) = (0.0, 0.0);
        for _ in 0..20000 {
            let k = 10f64.powf(rng.range(0.02, 6.0));
            let s2 = 10f64.powf(rng.range(0.0, k.log10()));
            let sigma = nalgebra::Vector3::new(k, s2, 1.0) * 10f64.powf(rng.range(-3.0, 3.0));
            let b = rng.rotation() * nalgebra::Matrix3::from_diagonal(&sigma) * rng.rotation().transpose();
            let det = b.determinant();
            assert!(det > 0.0);
            let s = crate::linalg::ssvd::ssvd(&b).sigma;
            let exact = s[0] / s[2];
            let cof2 = crate::measure::quality::cofactor(&b).norm_squared();
            let error = (super::distortion_estimate(&b, det, cof2) / exact - 1.0).abs();
            if exact < 100.0 {
                near = near.max(error);
            } else {
                far = far.max(error);
            }
        }
        assert!(near < 1e-9, "K < 100: worst relative error {:e}", near);
        assert!(far < 1e-3, "K >= 100: worst relative error {:e}", far);
    }

    #[test]
    fn clusters_are_the_components_of_the_moving_vertices() {
        let mesh = Mesh::unit_cube(4);
        let mut rng = Rng::new(7);
        for fraction in [0.05, 0.15, 0.3, 0.6] {
            let moving: Vec<bool> = (0..mesh.vertices.len()).map(|_| rng.uniform() < fraction).collect();
            let (label, count) = clusters(&mesh.tets, &moving);
            let expected = components_by_search(&mesh.tets, &moving);
            assert_eq!(count, expected.len(), "fraction {}", fraction);
            assert!(count > 1 || fraction > 0.2, "the case should have several clusters");
            for (c, part) in expected.iter().enumerate() {
                // numbered in the order of their smallest vertex: the search visits in that order too
                assert!(part.iter().all(|&v| label[v] == Some(c)), "fraction {} cluster {}", fraction, c);
            }
            assert!((0..moving.len()).all(|v| moving[v] == label[v].is_some()));
        }
    }

    /// When the held vertices already lie on the target map, the target itself is the
    /// exact minimiser (zero residual), whatever the free vertices start from: the
    /// fresh start must reproduce it, here the Table-2 map on a cube whose interior was
    /// scrambled into a fold.
    #[test]
    fn closest_to_recovers_a_target_that_fits_the_held_vertices() {
        let mesh = Mesh::unit_cube(5);
        let reference = crate::projection::reference::Reference::rest(&mesh.vertices, &mesh.tets).unwrap();
        let f = |p: &[f64; 3]| {
            let a = 5.0 * std::f64::consts::PI * p[0];
            [p[0], p[1] + p[0] * p[0] * a.sin(), p[2] + p[0] * p[0] * a.cos()]
        };
        let target: Vec<[f64; 3]> = mesh.vertices.iter().map(f).collect();
        let held: Vec<bool> = mesh.vertices.iter().map(|p| p.iter().any(|&c| c == 0.0 || c == 1.0)).collect();
        let mut rng = Rng::new(3);
        let w: Vec<[f64; 3]> = target
            .iter()
            .zip(&held)
            .map(|(p, &h)| if h { *p } else { [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)] })
            .collect();
        let problem =
            crate::projection::Problem { tets: &mesh.tets, reference: &reference, pinned: &held, slide: None };
        let out = super::closest_to(&problem, &w, &target).unwrap();
        let worst = out
            .iter()
            .zip(&target)
            .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(worst < 1e-10, "the fresh start is {:e} away from the target", worst);
        assert!(held.iter().zip(&out).zip(&w).all(|((&h, a), b)| !h || a == b), "held vertices moved");
    }
}
