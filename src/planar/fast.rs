//! The fast method in 2D: per triangle the closest bounded 2x2 matrix T_j = Pr(B_j)
//! (Theorem 1 in 2D, `linalg::ssvd2`) aimed slightly inside the bound, then the map whose
//! differentials are closest to the T_j (one back-solve with the prefactored,
//! area-weighted Laplacian), accelerated by Anderson mixing and safeguarded by the
//! alternating-projection energy, as the 3D fast method does. Stops when the independent
//! certificate (`certify_planar`) holds.

use faer::Mat;
use nalgebra::Matrix2;
use rayon::prelude::*;

use super::Frames;
use crate::linalg::bounded::Measure;
use crate::linalg::cholesky::Cholesky;
use crate::linalg::ssvd2::{measure2, project2, ssvd2};
use crate::projection::certificate::{certify_planar, Certificate};
use crate::projection::fast::anderson::Anderson;
use crate::projection::{Ending, Last, StopReason};

/// What a planar run ended with.
pub struct PlanarOutcome {
    pub ending: Ending,
    pub vertices: Vec<[f64; 2]>,
    /// The iterate with the fewest triangles over the bound (none inverted when any was
    /// flip-free), and its certificate.
    pub best: Vec<[f64; 2]>,
    pub best_certificate: Certificate,
    pub iterations: usize,
}

/// The knobs, as the 3D fast method's.
#[derive(Clone, Debug)]
pub struct PlanarSettings {
    pub bound: f64,
    pub measure: Measure,
    pub aim: f64,
    pub window: usize,
    pub max_iterations: usize,
}

/// Iterations without a new low of triangles over the bound before giving up.
const LOW_PATIENCE: usize = 200;

/// Every this many iterations, triangles still over the bound aim 3% tighter and weigh
/// REWEIGHT times more in the global step (up to REWEIGHT_CAP times their area weight).
const TIGHTEN_EVERY: usize = 10;
const REWEIGHT: f64 = 4.0;
const REWEIGHT_CAP: f64 = 1e6;

/// Projects the planar map `source` of `triangles` (frames from the rest mesh) onto the
/// bounded maps, holding the vertices `fixed` where they are.
pub fn project_planar_fast(
    triangles: &[[u32; 3]],
    frames: &Frames,
    fixed: &[bool],
    source: &[[f64; 2]],
    s: &PlanarSettings,
    progress: &mut dyn FnMut(usize, &Certificate),
) -> Result<PlanarOutcome, String> {
    let n = source.len();
    let mut index = vec![None; n];
    let mut count = 0u32;
    for v in 0..n {
        if !fixed[v] {
            index[v] = Some(count);
            count += 1;
        }
    }
    let total: f64 = frames.weight.iter().sum();
    let mut wt: Vec<f64> = frames.weight.iter().map(|a| a / total).collect();
    let points: Vec<[f64; 3]> = (0..n).filter(|&v| !fixed[v]).map(|v| [source[v][0], source[v][1], 0.0]).collect();
    let factorize = |wt: &[f64]| -> Result<Cholesky, String> {
        let mut upper = Vec::new();
        for (j, t) in triangles.iter().enumerate() {
            let g = &frames.grads[j];
            for a in 0..3 {
                for b in 0..3 {
                    if let (Some(ia), Some(ib)) = (index[t[a] as usize], index[t[b] as usize]) {
                        if ia <= ib {
                            upper.push((ia, ib, wt[j] * g.row(a).dot(&g.row(b))));
                        }
                    }
                }
            }
        }
        Cholesky::new(&upper, &points, crate::linalg::cholesky::Precision::Double)
            .map_err(|e| format!("the Laplacian: {}", e))
    };
    let mut factor = factorize(&wt)?;
    let mut aim = vec![s.aim; triangles.len()];
    let local = |w: &[[f64; 2]], aim: &[f64], wt: &[f64]| -> Local {
        let per: Vec<(Option<Matrix2<f64>>, f64)> = triangles
            .par_iter()
            .enumerate()
            .map(|(j, t)| {
                let b = frames.differential(w, t, j);
                let sv = ssvd2(&b);
                // mirrored frames carry the orientation: a good triangle has det B > 0 either way
                let value = measure2(s.measure, &sv.sigma);
                let target = s.measure.aimed(s.bound, aim[j]);
                if value <= target {
                    return (None, value);
                }
                (Some(sv.compose(&project2(s.measure, &sv.sigma, target)) - b), value)
            })
            .collect();
        let energy = per.iter().zip(wt).map(|(p, w)| p.0.map_or(0.0, |c| w * c.norm_squared())).sum();
        let stubborn: Vec<bool> = per.iter().map(|p| !(p.1 <= s.bound)).collect();
        let mut rhs = Mat::<f64>::zeros(count as usize, 2);
        for (j, t) in triangles.iter().enumerate() {
            if let Some(c) = per[j].0 {
                let m = c * frames.grads[j].transpose() * wt[j]; // 2x3: column a for vertex a
                for a in 0..3 {
                    if let Some(i) = index[t[a] as usize] {
                        rhs[(i as usize, 0)] += m[(0, a)];
                        rhs[(i as usize, 1)] += m[(1, a)];
                    }
                }
            }
        }
        Local { energy, stubborn, rhs }
    };
    let step = |factor: &Cholesky, w: &[[f64; 2]], mut rhs: Mat<f64>| -> Vec<[f64; 2]> {
        factor.solve_in_place(rhs.as_mut());
        w.iter()
            .zip(&index)
            .map(|(p, i)| match i {
                Some(i) => [p[0] + rhs[(*i as usize, 0)], p[1] + rhs[(*i as usize, 1)]],
                None => *p,
            })
            .collect()
    };
    let flat = |w: &[[f64; 2]]| -> Vec<f64> {
        w.iter().zip(&index).filter(|(_, i)| i.is_some()).flat_map(|(p, _)| [p[0], p[1]]).collect()
    };
    let unflat = |base: &[[f64; 2]], x: &[f64]| -> Vec<[f64; 2]> {
        let mut out = base.to_vec();
        for (v, i) in index.iter().enumerate() {
            if let Some(i) = i {
                out[v] = [x[2 * *i as usize], x[2 * *i as usize + 1]];
            }
        }
        out
    };
    let certify = |w: &[[f64; 2]]| certify_planar(w, triangles, frames, s.bound, s.measure);
    let mut w = source.to_vec();
    let mut cert = certify(&w);
    let (mut best, mut best_cert) = (w.clone(), cert);
    let better = |c: &Certificate, b: &Certificate| (c.inverted, c.over_bound) < (b.inverted, b.over_bound);
    if cert.holds() {
        return Ok(PlanarOutcome {
            ending: Ending::Certified,
            vertices: w,
            best,
            best_certificate: best_cert,
            iterations: 0,
        });
    }
    let mut anderson = Anderson::new(s.window);
    let mut cur = local(&w, &aim, &wt);
    let mut accepted = cur.energy;
    let (mut low, mut low_at) = (usize::MAX, 0);
    for it in 1..=s.max_iterations {
        let plain = step(&factor, &w, cur.rhs);
        let mixed = unflat(&w, &anderson.mix(flat(&w), flat(&plain)));
        let mut next_local = local(&mixed, &aim, &wt);
        let mut next = mixed;
        if next_local.energy > accepted {
            anderson.clear();
            next_local = local(&plain, &aim, &wt);
            next = plain;
        }
        accepted = next_local.energy;
        w = next;
        cur = next_local;
        cert = certify(&w);
        progress(it, &cert);
        if better(&cert, &best_cert) {
            (best, best_cert) = (w.clone(), cert);
        }
        if cert.holds() {
            return Ok(PlanarOutcome {
                ending: Ending::Certified,
                vertices: w,
                best,
                best_certificate: best_cert,
                iterations: it,
            });
        }
        if it % TIGHTEN_EVERY == 0 {
            for (a, &st) in aim.iter_mut().zip(&cur.stubborn) {
                if st && *a > 0.5 {
                    *a = (*a * 0.97).max(0.5);
                }
            }
            // small triangles weigh little in the area-weighted global step: the stubborn
            // ones weigh more each round (the factorisation is cheap in 2D)
            let mut reweighted = false;
            for (j, &st) in cur.stubborn.iter().enumerate() {
                if st && wt[j] < REWEIGHT_CAP * frames.weight[j] / total {
                    wt[j] *= REWEIGHT;
                    reweighted = true;
                }
            }
            if reweighted {
                factor = factorize(&wt)?;
            }
            anderson.clear();
            cur = local(&w, &aim, &wt);
            accepted = cur.energy;
        }
        let bad = cert.over_bound;
        if bad + (low / 100).max(1) <= low {
            (low, low_at) = (bad, it);
        } else if it - low_at >= LOW_PATIENCE {
            let last = Last::from(&cert);
            let why = StopReason::NoNewLow { iterations: it, patience: LOW_PATIENCE, low, low_at, last };
            return Ok(PlanarOutcome {
                ending: Ending::NotReached(why),
                vertices: w,
                best,
                best_certificate: best_cert,
                iterations: it,
            });
        }
    }
    let why = StopReason::OutOfIterations { iterations: s.max_iterations, last: Last::from(&cert) };
    Ok(PlanarOutcome {
        ending: Ending::NotReached(why),
        vertices: w,
        best,
        best_certificate: best_cert,
        iterations: s.max_iterations,
    })
}

struct Local {
    energy: f64,
    stubborn: Vec<bool>,
    rhs: Mat<f64>,
}
