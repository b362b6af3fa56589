//! What would help a run that did not reach the bound, chosen from what its leftover tets
//! are (measured on the run's last map, the one its summary describes), for the binary
//! to word.

use crate::boundary::BoundaryMode;
use crate::measure::quality;
use crate::projection::{Ending, StopReason};

use super::options::ImproveOptions;
use super::run::Improvement;

/// One remedy, with the counts that make it worth trying.
#[derive(Clone, Debug, PartialEq)]
pub enum Hint {
    /// `around` of the `over` tets left over the bound lie around interior edges shared by
    /// three tets: `--flip-valence3` flips such edges first, `--fewest-flips` undoes the
    /// flips the bound allows.
    FlipValence3 { around: usize, over: usize },
    /// `all_boundary` of the `over` tets left over the bound have all four vertices on the
    /// boundary, so no interior vertex can fix them: `--split-boundary-tets` gives them one;
    /// with a pinned boundary, `--boundary slide` lets their vertices move along the surface.
    BoundaryTets { all_boundary: usize, over: usize, pinned: bool },
    /// A bound this close to 1 is seldom reachable (regular tets do not fill space).
    NearOne { k: f64 },
}

/// Bounds below this are called near 1 when they fail.
pub const NEAR_ONE: f64 = 2.0;

/// The remedies for a run that iterated and was not certified; none for a certified run,
/// a refusal before the first iteration (its message names the remedy), or a
/// self-intersecting result (its reason names the remedy). A bound near 1 is the only
/// hint when it applies; flips and splits are named when the tets they help are at
/// least half of those left over (all-boundary tets with a pinned or sliding boundary
/// whenever there are any, since those modes hold their vertices).
pub fn hints(run: &Improvement, options: &ImproveOptions) -> Vec<Hint> {
    let failed_after_work = matches!(run.outcome.ending, Ending::NotReached(ref r) if !matches!(r, StopReason::BelowFloor { .. } | StopReason::BelowFaceFloor { .. } | StopReason::FrozenInverted { .. }));
    if !failed_after_work || run.outcome.history.is_empty() {
        return Vec::new();
    }
    let k = options.k();
    if k < NEAR_ONE {
        return vec![Hint::NearOne { k }];
    }
    if options.reconnects_when_needed() {
        // the second try has made the splits and flips these hints would name
        return Vec::new();
    }
    let last = &run.mesh;
    let over: Vec<usize> = quality::mesh_quality(last)
        .iter()
        .enumerate()
        .filter(|(_, q)| q.inverted() || !(q.k <= k))
        .map(|(t, _)| t)
        .collect();
    let mut hints = Vec::new();
    if !(options.flip_valence3 || options.fewest_flips) {
        let around = crate::remesh::flip::around_valence3_edges(last);
        let n = over.iter().filter(|&&t| around[t]).count();
        if n > 0 && 2 * n >= over.len() {
            hints.push(Hint::FlipValence3 { around: n, over: over.len() });
        }
    }
    if options.split_boundary_tets == crate::remesh::split::SplitBoundaryTets::No {
        let mut on_boundary = vec![false; last.vertices.len()];
        for f in &run.topology.boundary {
            f.iter().for_each(|&v| on_boundary[v as usize] = true);
        }
        let n = over.iter().filter(|&&t| last.tets[t].iter().all(|&v| on_boundary[v as usize])).count();
        // a free boundary moves them like any tet; a sliding one holds them to the surface
        if n > 0 && (options.boundary != BoundaryMode::Free || 2 * n >= over.len()) {
            hints.push(Hint::BoundaryTets {
                all_boundary: n,
                over: over.len(),
                pinned: options.boundary == BoundaryMode::Pin,
            });
        }
    }
    hints
}
