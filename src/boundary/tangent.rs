//! The boundary triangles as 2D elements in the input surface's tangent planes (issue 20
//! item 2; the paper's 2D case, Section 5.4, used on the boundary of a 3D mesh).
//!
//! A sliding boundary keeps each vertex near the input surface, but nothing in the tets'
//! distortion stops the boundary triangulation from wrinkling within the band: a
//! triangle may turn 70-80 degrees away from the surface while every tet under it stays
//! positive, and neighbouring triangles then cross (TetGen -pq1.2Y homer: 43 crossing
//! pairs at 0.47% deviation). Poor input triangles (needles of 0.5 deg) also make every
//! tet on them poor, and the tets alone see that only as stiff elements.
//!
//! So each boundary face f gets a frame F_f (3x2, orthonormal) of the input surface's
//! tangent plane there, and an equilateral reference triangle of its input area. The
//! fast method projects the face's differential, read in that frame, onto the K-bounded
//! 2x2 matrices (Theorem 1 in 2D), and the target F_f Pr(F_f^T J_f) pulls the triangle
//! into the tangent plane (no wrinkle, no fold) and towards a good shape.
//!
//! The tangent plane is the patch-smoothed normal: the area-weighted mean of the normals
//! of the input faces of f's patch that share a vertex with f. Needles have little area,
//! so their noisy normals barely count; faces across a feature edge never mix.

use crate::boundary::surface::{dot, normal};
use crate::mesh::Point;

/// The boundary faces and their tangent normals, on the input surface.
#[derive(Clone, Debug, Default)]
pub struct Tangent {
    /// Boundary faces (vertex numbers of the mesh), outward orientation as in the topology.
    pub faces: Vec<[u32; 3]>,
    /// Per face: the unit tangent-plane normal (outward, like the face).
    pub normals: Vec<Point>,
    /// Per face: its area in the input.
    pub areas: Vec<f64>,
    /// Per face: the cosine of the largest angle its normal may turn away from the
    /// tangent normal before its term pulls it back: TURN_LIMIT degrees, or TURN_MARGIN
    /// more than the face's own input normal is already turned (a jagged surface).
    pub turn: Vec<f64>,
}

/// A boundary face whose normal turns further than this (degrees) from the tangent
/// normal is folding over its neighbours.
pub(crate) const TURN_LIMIT: f64 = 60.0;

/// How much further than in the input a face already turned beyond TURN_LIMIT may turn.
pub(crate) const TURN_MARGIN: f64 = 15.0;

impl Tangent {
    /// The frames of `faces` on the input positions `v`; `patches[f]` numbers face f's
    /// patch (faces joined across edges that are not features).
    pub fn new(v: &[Point], faces: &[[u32; 3]], patches: &[u32]) -> Tangent {
        let corner = |f: &[u32; 3]| f.map(|x| v[x as usize]);
        let own: Vec<(Point, f64)> = faces
            .iter()
            .map(|f| {
                let [a, b, c] = corner(f);
                normal(&a, &b, &c)
            })
            .collect();
        let mut at: Vec<Vec<u32>> = vec![Vec::new(); v.len()];
        for (i, f) in faces.iter().enumerate() {
            for &x in f {
                at[x as usize].push(i as u32);
            }
        }
        let normals = faces
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let mut near: Vec<u32> = f.iter().flat_map(|&x| at[x as usize].iter().copied()).collect();
                near.sort_unstable();
                near.dedup();
                let mut sum = [0.0; 3];
                for &g in near.iter().filter(|&&g| patches[g as usize] == patches[i]) {
                    let (n, area) = own[g as usize];
                    for k in 0..3 {
                        sum[k] += area * n[k];
                    }
                }
                let len = sum.iter().map(|c| c * c).sum::<f64>().sqrt();
                if len > 0.0 {
                    sum.map(|c| c / len)
                } else {
                    own[i].0
                }
            })
            .collect();
        let turn = own
            .iter()
            .zip(&normals)
            .map(|((n, _), t)| {
                let input = dot(n, t).clamp(-1.0, 1.0).acos().to_degrees();
                (input + TURN_MARGIN).clamp(TURN_LIMIT, 180.0).to_radians().cos()
            })
            .collect();
        Tangent { faces: faces.to_vec(), normals, areas: own.iter().map(|o| o.1 / 2.0).collect(), turn }
    }

    /// The faces whose three vertices are all in `vertices` (ascending), renumbered to
    /// their positions there (for a sub-mesh).
    pub(crate) fn restricted(&self, vertices: &[u32]) -> Tangent {
        let mut out = Tangent::default();
        for (i, f) in self.faces.iter().enumerate() {
            let local: Option<Vec<u32>> = f.iter().map(|x| vertices.binary_search(x).ok().map(|p| p as u32)).collect();
            if let Some(l) = local {
                out.faces.push([l[0], l[1], l[2]]);
                out.normals.push(self.normals[i]);
                out.areas.push(self.areas[i]);
                out.turn.push(self.turn[i]);
            }
        }
        out
    }

    /// An orthonormal frame (t1, t2) of the plane normal to n, with t1 x t2 = n: F = [t1 t2].
    pub fn frame(n: &Point) -> (Point, Point) {
        let k = (0..3).fold(0, |k, a| if n[a].abs() < n[k].abs() { a } else { k });
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let t1 = crate::boundary::surface::cross(&e, n);
        let len = t1.iter().map(|c| c * c).sum::<f64>().sqrt();
        let t1 = t1.map(|c| c / len);
        (t1, crate::boundary::surface::cross(n, &t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::surface::cross;

    #[test]
    fn frames_are_orthonormal_and_right_handed() {
        for n in [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.6, -0.8, 0.0], [0.48, 0.6, 0.64]] {
            let (t1, t2) = Tangent::frame(&n);
            assert!((dot(&t1, &t1) - 1.0).abs() < 1e-15 && (dot(&t2, &t2) - 1.0).abs() < 1e-15);
            assert!(dot(&t1, &t2).abs() < 1e-15 && dot(&t1, &n).abs() < 1e-15);
            let c = cross(&t1, &t2);
            assert!((0..3).all(|k| (c[k] - n[k]).abs() < 1e-15));
        }
    }

    #[test]
    fn a_needle_barely_tilts_the_normal_of_its_neighbour() {
        // a big flat face in z = 0 and a needle sharing its edge, tilted 60 degrees
        let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.5, -0.001, 0.001 * 3f64.sqrt()]];
        let faces = [[0, 1, 2], [1, 0, 3]];
        let t = Tangent::new(&v, &faces, &[0, 0]);
        assert!(t.normals[0][2] > 0.999_99, "{:?}", t.normals[0]);
        // faces in different patches never mix
        let apart = Tangent::new(&v, &faces, &[0, 1]);
        assert_eq!(apart.normals[0], [0.0, 0.0, 1.0]);
        assert!((apart.areas[0] - 0.5).abs() < 1e-15);
        // apart, each face's normal is its own and may turn TURN_LIMIT; mixed, the needle
        // sits 59.9 degrees from its smoothed normal (nearly the big face's) and may turn
        // TURN_MARGIN further
        assert!((apart.turn[0] - TURN_LIMIT.to_radians().cos()).abs() < 1e-12);
        let needle_turn = t.turn[1].acos().to_degrees();
        assert!((needle_turn - (59.9 + TURN_MARGIN)).abs() < 0.01, "{needle_turn}");
    }
}
