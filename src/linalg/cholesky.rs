//! The sparse Cholesky factor L L^T of a symmetric positive definite matrix (the
//! volume-weighted Laplacian of the fast method), with faer's supernodal factorisation.
//! The elimination order is the one of two with the smaller factor: faer's approximate
//! minimum degree (AMD), or the nested dissection of [`super::ordering`]. Neither wins
//! everywhere: nested dissection's factor is smaller on Table 2's unit cubes, AMD's on
//! the TetGen and CGAL meshes tried, and trying both costs little beside the factorisation
//! (measurements in benchmarks/results/tuning.md). Factoring and solving run
//! sequentially, so the choice and the bits do not depend on the thread count.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::Perm;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::SparseColMat;
use faer::{Conj, MatMut, Par, Side};

use crate::mesh::Point;

/// A factored matrix, ready for repeated solves.
pub(crate) struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl Cholesky {
    /// Factors the n x n matrix given by its upper-triangle entries (i <= j; repeated
    /// entries add up), whose unknowns sit at `points` (which guide the ordering).
    pub fn new(upper: &[(u32, u32, f64)], points: &[Point]) -> Result<Cholesky, String> {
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
        let mut values = vec![0.0; symbolic.len_val()];
        let mut scratch =
            MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()))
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
        Ok(Cholesky { symbolic, values })
    }

    /// Overwrites `rhs` (n x m) with A^-1 rhs.
    pub(crate) fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        let mut scratch = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), Par::Seq));
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut scratch),
        );
    }
}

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
    use super::Cholesky;
    use crate::linalg::test_util::Rng;
    use crate::mesh::Mesh;

    /// The solve against the residual A x - b, with A applied from its entries directly:
    /// a graph Laplacian of the cube mesh with random positive edge weights, plus a
    /// small diagonal shift, and three random right-hand sides.
    #[test]
    fn solves_a_mesh_laplacian() {
        let mesh = Mesh::unit_cube(6);
        let n = mesh.vertices.len();
        let mut rng = Rng::new(5);
        let mut upper = vec![];
        for t in &mesh.tets {
            for a in 0..4 {
                for b in a + 1..4 {
                    let (i, j) = (t[a].min(t[b]), t[a].max(t[b]));
                    let w = rng.range(0.5, 2.0);
                    upper.extend([(i, j, -w), (i, i, w), (j, j, w)]);
                }
            }
        }
        upper.extend((0..n as u32).map(|i| (i, i, 1e-3)));
        let factor = Cholesky::new(&upper, &mesh.vertices).unwrap();
        let b = faer::Mat::<f64>::from_fn(n, 3, |_, _| rng.range(-1.0, 1.0));
        let mut x = b.clone();
        factor.solve_in_place(x.as_mut());
        let mut ax = faer::Mat::<f64>::zeros(n, 3);
        for &(i, j, v) in &upper {
            for k in 0..3 {
                ax[(i as usize, k)] += v * x[(j as usize, k)];
                if i != j {
                    ax[(j as usize, k)] += v * x[(i as usize, k)];
                }
            }
        }
        let worst = (0..n)
            .flat_map(|i| (0..3).map(move |k| (i, k)))
            .map(|(i, k)| (ax[(i, k)] - b[(i, k)]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "residual {:e}", worst);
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
