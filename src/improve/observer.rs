//! What a caller of `improve` hears while it runs: every iteration of the projection and
//! the stages around it. The binary prints them; a library caller may ignore them (`()`
//! is an observer that does nothing).

use crate::boundary::slide::Census;
use crate::boundary::Floor;
use crate::mesh::Topology;
use crate::projection::Iteration;
use crate::remesh::flip::Flips;
use crate::remesh::split::Split;
use crate::remesh::unflip::Round;

use super::restore::Restoration;

/// A stage of the pipeline, reported once it is done.
pub enum Event<'a> {
    /// The input's connectivity, computed once read (its counts of non-manifold faces and
    /// unreferenced vertices deserve a warning).
    Topology(&'a Topology),
    /// The mesh's size was far from 1: it is improved scaled by 2^exponent (exactly) and
    /// scaled back; `diagonal` is the input's bounding-box diagonal.
    Rescaled { diagonal: f64, exponent: i32 },
    /// 3-2 flips were made; the mesh went from `tets_before` to `tets_after` tets.
    Flipped { flips: &'a Flips, tets_before: usize, tets_after: usize },
    /// All-boundary tets were split; the mesh now has `vertices` and `tets`.
    Split { split: &'a Split, vertices: usize, tets: usize },
    /// Boundary edges of frozen triangles were split (`--refine-surface`); the mesh now
    /// has `vertices` and `tets`.
    SurfaceSplit { split: &'a crate::remesh::surface_split::SurfaceSplit, vertices: usize, tets: usize },
    /// What bounds the reachable K, known before the first iteration: the tets with all
    /// four vertices on the boundary, and for a sliding boundary the deviation bound
    /// (absolute) and how its vertices were classified.
    Planned { boundary_tets: &'a Floor, slide: Option<(f64, Census)> },
    /// One round of `--fewest-flips`' undo.
    UndoRound(&'a Round),
    /// A held-boundary run on the input's connectivity was not certified (`reason`): it is
    /// tried again with `ImproveOptions::with_connectivity_help`.
    Retrying { reason: String },
    /// That second try was not certified either (`reason`); the first run is the result.
    RetryFailed { reason: String },
    /// `project`'s continuation on K: a run at bound `k` ended, `certified` or not.
    Continued { k: f64, certified: bool },
    /// `--fewest-flips` ended; the output has `tets` tets where the input had `input_tets`.
    Restored { restoration: &'a Restoration, tets: usize, input_tets: usize },
}

/// Receives the progress of `improve`. Both methods have empty defaults.
pub trait Observer {
    /// After every iteration of the projection (Algorithm 1's QPs or the fast method's
    /// global solves).
    fn iteration(&mut self, _iteration: &Iteration) {}
    /// After each stage around the projection.
    fn event(&mut self, _event: &Event) {}
}

/// Hears nothing.
impl Observer for () {}
