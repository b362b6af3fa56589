//! Reference frames of a triangle map (Section 5.4): each rest triangle, in an
//! orthonormal frame of its own plane, is the reference R_j (2x2 edge matrix); the map's
//! differential on it is B_j = P_j R_j^-1, P_j the mapped triangle's 2x2 edge matrix.
//! A surface patch has no orientation relative to the plane: `orientation` (+1 or -1)
//! says which the map is meant to keep; with -1 every frame is mirrored.

use nalgebra::{Matrix2, Matrix3x2};

use super::TriMesh;

/// Per-triangle R_j^-1, weights (rest areas) and gradient operators G_j = D R_j^-1
/// (B_j = X_j G_j for the 2x3 matrix X_j of the triangle's mapped vertices).
#[derive(Clone, Debug)]
pub struct Frames {
    pub r_inv: Vec<Matrix2<f64>>,
    pub weight: Vec<f64>,
    pub grads: Vec<Matrix3x2<f64>>,
    /// +1: the map keeps the plane's orientation of the rest frames; -1: it mirrors them.
    pub orientation: f64,
}

/// d(edges)/d(vertices): P = X D for the 2x3 vertex matrix X.
fn d() -> Matrix3x2<f64> {
    Matrix3x2::new(-1.0, -1.0, 1.0, 0.0, 0.0, 1.0)
}

impl Frames {
    /// The frames of `rest`'s triangles; Err(j) names a flat rest triangle.
    pub fn new(rest: &TriMesh, orientation: f64) -> Result<Frames, usize> {
        let mut r_inv = Vec::with_capacity(rest.triangles.len());
        let mut weight = Vec::with_capacity(rest.triangles.len());
        for (j, t) in rest.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|v| rest.vertices[v as usize]);
            let e1 = nalgebra::Vector3::new(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
            let e2 = nalgebra::Vector3::new(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
            let n = e1.cross(&e2);
            let (l1, area2) = (e1.norm(), n.norm());
            if !(l1 > 0.0 && area2 > 0.0 && area2.is_finite()) {
                return Err(j);
            }
            let u = e1 / l1;
            let v = n.cross(&u) / area2;
            let r = Matrix2::new(l1, e2.dot(&u), 0.0, orientation * e2.dot(&v));
            r_inv.push(r.try_inverse().ok_or(j)?);
            weight.push(area2 / 2.0);
        }
        let grads = r_inv.iter().map(|ri| d() * ri).collect();
        Ok(Frames { r_inv, weight, grads, orientation })
    }

    /// Equilateral reference triangles of the areas of `mesh`'s triangles (mesh
    /// improvement in 2D, as Section 5.3 does in 3D): K(B_j) is then the triangle's own
    /// aspect-ratio distortion. A flat triangle gets the mean area of the others.
    pub fn regular(mesh: &TriMesh, orientation: f64) -> Frames {
        let area = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| mesh.vertices[v as usize]);
            let e1 = nalgebra::Vector3::new(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
            let e2 = nalgebra::Vector3::new(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
            e1.cross(&e2).norm() / 2.0
        };
        let areas: Vec<f64> = mesh.triangles.iter().map(area).collect();
        let positive: Vec<f64> = areas.iter().copied().filter(|a| *a > 0.0 && a.is_finite()).collect();
        let mean = if positive.is_empty() { 1.0 } else { positive.iter().sum::<f64>() / positive.len() as f64 };
        let weight: Vec<f64> = areas.iter().map(|&a| if a > 0.0 && a.is_finite() { a } else { mean }).collect();
        let unit = Matrix2::new(1.0, 0.5, 0.0, orientation * 3f64.sqrt() / 2.0);
        let unit_area = 3f64.sqrt() / 4.0;
        let r_inv: Vec<Matrix2<f64>> = weight
            .iter()
            .map(|&a| (unit * (a / unit_area).sqrt()).try_inverse().unwrap_or_else(Matrix2::identity))
            .collect();
        let grads = r_inv.iter().map(|ri| d() * ri).collect();
        Frames { r_inv, weight, grads, orientation }
    }

    /// B_j of the map `w` (2D positions).
    pub(crate) fn differential(&self, w: &[[f64; 2]], t: &[u32; 3], j: usize) -> Matrix2<f64> {
        let [a, b, c] = t.map(|v| w[v as usize]);
        Matrix2::new(b[0] - a[0], c[0] - a[0], b[1] - a[1], c[1] - a[1]) * self.r_inv[j]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flattening_that_keeps_each_triangle_has_the_identity_differential() {
        // a tilted 3D triangle laid flat by an isometry: B is a rotation (sigma = 1, 1)
        let rest = TriMesh {
            vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 2.0, 0.0]],
            triangles: vec![[0, 1, 2]],
            planar: false,
        };
        let f = Frames::new(&rest, 1.0).unwrap();
        let flat = [[0.0, 0.0], [2f64.sqrt(), 0.0], [0.0, 2.0]];
        let b = f.differential(&flat, &rest.triangles[0], 0);
        assert!((b.transpose() * b - Matrix2::identity()).norm() < 1e-14 && b.determinant() > 0.0, "{b}");
        assert!((f.weight[0] - 2f64.sqrt()).abs() < 1e-14);
        let mirrored = [[0.0, 0.0], [-(2f64.sqrt()), 0.0], [0.0, 2.0]];
        assert!(f.differential(&mirrored, &rest.triangles[0], 0).determinant() < 0.0);
        let g = Frames::new(&rest, -1.0).unwrap();
        assert!(g.differential(&mirrored, &rest.triangles[0], 0).determinant() > 0.0);
    }
}
