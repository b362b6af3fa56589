//! The boundary faces' terms of the fast method on a sliding boundary: each face's
//! differential J_f (3x2, against an equilateral reference of its input area) read in
//! its tangent frame F_f, projected by Theorem 1 in 2D, and the target F_f Pr(F_f^T J_f)
//! (see `crate::boundary::tangent` for why). The terms join the AP energy
//!   E(w) = sum_j w_j ||B_j - Pr(B_j)||^2 + sum_f w_f ||J_f - F_f Pr(F_f^T J_f)||^2 + slide terms,
//! so the global step's Laplacian gains w_f G_f G_f^T per face and the Anderson safeguard
//! keeps working on the whole energy.
//!
//! Only a face that has turned past its limit (`Tangent::turn`: 60 degrees from the
//! tangent plane) is projected; any other face is its own target and adds nothing to the
//! right-hand side. Its G_f G_f^T stays in the Laplacian, though, which stiffens the
//! boundary: on TetGen -pq1.2Y femur's second try the guard left about 220 tets over the
//! bound where 64 were left without it (neither certifies), and an always-on guard made
//! fandisk's failing first try 4x slower. Hence the guard only in runs that change the
//! connectivity (`SlideSettings::guard_folds`), where the folds were measured.

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector3};
use rayon::prelude::*;

use crate::boundary::tangent::Tangent;
use crate::linalg::bounded::Measure;
use crate::linalg::ssvd2::{project2, ssvd2};
use crate::mesh::Point;
use crate::projection::qp::{Triplets, Unknowns};

/// Weight of a face's term relative to a tet's: w_f = FACE_WEIGHT x area_f x s / V for
/// the length scale s and total tet volume V (a tet's weight is |t_j| / V), so a face
/// weighs about as much as a tet of its size standing on it.
pub(super) const FACE_WEIGHT: f64 = 1.0;

/// The fixed data of the face terms.
pub(super) struct FaceTerms {
    faces: Vec<[u32; 3]>,
    /// G_f = D R_f^-1: J_f = X_f G_f for the 3x3 matrix X_f of the face's vertices (columns).
    grads: Vec<Matrix3x2<f64>>,
    /// F_f = [t1 t2], orthonormal, t1 x t2 = the outward tangent normal.
    frames: Vec<Matrix3x2<f64>>,
    /// w_f (volume-normalised like the tets' weights).
    weight: Vec<f64>,
    /// Per face: the cosine of the turn beyond which its term acts (`Tangent::turn`).
    turn: Vec<f64>,
}

impl FaceTerms {
    /// The terms of `tangent`'s faces; `volume` is the tets' total reference volume and
    /// `scale` the length scale s.
    pub(super) fn new(tangent: &Tangent, volume: f64, scale: f64) -> FaceTerms {
        let mean_area = tangent.areas.iter().sum::<f64>() / tangent.areas.len().max(1) as f64;
        let d = Matrix3x2::new(-1.0, -1.0, 1.0, 0.0, 0.0, 1.0);
        let mut out = FaceTerms {
            faces: Vec::new(),
            grads: Vec::new(),
            frames: Vec::new(),
            weight: Vec::new(),
            turn: Vec::new(),
        };
        for (((f, n), &area), &turn) in
            tangent.faces.iter().zip(&tangent.normals).zip(&tangent.areas).zip(&tangent.turn)
        {
            let area = if area > 0.0 { area } else { mean_area };
            // the equilateral triangle of this area: side l, edge matrix [[l, l/2], [0, l sqrt(3)/2]]
            let l = (4.0 * area / 3f64.sqrt()).sqrt();
            let r = Matrix2::new(l, l / 2.0, 0.0, l * 3f64.sqrt() / 2.0);
            let Some(r_inv) = r.try_inverse() else { continue };
            let (t1, t2) = Tangent::frame(n);
            out.faces.push(*f);
            out.turn.push(turn);
            out.grads.push(d * r_inv);
            out.frames.push(Matrix3x2::from_columns(&[Vector3::from(t1), Vector3::from(t2)]));
            out.weight.push(FACE_WEIGHT * area * scale / volume);
        }
        out
    }

    /// Upper-triangle triplets of sum_f w_f s^2 G_f G_f^T over the unknowns.
    pub(super) fn laplacian(&self, u: &Unknowns, scale: f64) -> Triplets {
        let mut out = Triplets::new();
        for ((f, g), w) in self.faces.iter().zip(&self.grads).zip(&self.weight) {
            for a in 0..3 {
                for b in 0..3 {
                    if let (Some(ia), Some(ib)) = (u.index[f[a] as usize], u.index[f[b] as usize]) {
                        if ia <= ib {
                            out.push((ia, ib, w * scale * scale * g.row(a).dot(&g.row(b))));
                        }
                    }
                }
            }
        }
        out
    }

    /// The local step on map `w` at the bound `k_aim`: adds each face's w_f s (G_f C_f^T)
    /// (C_f = target - J_f) to the rows of its free vertices in `rhs`, face by face in a
    /// fixed order, and returns the faces' energy sum_f w_f ||C_f||^2.
    pub(super) fn local(
        &self,
        w: &[Point],
        k_aim: f64,
        measure: Measure,
        u: &Unknowns,
        scale: f64,
        rhs: &mut faer::Mat<f64>,
    ) -> f64 {
        let corrections: Vec<Matrix3x2<f64>> = self
            .faces
            .par_iter()
            .zip(self.grads.par_iter())
            .zip(self.frames.par_iter().zip(self.turn.par_iter()))
            .map(|((f, g), (frame, &turn))| {
                let j = Matrix3::from_fn(|r, c| w[f[c] as usize][r]) * g;
                let n = j.column(0).cross(&j.column(1));
                let tangent = frame.column(0).cross(&frame.column(1));
                if n.dot(&tangent) >= turn * n.norm() && n.norm() > 0.0 {
                    return Matrix3x2::zeros();
                }
                let s = ssvd2(&(frame.transpose() * j));
                frame * s.compose(&project2(measure, &s.sigma, k_aim)) - j
            })
            .collect();
        let mut energy = 0.0;
        for (((f, g), w), c) in self.faces.iter().zip(&self.grads).zip(&self.weight).zip(&corrections) {
            energy += w * c.norm_squared();
            for (corner, &v) in f.iter().enumerate() {
                let Some(i) = u.index[v as usize] else { continue };
                let gc = g.row(corner);
                for k in 0..3 {
                    rhs[(i as usize, k)] += w * scale * (gc * c.row(k).transpose())[0];
                }
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One face with every vertex free: a face turned less than its limit (60 degrees
    /// here) adds nothing, however poor its shape; the target of a folded one lies in the
    /// tangent plane with positive orientation and K within the bound.
    #[test]
    fn targets_lie_in_the_tangent_plane_within_the_bound() {
        let tangent = Tangent {
            faces: vec![[0, 1, 2]],
            normals: vec![[0.0, 0.0, 1.0]],
            areas: vec![3f64.sqrt() / 4.0],
            turn: vec![0.5],
        };
        let terms = FaceTerms::new(&tangent, 1.0, 1.0);
        let u = Unknowns { index: vec![Some(0), Some(1), Some(2)], count: 3 };
        let equilateral = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 3f64.sqrt() / 2.0, 0.0]];
        let mut rhs = faer::Mat::zeros(3, 3);
        let e = terms.local(&equilateral, 2.0, Measure::Distortion, &u, 1.0, &mut rhs);
        assert!(e < 1e-28, "{e}");
        // a needle tilted 45 degrees: not folding, so no term
        let tilted = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.01, 0.01]];
        let e = terms.local(&tilted, 2.0, Measure::Distortion, &u, 1.0, &mut rhs);
        assert!(e == 0.0 && rhs.norm_l2() == 0.0, "{e}");
        // a needle, tilted out of the plane and folded (its third vertex on the wrong side)
        let needle = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, -0.01, 0.3]];
        let x = Matrix3::from_fn(|r, c| needle[c][r]);
        let j = x * terms.grads[0];
        let frame = terms.frames[0];
        let s = ssvd2(&(frame.transpose() * j));
        let target = frame * s.compose(&project2(Measure::Distortion, &s.sigma, 2.0));
        // in the plane z = 0
        assert!(target.row(2).norm() < 1e-15);
        let t2 = frame.transpose() * target;
        let s2 = ssvd2(&t2);
        assert!(t2.determinant() > 0.0 && s2.sigma[0] / s2.sigma[1] <= 2.0 + 1e-12);
        let mut rhs = faer::Mat::zeros(3, 3);
        let e = terms.local(&needle, 2.0, Measure::Distortion, &u, 1.0, &mut rhs);
        assert!((e - terms.weight[0] * (target - j).norm_squared()).abs() < 1e-12);
    }
}
