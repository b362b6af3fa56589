//! Mesh improvement (paper Section 5.3): map a regular reference tet onto every input
//! tet and project that map onto the K-bounded-distortion maps. Connectivity, regions
//! and markers are kept; only vertex positions change.

use std::time::Instant;

use crate::boundary::{self, BoundaryMode, Floor};
use crate::error::{Error, Result};
use crate::mesh::{Mesh, Topology};
use crate::projection::{self, reference::Reference, Ending, Iteration, Outcome, Problem};
use crate::quality::{self, Summary};

/// Which projection runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Algorithm 1: one convex QP per iteration (closest result, quadratic convergence).
    Qp,
    /// Prefactored alternating projection with Anderson acceleration (fast on large meshes).
    Fast,
}

/// What to improve towards.
#[derive(Clone, Debug)]
pub struct ImproveSettings {
    pub boundary: BoundaryMode,
    pub method: Method,
    /// Settings of the fast method.
    pub fast: projection::fast::FastSettings,
    /// After the fast method, one Algorithm-1 QP that pulls the certified map back
    /// towards the input (kept only if it is certified too).
    pub finish: bool,
    /// The projection's settings; `projection.k` is the bound K.
    pub projection: projection::Settings,
}

/// An improvement run: the output mesh (certified when `outcome.ending` is Certified)
/// and the measurements that go into the Table-1 row.
pub struct Improvement {
    pub mesh: Mesh,
    pub outcome: Outcome,
    pub before: Summary,
    pub after: Summary,
    /// The tets that pinning freezes, and their worst K.
    pub floor: Floor,
    /// Largest displacement of a boundary vertex over the bounding-box diagonal.
    pub boundary_displacement: f64,
    /// (output volume - input volume) / input volume.
    pub volume_change: f64,
    pub seconds: f64,
}

impl Improvement {
    /// True when the output is certified.
    pub fn certified(&self) -> bool {
        self.outcome.ending == Ending::Certified
    }
}

/// Improves `mesh` (with `topo` from `mesh.topology()`) so every tet has K <= settings'
/// bound and none is inverted. A pinned run whose frozen tets already exceed the bound
/// is refused before any iteration: its outcome is NotReached with no history.
pub fn improve(mesh: &Mesh, topo: &Topology, settings: &ImproveSettings, progress: impl FnMut(&Iteration)) -> Result<Improvement> {
    let start = Instant::now();
    let k = settings.projection.k;
    if !(k > 1.0) || !k.is_finite() {
        return Err(Error::Usage(format!("the bound K must be a finite number > 1 (got {})", k)));
    }
    let q = quality::mesh_quality(mesh);
    let pinned = boundary::pinned(mesh, topo, settings.boundary);
    let floor = boundary::floor(mesh, &pinned, &q);
    let reference = Reference::regular(mesh);
    let problem = Problem { tets: &mesh.tets, reference: &reference, pinned: &pinned };
    let mut outcome = match check_floor(&floor, k) {
        Err(why) => refused(&problem, &mesh.vertices, k, why),
        Ok(()) => match settings.method {
            Method::Qp => projection::project(&problem, &mesh.vertices, &settings.projection, progress),
            Method::Fast => projection::fast::project_fast(&problem, &mesh.vertices, &settings.projection, &settings.fast, progress),
        },
    };
    if settings.finish && settings.method == Method::Fast && outcome.ending == Ending::Certified {
        finish(&problem, &mesh.vertices, &settings.projection, &mut outcome);
    }
    let mut out = mesh.clone();
    out.vertices = outcome.vertices.clone();
    let after = quality::summarize(&quality::mesh_quality(&out));
    Ok(Improvement {
        boundary_displacement: max_displacement(mesh, &out, topo),
        volume_change: total_volume(&out) / total_volume(mesh) - 1.0,
        before: quality::summarize(&q),
        after,
        floor,
        mesh: out,
        outcome,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Pulls a certified fast result back towards the input: one pull-back QP, then
/// Algorithm 1 from there; the result replaces the fast one only if it is certified and
/// closer to the input.
fn finish(problem: &Problem, input: &[crate::mesh::Point], settings: &projection::Settings, outcome: &mut Outcome) {
    let Some(start) = projection::pull_back(problem, input, &outcome.vertices, settings) else { return };
    let polished = projection::project(problem, &start, settings, |_| {});
    let d = projection::map_dist(problem, input, &polished.vertices);
    if polished.ending == Ending::Certified && d < outcome.dist_to_source {
        outcome.vertices = polished.vertices;
        outcome.dist_to_source = d;
        outcome.history.extend(polished.history);
    }
}

/// The outcome of a run refused before any iteration: the input unchanged, not reached.
fn refused(problem: &Problem, input: &[crate::mesh::Point], k: f64, why: String) -> Outcome {
    let c = projection::certificate::certify(input, problem.tets, problem.reference, k);
    Outcome {
        ending: Ending::NotReached(why),
        vertices: input.to_vec(),
        best: input.to_vec(),
        best_certificate: c,
        history: Vec::new(),
        dist_to_source: 0.0,
    }
}

/// Refuses a bound below the floor set by frozen tets, saying why.
fn check_floor(floor: &Floor, k: f64) -> std::result::Result<(), String> {
    if floor.inverted > 0 {
        return Err(format!(
            "{} tets with all four vertices pinned are inverted or flat: no motion of the other vertices can fix them",
            floor.inverted
        ));
    }
    if floor.k > k {
        return Err(format!(
            "K = {} is below the floor {:.4} set by the {} tets whose four vertices are all on the pinned boundary (they cannot change); ask for K > {:.4} or free the boundary",
            k, floor.k, floor.tets.len(), floor.k
        ));
    }
    Ok(())
}

/// Largest boundary-vertex displacement relative to the input's bounding-box diagonal.
fn max_displacement(a: &Mesh, b: &Mesh, topo: &Topology) -> f64 {
    let on = Mesh::boundary_vertices(&topo.boundary, a.vertices.len());
    let d = a
        .vertices
        .iter()
        .zip(&b.vertices)
        .zip(&on)
        .filter(|(_, &on)| on)
        .map(|((p, q), _)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt())
        .fold(0.0, f64::max);
    d / a.bbox_diagonal()
}

/// Sum of signed tet volumes.
fn total_volume(m: &Mesh) -> f64 {
    (0..m.tets.len()).map(|t| quality::signed_volume(&m.tet_points(t))).sum()
}
