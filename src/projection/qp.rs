//! Assembly of the convex QP of one iteration of Algorithm 1 (paper Sections 4 and 4.5).
//!
//! Unknowns are the displacements d = w - w^n of the free vertices (pinned vertices and
//! one gauge vertex per connected component are eliminated), coordinate-major:
//! unknown (v, k) sits at k * n_free + index(v). Because B_j^n is itself the
//! differential of Psi^n, the objective Dist(Psi w, Psi^n)^2 = sum_j |t_j| ||B_j(d)||_F^2
//! is d^T L d per coordinate, with L = sum_j |t_j| G_j G_j^T the volume-weighted
//! Laplacian (G_j = D R_j^-1 the tet's gradient operator): no linear term at all.
//! Constraints, per tet with a free vertex: the diagonal x of U_j^T B_j(w) V_j obeys
//! x_1 <= K x_3 (Section 4.5), or all six x_k <= K x_l; x(w^n) = sigma_j, so each row is
//! a^T d <= K sigma_3 - sigma_1 (resp. K sigma_l - sigma_k).
//!
//! All quantities are scaled by a length `s` (the cube root of the reference volume)
//! so that the solver sees O(1) numbers: the unknowns are d / s.

use crate::linalg::bounded::Measure;
use clarabel::algebra::CscMatrix;
use nalgebra::{Matrix3, Matrix4x3, Vector3};
use rayon::prelude::*;

use crate::boundary::slide::{Linearised, Slide};

use crate::linalg::ssvd::Ssvd;

/// (row, column, value) entries of a sparse matrix.
pub(crate) type Triplets = Vec<(u32, u32, f64)>;

/// Which inequalities of Algorithm 1 each tet contributes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Constraints {
    /// x_1 <= K x_3 only (the paper's Section 4.5 choice: one row per tet).
    Single,
    /// All six x_k <= K x_l, k != l (Algorithm 1 as printed).
    All,
}

/// The gradient operator G_j = D R_j^-1 (4x3): B_j(w) = [w_a w_b w_c w_d] G_j.
pub(crate) fn gradient_operator(r_inv: &Matrix3<f64>) -> Matrix4x3<f64> {
    let d = Matrix4x3::new(-1.0, -1.0, -1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    d * r_inv
}

/// The numbering of the unknowns: `index[v]` is vertex v's unknown, None if eliminated.
#[derive(Clone, Debug)]
pub struct Unknowns {
    pub index: Vec<Option<u32>>,
    pub count: usize,
}

impl Unknowns {
    /// Numbers the vertices not marked `fixed`, in vertex order.
    pub fn new(fixed: &[bool]) -> Unknowns {
        let mut count = 0;
        let index = fixed
            .iter()
            .map(|&f| {
                (!f).then(|| {
                    count += 1;
                    (count - 1) as u32
                })
            })
            .collect();
        Unknowns { index, count }
    }
}

/// Triplets (row, col, value) summed into a CSC matrix of the given shape. Sorting by
/// (col, row) and then summing in input order keeps the result independent of threads.
pub(crate) fn csc_from_triplets(rows: usize, cols: usize, mut t: Triplets) -> CscMatrix<f64> {
    t.sort_by_key(|&(r, c, _)| (c, r));
    let mut colptr = vec![0usize; cols + 1];
    let mut rowval = Vec::with_capacity(t.len());
    let mut nzval: Vec<f64> = Vec::with_capacity(t.len());
    let mut last: Option<(u32, u32)> = None;
    for (r, c, v) in t {
        if last == Some((r, c)) {
            *nzval.last_mut().expect("an entry exists") += v;
            continue;
        }
        last = Some((r, c));
        rowval.push(r as usize);
        nzval.push(v);
        colptr[c as usize + 1] += 1;
    }
    for c in 0..cols {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// The upper triangle (row <= col) of L_ff = sum_j c_j G_j G_j^T over the unknowns of
/// one coordinate, as triplets in tet order (duplicates are summed by the consumer).
pub(crate) fn laplacian_upper(tets: &[[u32; 4]], grads: &[Matrix4x3<f64>], c: &[f64], u: &Unknowns) -> Triplets {
    tets.par_iter()
        .enumerate()
        .flat_map_iter(|(j, tet)| {
            let g = &grads[j];
            let mut out = Vec::with_capacity(10);
            for a in 0..4 {
                for b in 0..4 {
                    if let (Some(ia), Some(ib)) = (u.index[tet[a] as usize], u.index[tet[b] as usize]) {
                        if ia <= ib {
                            out.push((ia, ib, c[j] * g.row(a).dot(&g.row(b))));
                        }
                    }
                }
            }
            out.into_iter()
        })
        .collect()
}

/// The objective's Hessian P = 2 s^2 / V blockdiag(L, L, L), upper triangle, for
/// unknowns d / s (V = total weight, so Dist is volume-normalised).
pub(crate) fn hessian(
    tets: &[[u32; 4]],
    grads: &[Matrix4x3<f64>],
    weight: &[f64],
    u: &Unknowns,
    s: f64,
) -> CscMatrix<f64> {
    let total: f64 = weight.iter().sum();
    let c: Vec<f64> = weight.iter().map(|w| 2.0 * s * s * w / total).collect();
    let one = laplacian_upper(tets, grads, &c, u);
    let n = u.count as u32;
    let blocks = (0..3).flat_map(|k| one.iter().map(move |&(i, j, v)| (i + k * n, j + k * n, v))).collect();
    csc_from_triplets(3 * u.count, 3 * u.count, blocks)
}

/// The linear term q for the objective Dist(Psi w, Phi)^2 with Phi = `target`, in the
/// unknowns d / s around `current`: q = -(2 s / V) sum_j |t_j| G_j C_j^T per vertex and
/// coordinate, C_j = B_j(target) - B_j(current). With it, `hessian` and `constraints`
/// describe a QP that pulls `current` back towards `target`.
pub(crate) fn linear_term(
    tets: &[[u32; 4]],
    grads: &[Matrix4x3<f64>],
    weight: &[f64],
    u: &Unknowns,
    s: f64,
    target: &[[f64; 3]],
    current: &[[f64; 3]],
) -> Vec<f64> {
    let total: f64 = weight.iter().sum();
    let n = u.count;
    let mut q = vec![0.0; 3 * n];
    for (j, t) in tets.iter().enumerate() {
        let c =
            nalgebra::Matrix3x4::from_fn(|k, corner| target[t[corner] as usize][k] - current[t[corner] as usize][k])
                * grads[j];
        let gc = grads[j] * c.transpose(); // 4x3: corner x coordinate
        for (corner, &v) in t.iter().enumerate() {
            if let Some(i) = u.index[v as usize] {
                for k in 0..3 {
                    q[k * n + i as usize] -= 2.0 * s / total * weight[j] * gc[(corner, k)];
                }
            }
        }
    }
    q
}

/// The set each tet's frame diagonal x = diag(U_j^T B_j V_j) is held in: the cone D_K
/// (`Measure::Distortion`, eq. 10) or the cube 1/S <= x_i <= S (`Measure::Isometric`,
/// Section 4.4), with `bound` = K or S, and which of its rows each tet gets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    pub bound: f64,
    pub measure: Measure,
    pub which: Constraints,
}

/// One inequality on a tet's frame diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Row {
    /// x_a <= K x_b.
    Ratio(usize, usize),
    /// x_a <= S.
    Upper(usize),
    /// x_a >= 1/S.
    Lower(usize),
}

/// The rows of each tet, 0-based: Section 4.5's single row x_1 <= K x_3 (for the cube:
/// x_1 <= S and x_3 >= 1/S, the largest and smallest), or all of them.
fn rows_of(cone: &Cone) -> &'static [Row] {
    use Row::*;
    match (cone.measure, cone.which) {
        (Measure::Distortion, Constraints::Single) => &[Ratio(0, 2)],
        (Measure::Distortion, Constraints::All) => {
            &[Ratio(0, 1), Ratio(0, 2), Ratio(1, 0), Ratio(1, 2), Ratio(2, 0), Ratio(2, 1)]
        }
        (Measure::Isometric, Constraints::Single) => &[Upper(0), Lower(2)],
        (Measure::Isometric, Constraints::All) => &[Upper(0), Upper(1), Upper(2), Lower(0), Lower(1), Lower(2)],
    }
}

impl Row {
    /// Whether the frame diagonal `x` satisfies the row.
    fn holds(&self, x: &Vector3<f64>, bound: f64) -> bool {
        match *self {
            Row::Ratio(a, b) => x[a] <= bound * x[b],
            Row::Upper(a) => x[a] <= bound,
            Row::Lower(a) => x[a] >= 1.0 / bound,
        }
    }
}

/// The tets that get constraint rows: those with a free vertex whose differential is
/// inverted or has K(B_j) > screen x K (screen = 0 keeps them all). Far inside the cone
/// a row cannot bind for a small step; `violated` catches the ones that would.
pub(crate) fn screened_tets(tets: &[[u32; 4]], svd: &[Ssvd], u: &Unknowns, cone: &Cone, screen: f64) -> Vec<u32> {
    let inside = cone.measure.aimed(cone.bound, screen);
    (0..tets.len() as u32)
        .filter(|&j| tets[j as usize].iter().any(|&v| u.index[v as usize].is_some()))
        .filter(|&j| {
            let sg = &svd[j as usize].sigma;
            match cone.measure {
                Measure::Distortion => !(sg[2] > 0.0) || !(sg[0] <= screen * cone.bound * sg[2]),
                Measure::Isometric => screen == 0.0 || !(cone.measure.of_sigma(sg) <= inside),
            }
        })
        .collect()
}

/// The tets outside `with_rows` whose rows the map `w` violates (x_a > K x_b on the
/// diagonal of U_j^T B_j(w) V_j, with the frames of this iteration).
pub(crate) fn violated(
    w: &[[f64; 3]],
    tets: &[[u32; 4]],
    grads: &[Matrix4x3<f64>],
    svd: &[Ssvd],
    with_rows: &[u32],
    cone: &Cone,
) -> Vec<u32> {
    let mut has = vec![false; tets.len()];
    with_rows.iter().for_each(|&j| has[j as usize] = true);
    (0..tets.len() as u32)
        .into_par_iter()
        .filter(|&j| !has[j as usize])
        .filter(|&j| {
            let t = &tets[j as usize];
            let b = nalgebra::Matrix3x4::from_fn(|r, c| w[t[c] as usize][r]) * grads[j as usize];
            let sv = &svd[j as usize];
            let x = Vector3::from_fn(|i, _| (sv.u.column(i).transpose() * b * sv.v.column(i))[0]);
            rows_of(cone).iter().any(|r| !r.holds(&x, cone.bound))
        })
        .collect()
}

/// The constraint rows A d/s <= b, one block per tet in `active`. Returns A, b and, per
/// row, the tet it belongs to.
#[allow(clippy::too_many_arguments)] // the problem (four), the cone (three) and the rows wanted
pub fn constraints(
    tets: &[[u32; 4]],
    grads: &[Matrix4x3<f64>],
    svd: &[Ssvd],
    u: &Unknowns,
    cone: &Cone,
    s: f64,
    active: &[u32],
) -> (CscMatrix<f64>, Vec<f64>, Vec<u32>) {
    let n = u.count as u32;
    let rows_per = rows_of(cone);
    let per = rows_per.len();
    let k = cone.bound;
    let rows: Vec<(Triplets, f64)> = active
        .par_iter()
        .enumerate()
        .flat_map_iter(|(r, &j)| {
            let (tet, g, sv) = (&tets[j as usize], &grads[j as usize], &svd[j as usize]);
            rows_per.iter().enumerate().map(move |(p, &kind)| {
                let row = (r * per + p) as u32;
                // the row as c . d <= rhs, d the displacement; x = sigma at d = 0
                let (coeff, rhs) = match kind {
                    Row::Ratio(a, b) => (row_coefficients(g, sv, a, Some((b, k))), k * sv.sigma[b] - sv.sigma[a]),
                    Row::Upper(a) => (row_coefficients(g, sv, a, None), k - sv.sigma[a]),
                    Row::Lower(a) => (row_coefficients(g, sv, a, None).map(|c| c.map(|x| -x)), sv.sigma[a] - 1.0 / k),
                };
                let mut t = Vec::with_capacity(12);
                for (corner, &v) in tet.iter().enumerate() {
                    if let Some(i) = u.index[v as usize] {
                        for (c, &x) in coeff[corner].iter().enumerate() {
                            t.push((row, i + c as u32 * n, s * x));
                        }
                    }
                }
                (t, rhs)
            })
        })
        .collect();
    let b: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let owner: Vec<u32> = active.iter().flat_map(|&j| std::iter::repeat_n(j, per)).collect();
    let triplets: Triplets = rows.into_iter().flat_map(|r| r.0).collect();
    (csc_from_triplets(b.len(), 3 * u.count, triplets), b, owner)
}

/// Coefficients of x_a(d) - K x_b(d) (or of x_a(d) alone, `minus` None) in the
/// displacement d of each corner and coordinate, where x_i(d) = u_i^T (D G) v_i = sum
/// over corners c and coordinates k of d_{c,k} U_{k,i} (G v_i)_c.
fn row_coefficients(g: &Matrix4x3<f64>, sv: &Ssvd, a: usize, minus: Option<(usize, f64)>) -> [[f64; 3]; 4] {
    let ga = g * Vector3::from(sv.v.column(a));
    let mut out = [[0.0; 3]; 4];
    for (c, row) in out.iter_mut().enumerate() {
        for (coord, x) in row.iter_mut().enumerate() {
            *x = sv.u[(coord, a)] * ga[c];
        }
    }
    if let Some((b, k)) = minus {
        let gb = g * Vector3::from(sv.v.column(b));
        for (c, row) in out.iter_mut().enumerate() {
            for (coord, x) in row.iter_mut().enumerate() {
                *x -= k * sv.u[(coord, b)] * gb[c];
            }
        }
    }
    out
}

/// The rows that keep sliding vertices in their sets, linearised at `current`
/// (`Slide::linearise`): band rows join the inequalities, plane and line rows are
/// equalities. Returns (A, b, equality count) for A d/s <= b (last rows = b) with these
/// rows after the rows of `a`, `b`.
pub(crate) fn with_slide_rows(
    a: CscMatrix<f64>,
    b: Vec<f64>,
    slide: &Slide,
    current: &[[f64; 3]],
    u: &Unknowns,
    s: f64,
    band: f64,
) -> (CscMatrix<f64>, Vec<f64>, usize) {
    let n = u.count as u32;
    let mut t = csc_triplets(&a);
    let mut rhs = b;
    let mut eq: Vec<(Vec<(u32, f64)>, f64)> = Vec::new();
    let row = |i: u32, normal: &[f64; 3]| (0..3).map(|k| (i + k as u32 * n, s * normal[k])).collect::<Vec<_>>();
    for (v, i) in u.index.iter().enumerate() {
        let Some(i) = *i else { continue };
        match slide.linearise(v, &current[v]) {
            Linearised::None => {}
            Linearised::Band { normal, offset } => {
                let r = row(i, &normal);
                let m = rhs.len() as u32;
                t.extend(r.iter().map(|&(c, x)| (m, c, x)));
                t.extend(r.iter().map(|&(c, x)| (m + 1, c, -x)));
                rhs.push(band * slide.delta - offset);
                rhs.push(band * slide.delta + offset);
            }
            Linearised::Fix { normals, offsets, count } => {
                for k in 0..count {
                    eq.push((row(i, &normals[k]), -offsets[k]));
                }
            }
        }
    }
    let equalities = eq.len();
    for (r, b) in eq {
        let m = rhs.len() as u32;
        t.extend(r.into_iter().map(|(c, x)| (m, c, x)));
        rhs.push(b);
    }
    (csc_from_triplets(rhs.len(), a.n, t), rhs, equalities)
}

/// The entries of a CSC matrix as (row, col, value).
fn csc_triplets(a: &CscMatrix<f64>) -> Triplets {
    (0..a.n)
        .flat_map(|c| (a.colptr[c]..a.colptr[c + 1]).map(move |k| (a.rowval[k] as u32, c as u32, a.nzval[k])))
        .collect()
}
