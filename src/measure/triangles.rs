//! The quality of a surface triangulation: each boundary triangle's aspect-ratio
//! distortion K (sigma_max / sigma_min of the affine map from an equilateral triangle, the
//! paper's 2D case; 1 for an equilateral triangle) and its angles. A surface with needle or
//! cap triangles holds back every tet standing on it, so improve reports it before and
//! after.

use rayon::prelude::*;

use crate::mesh::Point;

/// The worst of a set of triangles.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TriangleSummary {
    /// Largest K (infinity for a degenerate triangle).
    pub k_max: f64,
    /// Smallest and largest interior angle, degrees.
    pub angle_min: f64,
    pub angle_max: f64,
}

/// K of the triangle (a, b, c). With e1 = b - a, e2 = c - a and the equilateral reference
/// [(1,0), (1/2, sqrt3/2)], the map's columns are e1 and (2 e2 - e1)/sqrt3, so
/// s1^2 + s2^2 = F = |e1|^2 + |2 e2 - e1|^2 / 3 and s1 s2 = D = 2 |e1 x e2| / sqrt3; K = s1/s2
/// solves K + 1/K = F / D.
pub(crate) fn triangle_k(a: &Point, b: &Point, c: &Point) -> f64 {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let w = [2.0 * e2[0] - e1[0], 2.0 * e2[1] - e1[1], 2.0 * e2[2] - e1[2]];
    let f = dot(&e1, &e1) + dot(&w, &w) / 3.0;
    let d = 2.0 * norm(&cross(&e1, &e2)) / 3f64.sqrt();
    if !(d > 0.0) {
        return f64::INFINITY;
    }
    let r = f / d;
    // r >= 2; K = (r + sqrt(r^2 - 4)) / 2, written to avoid cancellation near K = 1
    0.5 * (r + ((r - 2.0).max(0.0) * (r + 2.0)).sqrt())
}

/// The three interior angles of (a, b, c), degrees (atan2 of |cross| and dot: accurate for
/// needles and caps alike).
pub(crate) fn triangle_angles(a: &Point, b: &Point, c: &Point) -> [f64; 3] {
    let angle = |p: &Point, q: &Point, r: &Point| {
        let (u, v) = (sub(q, p), sub(r, p));
        norm(&cross(&u, &v)).atan2(dot(&u, &v)).to_degrees()
    };
    [angle(a, b, c), angle(b, c, a), angle(c, a, b)]
}

/// The worst K and the angle range over `triangles` of `vertices` (an empty set gives
/// K 1 and angles 60).
pub fn summarize(vertices: &[Point], triangles: &[[u32; 3]]) -> TriangleSummary {
    let id = TriangleSummary { k_max: 1.0, angle_min: 60.0, angle_max: 60.0 };
    triangles
        .par_iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| vertices[v as usize]);
            let angles = triangle_angles(&a, &b, &c);
            TriangleSummary {
                k_max: triangle_k(&a, &b, &c),
                angle_min: angles.iter().copied().fold(f64::INFINITY, f64::min),
                angle_max: angles.iter().copied().fold(0.0, f64::max),
            }
        })
        .reduce(
            || id,
            |x, y| TriangleSummary {
                k_max: if x.k_max >= y.k_max || y.k_max.is_nan() { x.k_max } else { y.k_max },
                angle_min: x.angle_min.min(y.angle_min),
                angle_max: x.angle_max.max(y.angle_max),
            },
        )
}

fn sub(a: &Point, b: &Point) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// K by brute force: the 3x2 map A = E R^-1, its singular values from the 2x2 Gram
    /// matrix's eigenvalues by the quadratic formula.
    fn k_brute(a: &Point, b: &Point, c: &Point) -> f64 {
        let s3 = 3f64.sqrt();
        let (e1, e2) = (sub(b, a), sub(c, a));
        // R = [[1, 1/2], [0, s3/2]], R^-1 = [[1, -1/s3], [0, 2/s3]]
        let col2: Vec<f64> = (0..3).map(|k| -e1[k] / s3 + 2.0 * e2[k] / s3).collect();
        let g11: f64 = e1.iter().map(|x| x * x).sum();
        let g22: f64 = col2.iter().map(|x| x * x).sum();
        let g12: f64 = (0..3).map(|k| e1[k] * col2[k]).sum();
        let tr = g11 + g22;
        let disc = ((g11 - g22).powi(2) + 4.0 * g12 * g12).sqrt();
        ((tr + disc) / (tr - disc)).sqrt()
    }

    #[test]
    fn equilateral_is_one_and_others_match_brute_force() {
        let s3 = 3f64.sqrt();
        let eq = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, s3, 0.0]];
        assert!((triangle_k(&eq[0], &eq[1], &eq[2]) - 1.0).abs() < 1e-12);
        assert!(triangle_angles(&eq[0], &eq[1], &eq[2]).iter().all(|a| (a - 60.0).abs() < 1e-12));
        let cases = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.01, 0.3]],
            [[1.0, 2.0, 3.0], [4.0, -1.0, 0.5], [0.2, 0.7, 9.0]],
        ];
        for t in &cases {
            let (k, kb) = (triangle_k(&t[0], &t[1], &t[2]), k_brute(&t[0], &t[1], &t[2]));
            assert!((k - kb).abs() < 1e-9 * kb, "{} vs {}", k, kb);
            let sum: f64 = triangle_angles(&t[0], &t[1], &t[2]).iter().sum();
            assert!((sum - 180.0).abs() < 1e-9);
        }
        // the right isosceles triangle: angles 45, 45, 90; K = sqrt(3) (closed form: F/D = 4/sqrt3)
        let r = &cases[0];
        assert!((triangle_k(&r[0], &r[1], &r[2]) - 3f64.sqrt()).abs() < 1e-12);
        assert_eq!(triangle_k(&r[0], &r[0], &r[2]), f64::INFINITY);
    }

    /// The floor of frozen faces (`boundary::frozen_faces`) rests on K(face) <= K(tet):
    /// checked on random tets, needles and slivers among them, with the tet's K from
    /// nalgebra's SVD of P R^-1 (R the regular tet's edges), each face by the brute force.
    #[test]
    fn a_face_is_never_more_distorted_than_its_tet() {
        use nalgebra::Matrix3;
        let r = Matrix3::new(1.0, 0.5, 0.5, 0.0, 3f64.sqrt() / 2.0, 3f64.sqrt() / 6.0, 0.0, 0.0, (2.0f64 / 3.0).sqrt());
        let r_inv = r.try_inverse().unwrap();
        let mut rng = crate::linalg::test_util::Rng::new(23);
        let mut checked = 0;
        for n in 0..2000 {
            let squash = [1.0, 1e-2, 1e-4][n % 3];
            let p: [Point; 4] =
                std::array::from_fn(|_| [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), squash * rng.range(-1.0, 1.0)]);
            let e = Matrix3::from_fn(|i, j| p[j + 1][i] - p[0][i]);
            let s = (e * r_inv).singular_values();
            let (smax, smin) = (s.max(), s.min());
            if !(smin > 0.0) {
                continue;
            }
            let k_tet = smax / smin;
            for f in [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]] {
                let k_face = k_brute(&p[f[0]], &p[f[1]], &p[f[2]]);
                assert!(k_face <= k_tet * (1.0 + 1e-9), "face {} over tet {} at {:?}", k_face, k_tet, p);
            }
            checked += 1;
        }
        assert!(checked > 1900);
    }
}
