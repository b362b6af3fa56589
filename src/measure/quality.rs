//! Per-tet quality: the paper's aspect-ratio distortion K (Section 3), signed volume,
//! orientation and the six dihedral angles; and their per-mesh summary.
//!
//! K of a tet with corners p0..p3 is the condition number sigma_max / sigma_min of the
//! affine map A = P R^-1 that takes a regular tet (edge matrix R) onto it
//! (P = [p1-p0, p2-p0, p3-p0]). K = 1 exactly for a regular tet, any size or pose.

use nalgebra::Matrix3;
use rayon::prelude::*;

use crate::mesh::{Mesh, Point, OPPOSITE_FACE};

/// Quality of one tet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TetQuality {
    /// Aspect-ratio distortion K >= 1; infinity for a degenerate tet.
    pub k: f64,
    /// Signed volume (positive for a positively oriented tet).
    pub volume: f64,
    /// Smallest of the six dihedral angles, degrees.
    pub dihedral_min: f64,
    /// Largest of the six dihedral angles, degrees.
    pub dihedral_max: f64,
    /// det <= 0, decided where the volume is representable (see `mesh_quality`).
    pub inverted: bool,
}

impl TetQuality {
    /// det <= 0: the tet is inverted or flat.
    pub fn inverted(&self) -> bool {
        self.inverted
    }
}

/// The edge matrix R = [r1-r0, r2-r0, r3-r0] of the regular reference tet with unit edges
/// r0 = 0, r1 = (1,0,0), r2 = (1/2, sqrt3/2, 0), r3 = (1/2, sqrt3/6, sqrt(2/3)).
pub fn regular_edges() -> Matrix3<f64> {
    let s3 = 3f64.sqrt();
    Matrix3::new(1.0, 0.5, 0.5, 0.0, s3 / 2.0, s3 / 6.0, 0.0, 0.0, (2.0f64 / 3.0).sqrt())
}

/// R^-1 for `regular_edges`, computed once.
pub fn regular_edges_inverse() -> Matrix3<f64> {
    regular_edges().try_inverse().expect("the regular tet is not degenerate")
}

/// The edge matrix P = [p1-p0, p2-p0, p3-p0] of a tet.
pub fn edge_matrix(p: &[Point; 4]) -> Matrix3<f64> {
    let c = |i: usize, k: usize| p[i][k] - p[0][k];
    Matrix3::new(c(1, 0), c(2, 0), c(3, 0), c(1, 1), c(2, 1), c(3, 1), c(1, 2), c(2, 2), c(3, 2))
}

/// Signed volume det(P)/6 of a tet.
pub fn signed_volume(p: &[Point; 4]) -> f64 {
    edge_matrix(p).determinant() / 6.0
}

/// The condition number sigma_1 / sigma_3 of a 3x3 matrix, without forming sigma_3 by
/// subtraction: sigma_1 = ||A||_2, sigma_1 sigma_2 = ||cof A||_2, sigma_3 = |det A| / (sigma_1 sigma_2),
/// so K = ||A||_2 ||cof A||_2 / |det A|. Accurate on slivers; infinity when det A = 0.
pub(crate) fn condition_number(a: &Matrix3<f64>) -> f64 {
    condition_from(largest_singular_value(a), largest_singular_value(&cofactor(a)), a.determinant().abs())
}

/// `condition_number` from its parts: s1 = ||A||_2, s12 = ||cof A||_2 and |det A|, for a
/// caller that has them already.
pub(crate) fn condition_from(s1: f64, s12: f64, det: f64) -> f64 {
    if det == 0.0 || !det.is_finite() {
        return f64::INFINITY;
    }
    let k = s1 * s12 / det;
    if k.is_finite() {
        k.max(1.0)
    } else {
        f64::INFINITY
    }
}

/// The cofactor matrix of A (det(A) A^-T when A is invertible); its singular values are
/// sigma_2 sigma_3, sigma_1 sigma_3, sigma_1 sigma_2.
pub fn cofactor(a: &Matrix3<f64>) -> Matrix3<f64> {
    let c0 = a.column(1).cross(&a.column(2));
    let c1 = a.column(2).cross(&a.column(0));
    let c2 = a.column(0).cross(&a.column(1));
    Matrix3::from_columns(&[c0, c1, c2])
}

/// ||A||_2: the square root of the largest eigenvalue of A^T A, from nalgebra's
/// symmetric eigensolver (accurate to rounding relative to ||A||^2 even when eigenvalues
/// coincide, where closed-form cubic roots lose half the digits).
pub(crate) fn largest_singular_value(a: &Matrix3<f64>) -> f64 {
    let scale = a.amax();
    if scale == 0.0 || !scale.is_finite() {
        return if scale == 0.0 { 0.0 } else { f64::INFINITY };
    }
    let b = a / scale;
    let m = b.transpose() * b;
    let largest = m.symmetric_eigenvalues().max();
    largest.max(0.0).sqrt() * scale
}

/// K of a tet: the condition number of A = P R^-1 (paper, Section 3).
pub fn aspect_ratio_distortion(p: &[Point; 4], r_inv: &Matrix3<f64>) -> f64 {
    condition_number(&(edge_matrix(p) * r_inv))
}

/// The six dihedral angles of a tet in degrees, for edges (01, 02, 03, 12, 13, 23).
/// A flat or degenerate face gives 0 or 180 as its limit; never NaN.
pub fn dihedral_angles(p: &[Point; 4]) -> [f64; 6] {
    let normals = OPPOSITE_FACE.map(|f| face_normal(p[f[0]], p[f[1]], p[f[2]]));
    // edge (i, j) lies on the faces opposite the two other corners k, l
    const EDGES: [(usize, usize); 6] = [(2, 3), (1, 3), (1, 2), (0, 3), (0, 2), (0, 1)];
    EDGES.map(|(k, l)| {
        let (a, b) = (normals[k], normals[l]);
        let cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        let sin = (cross[0].powi(2) + cross[1].powi(2) + cross[2].powi(2)).sqrt();
        let cos = -(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
        if sin == 0.0 && cos == 0.0 {
            0.0
        } else {
            sin.atan2(cos).to_degrees()
        }
    })
}

/// Outward (for a positive tet) area-weighted normal of the triangle a, b, c.
fn face_normal(a: Point, b: Point, c: Point) -> Point {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
}

/// All quality measures of one tet.
pub fn tet_quality(p: &[Point; 4], r_inv: &Matrix3<f64>) -> TetQuality {
    let d = dihedral_angles(p);
    let volume = signed_volume(p);
    TetQuality {
        k: aspect_ratio_distortion(p, r_inv),
        volume,
        inverted: !(volume > 0.0),
        dihedral_min: d.iter().copied().fold(f64::INFINITY, f64::min),
        dihedral_max: d.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// Quality of every tet of `mesh`, in parallel (order = tet order; deterministic). A
/// mesh of extreme size is measured in its normalised frame (`Mesh::frame_exponent`):
/// K, angles and orientation do not depend on scale, and volumes are scaled back
/// (a volume below the smallest double then reads 0 while `inverted` stays right).
pub fn mesh_quality(mesh: &Mesh) -> Vec<TetQuality> {
    let r_inv = regular_edges_inverse();
    let e = mesh.frame_exponent();
    if e == 0 {
        return (0..mesh.tets.len()).into_par_iter().map(|t| tet_quality(&mesh.tet_points(t), &r_inv)).collect();
    }
    (0..mesh.tets.len())
        .into_par_iter()
        .map(|t| {
            let p = mesh.tet_points(t).map(|v| v.map(|c| crate::mesh::scale_pow2(c, e)));
            let q = tet_quality(&p, &r_inv);
            TetQuality { volume: crate::mesh::scale_pow2(q.volume, -3 * e), ..q }
        })
        .collect()
}

/// Per-mesh summary of per-tet quality: the "before" half of the paper's Table 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub tets: usize,
    /// Tets with det <= 0.
    pub inverted: usize,
    /// Tets with infinite K (zero volume or coincident points).
    pub degenerate: usize,
    pub k_max: f64,
    /// Mean K over the tets with finite K.
    pub k_mean: f64,
    /// 99th percentile of K (nearest rank).
    pub k_p99: f64,
    pub dihedral_min: f64,
    pub dihedral_max: f64,
}

/// Summarises per-tet quality. Sums run in tet order so results do not depend on threads.
pub fn summarize(q: &[TetQuality]) -> Summary {
    let finite: Vec<f64> = q.iter().map(|t| t.k).filter(|k| k.is_finite()).collect();
    let mut ks: Vec<f64> = q.iter().map(|t| t.k).collect();
    let k_p99 = if ks.is_empty() {
        f64::NAN
    } else {
        let rank = ((0.99 * ks.len() as f64).ceil() as usize).clamp(1, ks.len());
        *ks.select_nth_unstable_by(rank - 1, |a, b| a.total_cmp(b)).1
    };
    Summary {
        tets: q.len(),
        inverted: q.iter().filter(|t| t.inverted()).count(),
        degenerate: q.len() - finite.len(),
        k_max: q.iter().map(|t| t.k).fold(f64::NEG_INFINITY, f64::max),
        k_mean: finite.iter().sum::<f64>() / finite.len() as f64,
        k_p99,
        dihedral_min: q.iter().map(|t| t.dihedral_min).fold(f64::INFINITY, f64::min),
        dihedral_max: q.iter().map(|t| t.dihedral_max).fold(f64::NEG_INFINITY, f64::max),
    }
}

/// Number of tets with K above `bound` (inverted tets count as over any bound).
pub fn tets_over_bound(q: &[TetQuality], bound: f64) -> usize {
    q.iter().filter(|t| t.inverted() || !(t.k <= bound)).count()
}
