//! The certificate: the only place that says a map is K-bounded and flip-free.
//!
//! It recomputes, from the final vertex positions alone, every tet's differential
//! B_j = P_j R_j^-1 and its distortion with `quality::condition_number` (an independent
//! formula, not the SSVD the loop uses), and its orientation from det P_j. Nothing the
//! solver reports is trusted.

use rayon::prelude::*;

use super::reference::Reference;
use crate::linalg::bounded::Measure;
use crate::measure::quality::{cofactor, condition_number, edge_matrix, largest_singular_value};
use crate::mesh::Point;

/// What the certificate measured on one map, or what a loop estimated of it. Only
/// `certify`, the independent check on the final vertex positions, makes one that can
/// hold; the fast loop's per-iteration numbers (`estimate`) never do, so no path can
/// report a map certified on the loop's own word. The fields are public to read; the
/// private `independent` keeps construction inside this module.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Certificate {
    /// Largest K(B_j) over all tets (infinity if one is degenerate).
    pub max_k: f64,
    /// Tets with K(B_j) > bound or det <= 0.
    pub over_bound: usize,
    /// Tets with det B_j <= 0.
    pub inverted: usize,
    /// The bound checked against.
    pub bound: f64,
    /// Volume-weighted mean of det B_j (1 when the map keeps every reference volume;
    /// near 0 when the map collapses; NaN in an estimate).
    pub volume_ratio: f64,
    /// What `max_k` measures and `bound` bounds: K, or max(sigma_1, 1/sigma_3).
    measure: Measure,
    /// Made by `certify`.
    independent: bool,
}

impl Certificate {
    /// True when the independent check found every tet with K <= bound and none
    /// inverted; never for an estimate.
    pub fn holds(&self) -> bool {
        self.independent && self.over_bound == 0 && self.inverted == 0 && self.max_k <= self.bound
    }

    /// K (the default) or the isometric distortion max(sigma_1, 1/sigma_3).
    pub fn measure(&self) -> Measure {
        self.measure
    }

    /// Whether `certify` made this (rather than `estimate`).
    pub(crate) fn is_independent(&self) -> bool {
        self.independent
    }

    /// A loop's own measurement of its map (max K, tets over the bound, inverted tets),
    /// for progress and stopping rules: it cannot hold.
    pub(crate) fn estimate(
        max_k: f64,
        over_bound: usize,
        inverted: usize,
        bound: f64,
        measure: Measure,
    ) -> Certificate {
        Certificate { max_k, over_bound, inverted, bound, volume_ratio: f64::NAN, measure, independent: false }
    }
}

/// Distortion K, orientation and det B_j of every tet's differential under `vertices`.
pub fn per_tet(vertices: &[Point], tets: &[[u32; 4]], reference: &Reference) -> Vec<(f64, bool, f64)> {
    per_tet_with(vertices, tets, reference, Measure::Distortion)
}

/// `measure` (K, or max(sigma_1, 1/sigma_3) with sigma_1 = ||B||_2 and sigma_3 =
/// |det B| / ||cof B||_2), orientation and det B_j of every tet's differential.
fn per_tet_with(
    vertices: &[Point],
    tets: &[[u32; 4]],
    reference: &Reference,
    measure: Measure,
) -> Vec<(f64, bool, f64)> {
    tets.par_iter()
        .enumerate()
        .map(|(j, t)| {
            let p = edge_matrix(&t.map(|v| vertices[v as usize]));
            let b = p * reference.r_inv[j];
            let value = match measure {
                Measure::Distortion => condition_number(&b),
                Measure::Isometric => {
                    let s12 = largest_singular_value(&cofactor(&b));
                    let s3 = b.determinant().abs() / s12;
                    if s3 > 0.0 {
                        largest_singular_value(&b).max(1.0 / s3)
                    } else {
                        f64::INFINITY
                    }
                }
            };
            (value, !(p.determinant() > 0.0), b.determinant())
        })
        .collect()
}

/// Each tet's value of `measure` (K, or max(sigma_1, 1/sigma_3)); infinite when inverted.
pub fn values(vertices: &[Point], tets: &[[u32; 4]], reference: &Reference, measure: Measure) -> Vec<f64> {
    per_tet_with(vertices, tets, reference, measure)
        .into_iter()
        .map(|(v, inv, _)| if inv { f64::INFINITY } else { v })
        .collect()
}

/// Checks the map given by `vertices` against the bound K = `bound`.
pub fn certify(vertices: &[Point], tets: &[[u32; 4]], reference: &Reference, bound: f64) -> Certificate {
    certify_with(vertices, tets, reference, bound, Measure::Distortion)
}

/// Checks the map given by `vertices` against `bound` on `measure`.
pub(crate) fn certify_with(
    vertices: &[Point],
    tets: &[[u32; 4]],
    reference: &Reference,
    bound: f64,
    measure: Measure,
) -> Certificate {
    let t = per_tet_with(vertices, tets, reference, measure);
    Certificate {
        max_k: t.iter().map(|x| x.0).fold(1.0, f64::max),
        over_bound: t.iter().filter(|x| x.1 || !(x.0 <= bound)).count(),
        inverted: t.iter().filter(|x| x.1).count(),
        bound,
        volume_ratio: t.iter().zip(&reference.weight).map(|(x, w)| x.2 * w).sum::<f64>()
            / reference.weight.iter().sum::<f64>(),
        measure,
        independent: true,
    }
}

/// Checks a planar map (2D positions `w` of `triangles`) against `bound` on `measure`:
/// each triangle's orientation by exact orient2d against `frames.orientation`, and its
/// singular values from ||B||_F and det B in closed form (sigma_1 sigma_2 = |det B|,
/// sigma_1^2 + sigma_2^2 = ||B||_F^2), not the signed SVD the loop uses.
pub(crate) fn certify_planar(
    w: &[[f64; 2]],
    triangles: &[[u32; 3]],
    frames: &crate::planar::Frames,
    bound: f64,
    measure: Measure,
) -> Certificate {
    use crate::geom::predicates::orient2d_exact;
    let per: Vec<(f64, bool, f64)> = triangles
        .par_iter()
        .enumerate()
        .map(|(j, t)| {
            let inverted =
                !(orient2d_exact(w[t[0] as usize], w[t[1] as usize], w[t[2] as usize]) * frames.orientation > 0.0);
            let b = frames.differential(w, t, j);
            let (f2, det) = (b.norm_squared(), b.determinant().abs());
            let s1 = 0.5 * ((f2 + 2.0 * det).max(0.0).sqrt() + (f2 - 2.0 * det).max(0.0).sqrt());
            let s2 = if s1 > 0.0 { det / s1 } else { 0.0 };
            let value = if inverted || !(s2 > 0.0) {
                f64::INFINITY
            } else {
                match measure {
                    Measure::Distortion => (s1 / s2).max(1.0),
                    Measure::Isometric => s1.max(1.0 / s2),
                }
            };
            (value, inverted, b.determinant())
        })
        .collect();
    Certificate {
        max_k: per.iter().map(|x| x.0).fold(1.0, f64::max),
        over_bound: per.iter().filter(|x| x.1 || !(x.0 <= bound)).count(),
        inverted: per.iter().filter(|x| x.1).count(),
        bound,
        volume_ratio: per.iter().zip(&frames.weight).map(|(x, a)| x.2 * a).sum::<f64>()
            / frames.weight.iter().sum::<f64>(),
        measure,
        independent: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_independent_check_can_hold() {
        let e = Certificate::estimate(1.0, 0, 0, 5.0, Measure::Distortion);
        assert!(!e.holds() && !e.is_independent());
        let cube = crate::mesh::Mesh::unit_cube(2);
        let reference = Reference::regular(&cube);
        let c = certify(&cube.vertices, &cube.tets, &reference, 5.0);
        assert!(c.is_independent());
        assert_eq!(c.holds(), c.max_k <= 5.0 && c.inverted == 0);
    }
}
