//! Boundary handling: which vertices the projection may move.
//!
//! - `Free`: every vertex moves (the paper's Section 5.3 setting); the boundary surface
//!   may move a lot, which the reports measure.
//! - `Pin`: boundary vertices keep their input positions bit for bit. A tet whose four
//!   vertices are all pinned cannot change, so its K is a floor for the whole run
//!   (`Floor`), known before any QP is solved.
//! - `Slide`: boundary vertices move along the input surface, no further from it than a
//!   deviation bound (`slide`), on the input surface held in an R-tree (`surface`).

pub mod features;
pub mod slide;
pub mod surface;
pub mod tangent;

use crate::boundary::slide::Slide;
use crate::measure::quality::TetQuality;
use crate::mesh::{Mesh, Topology};

/// How the boundary may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundaryMode {
    /// Boundary vertices move freely.
    Free,
    /// Boundary vertices stay exactly where they are.
    Pin,
    /// Boundary vertices slide along the input surface, within a deviation bound;
    /// corners stay, feature-line vertices stay on their lines.
    Slide,
}

/// Vertices that must not move under `mode`.
/// Vertices that must not move under `mode`; for Slide, the corners of `slide`.
pub fn pinned(mesh: &Mesh, topo: &Topology, mode: BoundaryMode, slide: Option<&Slide>) -> Vec<bool> {
    match (mode, slide) {
        (BoundaryMode::Pin, _) => Mesh::boundary_vertices(&topo.boundary, mesh.vertices.len()),
        (BoundaryMode::Slide, Some(s)) => s.fixed(),
        _ => vec![false; mesh.vertices.len()],
    }
}

/// The tets no vertex motion can change (all four vertices pinned) and their worst K.
#[derive(Clone, Debug, PartialEq)]
pub struct Floor {
    /// Indices of the fully pinned tets.
    pub tets: Vec<usize>,
    /// Their largest K (1 when there are none): no run can end below it.
    pub k: f64,
    /// How many of them are inverted or degenerate.
    pub inverted: usize,
}

/// The K of every triangle that no vertex motion can change (a face of a tet with all three
/// vertices pinned), each face once; K against an equilateral triangle, infinite for a
/// degenerate one. A tet is at least as distorted as each of its faces: its differential
/// restricted to a face's plane maps the reference's equilateral face onto that face, and
/// the singular values of a restriction lie within the differential's. So these K are a
/// floor too, and with a pinned boundary every boundary triangle is among them: a surface
/// with needle or cap triangles holds the tets on it above their K whatever else moves.
pub fn frozen_faces(mesh: &Mesh, pinned: &[bool]) -> Vec<f64> {
    let mut faces: Vec<[u32; 3]> = mesh
        .tets
        .iter()
        .flat_map(|t| crate::mesh::OPPOSITE_FACE.map(|f| f.map(|i| t[i])))
        .filter(|f| f.iter().all(|&v| pinned[v as usize]))
        .map(|mut f| {
            f.sort_unstable();
            f
        })
        .collect();
    faces.sort_unstable();
    faces.dedup();
    faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| mesh.vertices[v as usize]);
            crate::measure::triangles::triangle_k(&a, &b, &c)
        })
        .collect()
}

/// The floor that `pinned` sets, from the input quality `q`.
pub fn floor(mesh: &Mesh, pinned: &[bool], q: &[TetQuality]) -> Floor {
    let tets: Vec<usize> = (0..mesh.tets.len()).filter(|&t| mesh.tets[t].iter().all(|&v| pinned[v as usize])).collect();
    Floor {
        k: tets.iter().map(|&t| q[t].k).fold(1.0, f64::max),
        inverted: tets.iter().filter(|&&t| q[t].inverted()).count(),
        tets,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// frozen_faces against a brute force over vertex triples: on the 3x3x3 cube with its
    /// boundary pinned, the faces of tets whose three vertices are all on the boundary,
    /// each once; K of each matches the triangle's.
    #[test]
    fn frozen_faces_are_the_faces_with_three_pinned_vertices() {
        let mesh = Mesh::unit_cube(3);
        let pinned = Mesh::boundary_vertices(&mesh.topology().boundary, mesh.vertices.len());
        let got = frozen_faces(&mesh, &pinned);
        let mut want = vec![];
        let n = mesh.vertices.len() as u32;
        for a in 0..n {
            for b in a + 1..n {
                for c in b + 1..n {
                    let all = [a, b, c].iter().all(|&v| pinned[v as usize]);
                    let in_a_tet = mesh.tets.iter().any(|t| [a, b, c].iter().all(|v| t.contains(v)));
                    if all && in_a_tet {
                        let [p, q, r] = [a, b, c].map(|v| mesh.vertices[v as usize]);
                        want.push(crate::measure::triangles::triangle_k(&p, &q, &r));
                    }
                }
            }
        }
        // the boundary triangles alone are 6 x 9 x 2
        assert!(want.len() >= 108, "{}", want.len());
        let sorted = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v
        };
        assert_eq!(sorted(got), sorted(want));
        assert!(frozen_faces(&mesh, &vec![false; mesh.vertices.len()]).is_empty());
    }
}
