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

/// The floor that `pinned` sets, from the input quality `q`.
pub fn floor(mesh: &Mesh, pinned: &[bool], q: &[TetQuality]) -> Floor {
    let tets: Vec<usize> = (0..mesh.tets.len()).filter(|&t| mesh.tets[t].iter().all(|&v| pinned[v as usize])).collect();
    Floor {
        k: tets.iter().map(|&t| q[t].k).fold(1.0, f64::max),
        inverted: tets.iter().filter(|&&t| q[t].inverted()).count(),
        tets,
    }
}
