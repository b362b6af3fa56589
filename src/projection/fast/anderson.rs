//! Anderson mixing of the fixed-point iteration w -> G(w) over the last few steps, and
//! the flattening of a map to the vector of its free coordinates that it works on.

use crate::mesh::Point;
use crate::projection::qp::Unknowns;

/// Anderson mixing over the last `window` fixed-point steps x -> g(x) with residual
/// f = g - x (type II, least squares on residual differences).
pub(crate) struct Anderson {
    pub(super) window: usize,
    pub(super) xs: Vec<Vec<f64>>,
    pub(super) gs: Vec<Vec<f64>>,
}

impl Anderson {
    pub(crate) fn new(window: usize) -> Anderson {
        Anderson { window, xs: Vec::new(), gs: Vec::new() }
    }

    pub(crate) fn clear(&mut self) {
        self.xs.clear();
        self.gs.clear();
    }

    /// Records the step x -> g and returns the mixed next iterate (g itself while the
    /// history is too short).
    pub(crate) fn mix(&mut self, x: Vec<f64>, g: Vec<f64>) -> Vec<f64> {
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

pub(super) fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// argmin_gamma || f - sum_i gamma_i df_i || by regularised normal equations (m <= 10).
pub(super) fn least_squares(df: &[Vec<f64>], f: &[f64]) -> Option<Vec<f64>> {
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
pub(super) fn flatten(w: &[Point], u: &Unknowns) -> Vec<f64> {
    w.iter().zip(&u.index).filter(|(_, i)| i.is_some()).flat_map(|(p, _)| p.iter().copied()).collect()
}

/// A map from `base` with its free vertices replaced by `x`.
pub(super) fn unflatten(base: &[Point], x: &[f64], u: &Unknowns) -> Vec<Point> {
    let mut next = base.to_vec();
    for (v, i) in u.index.iter().enumerate() {
        if let Some(i) = i {
            let i = *i as usize;
            next[v] = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
        }
    }
    next
}
