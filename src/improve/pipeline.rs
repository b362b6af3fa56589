//! The whole of `tetbound improve` as one call: rescale an extreme mesh, reconnect
//! (opt-in flips and splits), plan, project, certify and measure, undo flips
//! (`--fewest-flips`), and map back to the input's frame.

use crate::error::Result;
use crate::measure::quality;
use crate::mesh::{scale_pow2, Mesh, Topology};
use crate::remesh::split::SplitBoundaryTets;

use super::observer::{Event, Observer};
use super::options::ImproveOptions;
use super::phases::Phases;
use super::restore::restore_connectivity;
use super::run::{self, Improvement};

/// Improves `mesh` so that every tet has K <= `options.k()` and none is inverted, with
/// the boundary kept as `options.boundary` says; `observer` hears every iteration and
/// stage. The result is certified when `Improvement::certified()`; otherwise its
/// `outcome.ending` says why not and `outcome.best` holds the best flip-free iterate.
/// Errors are bad options (checked first) and meshes that cannot be planned.
///
/// With a held boundary (pin or slide) and no connectivity change asked for, a run that
/// is not certified (self-intersecting included: a sliding boundary can fold within its
/// band, and the second try guards against folds) is tried once more with interior
/// vertices in the all-boundary tets over the bound and 3-2 flips
/// (`ImproveOptions::reconnects_when_needed`); that second run is the result when it is
/// certified. When both fail, the first is the result, and `Improvement::second_try`
/// says how the second ended.
/// The fidelity to the input surface is measured on the returned run only.
pub fn improve(mesh: &Mesh, options: &ImproveOptions, observer: &mut impl Observer) -> Result<Improvement> {
    let mut result = improve_unmeasured(mesh, options, observer)?;
    // splits add interior vertices after the input's: the boundary indices are the input's
    run::measure_fidelity(&mut result, mesh);
    Ok(result)
}

/// `improve` but for the fidelity.
fn improve_unmeasured(mesh: &Mesh, options: &ImproveOptions, observer: &mut impl Observer) -> Result<Improvement> {
    let mut first = improve_once(mesh, &options.first_try(), observer)?;
    if first.certified() || !options.reconnects_when_needed() {
        return Ok(first);
    }
    observer.event(&Event::Retrying { reason: first.outcome.ending.reason() });
    let mut second = improve_once(mesh, &options.with_connectivity_help(), &mut SecondPass(observer))?;
    // the result's time and stages are those of both tries
    let seconds = first.seconds + second.seconds;
    if second.certified() {
        let mut phases = first.phases.clone();
        phases.extend(&second.phases);
        second.phases = phases;
        second.seconds = seconds;
        return Ok(second);
    }
    observer.event(&Event::RetryFailed { reason: second.outcome.ending.reason() });
    first.phases.extend(&second.phases);
    first.seconds = seconds;
    first.second_try = Some(second.outcome.ending);
    Ok(first)
}

/// The observer of the second try: the input's topology was reported by the first.
struct SecondPass<'a, O: Observer>(&'a mut O);

impl<O: Observer> Observer for SecondPass<'_, O> {
    fn iteration(&mut self, it: &crate::projection::Iteration) {
        self.0.iteration(it)
    }
    fn event(&mut self, event: &Event) {
        if !matches!(event, Event::Topology(_)) {
            self.0.event(event)
        }
    }
}

/// One pass of the pipeline with the connectivity changes `options` asks for.
fn improve_once(mesh: &Mesh, options: &ImproveOptions, observer: &mut impl Observer) -> Result<Improvement> {
    options.validate()?;
    let start = std::time::Instant::now();
    let mut phases = Phases::default();
    let topo = phases.time("topology", || mesh.topology());
    observer.event(&Event::Topology(&topo));
    let mut work = mesh.clone();
    let frame = work.frame_exponent();
    if frame != 0 {
        work.scale_by_pow2(frame);
        observer.event(&Event::Rescaled { diagonal: mesh.bbox_diagonal(), exponent: frame });
    }
    let reconnecting = options.flip_valence3
        || options.fewest_flips
        || options.split_boundary_tets != SplitBoundaryTets::No
        || options.refine_surface;
    // the input's quality, reported as "before" even when flips or splits change the mesh
    let input_quality = reconnecting.then(|| quality::summarize(&quality::mesh_quality(&work)));
    let input = options.fewest_flips.then(|| (work.clone(), topo.clone()));
    let (work, topo, surface_split) = match options.refine_surface {
        true => phases.time("refine surface", || refine_surface(options, work, topo, observer)),
        false => (work, topo, None),
    };
    let (work, topo, flips, split) = phases.time("reconnect", || reconnect(options, work, topo, observer));
    let plan = run::plan(&work, &topo, options)?;
    observer.event(&Event::Planned { boundary_tets: &plan.boundary_tets, slide: plan.slide() });
    let mut run = run::run_unmeasured(plan, options, |it| observer.iteration(it));
    phases.extend(&run.phases);
    if let (Some((input, input_topo)), Some(flips)) = (&input, &flips) {
        let restored = phases.time("undo flips", || {
            restore_connectivity(&mut run, input, input_topo, flips, options, |r| observer.event(&Event::UndoRound(r)))
        });
        if let Some(r) = &restored {
            observer.event(&Event::Restored {
                restoration: r,
                tets: run.mesh.tets.len(),
                input_tets: input.tets.len(),
            });
        }
        run.restoration = restored;
    }
    if let Some(q) = input_quality {
        run.before = q;
    }
    run.flips = flips;
    run.split = split;
    run.surface_split = surface_split;
    run.phases = phases;
    run.seconds = start.elapsed().as_secs_f64();
    if frame != 0 {
        unscale(&mut run, frame);
    }
    Ok(run)
}

/// `refine_surface`'s splits of boundary edges, reported to `observer`.
fn refine_surface(
    options: &ImproveOptions,
    mesh: Mesh,
    topo: Topology,
    observer: &mut impl Observer,
) -> (Mesh, Topology, Option<crate::remesh::surface_split::SurfaceSplit>) {
    let (refined, s) =
        crate::remesh::surface_split::split_frozen_triangles(&mesh, &topo, &options.slide_settings(), options.k());
    observer.event(&Event::SurfaceSplit { split: &s, vertices: refined.vertices.len(), tets: refined.tets.len() });
    if s.edges == 0 {
        return (mesh, topo, Some(s));
    }
    let topo = refined.topology();
    (refined, topo, Some(s))
}

/// The opt-in connectivity changes (`flip_valence3` or `fewest_flips`, then
/// `split_boundary_tets`), each reported to `observer`.
fn reconnect(
    options: &ImproveOptions,
    mut mesh: Mesh,
    mut topo: Topology,
    observer: &mut impl Observer,
) -> (Mesh, Topology, Option<crate::remesh::flip::Flips>, Option<crate::remesh::split::Split>) {
    let mut flips = None;
    if options.flip_valence3 || options.fewest_flips {
        let (flipped, f) = crate::remesh::flip::flip_valence3_edges(&mesh);
        observer.event(&Event::Flipped { flips: &f, tets_before: mesh.tets.len(), tets_after: flipped.tets.len() });
        topo = flipped.topology();
        mesh = flipped;
        flips = Some(f);
    }
    let mut split = None;
    let refined = match options.split_boundary_tets {
        SplitBoundaryTets::No => None,
        SplitBoundaryTets::All => Some(crate::remesh::split::split_boundary_tets(&mesh, &topo)),
        SplitBoundaryTets::OverBound => Some(crate::remesh::split::split_boundary_tets_over(&mesh, &topo, options.k())),
    };
    if let Some((refined, s)) = refined {
        observer.event(&Event::Split { split: &s, vertices: refined.vertices.len(), tets: refined.tets.len() });
        topo = refined.topology();
        mesh = refined;
        split = Some(s);
    }
    (mesh, topo, flips, split)
}

/// Maps a run made in a frame scaled by 2^frame back to the input's coordinates (exact,
/// short of subnormal results); every measure but the diagonal is relative already.
fn unscale(run: &mut Improvement, frame: i32) {
    run.mesh.scale_by_pow2(-frame);
    for v in [&mut run.outcome.vertices, &mut run.outcome.best] {
        for p in v.iter_mut() {
            *p = p.map(|c| scale_pow2(c, -frame));
        }
    }
    run.diagonal = scale_pow2(run.diagonal, -frame);
    for q in run.after_tets.iter_mut() {
        q.volume = scale_pow2(q.volume, -3 * frame);
    }
}
