//! One improvement run on a given connectivity (paper Section 5.3): map a regular
//! reference tet onto every tet and project that map onto the K-bounded-distortion maps,
//! then check the result (certificate, deviation, bijectivity) and measure it.
//! Connectivity, regions and markers are kept; only vertex positions change.

use std::time::Instant;

use crate::boundary::slide::{Census, Slide, SlideSettings};
use crate::boundary::{self, BoundaryMode, Floor};
use crate::error::{Error, Result};
use crate::linalg::bounded::Measure;
use crate::measure::bijectivity::{self, Bijectivity};
use crate::measure::compare::{max_displacement, total_volume};
use crate::measure::fidelity::{self, Fidelity};
use crate::measure::quality::{self, Summary};
use crate::measure::triangles::{self, TriangleSummary};
use crate::mesh::{Mesh, Topology};
use crate::projection::{self, reference::Reference, Ending, Frozen, Iteration, Outcome, Problem, StopReason};

use super::options::{ImproveOptions, Method};
use super::phases::Phases;
use super::restore::Restoration;

/// An improvement run: the output mesh (certified when `outcome.ending` is Certified)
/// and the measurements that go into the Table-1 row.
pub struct Improvement {
    pub mesh: Mesh,
    pub outcome: Outcome,
    pub before: Summary,
    pub after: Summary,
    /// The output mesh's per-tet quality, which `after` summarises (for the writer's
    /// quality arrays: computed once).
    pub after_tets: Vec<quality::TetQuality>,
    /// The tets that pinning freezes, and their worst K.
    pub floor: Floor,
    /// Largest displacement of a boundary vertex over the bounding-box diagonal.
    pub boundary_displacement: f64,
    /// How far the output boundary lies from the input's.
    pub fidelity: Fidelity,
    /// The boundary triangles' worst K and angle range, of the input and of the output.
    pub surface_before: TriangleSummary,
    pub surface_after: TriangleSummary,
    /// The tets with all four vertices on the boundary (no interior vertex to move) and
    /// their worst input K: under pinning they are the floor, under sliding they change
    /// only as far as their vertices slide.
    pub boundary_tets: Floor,
    /// Sliding boundary: the deviation bound (absolute) and how vertices were classified.
    pub slide: Option<(f64, Census)>,
    /// Theorem 3 on the output: no tet inverted and the boundary embedded.
    pub bijectivity: Bijectivity,
    /// The output's topology (its boundary triangles name the crossings).
    pub topology: Topology,
    /// The 3-2 flips made before the projection (`flip_valence3`, `fewest_flips`).
    pub flips: Option<crate::remesh::flip::Flips>,
    /// The splits made before the projection (`split_boundary_tets`).
    pub split: Option<crate::remesh::split::Split>,
    /// The boundary edges split before the projection (`refine_surface`).
    pub surface_split: Option<crate::remesh::surface_split::SurfaceSplit>,
    /// What `fewest_flips` undid.
    pub restoration: Option<Restoration>,
    /// When this run is a first try that a second one, with connectivity help
    /// (`ImproveOptions::with_connectivity_help`), followed and did not certify either:
    /// how that second try ended. Its reason may name a lower floor or another cause.
    pub second_try: Option<Ending>,
    /// The output map's singular values against the regular reference tets (the
    /// isometric distortion's range; `--isometric S` bounds it to [1/S, S]).
    pub sigma: crate::measure::map::SigmaRange,
    /// The input's bounding-box diagonal.
    pub diagonal: f64,
    /// (output volume - input volume) / input volume.
    pub volume_change: f64,
    /// Wall time, of both tries when a second one followed.
    pub seconds: f64,
    /// Where the time went, stage by stage.
    pub phases: Phases,
}

impl Improvement {
    /// True when the output is certified.
    pub fn certified(&self) -> bool {
        self.outcome.ending == Ending::Certified
    }

    /// Why the run ended as it did (`Ending::reason`), and, when a second try with
    /// connectivity help failed too, why that one did.
    pub fn reason(&self) -> String {
        match &self.second_try {
            None => self.outcome.ending.reason(),
            Some(second) => format!(
                "{}; the second try, with interior vertices in the all-boundary tets over the bound and 3-2 flips: {}",
                self.outcome.ending.reason(),
                second.reason()
            ),
        }
    }

    /// The flips the output still has: the 3-2 flips made, less those `--fewest-flips`
    /// undid in the map it used, and the 2-3 flips of `--split-boundary-tets`.
    pub fn flips_kept(&self) -> usize {
        let three_two = match (&self.flips, &self.restoration) {
            (None, _) => 0,
            (Some(_), Some(r)) if r.used => r.kept,
            (Some(f), _) => f.flips,
        };
        three_two + self.split.as_ref().map_or(0, |s| s.flipped)
    }

    /// Vertices the output has that the input had not (`--split-boundary-tets`,
    /// `--refine-surface`).
    pub fn vertices_added(&self) -> usize {
        self.split.as_ref().map_or(0, |s| s.edges) + self.surface_splits()
    }

    /// Boundary edges split (`--refine-surface`): the output's surface triangulation is
    /// the input's when this is 0.
    pub fn surface_splits(&self) -> usize {
        self.surface_split.as_ref().map_or(0, |s| s.edges)
    }

    /// Whether the output has the input's tets, in order (no flip kept, no vertex added).
    pub fn keeps_connectivity(&self) -> bool {
        self.flips_kept() == 0 && self.vertices_added() == 0
    }
}

/// What is known about a run before its first iteration: the input quality, which
/// vertices may move and how, and the tets that bound the reachable K.
pub struct Plan<'m> {
    mesh: &'m Mesh,
    topo: &'m Topology,
    quality: Vec<quality::TetQuality>,
    slide: Option<Slide>,
    pinned: Vec<bool>,
    /// The tets that pinning freezes, and their worst K.
    pub floor: Floor,
    /// K of each triangle that pinning freezes (`boundary::frozen_faces`): a floor too.
    frozen_faces: Vec<f64>,
    /// Which vertices froze them: for a refused sliding run, whether the floor stays
    /// with features off.
    frozen: Frozen,
    /// The tets with all four vertices on the boundary, and their worst K.
    pub boundary_tets: Floor,
    reference: Reference,
    start: Instant,
    phases: Phases,
}

impl Plan<'_> {
    /// Sliding boundary: the deviation bound (absolute) and how vertices were classified.
    pub fn slide(&self) -> Option<(f64, Census)> {
        self.slide.as_ref().map(|s| (s.delta, s.census))
    }
}

/// Checks the settings and prepares a run on `mesh` (with `topo` from `mesh.topology()`).
pub fn plan<'m>(mesh: &'m Mesh, topo: &'m Topology, settings: &ImproveOptions) -> Result<Plan<'m>> {
    let start = Instant::now();
    let k = settings.projection.k;
    if !(k > 1.0) || !k.is_finite() {
        return Err(Error::Usage(format!("the bound K must be a finite number > 1 (got {})", k)));
    }
    let mut phases = Phases::default();
    let quality = phases.time("quality", || quality::mesh_quality(mesh));
    let slide = phases.time("surface", || {
        (settings.boundary == BoundaryMode::Slide).then(|| Slide::new(mesh, topo, &settings.slide_settings()))
    });
    let pinned = boundary::pinned(mesh, topo, settings.boundary, slide.as_ref());
    let boundary_tets = boundary::floor(mesh, &Mesh::boundary_vertices(&topo.boundary, mesh.vertices.len()), &quality);
    let reference = phases.time("reference", || Reference::regular(mesh));
    let (floor, frozen_faces) = floors(mesh, &pinned, &quality, &reference, settings);
    let mut frozen = match slide {
        Some(_) => Frozen::Corners { without_features: None },
        None => Frozen::Pinned,
    };
    if slide.is_some() && check_floor(&floor, &frozen_faces, k, frozen, false).is_err() {
        // refused: would the corners that features do not make (non-manifold edges,
        // region or marker changes) refuse it too?
        let off = SlideSettings { feature_angle: 180.0, ..settings.slide_settings() };
        let corners = Slide::new(mesh, topo, &off).fixed();
        let (floor, faces) = floors(mesh, &corners, &quality, &reference, settings);
        let without_features = match check_floor(&floor, &faces, k, frozen, false) {
            Err(StopReason::FrozenInverted { .. }) => Some(f64::INFINITY),
            Err(_) => Some(faces.iter().copied().fold(floor.k, f64::max)),
            Ok(()) => None,
        };
        frozen = Frozen::Corners { without_features };
    }
    Ok(Plan {
        mesh,
        topo,
        quality,
        slide,
        pinned,
        floor,
        frozen_faces,
        frozen,
        boundary_tets,
        reference,
        start,
        phases,
    })
}

/// The floors that the `pinned` vertices set: the tets with all four pinned (their K, or
/// their isometric distortion under that measure) and the K of each triangle with all
/// three pinned (`boundary::frozen_faces`; none under the isometric measure, since a
/// face's K bounds its tets' K, not their isometric distortion).
fn floors(
    mesh: &Mesh,
    pinned: &[bool],
    quality: &[quality::TetQuality],
    reference: &Reference,
    settings: &ImproveOptions,
) -> (Floor, Vec<f64>) {
    let mut floor = boundary::floor(mesh, pinned, quality);
    match settings.projection.measure {
        Measure::Distortion => (floor, boundary::frozen_faces(mesh, pinned)),
        Measure::Isometric => {
            let values = projection::certificate::values(&mesh.vertices, &mesh.tets, reference, Measure::Isometric);
            floor.k = floor.tets.iter().map(|&t| values[t]).fold(1.0, f64::max);
            (floor, Vec::new())
        }
    }
}

/// Runs a planned improvement. A run whose frozen tets or frozen triangles (all vertices
/// pinned, or fixed corners of a sliding boundary) already exceed the bound is refused
/// before any iteration: its outcome is NotReached with no history. A sliding
/// run is certified only if every output boundary vertex also lies within the deviation
/// bound of the input surface.
pub fn run(plan: Plan, settings: &ImproveOptions, progress: impl FnMut(&Iteration)) -> Improvement {
    let input = plan.mesh;
    let mut run = run_unmeasured(plan, settings, progress);
    measure_fidelity(&mut run, input);
    run
}

/// `run` without the fidelity (`Improvement::fidelity` left at its default), for a
/// caller that may discard the run: the pipeline measures only the run it returns.
pub(crate) fn run_unmeasured(plan: Plan, settings: &ImproveOptions, progress: impl FnMut(&Iteration)) -> Improvement {
    let (mesh, topo, k) = (plan.mesh, plan.topo, settings.projection.k);
    let problem =
        Problem { tets: &mesh.tets, reference: &plan.reference, pinned: &plan.pinned, slide: plan.slide.as_ref() };
    let mut phases = plan.phases.clone();
    let projecting = Instant::now();
    let mut outcome = match check_floor(&plan.floor, &plan.frozen_faces, k, plan.frozen, settings.refine_surface) {
        Err(why) => refused(&problem, &mesh.vertices, k, settings.projection.measure, why),
        Ok(()) => match settings.method() {
            Method::Qp => {
                let mut o = projection::project(&problem, &mesh.vertices, &settings.projection, progress);
                snap_qp_result(&problem, k, &mut o);
                o
            }
            Method::Fast => projection::fast::project_fast(
                &problem,
                &mesh.vertices,
                &settings.projection,
                &settings.fast(),
                progress,
            ),
        },
    };
    // the fast method's first iteration carries its setup (ordering, factorisation)
    let setup = match settings.method() {
        Method::Fast => outcome.history.first().map_or(0.0, |it| it.assembly_seconds),
        Method::Qp => 0.0,
    };
    phases.add("setup", setup);
    phases.add("iterations", projecting.elapsed().as_secs_f64() - setup);
    if settings.finish && settings.method() == Method::Fast && outcome.ending == Ending::Certified {
        phases.time("finish", || finish(&problem, &mesh.vertices, &settings.projection, &mut outcome));
    }
    let mut out = mesh.clone();
    out.vertices = outcome.vertices.clone();
    if let Some(s) = &plan.slide {
        phases.time("deviation", || check_deviation(s, &out, topo, &mut outcome));
    }
    let bijectivity = phases.time("bijectivity", || bijectivity::check(&out, &topo.boundary));
    if settings.require_bijective {
        check_bijective(&problem, &bijectivity, k, settings.projection.measure, &mut outcome);
    }
    if plan.slide.is_some() && outcome.ending == Ending::Certified {
        let surface = phases.time("surface check", || {
            fidelity::fidelity(&mesh.vertices, &out.vertices, &topo.boundary, mesh.bbox_diagonal())
        });
        check_surface(&problem, &surface, settings, &mut outcome);
    }
    let measuring = Instant::now();
    let after_tets = quality::mesh_quality(&out);
    Improvement {
        boundary_displacement: max_displacement(mesh, &out, topo),
        fidelity: Fidelity::default(),
        slide: plan.slide(),
        bijectivity,
        topology: topo.clone(),
        flips: None,
        split: None,
        surface_split: None,
        restoration: None,
        second_try: None,
        sigma: crate::measure::map::sigma_range(&out.vertices, &mesh.tets, &plan.reference),
        diagonal: mesh.bbox_diagonal(),
        volume_change: total_volume(&out) / total_volume(mesh) - 1.0,
        surface_before: triangles::summarize(&mesh.vertices, &topo.boundary),
        surface_after: triangles::summarize(&out.vertices, &topo.boundary),
        before: quality::summarize(&plan.quality),
        after: quality::summarize(&after_tets),
        after_tets,
        floor: plan.floor,
        boundary_tets: plan.boundary_tets,
        mesh: out,
        outcome,
        seconds: plan.start.elapsed().as_secs_f64(),
        phases: {
            phases.add("measures", measuring.elapsed().as_secs_f64());
            phases
        },
    }
}

/// Measures how far `run`'s output boundary lies from that of `input`, the mesh it was
/// made from (or one whose boundary vertices have the same indices and positions: the
/// output may have more vertices, added inside).
/// Measured in the frame the run was made in (`Mesh::frame_exponent`): squared lengths of
/// a mesh at extreme coordinates would overflow or underflow.
pub(crate) fn measure_fidelity(run: &mut Improvement, input: &Mesh) {
    let start = Instant::now();
    let frame = input.frame_exponent();
    let scaled = |v: &[crate::mesh::Point]| -> Vec<crate::mesh::Point> {
        v.iter().map(|p| p.map(|c| crate::mesh::scale_pow2(c, frame))).collect()
    };
    let before = Mesh { vertices: scaled(&input.vertices), ..Mesh::default() };
    let after = scaled(&run.mesh.vertices);
    run.fidelity = if run.surface_splits() == 0 {
        fidelity::fidelity(&before.vertices, &after, &run.topology.boundary, before.bbox_diagonal())
    } else {
        // split boundary edges: the two surfaces no longer share their triangles
        let input_surface = input.topology().boundary;
        fidelity::fidelity_between(
            (&before.vertices, &input_surface),
            (&after, &run.topology.boundary),
            before.bbox_diagonal(),
        )
    };
    let seconds = start.elapsed().as_secs_f64();
    run.phases.add("fidelity", seconds);
    run.seconds += seconds;
}

/// Pulls a certified fast result back towards the input: one pull-back QP, then
/// Algorithm 1 from there; the result replaces the fast one only if it is certified and
/// closer to the input.
fn finish(problem: &Problem, input: &[crate::mesh::Point], settings: &projection::Settings, outcome: &mut Outcome) {
    let Some(start) = projection::pull_back(problem, input, &outcome.vertices, settings) else { return };
    let mut polished = projection::project(problem, &start, settings, |_| {});
    snap_qp_result(problem, settings.k, &mut polished);
    let d = projection::map_dist(problem, input, &polished.vertices);
    if polished.ending == Ending::Certified && d < outcome.dist_to_source {
        outcome.vertices = polished.vertices;
        outcome.dist_to_source = d;
        outcome.history.extend(polished.history);
    }
}

/// The independent check of a sliding run: every boundary vertex of the output lies
/// within the deviation bound of the input surface. A certified outcome that fails it
/// becomes NotReached.
fn check_deviation(slide: &Slide, out: &Mesh, topo: &Topology, outcome: &mut Outcome) {
    if outcome.ending != Ending::Certified {
        return;
    }
    let on = Mesh::boundary_vertices(&topo.boundary, out.vertices.len());
    let worst =
        (0..out.vertices.len()).filter(|&v| on[v]).map(|v| slide.deviation(&out.vertices[v])).fold(0.0, f64::max);
    if worst > slide.delta {
        outcome.ending = Ending::NotReached(StopReason::OffSurface { deviation: worst, bound: slide.delta });
    }
}

/// A certified sliding outcome whose output surface lies farther from the input's than
/// `ImproveOptions::max_surface_distance()` (`fidelity`, sampled) is not reached
/// (`StopReason::SurfaceMoved`); its map (within the bound, only off the shape) becomes
/// the best iterate, for `--best`.
fn check_surface(problem: &Problem, fidelity: &Fidelity, settings: &ImproveOptions, outcome: &mut Outcome) {
    let allowed = settings.max_surface_distance();
    if fidelity.hausdorff > allowed {
        let (k, measure) = (settings.projection.k, settings.projection.measure);
        outcome.best = outcome.vertices.clone();
        outcome.best_certificate =
            projection::certificate::certify_with(&outcome.vertices, problem.tets, problem.reference, k, measure);
        outcome.ending = Ending::NotReached(StopReason::SurfaceMoved {
            hausdorff: fidelity.hausdorff,
            resolution: fidelity.resolution,
            allowed,
            max_deviation: settings.slide.max_deviation,
        });
    }
}

/// With `require_bijective`: a certified outcome whose output boundary intersects itself
/// becomes SelfIntersecting, and its map (within the bound, only not injective) is the
/// best iterate. (The certificate already excludes inverted tets.)
fn check_bijective(problem: &Problem, b: &Bijectivity, k: f64, measure: Measure, outcome: &mut Outcome) {
    if outcome.ending == Ending::Certified && !b.bijective {
        outcome.best = outcome.vertices.clone();
        outcome.best_certificate =
            projection::certificate::certify_with(&outcome.vertices, problem.tets, problem.reference, k, measure);
        outcome.ending = Ending::SelfIntersecting { crossings: b.crossings.len(), sliding: problem.slide.is_some() };
    }
}

/// A sliding boundary's QP rows are linearised: the result is snapped onto the exact
/// sets and certified again.
fn snap_qp_result(problem: &Problem, k: f64, outcome: &mut Outcome) {
    let Some(slide) = problem.slide else { return };
    outcome.vertices = slide.snap(&outcome.vertices, SNAP_BAND);
    if outcome.ending == Ending::Certified
        && !projection::certificate::certify(&outcome.vertices, problem.tets, problem.reference, k).holds()
    {
        outcome.ending = Ending::NotReached(StopReason::SnapFailed);
    }
}

/// The band that results are snapped into, as a fraction of the deviation bound.
const SNAP_BAND: f64 = 0.999;

/// The outcome of a run refused before any iteration: the input unchanged, not reached.
fn refused(problem: &Problem, input: &[crate::mesh::Point], k: f64, measure: Measure, why: StopReason) -> Outcome {
    let c = projection::certificate::certify_with(input, problem.tets, problem.reference, k, measure);
    Outcome {
        ending: Ending::NotReached(why),
        vertices: input.to_vec(),
        best: input.to_vec(),
        best_certificate: c,
        history: Vec::new(),
        dist_to_source: 0.0,
    }
}

/// Refuses a bound below the floor set by frozen tets, or by frozen faces (`faces`: their
/// K), saying why and naming the higher of the two floors (the bound a user must pass).
/// `sliding`: the frozen vertices are the corners of a sliding boundary; `refined`: its
/// surface was refined (`ImproveOptions::refine_surface`).
fn check_floor(
    floor: &Floor,
    faces: &[f64],
    k: f64,
    frozen: Frozen,
    refined: bool,
) -> std::result::Result<(), StopReason> {
    if floor.inverted > 0 {
        return Err(StopReason::FrozenInverted { tets: floor.inverted, frozen });
    }
    let face_floor = faces.iter().copied().fold(1.0, f64::max);
    if floor.k > k && floor.k >= face_floor {
        return Err(StopReason::BelowFloor { k, floor: floor.k, tets: floor.tets.len(), frozen });
    }
    let over = faces.iter().filter(|&&f| !(f <= k)).count();
    if over > 0 {
        return Err(StopReason::BelowFaceFloor { k, floor: face_floor, faces: over, frozen, refined });
    }
    Ok(())
}
