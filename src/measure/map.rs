//! Measures of a map against a rest mesh (`tetbound project`): each tet's differential
//! B_j = P_j R_j^-1 (paper Section 3), its singular values and orientation.
//!
//! Computed from the vertex positions alone with the formulas of `quality` (sigma_1 =
//! ||B||_2, sigma_3 = |det B| / ||cof B||_2), not the signed SVD the projection uses.

use rayon::prelude::*;

use super::quality::{cofactor, condition_from, edge_matrix, largest_singular_value};
use crate::mesh::Point;
use crate::projection::reference::Reference;

/// The range of the singular values over a map's tets, and its worst K.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SigmaRange {
    /// Smallest sigma_3 over the tets (0 for a flat tet; inverted tets count by |det|).
    pub sigma_min: f64,
    /// Largest sigma_1 over the tets.
    pub sigma_max: f64,
    /// Largest K = sigma_1 / sigma_3 (infinite when a tet is flat or inverted).
    pub k_max: f64,
    /// Tets with det B_j <= 0.
    pub inverted: usize,
}

/// sigma_1, sigma_3, K and whether inverted, per tet of the map `vertices`.
pub fn per_tet(vertices: &[Point], tets: &[[u32; 4]], reference: &Reference) -> Vec<(f64, f64, f64, bool)> {
    tets.par_iter()
        .enumerate()
        .map(|(j, t)| {
            let p = edge_matrix(&t.map(|v| vertices[v as usize]));
            let b = p * reference.r_inv[j];
            let s1 = largest_singular_value(&b);
            let s12 = largest_singular_value(&cofactor(&b));
            let det = b.determinant();
            let s3 = if s12 > 0.0 { det.abs() / s12 } else { 0.0 };
            let inverted = !(det > 0.0);
            (s1, s3, if inverted { f64::INFINITY } else { condition_from(s1, s12, det) }, inverted)
        })
        .collect()
}

/// The singular-value range, worst K and inverted count of the map `vertices`.
pub(crate) fn sigma_range(vertices: &[Point], tets: &[[u32; 4]], reference: &Reference) -> SigmaRange {
    let t = per_tet(vertices, tets, reference);
    SigmaRange {
        sigma_min: t.iter().map(|x| x.1).fold(f64::INFINITY, f64::min),
        sigma_max: t.iter().map(|x| x.0).fold(0.0, f64::max),
        k_max: t.iter().map(|x| x.2).fold(1.0, f64::max),
        inverted: t.iter().filter(|x| x.3).count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stretch_has_its_factors_as_singular_values() {
        // rest: the unit corner tet; map: x scaled by 3, z by 0.5 (closed form)
        let rest = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let tets = [[0, 1, 2, 3]];
        let reference = Reference::rest(&rest, &tets).unwrap();
        let mapped: Vec<Point> = rest.iter().map(|p| [3.0 * p[0], p[1], 0.5 * p[2]]).collect();
        let s = sigma_range(&mapped, &tets, &reference);
        assert!((s.sigma_max - 3.0).abs() < 1e-14 && (s.sigma_min - 0.5).abs() < 1e-14);
        assert!((s.k_max - 6.0).abs() < 1e-13 && s.inverted == 0);
        let mirrored: Vec<Point> = rest.iter().map(|p| [-p[0], p[1], p[2]]).collect();
        let m = sigma_range(&mirrored, &tets, &reference);
        assert_eq!((m.inverted, m.k_max), (1, f64::INFINITY));
        assert!((m.sigma_min - 1.0).abs() < 1e-14);
    }
}
