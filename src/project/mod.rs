//! Projection of a given map (paper Sections 4, 5.1 and 5.5): `tetbound project`.
//!
//! A rest mesh gives each tet its reference shape R_j (its own edges: the rest tet maps
//! to itself with B_j = I); a mapped mesh with the same tets gives the source map Phi,
//! whose tets may be distorted, flat or inverted. Algorithm 1 (or the fast method) finds
//! a nearby map whose every tet has K(B_j) <= K and none inverted, with some vertices held
//! at given positions (hard constraints, Section 5.1). Used for deformations that must
//! stay valid: morphing a template mesh onto a new surface, moving-mesh (ALE) steps,
//! untangling a mesh whose boundary was moved.
//!
//! - `options`: every default and check;
//! - `connectivity`: whether the two meshes describe one map;
//! - this file: the pipeline (constraints, floor, projection, continuation on K, checks).

mod connectivity;
mod options;

pub use connectivity::{compare, Mismatch};
pub use options::ProjectOptions;

use std::time::Instant;

use crate::error::{Error, Result};
use crate::improve::{Event, Method, Observer};
use crate::linalg::bounded::Measure;
use crate::measure::bijectivity::{self, Bijectivity};
use crate::measure::map::{per_tet, sigma_range, SigmaRange};
use crate::measure::quality::signed_volume;
use crate::mesh::{scale_pow2, Mesh, Point};
use crate::projection::certificate::certify_with;
use crate::projection::reference::Reference;
use crate::projection::{self, fast, Ending, Frozen, Outcome, Problem, StopReason};

/// A projected map: the output mesh (the mapped mesh with the projected positions) and
/// what its report row says.
pub struct Projection {
    pub mesh: Mesh,
    /// How the run ended; `outcome.best` is the best map found when not certified (the
    /// map at `lowest_k` when the continuation found one).
    pub outcome: Outcome,
    /// The source map (after the pins are applied) measured against the rest mesh.
    pub before: SigmaRange,
    /// The output map measured against the rest mesh.
    pub after: SigmaRange,
    /// K of each tet of the output map relative to its rest tet (infinite when inverted).
    pub k_per_tet: Vec<f64>,
    /// K of each tet of `outcome.best`.
    pub best_k_per_tet: Vec<f64>,
    /// Vertices held at their positions.
    pub pinned: usize,
    /// Tets whose four vertices are all held (their K cannot change).
    pub frozen_tets: usize,
    /// Not certified at K: the lowest bound at which a map was certified (that map is
    /// `outcome.best`), if the continuation found one.
    pub lowest_k: Option<f64>,
    /// Each run of the continuation: its bound and whether it was certified.
    pub steps: Vec<(f64, bool)>,
    /// Projection iterations over all runs.
    pub iterations: usize,
    /// Dist (volume-normalised) from the output map to the source map.
    pub dist_to_source: f64,
    /// Theorem 3 on the output: no tet inverted and the boundary embedded.
    pub bijectivity: Bijectivity,
    pub seconds: f64,
}

impl Projection {
    pub fn certified(&self) -> bool {
        self.outcome.ending == Ending::Certified
    }
}

/// Projects the map `rest -> mapped` onto the maps with K(B_j) <= `options.k()` and no
/// inverted tet, holding the vertices `options` pins. Errors: options out of range, two
/// meshes that are not one map, a flat or inverted rest tet, pins out of range.
pub fn project(
    rest: &Mesh,
    mapped: &Mesh,
    options: &ProjectOptions,
    observer: &mut impl Observer,
) -> Result<Projection> {
    let start = Instant::now();
    options.validate()?;
    if let Some(m) = compare(rest, mapped) {
        return Err(Error::Usage(m.to_string()));
    }
    let topo = mapped.topology();
    observer.event(&Event::Topology(&topo));
    let (pinned, mut source) = constraints(mapped, &topo.boundary, options)?;
    // work near unit size (exactly: powers of two), as improve does
    let e = rest.frame_exponent();
    let scale = |pts: &mut Vec<Point>, e: i32| pts.iter_mut().flatten().for_each(|x| *x = scale_pow2(*x, e));
    let mut rest_points = rest.vertices.clone();
    scale(&mut rest_points, e);
    scale(&mut source, e);
    let reference = rest_reference(&rest_points, &rest.tets)?;
    let problem = Problem { tets: &rest.tets, reference: &reference, pinned: &pinned, slide: None };
    let k = options.k();
    let before = sigma_range(&source, &rest.tets, &reference);
    let frozen: Vec<usize> =
        (0..rest.tets.len()).filter(|&t| rest.tets[t].iter().all(|&v| pinned[v as usize])).collect();
    let mut steps = Vec::new();
    let mut iterations = 0;
    let mut lowest_k = None;
    let mut outcome = match frozen_floor(&frozen, &source, &problem, k, options.projection.measure) {
        Some(why) => refused(&problem, &source, k, options.projection.measure, why),
        None => {
            let direct = run_at(&problem, &source, k, options, observer, &mut iterations);
            steps.push((k, direct.ending == Ending::Certified));
            if direct.ending == Ending::Certified || !options.continuation {
                direct
            } else {
                let (o, low) = continuation(&problem, k, direct, options, observer, &mut steps, &mut iterations);
                lowest_k = low;
                o
            }
        }
    };
    let dist_to_source = projection::map_dist(&problem, &source, &outcome.vertices);
    outcome.dist_to_source = dist_to_source;
    let after = sigma_range(&outcome.vertices, &rest.tets, &reference);
    let mut out = mapped.clone();
    out.vertices = outcome.vertices.clone();
    scale(&mut out.vertices, -e);
    scale(&mut outcome.vertices, -e);
    scale(&mut outcome.best, -e);
    let bijectivity = bijectivity::check(&out, &topo.boundary);
    if options.require_bijective && outcome.ending == Ending::Certified && !bijectivity.bijective {
        outcome.best = outcome.vertices.clone();
        outcome.ending = Ending::SelfIntersecting { crossings: bijectivity.crossings.len(), sliding: false };
    }
    // K is invariant under the uniform scaling: the rest frames serve the output frame too
    let k_of = |w: &[Point]| per_tet(w, &rest.tets, &reference).into_iter().map(|t| t.2).collect::<Vec<f64>>();
    let (k_per_tet, best_k_per_tet) = (k_of(&outcome.vertices), k_of(&outcome.best));
    Ok(Projection {
        mesh: out,
        outcome,
        before,
        after,
        k_per_tet,
        best_k_per_tet,
        pinned: pinned.iter().filter(|&&p| p).count(),
        frozen_tets: frozen.len(),
        lowest_k,
        steps,
        iterations,
        dist_to_source,
        bijectivity,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Which vertices are held, and the source map with the pins' targets in place.
fn constraints(mapped: &Mesh, boundary: &[[u32; 3]], options: &ProjectOptions) -> Result<(Vec<bool>, Vec<Point>)> {
    let n = mapped.vertices.len();
    let mut pinned = if options.pin_boundary { Mesh::boundary_vertices(boundary, n) } else { vec![false; n] };
    let mut source = mapped.vertices.clone();
    for p in &options.pins {
        let v = p.vertex as usize;
        if v >= n {
            return Err(Error::Usage(format!("pinned vertex {} does not exist (the mesh has {} vertices)", v + 1, n)));
        }
        pinned[v] = true;
        source[v] = p.target;
    }
    Ok((pinned, source))
}

/// The rest mesh's tets as reference frames; a flat or inverted rest tet is an error.
fn rest_reference(rest: &[Point], tets: &[[u32; 4]]) -> Result<Reference> {
    Reference::rest(rest, tets).ok_or_else(|| {
        let bad = tets.iter().position(|t| !(signed_volume(&t.map(|v| rest[v as usize])) > 0.0)).unwrap_or(0);
        Error::Usage(format!(
            "tet {} of the rest mesh is flat or inverted: a rest tet must have positive volume to be a reference shape (tets counted from 1 in file order)",
            bad + 1
        ))
    })
}

/// Why no run can succeed when tets with four held vertices are inverted or over K.
fn frozen_floor(frozen: &[usize], source: &[Point], problem: &Problem, k: f64, measure: Measure) -> Option<StopReason> {
    if frozen.is_empty() {
        return None;
    }
    let tets: Vec<[u32; 4]> = frozen.iter().map(|&t| problem.tets[t]).collect();
    let reference = Reference {
        r_inv: frozen.iter().map(|&t| problem.reference.r_inv[t]).collect(),
        weight: frozen.iter().map(|&t| problem.reference.weight[t]).collect(),
    };
    let s = sigma_range(source, &tets, &reference);
    let floor = match measure {
        Measure::Distortion => s.k_max,
        Measure::Isometric => s.sigma_max.max(1.0 / s.sigma_min),
    };
    if s.inverted > 0 {
        Some(StopReason::FrozenInverted { tets: s.inverted, frozen: Frozen::Pinned })
    } else if floor > k {
        Some(StopReason::BelowFloor { k, floor, tets: frozen.len(), frozen: Frozen::Pinned })
    } else {
        None
    }
}

/// One projection of the map `start` at bound `k` by the chosen method.
fn run_at(
    problem: &Problem,
    start: &[Point],
    k: f64,
    options: &ProjectOptions,
    observer: &mut impl Observer,
    iterations: &mut usize,
) -> Outcome {
    let settings = projection::Settings { k, ..options.projection.clone() };
    let progress = |it: &projection::Iteration| observer.iteration(it);
    let o = match options.method {
        Method::Qp => projection::project(problem, start, &settings, progress),
        Method::Fast => fast::project_fast(problem, start, &settings, &options.fast, progress),
    };
    *iterations += o.history.len();
    o
}

/// How many times K is doubled looking for a bound that is reached.
const LOOSENINGS: usize = 8;

/// Continuation on K after the direct run at `k` failed. Its best iterate, when no tet
/// of it is inverted, is a map certified at its own max K; otherwise K is doubled, each
/// run starting from the last map, until one is certified. From that certified map the
/// bound is tightened: first straight to `k`, then by bisection on log K, each run
/// starting from the last certified map. Returns the outcome at `k` when the tightening
/// reaches it; otherwise the direct run's outcome with `best` the map certified at the
/// lowest bound, and that bound.
#[allow(clippy::too_many_arguments)]
fn continuation(
    problem: &Problem,
    k: f64,
    direct: Outcome,
    options: &ProjectOptions,
    observer: &mut impl Observer,
    steps: &mut Vec<(f64, bool)>,
    iterations: &mut usize,
) -> (Outcome, Option<f64>) {
    let measure = options.projection.measure;
    let mut step = |k_try: f64, from: &[Point], observer: &mut _, steps: &mut Vec<(f64, bool)>| {
        let o = run_at(problem, from, k_try, options, observer, iterations);
        let ok = o.ending == Ending::Certified;
        steps.push((k_try, ok));
        Observer::event(observer, &Event::Continued { k: k_try, certified: ok });
        (o, ok)
    };
    let certified_at =
        |w: &[Point], bound: f64| certify_with(w, problem.tets, problem.reference, bound, measure).holds();
    let best_k = direct.best_certificate.max_k;
    let mut found = (best_k.is_finite() && certified_at(&direct.best, best_k)).then(|| (best_k, direct.best.clone()));
    let mut k_up = k;
    let mut from = direct.vertices.clone();
    for _ in 0..LOOSENINGS {
        if found.is_some() {
            break;
        }
        k_up *= 2.0;
        if k_up > crate::improve::MAX_BOUND {
            break;
        }
        let (o, ok) = step(k_up, &from, observer, steps);
        if ok {
            found = Some((k_up, o.vertices));
        } else {
            from = o.vertices;
        }
    }
    let Some((mut k_hi, mut map)) = found else { return (direct, None) };
    let (o, ok) = step(k, &map, observer, steps);
    if ok {
        return (o, None);
    }
    let mut k_lo = k;
    for _ in 0..options.tightening_steps {
        let mid = (k_lo * k_hi).sqrt();
        let (o, ok) = step(mid, &map, observer, steps);
        if ok {
            k_hi = certify_with(&o.vertices, problem.tets, problem.reference, mid, measure).max_k;
            map = o.vertices;
        } else {
            k_lo = mid;
        }
    }
    let mut failed = direct;
    failed.best_certificate = certify_with(&map, problem.tets, problem.reference, k_hi, measure);
    failed.best = map;
    (failed, Some(k_hi))
}

/// The outcome of a run refused before any iteration: the source unchanged.
fn refused(problem: &Problem, source: &[Point], k: f64, measure: Measure, why: StopReason) -> Outcome {
    Outcome {
        ending: Ending::NotReached(why),
        vertices: source.to_vec(),
        best: source.to_vec(),
        best_certificate: certify_with(source, problem.tets, problem.reference, k, measure),
        history: Vec::new(),
        dist_to_source: 0.0,
    }
}
