//! A part of a projection problem (a neighbourhood of tets) as a problem of its own.

use super::reference::Reference;
use super::Problem;
use crate::mesh::Point;

/// A part of a problem as a problem of its own: the tets `near` over their own vertices,
/// renumbered, those not `moving` held where they are (the rest of the mesh becomes a
/// fixed boundary). For local runs: a neighbourhood's map, put back, changes only tets
/// of `near`.
pub struct Part {
    /// The whole problem's number of each of the part's vertices, ascending.
    pub vertices: Vec<u32>,
    pub tets: Vec<[u32; 4]>,
    pub reference: Reference,
    pub fixed: Vec<bool>,
    pub slide: Option<crate::boundary::slide::Slide>,
}

impl Part {
    /// The tets `near` of `problem` (indices), with the vertices for which `moving` is
    /// false held as well as the pinned ones.
    pub fn new(problem: &Problem, near: &[usize], moving: impl Fn(u32) -> bool) -> Part {
        let mut vertices: Vec<u32> = near.iter().flat_map(|&j| problem.tets[j]).collect();
        vertices.sort_unstable();
        vertices.dedup();
        let local = |v: u32| vertices.binary_search(&v).expect("a vertex of the part's tets") as u32;
        let tets = near.iter().map(|&j| problem.tets[j].map(local)).collect();
        let reference = Reference {
            r_inv: near.iter().map(|&j| problem.reference.r_inv[j]).collect(),
            weight: near.iter().map(|&j| problem.reference.weight[j]).collect(),
        };
        let fixed: Vec<bool> = vertices.iter().map(|&v| problem.pinned[v as usize] || !moving(v)).collect();
        let slide = problem.slide.map(|s| s.restricted(&vertices, &fixed));
        Part { vertices, tets, reference, fixed, slide }
    }

    pub fn problem(&self) -> Problem<'_> {
        Problem { tets: &self.tets, reference: &self.reference, pinned: &self.fixed, slide: self.slide.as_ref() }
    }

    /// The part's vertices' positions in the whole map `w`.
    pub fn positions(&self, w: &[Point]) -> Vec<Point> {
        self.vertices.iter().map(|&v| w[v as usize]).collect()
    }

    /// The moving vertices' positions in the part's map `local`, by whole-problem number.
    pub fn moved(&self, local: &[Point]) -> Vec<(u32, Point)> {
        self.vertices.iter().zip(local).zip(&self.fixed).filter(|(_, &f)| !f).map(|((&v, &p), _)| (v, p)).collect()
    }
}
