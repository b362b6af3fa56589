//! What changed between a mesh and an improved version of it, made by tetbound or any other
//! tool: connectivity kept or not, vertices moved, added or removed, how far the boundary
//! moved, the volume change, the output boundary's fidelity to the input surface, and
//! whether the output is still an embedding (Theorem 3's test).
//!
//! Vertices are matched by their position in the files: vertex i of the output is vertex i
//! of the input, as tetbound, TetGen -r (input points first) and gmsh (node tags kept) leave
//! them. Extra output vertices count as added, missing ones as removed.

use std::collections::HashSet;

use super::bijectivity;
use super::fidelity::{fidelity_between, Fidelity};
use super::quality::signed_volume;
use crate::mesh::{Mesh, Topology};

/// A vertex counts as moved when it moved more than this fraction of the input's
/// bounding-box diagonal.
pub(crate) const MOVED: f64 = 1e-12;

/// The changes from an input mesh to an output mesh; lengths over the input's
/// bounding-box diagonal.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub vertices: usize,
    pub vertices_after: usize,
    pub tets: usize,
    pub tets_after: usize,
    /// Same vertex count and the same set of tets (as vertex sets).
    pub keeps_connectivity: bool,
    /// Vertices present in both that moved more than `MOVED`.
    pub vertices_moved: usize,
    pub vertices_added: usize,
    pub vertices_removed: usize,
    /// Tets (as vertex sets) of the output that the input does not have, and the reverse.
    pub tets_added: usize,
    pub tets_removed: usize,
    /// Largest move of an input boundary vertex that the output still has.
    pub boundary_displacement: f64,
    /// Relative change of the summed signed tet volume.
    pub volume_change: f64,
    /// The output boundary against the input boundary surface.
    pub fidelity: Fidelity,
    /// Output tets whose exact orientation is not positive.
    pub inverted_after: usize,
    /// Pairs of output boundary triangles that intersect improperly.
    pub self_intersections: usize,
}

/// Compares `output` with `input` (see the module doc for how vertices are matched).
pub fn compare(input: &Mesh, output: &Mesh) -> Comparison {
    let (topo_in, topo_out) = (input.topology(), output.topology());
    let diagonal = input.bbox_diagonal();
    let key = |t: &[u32; 4]| {
        let mut k = *t;
        k.sort_unstable();
        k
    };
    let before: HashSet<[u32; 4]> = input.tets.iter().map(key).collect();
    let after: HashSet<[u32; 4]> = output.tets.iter().map(key).collect();
    let (n_in, n_out) = (input.vertices.len(), output.vertices.len());
    let moved = input.vertices.iter().zip(&output.vertices).filter(|(p, q)| distance(p, q) > MOVED * diagonal).count();
    let embedding = bijectivity::check(output, &topo_out.boundary);
    Comparison {
        vertices: n_in,
        vertices_after: n_out,
        tets: input.tets.len(),
        tets_after: output.tets.len(),
        keeps_connectivity: n_in == n_out && before == after && input.tets.len() == output.tets.len(),
        vertices_moved: moved,
        vertices_added: n_out.saturating_sub(n_in),
        vertices_removed: n_in.saturating_sub(n_out),
        tets_added: after.difference(&before).count(),
        tets_removed: before.difference(&after).count(),
        boundary_displacement: max_displacement(input, output, &topo_in),
        volume_change: total_volume(output) / total_volume(input) - 1.0,
        fidelity: fidelity_between(
            (&input.vertices, &topo_in.boundary),
            (&output.vertices, &topo_out.boundary),
            diagonal,
        ),
        inverted_after: embedding.inverted,
        self_intersections: embedding.crossings.len(),
    }
}

/// Largest displacement of a boundary vertex of `a` (boundary from `topo`, its topology)
/// that `b` still has, relative to `a`'s bounding-box diagonal.
pub(crate) fn max_displacement(a: &Mesh, b: &Mesh, topo: &Topology) -> f64 {
    let on = Mesh::boundary_vertices(&topo.boundary, a.vertices.len());
    let d = a
        .vertices
        .iter()
        .zip(&b.vertices)
        .zip(&on)
        .filter(|(_, &on)| on)
        .map(|((p, q), _)| distance(p, q))
        .fold(0.0, f64::max);
    d / a.bbox_diagonal()
}

/// Sum of signed tet volumes.
pub(crate) fn total_volume(m: &Mesh) -> f64 {
    (0..m.tets.len()).map(|t| signed_volume(&m.tet_points(t))).sum()
}

fn distance(p: &[f64; 3], q: &[f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}
