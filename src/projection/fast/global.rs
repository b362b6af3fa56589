//! The two steps of the alternating projection: the local step (Theorem 1 per tet, onto
//! the aim cone, with a cheap bound that spares most tets the SSVD) and the global step
//! (the map whose differentials are closest to the local targets: one back-solve with the
//! volume-weighted Laplacian, factored once; sliding vertices add a diagonal term).

use std::sync::Mutex;

use faer::Mat;
use nalgebra::{Matrix3, Matrix4x3};
use rayon::prelude::*;

use crate::boundary::slide::Anchor;
use crate::linalg::bounded::{project_ssvd, Measure};
use crate::linalg::cholesky::{Cholesky, Precision};
use crate::linalg::ssvd::ssvd;
use crate::mesh::Point;
use crate::projection::qp::Unknowns;
use crate::projection::Problem;

use super::faces::FaceTerms;

/// The result of one local step on a map.
pub(super) struct Local {
    /// AP energy E(w), volume-normalised.
    pub(super) energy: f64,
    /// Per free unknown and coordinate: the global step's right-hand side.
    pub(super) rhs: Mat<f64>,
    /// Tets projected (outside the aim cone).
    pub(super) projected: usize,
    /// Tets over K or inverted, by the loop's own SSVD.
    pub(super) over: usize,
    /// Inverted tets (det B_j <= 0).
    pub(super) inverted: usize,
    /// Largest K by the loop's SSVD (tets screened by the Frobenius bound count with
    /// that bound): for progress lines, not for the certificate.
    pub(super) max_k: f64,
    /// Per tet: over K or inverted.
    pub(super) stubborn: Vec<bool>,
    /// Volume-weighted mean of det B_j: near 0 when the map collapses.
    pub(super) volume: f64,
    /// Sliding boundary: the largest distance of a sliding vertex outside its exact
    /// admissible set (0 without one).
    pub(super) slide_excess: f64,
}

/// Per vertex, the (tet, corner) pairs that touch it, in tet order (a fixed order keeps
/// the parallel gather deterministic).
pub(super) fn incidence(tets: &[[u32; 4]], n: usize) -> (Vec<usize>, Vec<(u32, u8)>) {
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
pub(super) struct Global<'a> {
    pub(super) problem: &'a Problem<'a>,
    pub(super) grads: Vec<Matrix4x3<f64>>,
    /// |t_j| / sum |t_j|.
    pub(super) weight: Vec<f64>,
    pub(super) unknowns: Unknowns,
    /// Length scale: unknowns are displacements / scale.
    pub(super) scale: f64,
    pub(super) factor: Cholesky,
    pub(super) incidence: (Vec<usize>, Vec<(u32, u8)>),
    /// Per vertex: the weight mu_v s^2 of its sliding term mu_v |x_v - P_v(x_v)|^2, in
    /// scaled units (0 for vertices that do not slide).
    pub(super) mu: Vec<f64>,
    /// The set each local step projects onto (K, or bounded isometric distortion).
    pub(super) measure: Measure,
    /// A sliding boundary's face terms (`super::faces`), when the loop uses them.
    pub(super) faces: Option<FaceTerms>,
    /// Per vertex: where its last surface query was made (`Slide::aim_near`), so the
    /// local steps skip the queries whose answer is known. A cache: it decides only
    /// which queries are made, not what a step computes.
    anchors: Mutex<Vec<Anchor>>,
}

impl<'a> Global<'a> {
    /// Assembles and factors L_ff = sum_j w_j s^2 G_j G_j^T over the free vertices
    /// (sequentially, so the bits do not depend on the thread count), its fill-reducing
    /// order guided by the vertices' `positions`. With `with_faces` and a sliding
    /// boundary, the boundary faces' terms join (`super::faces`). The factor is kept in
    /// `precision`: Single for the loop's steps (`crate::linalg::cholesky`: half the
    /// memory; the next step corrects what one misses), Double for a step that must be
    /// exact.
    pub(super) fn new(
        problem: &'a Problem<'a>,
        grads: Vec<Matrix4x3<f64>>,
        unknowns: Unknowns,
        positions: &[Point],
        measure: Measure,
        with_faces: bool,
        precision: Precision,
    ) -> Result<Self, String> {
        let total: f64 = problem.reference.weight.iter().sum();
        let weight: Vec<f64> = problem.reference.weight.iter().map(|w| w / total).collect();
        let scale = (total / problem.tets.len().max(1) as f64).cbrt();
        let c: Vec<f64> = weight.iter().map(|w| w * scale * scale).collect();
        // faer reads the lower triangle: transpose the upper-triangle triplets
        let mut upper = crate::projection::qp::laplacian_upper(problem.tets, &grads, &c, &unknowns);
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
        let faces = problem
            .slide
            .filter(|s| with_faces && s.guard_folds && !s.tangent.faces.is_empty())
            .map(|s| FaceTerms::new(&s.tangent, total, scale));
        if let Some(f) = &faces {
            upper.extend(f.laplacian(&unknowns, scale));
        }
        let mut points = vec![[0.0; 3]; unknowns.count];
        for (p, i) in positions.iter().zip(&unknowns.index) {
            if let Some(i) = i {
                points[*i as usize] = *p;
            }
        }
        let factor = Cholesky::new(&upper, &points, precision).map_err(|e| format!("the Laplacian: {}", e))?;
        let incidence = incidence(problem.tets, problem.pinned.len());
        let anchors = Mutex::new(Vec::new());
        Ok(Global { problem, grads, weight, unknowns, scale, factor, incidence, mu, measure, faces, anchors })
    }

    /// The local step on map `w`: Pr onto each tet's K_aim (`aim[j]` x K) where needed,
    /// the energy, the rhs.
    pub(super) fn local(&self, w: &[Point], k: f64, aim: &[f64]) -> Local {
        let tets = self.problem.tets;
        // per tet: the correction C_j = T_j - B_j (None inside the aim cone), K estimate, det
        let per_tet: Vec<(Option<Matrix3<f64>>, f64, f64)> = tets
            .par_iter()
            .zip(self.grads.par_iter())
            .zip(aim.par_iter())
            .map(|((t, g), a)| {
                let b = nalgebra::Matrix3x4::from_fn(|r, c| w[t[c] as usize][r]) * g;
                local_projection(&b, self.measure.aimed(k, *a), self.measure)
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
        let face_energy = self.faces.as_ref().map_or(0.0, |f| {
            f.local(w, self.measure.aimed(k, FACE_AIM), self.measure, &self.unknowns, self.scale, &mut rhs)
        });
        Local {
            energy: energy + slide_energy + face_energy,
            rhs,
            projected,
            over,
            inverted,
            max_k,
            stubborn,
            volume,
            slide_excess,
        }
    }

    /// The sliding boundary's part of the local step: per sliding vertex the correction
    /// e_v = P_v(x_v) - x_v onto its set (band narrowed to BAND_AIM), added to `rhs` as
    /// mu_v s e_v (scaled units); returns its energy mu_v |e_v|^2 and the largest excess
    /// of a vertex over its exact set.
    pub(super) fn slide_terms(&self, w: &[Point], rhs: &mut Mat<f64>) -> (f64, f64) {
        let Some(slide) = self.problem.slide else { return (0.0, 0.0) };
        let s = self.scale;
        // (mu_v > 0 only for sliding vertices, which are unknowns)
        let mut anchors = self.anchors.lock().unwrap_or_else(|e| e.into_inner());
        anchors.resize(w.len(), Anchor::default());
        let terms: Vec<(usize, usize, Point, f64)> = anchors
            .par_iter_mut()
            .enumerate()
            .filter(|(v, _)| self.mu[*v] > 0.0)
            .filter_map(|(v, anchor)| {
                let i = self.unknowns.index[v]? as usize;
                let (target, excess) = slide.aim_near(v, &w[v], BAND_AIM, anchor);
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
    pub(super) fn rhs(&self, per_tet: &[(Option<Matrix3<f64>>, f64, f64)]) -> Mat<f64> {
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
    pub(super) fn step(&self, w: &[Point], mut rhs: Mat<f64>) -> Vec<Point> {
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

/// The boundary faces' terms aim at this fraction of the bound.
pub(super) const FACE_AIM: f64 = super::DEFAULT_AIM;

/// Sliding vertices aim at their band narrowed to this fraction of the deviation bound,
/// so the iterates enter the band instead of creeping towards its edge.
pub(super) const BAND_AIM: f64 = 0.9;

/// Weight of a sliding vertex's term relative to its row of the Laplacian.
pub(super) const SLIDE_WEIGHT: f64 = 1.0;

/// Per vertex: mu_v s^2 = SLIDE_WEIGHT x (L_ff)_vv for sliding vertices, 0 for others, so
/// each sliding term weighs about as much as the tets around the vertex.
pub(super) fn sliding_weights(problem: &Problem, upper: &[(u32, u32, f64)], unknowns: &Unknowns) -> Vec<f64> {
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

/// For one differential B: the correction Pr_{K_aim}(B) - B when B lies outside the aim
/// cone (or is inverted), else None; an estimate of K(B) (exact when the SSVD was
/// needed, else an upper bound below K_aim); and det B. With the isometric measure,
/// `k_aim` is S_aim, the set is sigma in [1/S_aim, S_aim] and the value is
/// max(sigma_1, 1/sigma_3), always from the SSVD.
pub(super) fn local_projection(b: &Matrix3<f64>, k_aim: f64, measure: Measure) -> (Option<Matrix3<f64>>, f64, f64) {
    let det = b.determinant();
    if measure == Measure::Isometric {
        let s = ssvd(b);
        let value = measure.of_sigma(&s.sigma);
        if value <= k_aim {
            return (None, value, det);
        }
        return (Some(s.compose(&measure.project(&s.sigma, k_aim)) - b), value, det);
    }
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
pub(super) const ESTIMATE_MARGIN: f64 = 1e-6;

/// K(B) = sqrt(lambda_1 / lambda_3) for the eigenvalues of M = B^T B: lambda_1 in closed
/// form (the trigonometric solution of the characteristic cubic), then lambda_2 and
/// lambda_3 from lambda_2 lambda_3 = det(B)^2 / lambda_1 and lambda_2 + lambda_3 =
/// (||cof B||_F^2 - lambda_2 lambda_3) / lambda_1 (`cof2` = ||cof B||_F^2), sums of squares
/// that keep their relative accuracy on flat tets. Much cheaper than the SSVD; the test
/// below bounds its error.
pub(super) fn distortion_estimate(b: &Matrix3<f64>, det: f64, cof2: f64) -> f64 {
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
