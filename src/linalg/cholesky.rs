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
use faer::sparse::{SparseColMat, Triplet};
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
        // faer reads the lower triangle: transpose the upper-triangle entries
        let lower: Vec<Triplet<usize, usize, f64>> =
            upper.iter().map(|&(i, j, v)| Triplet::new(j as usize, i as usize, v)).collect();
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &lower).map_err(|e| format!("{:?}", e))?;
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
}
