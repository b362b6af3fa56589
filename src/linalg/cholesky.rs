//! The sparse Cholesky factor L L^T of a symmetric positive definite matrix (the
//! volume-weighted Laplacian of the fast method), with faer's supernodal factorisation.
//! The elimination order is the one of two with the smaller factor: faer's approximate
//! minimum degree (AMD), or the nested dissection of [`super::ordering`]. Neither wins
//! everywhere: nested dissection's factor is smaller on large meshes (Table 2's unit
//! cubes, a 1M-tet CGAL mesh, where it is half AMD's), AMD's on small and mid-size ones,
//! and trying both costs little beside the factorisation (measurements in
//! benchmarks/results/tuning.md). Factoring and solving run
//! sequentially, so the choice and the bits do not depend on the thread count.
//!
//! The factor may be kept in single precision (`Precision::Single`): half the memory,
//! and a factorisation that takes about two thirds of the time. Each solve is then
//! refined once: x = L^-T L^-1 b in single precision, then x += L^-T L^-1 (b - A x) with
//! the residual in double precision, which leaves about the square of the single solve's
//! relative error (1e-7 where that is 1e-4). Two single-precision solves read as many
//! bytes as one in double precision, so a refined solve costs about what a double one
//! does. The single solve alone was not enough: on Table 2's large deformations the fast
//! method's Anderson acceleration then took two or three times the iterations
//! (benchmarks/results/tuning.md). A single-precision factor is kept only when a refined
//! test solve recovers a known vector within `SINGLE_TOLERANCE`; an ill-conditioned
//! matrix gets a double-precision one.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::Perm;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::SparseColMat;
use faer::{Conj, MatMut, Par, Side};

use crate::mesh::Point;

/// The precision a factor is asked to be kept in (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Precision {
    /// f32, each solve refined once, when the refined test solve allows it, else f64:
    /// for solves that need not be exact to the last bits (the fast method's global
    /// step, whose next step corrects what this one missed).
    Single,
    /// f64: for solves that must be accurate.
    Double,
}

/// The factor's entries, in the precision it was kept in; a single-precision factor
/// keeps the matrix (its lower triangle) for the residuals of the refinement.
enum Values {
    Single(Vec<f32>, SparseColMat<usize, f64>),
    Double(Vec<f64>),
}

/// A factored matrix, ready for repeated solves.
pub(crate) struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Values,
}

/// The largest relative error (2-norm) of the refined test solve with which a
/// single-precision factor is kept.
const SINGLE_TOLERANCE: f64 = 1e-5;

impl Cholesky {
    /// Factors the n x n matrix given by its upper-triangle entries (i <= j; repeated
    /// entries add up), whose unknowns sit at `points` (which guide the ordering), in
    /// `precision`.
    pub fn new(upper: &[(u32, u32, f64)], points: &[Point], precision: Precision) -> Result<Cholesky, String> {
        let n = points.len();
        let a = lower_columns(n, upper)?;
        let analyse = |ordering: SymmetricOrdering<'_, usize>| {
            factorize_symbolic_cholesky(a.symbolic(), Side::Lower, ordering, CholeskySymbolicParams::default())
                .map_err(|e| format!("{:?}", e))
        };
        // the two candidates side by side (each sequential: the choice and the bits do
        // not depend on the thread count)
        let (amd, dissection) = rayon::join(
            || analyse(SymmetricOrdering::Amd),
            || analyse(SymmetricOrdering::Custom(dissection_order(upper, points).as_ref())),
        );
        let (amd, dissection) = (amd?, dissection?);
        let symbolic = if dissection.len_val() < amd.len_val() { dissection } else { amd };
        if precision == Precision::Single {
            let single = SparseColMat::new(
                a.symbolic().to_owned().map_err(|e| format!("{:?}", e))?,
                a.val().iter().map(|&v| v as f32).collect(),
            );
            if let Ok(values) = factor_single(&symbolic, &single) {
                drop(single);
                let factor = Cholesky { symbolic, values: Values::Single(values, a) };
                if factor.test_error() <= SINGLE_TOLERANCE {
                    return Ok(factor);
                }
                let Cholesky { symbolic, values: Values::Single(single, a) } = factor else { unreachable!() };
                // freed before the double-precision factor is made, not after
                drop(single);
                let values = factor_double(&symbolic, &a)?;
                return Ok(Cholesky { symbolic, values: Values::Double(values) });
            }
        }
        let values = factor_double(&symbolic, &a)?;
        Ok(Cholesky { symbolic, values: Values::Double(values) })
    }

    /// Whether the factor is kept in single precision.
    #[cfg(test)]
    pub(crate) fn is_single(&self) -> bool {
        matches!(self.values, Values::Single(..))
    }

    /// Overwrites `rhs` (n x m) with A^-1 rhs (refined once with a single-precision
    /// factor).
    pub(crate) fn solve_in_place(&self, mut rhs: MatMut<'_, f64>) {
        match &self.values {
            Values::Double(values) => solve_double(&self.symbolic, values, rhs),
            Values::Single(values, a) => {
                let (n, m) = (rhs.nrows(), rhs.ncols());
                let mut single = faer::Mat::<f32>::from_fn(n, m, |i, j| rhs[(i, j)] as f32);
                solve_single(&self.symbolic, values, single.as_mut());
                let x = faer::Mat::<f64>::from_fn(n, m, |i, j| single[(i, j)] as f64);
                let ax = apply(a, &x);
                let mut r = faer::Mat::<f32>::from_fn(n, m, |i, j| (rhs[(i, j)] - ax[(i, j)]) as f32);
                solve_single(&self.symbolic, values, r.as_mut());
                for j in 0..rhs.ncols() {
                    for i in 0..rhs.nrows() {
                        rhs[(i, j)] = x[(i, j)] + r[(i, j)] as f64;
                    }
                }
            }
        }
    }

    /// |x - y| / |y| for x the solve of A y, y a fixed vector with entries in [-1, 1]
    /// (0 for a double-precision factor, which is not tested).
    fn test_error(&self) -> f64 {
        let Values::Single(_, a) = &self.values else { return 0.0 };
        let n = a.ncols();
        let y: Vec<f64> = (0..n).map(|i| ((i as f64 + 1.0) * 0.618_033_988_749_894_9).fract() * 2.0 - 1.0).collect();
        let mut x = apply(a, &faer::Mat::<f64>::from_fn(n, 1, |i, _| y[i]));
        self.solve_in_place(x.as_mut());
        let error: f64 = (0..n).map(|i| (x[(i, 0)] - y[i]).powi(2)).sum();
        let norm: f64 = y.iter().map(|v| v * v).sum();
        let relative = (error / norm).sqrt();
        if relative.is_nan() {
            f64::INFINITY
        } else {
            relative
        }
    }
}

/// A x for the symmetric A whose lower triangle is `a` (sequential: the same bits for
/// any thread count).
fn apply(a: &SparseColMat<usize, f64>, x: &faer::Mat<f64>) -> faer::Mat<f64> {
    let mut ax = faer::Mat::<f64>::zeros(x.nrows(), x.ncols());
    for c in 0..a.ncols() {
        for (&r, &v) in a.symbolic().row_idx_of_col_raw(c).iter().zip(a.val_of_col(c)) {
            for k in 0..x.ncols() {
                ax[(r, k)] += v * x[(c, k)];
                if r != c {
                    ax[(c, k)] += v * x[(r, k)];
                }
            }
        }
    }
    ax
}

/// `$factor`: the numeric factor of `a` (lower triangle) by `symbolic`; `$solve`:
/// overwrites `rhs` with A^-1 rhs for that factor (`values`). One pair per precision
/// (faer does not export the trait its sparse Cholesky is generic over).
macro_rules! numeric {
    ($factor:ident, $solve:ident, $t:ty) => {
        fn $factor(symbolic: &SymbolicCholesky<usize>, a: &SparseColMat<usize, $t>) -> Result<Vec<$t>, String> {
            let mut values = vec![0.0 as $t; symbolic.len_val()];
            let mut scratch =
                MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<$t>(Par::Seq, Default::default()))
                    .map_err(|e| format!("{:?}", e))?;
            symbolic
                .factorize_numeric_llt(
                    &mut values,
                    a.as_ref(),
                    Side::Lower,
                    LltRegularization::default(),
                    Par::Seq,
                    MemStack::new(&mut scratch),
                    Default::default(),
                )
                .map_err(|e| format!("the matrix is not positive definite: {:?}", e))?;
            Ok(values)
        }

        fn $solve(symbolic: &SymbolicCholesky<usize>, values: &[$t], rhs: MatMut<'_, $t>) {
            let mut scratch = MemBuffer::new(symbolic.solve_in_place_scratch::<$t>(rhs.ncols(), Par::Seq));
            LltRef::new(symbolic, values).solve_in_place_with_conj(
                Conj::No,
                rhs,
                Par::Seq,
                MemStack::new(&mut scratch),
            );
        }
    };
}

numeric!(factor_single, solve_single, f32);
numeric!(factor_double, solve_double, f64);

/// The lower triangle (faer's side) of the n x n symmetric matrix given by its
/// upper-triangle entries (i <= j; repeated entries add up, in the order given), in
/// compressed columns: a counting sort of the entries by column, then each column, a
/// few dozen entries, sorted by row and its repeats summed. Linear in the entries,
/// where faer's triplet constructor sorts all of them at once, a fifth of the setup at
/// 1M tets (benchmarks/results/tuning.md).
fn lower_columns(n: usize, upper: &[(u32, u32, f64)]) -> Result<SparseColMat<usize, f64>, String> {
    if let Some(&(i, j, _)) = upper.iter().find(|&&(i, j, _)| i > j || j as usize >= n) {
        return Err(format!("entry ({}, {}) is not in the upper triangle of a {} x {} matrix", i, j, n, n));
    }
    let mut start = vec![0usize; n + 1];
    for &(i, _, _) in upper {
        start[i as usize + 1] += 1;
    }
    for c in 0..n {
        start[c + 1] += start[c];
    }
    let mut next = start.clone();
    let mut by_column = vec![(0u32, 0.0); upper.len()];
    for &(i, j, v) in upper {
        by_column[next[i as usize]] = (j, v);
        next[i as usize] += 1;
    }
    let (mut col_ptr, mut rows, mut values) = (Vec::with_capacity(n + 1), Vec::new(), Vec::new());
    col_ptr.push(0);
    for c in 0..n {
        let column = &mut by_column[start[c]..start[c + 1]];
        // stable: repeats are summed in the order they were given
        column.sort_by_key(|&(row, _)| row);
        for &(row, v) in column.iter() {
            let repeat = rows.len() > col_ptr[c] && rows.last() == Some(&(row as usize));
            match values.last_mut() {
                Some(last) if repeat => *last += v,
                _ => {
                    rows.push(row as usize);
                    values.push(v);
                }
            }
        }
        col_ptr.push(rows.len());
    }
    let symbolic = faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, rows);
    Ok(SparseColMat::new(symbolic, values))
}

/// The nested-dissection order of the unknowns of the matrix with upper-triangle entries
/// `upper`, as a permutation.
fn dissection_order(upper: &[(u32, u32, f64)], points: &[Point]) -> Perm<usize> {
    let edges: Vec<(u32, u32)> = upper.iter().filter(|(i, j, _)| i != j).map(|&(i, j, _)| (i, j)).collect();
    let order = super::ordering::nested_dissection(points, &edges);
    let mut inverse = vec![0usize; order.len()];
    for (k, &v) in order.iter().enumerate() {
        inverse[v] = k;
    }
    let n = order.len();
    Perm::new_checked(order.into_boxed_slice(), inverse.into_boxed_slice(), n)
}

#[cfg(test)]
mod tests {
    use super::{Cholesky, Precision, SINGLE_TOLERANCE};
    use crate::linalg::test_util::Rng;
    use crate::mesh::{Mesh, Point};

    /// A graph Laplacian of the cube mesh with random positive edge weights, plus
    /// `shift` on the diagonal, as upper-triangle entries, and the unknowns' positions.
    /// With `held`, vertex 0 is held (its row and column dropped, the others numbered
    /// from 0), as the fast method holds one vertex of a free mesh.
    fn laplacian(shift: f64, held: bool) -> (Vec<Point>, Vec<(u32, u32, f64)>) {
        let mesh = Mesh::unit_cube(6);
        let first = held as u32;
        let mut rng = Rng::new(5);
        let mut upper = vec![];
        for t in &mesh.tets {
            for a in 0..4 {
                for b in a + 1..4 {
                    let (i, j) = (t[a].min(t[b]), t[a].max(t[b]));
                    let w = rng.range(0.5, 2.0);
                    if i >= first {
                        upper.extend([(i - first, j - first, -w), (i - first, i - first, w)]);
                    }
                    upper.push((j - first, j - first, w));
                }
            }
        }
        let points = mesh.vertices[first as usize..].to_vec();
        upper.extend((0..points.len() as u32).map(|i| (i, i, shift)));
        (points, upper)
    }

    /// Three right-hand sides with entries in [-1, 1], and their solves by `factor`.
    fn solved(factor: &Cholesky, n: usize) -> (faer::Mat<f64>, faer::Mat<f64>) {
        let mut rng = Rng::new(11);
        let b = faer::Mat::<f64>::from_fn(n, 3, |_, _| rng.range(-1.0, 1.0));
        let mut x = b.clone();
        factor.solve_in_place(x.as_mut());
        (b, x)
    }

    /// A x, with A applied from its upper-triangle entries directly.
    fn apply(upper: &[(u32, u32, f64)], x: &faer::Mat<f64>) -> faer::Mat<f64> {
        let mut ax = faer::Mat::<f64>::zeros(x.nrows(), x.ncols());
        for &(i, j, v) in upper {
            for k in 0..x.ncols() {
                ax[(i as usize, k)] += v * x[(j as usize, k)];
                if i != j {
                    ax[(j as usize, k)] += v * x[(i as usize, k)];
                }
            }
        }
        ax
    }

    /// The energy norm sqrt(x^T A x), summed over the columns.
    fn energy(upper: &[(u32, u32, f64)], x: &faer::Mat<f64>) -> f64 {
        let ax = apply(upper, x);
        (0..x.nrows())
            .flat_map(|i| (0..x.ncols()).map(move |k| (i, k)))
            .map(|(i, k)| x[(i, k)] * ax[(i, k)])
            .sum::<f64>()
            .sqrt()
    }

    /// The solve against the residual A x - b.
    #[test]
    fn solves_a_mesh_laplacian() {
        let (points, upper) = laplacian(1e-3, false);
        let n = points.len();
        let factor = Cholesky::new(&upper, &points, Precision::Double).unwrap();
        assert!(!factor.is_single());
        let (b, x) = solved(&factor, n);
        let ax = apply(&upper, &x);
        let worst = (0..n)
            .flat_map(|i| (0..3).map(move |k| (i, k)))
            .map(|(i, k)| (ax[(i, k)] - b[(i, k)]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "residual {:e}", worst);
    }

    /// A single-precision factor of a Laplacian with one vertex held is kept, and its
    /// refined solves agree with the double-precision ones within `SINGLE_TOLERANCE` in
    /// the energy norm (which measures the differentials of a map, what the fast method's
    /// steps are for), relative, but not bit for bit (so it is not a double factor in
    /// disguise).
    #[test]
    fn a_single_precision_factor_solves_within_its_tolerance() {
        let (points, upper) = laplacian(0.0, true);
        let n = points.len();
        let single = Cholesky::new(&upper, &points, Precision::Single).unwrap();
        assert!(single.is_single());
        let double = Cholesky::new(&upper, &points, Precision::Double).unwrap();
        let ((_, xs), (_, xd)) = (solved(&single, n), solved(&double, n));
        let relative = energy(&upper, &(&xs - &xd)) / energy(&upper, &xd);
        assert!(relative <= SINGLE_TOLERANCE && relative > 0.0, "relative difference {:e}", relative);
    }

    /// With a shift of 1e-12 the Laplacian's condition number is near 1e13, beyond single
    /// precision: a request for a single-precision factor gets the double one, the same
    /// bits as asking for it.
    #[test]
    fn an_ill_conditioned_matrix_gets_a_double_precision_factor() {
        let (points, upper) = laplacian(1e-12, false);
        let n = points.len();
        let asked_single = Cholesky::new(&upper, &points, Precision::Single).unwrap();
        assert!(!asked_single.is_single());
        let double = Cholesky::new(&upper, &points, Precision::Double).unwrap();
        let ((_, xs), (_, xd)) = (solved(&asked_single, n), solved(&double, n));
        assert!((0..n).all(|i| (0..3).all(|k| xs[(i, k)].to_bits() == xd[(i, k)].to_bits())));
    }

    /// The compressed columns against a dense sum of the same entries, repeats and all,
    /// read back through faer; an entry below the diagonal is refused.
    #[test]
    fn lower_columns_sum_the_entries_into_the_lower_triangle() {
        let n = 9;
        let mut rng = Rng::new(17);
        let mut upper = vec![];
        let mut dense = vec![vec![0.0; n]; n];
        for _ in 0..200 {
            let (a, b) = ((rng.uniform() * n as f64) as u32 % n as u32, (rng.uniform() * n as f64) as u32 % n as u32);
            let (i, j, v) = (a.min(b), a.max(b), rng.range(-1.0, 1.0));
            upper.push((i, j, v));
            dense[j as usize][i as usize] += v;
        }
        let m = super::lower_columns(n, &upper).unwrap();
        let mut seen = vec![vec![0.0; n]; n];
        let columns = (0..n).map(|c| (c, m.symbolic().row_idx_of_col_raw(c), m.val_of_col(c)));
        for (c, rows, values) in columns {
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "column {} rows not strictly increasing", c);
            for (&r, &v) in rows.iter().zip(values) {
                assert!(r >= c);
                seen[r][c] = v;
            }
        }
        for (r, (got, want)) in seen.iter().zip(&dense).enumerate() {
            for (c, (a, b)) in got.iter().zip(want).enumerate() {
                assert!((a - b).abs() < 1e-12, "({}, {})", r, c);
            }
        }
        assert!(super::lower_columns(n, &[(3, 2, 1.0)]).is_err());
        assert!(super::lower_columns(n, &[(2, 9, 1.0)]).is_err());
    }
}
