//! Why a run ended, as types: certified, not reached (with the reason and what the loop
//! measured when it stopped), or certified but self-intersecting. `Display` gives the
//! sentence a user reads on stderr and in the report's `reason` column.

use std::fmt;

/// Why a projection (and the checks after it) ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// Certified: every tet K <= bound, none inverted.
    Certified,
    /// The bound was not reached.
    NotReached(StopReason),
    /// Every tet is within the bound and none is inverted, but the output's boundary
    /// intersects itself (`crossings` pairs of boundary triangles): the map is locally
    /// injective, not injective (Theorem 3), so the mesh overlaps itself in space.
    /// `sliding`: the boundary slid along the input surface (it folded within its band)
    /// rather than moving freely.
    SelfIntersecting { crossings: usize, sliding: bool },
}

/// What the loop measured on its last map: max K, tets over the bound, inverted tets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Last {
    pub max_k: f64,
    pub over_bound: usize,
    pub inverted: usize,
}

impl From<&super::certificate::Certificate> for Last {
    fn from(c: &super::certificate::Certificate) -> Last {
        Last { max_k: c.max_k, over_bound: c.over_bound, inverted: c.inverted }
    }
}

/// The vertices that cannot move and so set a floor under the bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Frozen {
    /// The pinned boundary's.
    Pinned,
    /// The fixed corners of a sliding boundary. Most come from the feature lines, which
    /// --feature-angle sets; others from the mesh itself (non-manifold edges, changes of
    /// region or marker), which no feature angle releases. `without_features`: the floor
    /// that still refuses the bound with features off (--feature-angle 180), None when
    /// nothing would.
    Corners { without_features: Option<f64> },
}

/// Why the bound was not reached.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// Refused before any iteration: `tets` frozen tets (all four vertices pinned, or
    /// corners of a sliding boundary: `frozen`) are inverted or flat.
    FrozenInverted { tets: usize, frozen: Frozen },
    /// Refused before any iteration: the bound `k` is below the `floor` set by `tets`
    /// frozen tets.
    BelowFloor { k: f64, floor: f64, tets: usize, frozen: Frozen },
    /// Refused before any iteration: `faces` triangles with all three vertices frozen have
    /// K above the bound, up to `floor` (infinite for a degenerate one); a tet is at least
    /// as distorted as each of its faces. `refined`: the surface refinement
    /// (`--refine-surface`) split every such triangle it could.
    BelowFaceFloor { k: f64, floor: f64, faces: usize, frozen: Frozen, refined: bool },
    /// Algorithm 1's QP of `iteration` has no solution within the bound `k`.
    Infeasible { iteration: usize, k: f64 },
    /// The QP solver stopped at `iteration` with `status`; its iterate was not used.
    SolverFailed { iteration: usize, status: String },
    /// The fast method's Laplacian could not be factored.
    Factorisation(String),
    /// Algorithm 1's map collapsed: its volume fell to `volume` of the input's.
    Collapsing { iteration: usize, volume: f64, max_k: f64 },
    /// The fast method's map collapsed.
    CollapsingFast { iteration: usize, volume: f64, last: Last },
    /// Inverted tets stayed for the patience window of Algorithm 1.
    FlipsPersist { inverted: usize, iterations: usize },
    /// Algorithm 1's Dist shrinks only linearly and no fewer tets are over the bound.
    Stalled { dist: f64, patience: usize, iterations: usize, last: Last },
    /// The fast method's projection energy stopped decreasing.
    StalledFast { iterations: usize, last: Last },
    /// The fast method's count of tets over the bound or inverted has not reached a new
    /// low (1% below the lowest, `low` at iteration `low_at`) for `patience` iterations.
    NoNewLow { iterations: usize, patience: usize, low: usize, low_at: usize, last: Last },
    /// The local finish at `iteration` could not certify `regions` regions holding `tets`
    /// tets over the bound: Algorithm 1 on the neighbourhood, the rest of the mesh held,
    /// found no map within the bound. `valence3`: each region lies around an interior
    /// edge shared by three tets (`Resisted::stuck`); otherwise the run was told to stop
    /// at its `finishes`-th finish that fails (`FastSettings::resisted_finishes`).
    Resisting { iteration: usize, regions: usize, tets: usize, valence3: bool, finishes: usize, last: Last },
    /// At `iteration`, `now` tets were still over the bound or inverted, more than
    /// `fraction` of the `start` at iteration 1 (`FastSettings::pace`).
    SlowPace { iteration: usize, start: usize, now: usize, fraction: f64, last: Last },
    /// The iteration limit was reached.
    OutOfIterations { iterations: usize, last: Last },
    /// The loop said certified but its final map failed the certificate.
    FinalCheckFailed,
    /// A sliding run's QP result, snapped onto the exact sets, failed the certificate.
    SnapFailed,
    /// A sliding run's output vertex ended `deviation` from the input surface, beyond the
    /// `bound` (both absolute).
    OffSurface { deviation: f64, bound: f64 },
    /// A sliding run's map is within the bound with every boundary vertex within the
    /// deviation bound, but its output surface lies `hausdorff` from the input's (sampled
    /// Hausdorff distance, within `resolution`), more than `allowed` for the deviation
    /// bound `max_deviation`: every length a fraction of the bounding-box diagonal.
    SurfaceMoved { hausdorff: f64, resolution: f64, allowed: f64, max_deviation: f64 },
}

impl Ending {
    /// The report's status word: certified, not_reached or self_intersecting.
    pub fn status(&self) -> &'static str {
        match self {
            Ending::Certified => "certified",
            Ending::NotReached(_) => "not_reached",
            Ending::SelfIntersecting { .. } => "self_intersecting",
        }
    }

    /// Why the run did not succeed; empty when certified.
    pub fn reason(&self) -> String {
        match self {
            Ending::Certified => String::new(),
            Ending::NotReached(why) => why.to_string(),
            Ending::SelfIntersecting { crossings, sliding } => format!(
                "self-intersecting: every tet is within the bound, but {} pairs of output boundary triangles intersect, so the mesh overlaps itself (Theorem 3); {}",
                crossings,
                if *sliding {
                    "the sliding boundary folded over itself within its band (accept such meshes with --allow-self-intersection)"
                } else {
                    "the boundary moved too far (hold it: improve --boundary slide or pin, project --pin-boundary; or accept such meshes with --allow-self-intersection)"
                }
            ),
        }
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // which vertices froze the floor, and what lowers it after "ask for K > floor or "
        let frozen = |frozen: &Frozen, floor: f64| {
            match *frozen {
            Frozen::Pinned => ("on the pinned boundary", "free the boundary".to_string()),
            Frozen::Corners { without_features: None } => (
                "fixed corners of the sliding boundary",
                "raise --feature-angle so fewer corners are detected, or free the boundary".to_string(),
            ),
            Frozen::Corners { without_features: Some(f) } if !(f < floor) => (
                "fixed corners of the sliding boundary",
                "free the boundary: these corners come from the mesh itself (non-manifold edges, or changes of region or marker), which no --feature-angle releases".to_string(),
            ),
            Frozen::Corners { without_features: Some(f) } => (
                "fixed corners of the sliding boundary",
                format!("K > {:.4} with --feature-angle 180 (the corners left then come from non-manifold edges or changes of region or marker), or free the boundary", f),
            ),
        }
        };
        match self {
            StopReason::FrozenInverted { tets, frozen: which } => write!(
                f,
                "{} tets with all four vertices {} are inverted or flat: no motion of the other vertices can fix them",
                tets,
                frozen(which, f64::INFINITY).0
            ),
            StopReason::BelowFloor { k, floor, tets, frozen: which } => {
                let (which, remedy) = frozen(which, *floor);
                write!(
                    f,
                    "K = {} is below the floor {:.4} set by the {} tets whose four vertices are all {} (they cannot change); ask for K > {:.4} or {}",
                    k, floor, tets, which, floor, remedy
                )
            }
            StopReason::BelowFaceFloor { k, floor, faces, frozen: by, refined } => {
                let (which, remedy) = frozen(by, *floor);
                let sliding = matches!(by, Frozen::Corners { .. });
                let remedy = match (sliding, *refined) {
                    (true, false) => format!("{}; --refine-surface splits an edge of each such boundary triangle when one is off the feature lines", remedy),
                    (true, true) => format!("{} (--refine-surface split each such boundary triangle it could: in those left, two feature lines meet at a corner too narrow for the bound, or the triangle is inside the mesh)", remedy),
                    (false, _) => remedy.to_string(),
                };
                if floor.is_finite() {
                    write!(
                        f,
                        "K = {} is below the floor {:.4} set by the {} over it whose three vertices are all {} (they cannot change, and a tet is at least as distorted as each of its faces); ask for K > {:.4} or {}",
                        k,
                        floor,
                        if *faces == 1 { "1 triangle".to_string() } else { format!("{} triangles", faces) },
                        which,
                        floor,
                        remedy
                    )
                } else {
                    write!(
                        f,
                        "{} triangles whose three vertices are all {} are over K = {}, some of them degenerate (zero area): no tet on them can be made valid; {}",
                        faces, which, k, remedy
                    )
                }
            }
            StopReason::Infeasible { iteration, k } => write!(
                f,
                "the QP of iteration {} is infeasible: no map near the current one satisfies K <= {} (the bound may be too small, or pinned vertices forbid it)",
                iteration, k
            ),
            StopReason::SolverFailed { iteration, status } => {
                write!(f, "the QP solver stopped at iteration {} with status {}; its iterate was not used", iteration, status)
            }
            StopReason::Factorisation(e) => write!(f, "cannot factor the Laplacian: {}", e),
            StopReason::Collapsing { iteration, volume, max_k } => write!(
                f,
                "the map is collapsing at iteration {} (volume down to {:.2e} of the input's, max K {:.4}): the bound is likely too small for this mesh",
                iteration, volume, max_k
            ),
            StopReason::CollapsingFast { iteration, volume, last } => write!(
                f,
                "the map is collapsing at iteration {} (volume down to {:.2e} of the input's, max K {:.4}, {} inverted)",
                iteration, volume, last.max_k, last.inverted
            ),
            StopReason::FlipsPersist { inverted, iterations } => {
                write!(f, "{} tets stay inverted after {} iterations", inverted, iterations)
            }
            StopReason::Stalled { dist, patience, iterations, last } => write!(
                f,
                "stalled: Dist shrinks only linearly (last {:.3e}) and no fewer tets over the bound for {} iterations (max K {:.4}, {} over, {} inverted after {} iterations)",
                dist, patience, last.max_k, last.over_bound, last.inverted, iterations
            ),
            StopReason::StalledFast { iterations, last } => write!(
                f,
                "stalled: the projection energy stopped decreasing after {} iterations (max K {:.4}, {} tets over the bound, {} inverted)",
                iterations, last.max_k, last.over_bound, last.inverted
            ),
            StopReason::NoNewLow { iterations, patience, low, low_at, last } => write!(
                f,
                "stalled: the tets over the bound or inverted have not fallen 1% below their lowest count ({} at iteration {}) in {} iterations, up to iteration {} (max K {:.4}, {} tets over the bound, {} inverted)",
                low, low_at, patience, iterations, last.max_k, last.over_bound, last.inverted
            ),
            StopReason::Resisting { iteration, regions, tets, valence3, finishes, last } => write!(
                f,
                "stuck: {} region{} around {} tets over the bound{} resisted the local finish (Algorithm 1 on their neighbourhood, the rest held) at iteration {}{} (max K {:.4}, {} tets over the bound, {} inverted)",
                regions,
                if *regions == 1 { "" } else { "s" },
                tets,
                if *valence3 { ", each next to an interior edge shared by three tets," } else { "" },
                iteration,
                if *finishes > 1 { format!(", its {} failed finishes having widened the neighbourhood each time", finishes) } else { String::new() },
                last.max_k,
                last.over_bound,
                last.inverted
            ),
            StopReason::SlowPace { iteration, start, now, fraction, last } => write!(
                f,
                "too slow: at iteration {} {} tets were still over the bound or inverted, more than {:.2} of the {} at the first (at that pace the run would not get there; max K {:.4}, {} inverted)",
                iteration, now, fraction, start, last.max_k, last.inverted
            ),
            StopReason::OutOfIterations { iterations, last } => write!(
                f,
                "{} iterations reached without a certified map (max K {:.4}, {} tets over the bound, {} inverted)",
                iterations, last.max_k, last.over_bound, last.inverted
            ),
            StopReason::FinalCheckFailed => write!(f, "the final map failed its certificate"),
            StopReason::SnapFailed => write!(f, "the map snapped onto the sliding boundary's sets fails its certificate"),
            StopReason::OffSurface { deviation, bound } => write!(
                f,
                "a boundary vertex ended {:.3e} from the input surface, beyond the deviation bound {:.3e}",
                deviation, bound
            ),
            StopReason::SurfaceMoved { hausdorff, resolution, allowed, max_deviation } => write!(
                f,
                "surface moved: every tet is within the bound and every boundary vertex within --max-deviation {} of the input surface, but the output surface lies {:.3}% of the diagonal from the input's (sampled Hausdorff distance, within {:.3}%), more than --max-surface-distance allows ({:.3}%): vertices slid far along a coarse surface and cut across it or left a tip behind; --max-surface-distance {:.3} accepts that, a finer input surface avoids it",
                max_deviation,
                100.0 * hausdorff,
                100.0 * resolution,
                100.0 * allowed,
                (hausdorff * 1000.0).ceil() / 1000.0
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Ending, Frozen, StopReason};

    /// The remedy of a floor follows what froze it: the pinned boundary; corners that a
    /// larger feature angle releases; corners that stay with features off, wholly or in
    /// part (the floor left at 180 is named).
    #[test]
    fn a_floor_names_the_remedy_of_what_froze_it() {
        let floor = |frozen| StopReason::BelowFloor { k: 5.0, floor: 6.4382, tets: 6, frozen }.to_string();
        let pinned = floor(Frozen::Pinned);
        assert!(pinned.contains("on the pinned boundary") && pinned.ends_with("free the boundary"), "{}", pinned);
        let features = floor(Frozen::Corners { without_features: None });
        assert!(features.contains("raise --feature-angle"), "{}", features);
        let mesh = floor(Frozen::Corners { without_features: Some(6.4382) });
        assert!(mesh.contains("no --feature-angle releases") && !mesh.contains("raise --feature-angle"), "{}", mesh);
        let part = floor(Frozen::Corners { without_features: Some(5.5) });
        assert!(part.contains("K > 5.5000 with --feature-angle 180"), "{}", part);
        let faces = StopReason::BelowFaceFloor {
            k: 5.0,
            floor: 9.0,
            faces: 1,
            frozen: Frozen::Corners { without_features: Some(9.0) },
            refined: false,
        }
        .to_string();
        assert!(faces.contains("no --feature-angle releases") && faces.contains("--refine-surface"), "{}", faces);
    }

    #[test]
    fn a_self_intersecting_reason_names_the_remedy_of_its_boundary_mode() {
        let free = Ending::SelfIntersecting { crossings: 3, sliding: false }.reason();
        let slid = Ending::SelfIntersecting { crossings: 3, sliding: true }.reason();
        assert!(free.contains("3 pairs") && slid.contains("3 pairs"));
        assert!(free.contains("--boundary slide") && !slid.contains("--boundary slide"), "{}", slid);
        assert!(slid.contains("folded over itself within its band"), "{}", slid);
        assert!(free.contains("--allow-self-intersection") && slid.contains("--allow-self-intersection"));
    }
}
