//! What the binary says on stderr while `improve` runs and when it ends: the progress
//! lines, the stages, and the before/after summary. Nothing here computes.

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tetbound::improve::{Event, Hint, ImproveOptions, Improvement, Method, Observer};
use tetbound::mesh::Mesh;
use tetbound::mesh::Topology;
use tetbound::projection::Iteration;

/// Prints progress and stage lines on stderr, nothing when `quiet` (warnings always).
/// On a terminal the progress is one live line, rewritten in place; elsewhere (a log, a
/// pipe, `make`) it is plain lines. A long step (the factorisation of a large mesh, a
/// local finish by Algorithm 1) prints no iteration, so a heartbeat thread says that the
/// run is still working whenever nothing has been printed for [`PROGRESS_EVERY`].
pub struct Printer<'a> {
    /// The input mesh, named in warnings.
    input: &'a Path,
    quiet: bool,
    method: Method,
    /// stderr is a terminal: progress as one line rewritten in place.
    live: bool,
    start: Instant,
    /// What the heartbeat shares with the printer.
    beat: Arc<Mutex<Beat>>,
    heartbeat: Option<std::thread::JoinHandle<()>>,
}

/// The printer's state that the heartbeat reads and updates.
struct Beat {
    /// When the last line (or live redraw) was printed.
    last_line: Instant,
    /// A live line is on the screen (to be cleared before any other line).
    open: bool,
    /// The last iteration shown, 0 before the first.
    iteration: usize,
    /// The run is over: the heartbeat ends.
    done: bool,
}

/// How often the live line is redrawn.
const LIVE_EVERY: Duration = Duration::from_millis(100);

/// The longest a long run stays silent: a progress line at least this often.
const PROGRESS_EVERY: Duration = Duration::from_secs(2);

impl<'a> Printer<'a> {
    pub fn new(input: &'a Path, quiet: bool, method: Method) -> Self {
        use std::io::IsTerminal;
        let live = !quiet && std::io::stderr().is_terminal();
        let beat = Arc::new(Mutex::new(Beat { last_line: Instant::now(), open: false, iteration: 0, done: false }));
        let start = Instant::now();
        let heartbeat = (!quiet).then(|| {
            let beat = Arc::clone(&beat);
            std::thread::spawn(move || heartbeat(&beat, live, start))
        });
        Printer { input, quiet, method, live, start, beat, heartbeat }
    }

    /// The shared state; a poisoned lock (a panic while printing) still prints.
    fn beat(&self) -> std::sync::MutexGuard<'_, Beat> {
        self.beat.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Clears the live line, if one is showing, so that the next line starts clean.
    pub fn close(&mut self) {
        let mut b = self.beat();
        if b.open {
            eprint!("\r\x1b[2K");
            b.open = false;
        }
    }

    /// The live line: iteration, max K, tets over the bound, inverted, elapsed.
    fn live_line(&mut self, it: &Iteration) {
        let start = self.start;
        let mut b = self.beat();
        b.iteration = it.n;
        if b.open && b.last_line.elapsed() < LIVE_EVERY {
            return;
        }
        b.last_line = Instant::now();
        let c = &it.certificate;
        eprint!(
            "\r\x1b[2Ktetbound: iteration {}  max K {:.4}  over K {}  inverted {}  {:.1} s",
            it.n,
            c.max_k,
            c.over_bound,
            c.inverted,
            start.elapsed().as_secs_f64()
        );
        use std::io::Write;
        let _ = std::io::stderr().flush();
        b.open = true;
    }
}

/// How often the heartbeat looks at the clock.
const TICK: Duration = Duration::from_millis(250);

/// The heartbeat thread: every [`TICK`], if the next tick would leave nothing printed for
/// [`PROGRESS_EVERY`], says the run is still working (on a terminal, as the live line).
fn heartbeat(beat: &Mutex<Beat>, live: bool, start: Instant) {
    loop {
        std::thread::sleep(TICK);
        let mut b = beat.lock().unwrap_or_else(|e| e.into_inner());
        if b.done {
            return;
        }
        if b.last_line.elapsed() + TICK < PROGRESS_EVERY {
            continue;
        }
        let t = start.elapsed().as_secs_f64();
        let what = match b.iteration {
            0 => "setting up".to_string(),
            n => format!("after iteration {}", n),
        };
        if live {
            eprint!("\r\x1b[2Ktetbound: still working ({}), {:.1} s", what, t);
            use std::io::Write;
            let _ = std::io::stderr().flush();
            b.open = true;
        } else {
            eprintln!("tetbound: still working ({}), {:.1} s", what, t);
        }
        b.last_line = Instant::now();
    }
}

impl Printer<'_> {
    /// Ends the heartbeat and clears the live line: the run is over, what follows is its
    /// summary.
    pub fn finish(&mut self) {
        self.beat().done = true;
        if let Some(h) = self.heartbeat.take() {
            let _ = h.join();
        }
        self.close();
    }
}

impl Drop for Printer<'_> {
    fn drop(&mut self) {
        self.finish();
    }
}

impl<'a> Printer<'a> {
    /// The line that opens a run, printed as soon as the input is read.
    pub fn started(&mut self, mesh: &Mesh, options: &ImproveOptions) {
        if !self.quiet {
            eprintln!(
                "tetbound: {}: {} vertices, {} tets; improving to {} ({} method, {} boundary)",
                self.input.display(),
                mesh.vertices.len(),
                mesh.tets.len(),
                match options.projection.measure {
                    tetbound::linalg::bounded::Measure::Distortion => format!("K <= {}", options.k()),
                    tetbound::linalg::bounded::Measure::Isometric =>
                        format!("every sigma in [1/{0}, {0}]", options.k()),
                },
                format!("{:?}", options.method()).to_lowercase(),
                format!("{:?}", options.boundary).to_lowercase()
            );
        }
        self.beat().last_line = Instant::now();
    }
}

impl Printer<'_> {
    /// The line that opens a projection.
    pub fn started_projection(&mut self, mesh: &Mesh, options: &tetbound::project::ProjectOptions) {
        if !self.quiet {
            let held = match (options.pin_boundary, options.pins.len()) {
                (false, 0) => "no vertex held".to_string(),
                (true, 0) => "boundary held".to_string(),
                (false, n) => format!("{} vertices pinned", n),
                (true, n) => format!("boundary held, {} vertices pinned", n),
            };
            eprintln!(
                "tetbound: {}: {} vertices, {} tets; projecting to {} ({} method, {})",
                self.input.display(),
                mesh.vertices.len(),
                mesh.tets.len(),
                match options.projection.measure {
                    tetbound::linalg::bounded::Measure::Distortion => format!("K <= {}", options.k()),
                    tetbound::linalg::bounded::Measure::Isometric =>
                        format!("every sigma in [1/{0}, {0}]", options.k()),
                },
                format!("{:?}", options.method).to_lowercase(),
                held
            );
        }
        self.beat().last_line = Instant::now();
    }
}

/// A bound's value with four decimals, or inf.
fn k(x: f64) -> String {
    if x.is_finite() {
        format!("{:.4}", x)
    } else {
        "inf".into()
    }
}

/// The before/after line of a planar projection or improvement.
pub fn planar_summary(p: &tetbound::planar::PlanarProjection) {
    eprintln!(
        "tetbound: {}max {} -> {}, flipped {} -> {}, sigma in [{:.4}, {:.4}], Dist to the source {:.4e}, {} iterations, {:.2} s; boundary {}{}",
        if p.certified() { "" } else { "NOT certified, the last map: " },
        k(p.before.k_max),
        k(p.after.k_max),
        p.before.inverted,
        p.after.inverted,
        p.after.sigma_min,
        p.after.sigma_max,
        p.dist_to_source,
        p.iterations,
        p.seconds,
        if p.crossings == 0 { "embedded".to_string() } else { format!("self-intersecting ({} edge pairs)", p.crossings) },
        if p.orientation < 0.0 { "; MAPPED mirrors the rest triangles: flips are counted against that" } else { "" }
    );
}

/// The before/after lines of a projection.
pub fn projection_summary(p: &tetbound::project::Projection) {
    let prefix = if p.certified() { "" } else { "NOT certified, the last map: " };
    eprintln!(
        "tetbound: {}max K {} -> {}, inverted {} -> {}, sigma in [{:.4}, {:.4}], Dist to the source {:.4e}",
        prefix,
        k(p.before.k_max),
        k(p.after.k_max),
        p.before.inverted,
        p.after.inverted,
        p.after.sigma_min,
        p.after.sigma_max,
        p.dist_to_source
    );
    eprintln!(
        "tetbound: {}, {} iterations, {:.2} s; {} vertices held, {} tets with all four held; boundary {}",
        tetbound::io::text::count_of(p.steps.len(), "run", "runs"),
        p.iterations,
        p.seconds,
        p.pinned,
        p.frozen_tets,
        match (&p.bijectivity, p.bijectivity.crossings.len()) {
            (b, _) if b.bijective => "embedded (bijective)".to_string(),
            (_, 0) => format!("not bijective ({} tets inverted)", p.bijectivity.inverted),
            (_, n) => format!("self-intersecting ({} crossing pairs)", n),
        }
    );
}

impl Observer for Printer<'_> {
    /// One line per QP; the fast method runs hundreds of cheap iterations: the first few,
    /// then every 25th, and at least one line every PROGRESS_EVERY.
    fn iteration(&mut self, it: &Iteration) {
        if self.live {
            return self.live_line(it);
        }
        let mut b = self.beat();
        b.iteration = it.n;
        let shown = self.method == Method::Qp
            || it.n <= 5
            || it.n.is_multiple_of(25)
            || b.last_line.elapsed() >= PROGRESS_EVERY;
        if self.quiet || !shown {
            return;
        }
        b.last_line = Instant::now();
        if it.n == 1 {
            eprintln!(
                "{:>4}  {:>10}  {:>12}  {:>8}  {:>8}  {:>8}",
                "iter", "Dist", "max K", "over K", "inverted", "seconds"
            );
        }
        let c = &it.certificate;
        // an iteration whose QP failed made no step, so it has no Dist
        let dist = if it.dist.is_finite() { format!("{:.3e}", it.dist) } else { "-".into() };
        eprintln!(
            "{:>4}  {:>10}  {:>12.6}  {:>8}  {:>8}  {:>8.2}",
            it.n, dist, c.max_k, c.over_bound, c.inverted, it.seconds
        );
    }

    fn event(&mut self, event: &Event) {
        self.close();
        match event {
            Event::Topology(topo) => topology_warnings(self.input, topo),
            _ if !self.quiet => stage(event),
            _ => {}
        }
        self.beat().last_line = Instant::now();
    }
}

/// Warnings about the input's connectivity: faces of more than two tets, vertices of none.
pub fn topology_warnings(path: &Path, topo: &Topology) {
    if topo.non_manifold_faces > 0 {
        eprintln!(
            "tetbound: warning: {}: {} faces are shared by more than two tets",
            path.display(),
            topo.non_manifold_faces
        );
    }
    if topo.unreferenced_vertices > 0 {
        eprintln!("tetbound: warning: {}: {} vertices belong to no tet", path.display(), topo.unreferenced_vertices);
    }
}

/// The line of one stage.
fn stage(event: &Event) {
    match event {
        Event::Topology(_) => {}
        Event::Rescaled { diagonal, exponent } => eprintln!(
            "tetbound: the mesh's size ({:.3e}) is far from 1: it is improved scaled by 2^{} (exactly) and scaled back",
            diagonal, exponent
        ),
        Event::Flipped { flips: f, tets_before, tets_after } => eprintln!(
            "tetbound: {} 3-2 flips of the {} interior edges shared by three tets ({} such edges remain); the mesh now has {} tets instead of {}, worst K {:.4} -> {:.4} (connectivity changed, vertices and boundary surface unchanged)",
            f.flips, f.candidates, f.remaining, tets_after, tets_before, f.k_before, f.k_after
        ),
        Event::SurfaceSplit { split: s, vertices, tets } => eprintln!(
            "tetbound: --refine-surface: {} boundary triangles over the bound have three fixed corners; split {} boundary edges at their midpoints on the input surface{}; the mesh now has {} vertices and {} tets (surface triangulation changed, surface unchanged)",
            s.frozen,
            s.edges,
            if s.wedged > 0 {
                format!(" ({} left alone: two feature lines meet at their corner too narrowly for the bound)", s.wedged)
            } else {
                String::new()
            },
            vertices,
            tets
        ),
        Event::Split { split: s, vertices, tets } => eprintln!(
            "tetbound: split {} interior edges of {} of the {} tets with all four vertices on the boundary{} ({} such tets remain); the mesh now has {} vertices and {} tets (connectivity changed, boundary surface unchanged)",
            s.edges,
            s.splittable,
            s.boundary_tets,
            if s.flipped > 0 {
                format!(", and 2-3 flipped {} without an interior edge towards an interior vertex", s.flipped)
            } else {
                String::new()
            },
            s.remaining,
            vertices,
            tets
        ),
        Event::Planned { boundary_tets: b, slide } => {
            if !b.tets.is_empty() {
                eprintln!(
                    "tetbound: {} tets have all four vertices on the boundary (worst K {:.4}{}); no interior vertex can fix them: pinned they are a floor, sliding they change only as far as their vertices slide",
                    b.tets.len(),
                    b.k,
                    if b.inverted > 0 { format!(", {} flat or inverted", b.inverted) } else { String::new() }
                );
            }
            if let Some((delta, c)) = slide {
                eprintln!(
                    "tetbound: sliding boundary within {:.4e} of the input surface: {} vertices in curved patches, {} on flat faces, {} on {} feature lines ({} feature edges), {} corners fixed",
                    delta, c.band, c.plane, c.line, c.chains, c.feature_edges, c.fixed
                );
            }
        }
        Event::Retrying { reason } => eprintln!(
            "tetbound: not certified on the input's connectivity ({}); trying again with an interior vertex in each all-boundary tet over the bound and 3-2 flips of valence-3 edges (the boundary surface triangulation is kept; --keep-connectivity stops here)",
            reason
        ),
        Event::RetryFailed { reason } => eprintln!(
            "tetbound: the second try was not certified either ({}); what follows is the first run, on the input's connectivity",
            reason
        ),
        Event::Continued { k, certified } => eprintln!(
            "tetbound: continuation: K <= {:.4} {}",
            k,
            if *certified { "reached" } else { "not reached" }
        ),
        Event::UndoRound(r) => eprintln!(
            "tetbound: undo round {}: {} free, {} by local projection{}, {} flips left ({} iterations, {:.2} s)",
            r.n,
            r.free,
            r.local,
            if r.tried == 0 { String::new() } else { format!(", {} tried {}", r.tried, if r.accepted { "and kept certified" } else { "and refused" }) },
            r.left,
            r.iterations,
            r.seconds
        ),
        Event::Restored { restoration: r, tets, input_tets } => match (r.used, r.kept) {
            (false, _) => eprintln!("tetbound: the map with {} flips undone failed its final check; the flipped mesh is kept", r.undone),
            (true, 0) => eprintln!("tetbound: all {} flips undone: the output has the input's connectivity", r.undone),
            (true, n) => eprintln!(
                "tetbound: {} of {} flips undone; {} kept: the output's connectivity differs from the input's only around {} interior edge{} ({} tets instead of {})",
                r.undone,
                r.undone + n,
                n,
                n,
                if n == 1 { "" } else { "s" },
                tets,
                input_tets
            ),
        },
    }
}

/// The before/after quality, the boundary's fidelity and bijectivity; of a run that was
/// not certified, each line says it describes the last map, not a result.
pub fn summary(run: &Improvement) {
    let of = if run.certified() { "" } else { "NOT certified, the last map: " };
    eprintln!(
        "tetbound: {}K {:.4} -> {:.4}, dihedral [{:.2}, {:.2}] -> [{:.2}, {:.2}] deg, sigma (against regular tets of the input volumes) in [{:.4}, {:.4}], {} iterations, {:.2} s, boundary moved up to {:.3}% of the bbox diagonal, volume {:+.3}%",
        of,
        run.before.k_max, run.after.k_max, run.before.dihedral_min, run.before.dihedral_max, run.after.dihedral_min,
        run.after.dihedral_max, run.sigma.sigma_min, run.sigma.sigma_max, run.outcome.history.len(), run.seconds,
        100.0 * run.boundary_displacement, 100.0 * run.volume_change
    );
    let f = &run.fidelity;
    eprintln!(
        "tetbound: {}output boundary vs input surface (% of the bbox diagonal): max {:.4}%, mean {:.4}%, Hausdorff {:.4}% (sampled, within {:.3}%)",
        of,
        100.0 * f.max_deviation, 100.0 * f.mean_deviation, 100.0 * f.hausdorff, 100.0 * f.resolution
    );
    let (s, t) = (&run.surface_before, &run.surface_after);
    eprintln!(
        "tetbound: {}boundary triangles: worst K {:.4} -> {:.4}, angles [{:.2}, {:.2}] -> [{:.2}, {:.2}] deg",
        of, s.k_max, t.k_max, s.angle_min, s.angle_max, t.angle_min, t.angle_max
    );
    bijectivity(run, of);
}

/// Theorem 3: bijective, or which boundary triangles intersect.
fn bijectivity(run: &Improvement, of: &str) {
    let b = &run.bijectivity;
    if b.bijective {
        eprintln!("tetbound: {}bijective=true (no tet inverted, output boundary embedded: Theorem 3)", of);
        return;
    }
    let boundary = &run.topology.boundary;
    let shown: Vec<String> = b
        .crossings
        .iter()
        .take(10)
        .map(|&(i, j)| {
            let t = |k: usize| boundary[k].map(|v| v + 1);
            format!("{:?} x {:?}", t(i), t(j))
        })
        .collect();
    eprintln!(
        "tetbound: {}bijective=false ({} tets inverted, {} pairs of boundary triangles intersect{}{})",
        of,
        b.inverted,
        b.crossings.len(),
        if shown.is_empty() { "" } else { "; by 1-based vertex numbers: " },
        shown.join(", ")
    );
}

/// The remedies `improve::hints` found, one line each (empty when none).
pub fn hints(hints: &[Hint]) -> String {
    hints.iter().map(|h| format!("\ntetbound: hint: {}", hint(h))).collect()
}

fn hint(h: &Hint) -> String {
    match *h {
        Hint::FlipValence3 { around, over } => format!(
            "{} of the {} tets still over the bound lie around interior edges shared by three tets; --flip-valence3 flips such edges away first (it changes the connectivity), which let TetGen meshes that stall here reach K = 5, and --fewest-flips then undoes every flip it can (on TetGen meshes all but a few, in several times the time)",
            around, over
        ),
        Hint::BoundaryTets { all_boundary, over, pinned } => format!(
            "{} of the {} tets still over the bound have all four vertices on the boundary, so no interior vertex can fix them; --split-boundary-tets gives each an interior vertex (adds vertices, keeps the boundary surface){}",
            all_boundary,
            over,
            if pinned { ", and --boundary slide lets their vertices move along the surface" } else { "" }
        ),
        Hint::NearOne { k } => format!(
            "K = {} is close to 1, which few meshes can reach everywhere (regular tets do not fill space); K = 3 to 5 is the usual range",
            k
        ),
    }
}
