//! `--fewest-flips`' last stage: once the flipped mesh is certified, undo its flips as
//! far as the bound allows (`unflip::undo_flips`) and make the result the run's output.

use std::time::Instant;

use crate::boundary::{self, BoundaryMode};
use crate::measure::bijectivity::{self, Bijectivity};
use crate::measure::quality;
use crate::mesh::{Mesh, Topology};
use crate::projection::{self, Problem};
use crate::remesh::unflip::{self, Round};

use super::options::ImproveOptions;
use super::run::Improvement;
use crate::measure::compare::{max_displacement, total_volume};

/// What `restore_connectivity` did.
#[derive(Clone, Debug)]
pub struct Restoration {
    /// Flips undone and flips kept (`kept` interior edges of the input are missing from
    /// the output, each with its three tets replaced by two).
    pub undone: usize,
    pub kept: usize,
    pub rounds: Vec<Round>,
    /// Whether the restored map replaced the flipped one (it must be certified, and
    /// bijective when that is required).
    pub used: bool,
}

/// `--fewest-flips`: from a certified `run` on a flipped copy of `input` (`flips` from
/// `flip::flip_valence3_edges`), undoes as many of the flips as it can while staying
/// certified (`unflip::undo_flips`, with the fast method whatever `settings.method` is),
/// and makes the result the run's output. A sliding boundary is not supported (the run
/// is left as it is). `topo` is the input's. The rounds' iterations join the run's
/// history whether or not their result is used.
pub(crate) fn restore_connectivity(
    run: &mut Improvement,
    input: &Mesh,
    topo: &Topology,
    flips: &crate::remesh::flip::Flips,
    settings: &ImproveOptions,
    progress: impl FnMut(&Round),
) -> Option<Restoration> {
    if !run.certified() || settings.boundary == BoundaryMode::Slide {
        return None;
    }
    let start = Instant::now();
    let pinned = boundary::pinned(input, topo, settings.boundary, None);
    let u =
        unflip::undo_flips(input, &run.mesh, &flips.made, &pinned, &settings.projection, &settings.fast(), progress);
    let reference = unflip::reference(input, &u.tets, &u.regions);
    let out = Mesh { vertices: u.vertices, tets: u.tets, regions: u.regions, ..input.clone() };
    let certificate = projection::certificate::certify(&out.vertices, &out.tets, &reference, settings.projection.k);
    let bijectivity = bijectivity::check(&out, &topo.boundary);
    let used = certificate.holds() && (bijectivity.bijective || !settings.require_bijective);
    if used {
        let problem = Problem { tets: &out.tets, reference: &reference, pinned: &pinned, slide: None };
        run.outcome.dist_to_source = projection::map_dist(&problem, &input.vertices, &out.vertices);
        run.outcome.best_certificate = certificate;
        remeasure(run, input, topo, out, bijectivity);
    }
    run.outcome.history.extend(u.history);
    run.seconds += start.elapsed().as_secs_f64();
    Some(Restoration { undone: u.undone, kept: u.kept.len(), rounds: u.rounds, used })
}

/// Makes `out` (a certified map of `input`'s vertices) the output of `run`, with the
/// measurements that depend on it.
fn remeasure(run: &mut Improvement, input: &Mesh, topo: &Topology, out: Mesh, bijectivity: Bijectivity) {
    run.outcome.vertices = out.vertices.clone();
    run.outcome.best = out.vertices.clone();
    run.boundary_displacement = max_displacement(input, &out, topo);
    run.volume_change = total_volume(&out) / total_volume(input) - 1.0;
    run.after_tets = quality::mesh_quality(&out);
    run.after = quality::summarize(&run.after_tets);
    run.bijectivity = bijectivity;
    run.topology = topo.clone();
    run.mesh = out;
}
