//! The `tetbound` binary: parses arguments (`cli`), calls the library, maps errors to
//! exit codes. No numerics here.
//!
//! Flag checks are written `!(x >= lo)` on purpose, so that a NaN value is refused.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;

use clap::Parser;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use cli::{Cli, Command, ConvertArgs, ImproveArgs, QualityArgs};
use tetbound::io::{self, CellData};
use tetbound::report::{self, QualityRow};
use tetbound::boundary::BoundaryMode;
use tetbound::improve::{self, ImproveSettings};
use tetbound::projection::{self, Ending};
use tetbound::{quality, Error, Result};

fn main() -> ExitCode {
    clean_up_on_signals();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tetbound: error: {}", e);
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// On SIGINT, SIGTERM or SIGHUP, removes the temporary files of outputs in progress and
/// exits with 128 + the signal number, as a shell expects. The signals are taken by one
/// thread (signal-hook's self-pipe), so the clean-up runs outside any signal handler.
#[cfg(unix)]
fn clean_up_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else { return };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            tetbound::io::atomic::remove_staged();
            std::process::exit(128 + sig);
        }
    });
}

#[cfg(not(unix))]
fn clean_up_on_signals() {}

/// More threads than this per core only add overhead (the results do not depend on it).
const MAX_THREADS_PER_CORE: usize = 4;

/// Sets up the thread pool and dispatches the subcommand.
fn run(cli: Cli) -> Result<()> {
    if let Some(mut n) = cli.threads {
        if n == 0 {
            return Err(Error::Usage("--threads must be at least 1".into()));
        }
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        if n > MAX_THREADS_PER_CORE * cores {
            eprintln!(
                "tetbound: warning: --threads {} on {} cores would only slow the run down; using {}",
                n,
                cores,
                MAX_THREADS_PER_CORE * cores
            );
            n = MAX_THREADS_PER_CORE * cores;
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Error::Usage(format!("cannot set up {} threads: {}", n, e)))?;
    }
    match cli.command {
        Command::Quality(args) => quality_cmd(&args),
        Command::Convert(args) => convert_cmd(&args),
        Command::Improve(args) => improve_cmd(&args),
    }
}

/// Reads a mesh and prints the reader's warnings and topology findings on stderr.
fn load(path: &Path, format: Option<io::Format>) -> Result<(tetbound::Mesh, tetbound::mesh::Topology)> {
    let loaded = io::read(path, format)?;
    for w in &loaded.warnings {
        eprintln!("tetbound: warning: {}", w);
    }
    let topo = loaded.mesh.topology();
    if topo.non_manifold_faces > 0 {
        eprintln!("tetbound: warning: {}: {} faces are shared by more than two tets", path.display(), topo.non_manifold_faces);
    }
    if topo.unreferenced_vertices > 0 {
        eprintln!("tetbound: warning: {}: {} vertices belong to no tet", path.display(), topo.unreferenced_vertices);
    }
    Ok((loaded.mesh, topo))
}

/// `tetbound quality`: one row per mesh; nothing is written unless every mesh reads.
fn quality_cmd(args: &QualityArgs) -> Result<()> {
    if let Some(b) = args.bound {
        if !(b >= 1.0) {
            return Err(Error::Usage(format!("--bound {} must be a number >= 1 (K of a regular tet is 1)", b)));
        }
    }
    let inputs: Vec<_> = args.meshes.iter().map(|m| (m.as_path(), args.format)).collect();
    let outputs: Vec<_> = [&args.out, &args.per_tet].into_iter().flatten().cloned().collect();
    check_files(&inputs, outputs)?;
    let mut rows = Vec::new();
    let mut per_tet: Vec<u8> = Vec::new();
    {
        let mut tet_csv = csv::Writer::from_writer(&mut per_tet as &mut dyn Write);
        for path in &args.meshes {
            let (mesh, topo) = load(path, args.format)?;
            let q = quality::mesh_quality(&mesh);
            let name = report::mesh_name(path);
            if args.per_tet.is_some() {
                report::write_tet_rows(&mut tet_csv, &name, &mesh, &q).map_err(|e| Error::io(path, e))?;
            }
            rows.push(QualityRow::new(&name, &mesh, &topo, &q, args.bound));
        }
        tet_csv.flush().map_err(|e| Error::io(Path::new("per-tet"), e))?;
    }
    if let Some(p) = &args.per_tet {
        io::write_atomic(p, |w| w.write_all(&per_tet))?;
    }
    let render = |w: &mut dyn Write| if args.table { report::write_table(w, &rows) } else { report::write_csv(w, &rows) };
    match &args.out {
        Some(p) => io::write_atomic(p, render),
        None => render(&mut std::io::stdout().lock()).map_err(|e| Error::io(Path::new("<stdout>"), e)),
    }
}

/// `tetbound improve`: project, certify, and write the mesh only when certified.
fn improve_cmd(args: &ImproveArgs) -> Result<()> {
    let settings = improve_settings(args)?;
    let mut outputs = io::check_mesh_output(&args.output, args.to, "--to")?;
    if let Some(best) = &args.best {
        outputs.extend(io::check_mesh_output(best, args.to, "--to")?);
    }
    outputs.extend([&args.report, &args.log].into_iter().flatten().cloned());
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    if args.fewest_flips && settings.boundary == BoundaryMode::Slide {
        return Err(Error::Usage("--fewest-flips works with a free or pinned boundary, not --boundary slide".into()));
    }
    let (mut mesh, topo) = load(&args.input, args.from)?;
    let frame = mesh.frame_exponent();
    if frame != 0 {
        mesh.scale_by_pow2(frame);
        if !args.quiet {
            eprintln!("tetbound: the mesh's size ({:.3e}) is far from 1: it is improved scaled by 2^{} (exactly) and scaled back", tetbound::mesh::scale_pow2(mesh.bbox_diagonal(), -frame), frame);
        }
    }
    // the input's quality, reported as "before" even when flips or splits change the mesh
    let input_quality = (args.flip_valence3 || args.fewest_flips || args.split_boundary_tets).then(|| quality::summarize(&quality::mesh_quality(&mesh)));
    let input = args.fewest_flips.then(|| (mesh.clone(), topo.clone()));
    let (mesh, topo, flips) = reconnect(args, mesh, topo);
    let plan = improve::plan(&mesh, &topo, &settings)?;
    if !args.quiet {
        announce(&plan);
    }
    let mut run = improve::run(plan, &settings, progress_printer(args.quiet, settings.method));
    let topo = match (input, flips) {
        (Some((input, input_topo)), Some(flips)) => {
            restore(args, &mut run, &input, &input_topo, &flips, &settings);
            input_topo
        }
        _ => topo,
    };
    if let Some(q) = input_quality {
        run.before = q;
    }
    if frame != 0 {
        unscale(&mut run, frame);
    }
    write_reports(args, &run, settings.boundary)?;
    if !args.quiet && !run.outcome.history.is_empty() {
        print_summary(&run, &topo.boundary);
    }
    conclude(args, &run)
}

/// The largest bound K accepted: K = ||A|| ||cof A|| / |det A| is computed with a relative
/// error of a few ulps times K, so far beyond this a bound no longer separates tets.
const MAX_BOUND: f64 = 1e8;

/// Maps a run made in a frame scaled by 2^frame back to the input's coordinates (exact,
/// short of subnormal results); every measure but the diagonal is relative already.
fn unscale(run: &mut improve::Improvement, frame: i32) {
    run.mesh.scale_by_pow2(-frame);
    for v in [&mut run.outcome.vertices, &mut run.outcome.best] {
        for p in v.iter_mut() {
            *p = p.map(|c| tetbound::mesh::scale_pow2(c, -frame));
        }
    }
    run.diagonal = tetbound::mesh::scale_pow2(run.diagonal, -frame);
}

/// The improvement settings the flags ask for, checked (bad values are usage errors,
/// reported before any mesh is read).
fn improve_settings(args: &ImproveArgs) -> Result<ImproveSettings> {
    let boundary = if args.pin_boundary { BoundaryMode::Pin } else { args.boundary };
    let aim = args.aim.unwrap_or(if boundary == BoundaryMode::Slide { 0.95 } else { 0.99 });
    if !(0.5..=1.0).contains(&aim) {
        return Err(Error::Usage(format!("--aim {} must lie in [0.5, 1]", aim)));
    }
    if !(args.margin >= 0.0 && args.margin < 0.5) {
        return Err(Error::Usage(format!("--margin {} must lie in [0, 0.5)", args.margin)));
    }
    if !(args.max_deviation > 0.0 && args.max_deviation.is_finite()) {
        return Err(Error::Usage(format!("--max-deviation {} must be a positive fraction of the bounding-box diagonal", args.max_deviation)));
    }
    if !(args.feature_angle >= 0.0 && args.feature_angle <= 180.0) {
        return Err(Error::Usage(format!("--feature-angle {} must lie in [0, 180] degrees", args.feature_angle)));
    }
    if !(args.screen >= 0.0 && args.screen <= 1.0) {
        return Err(Error::Usage(format!("--screen {} must lie in [0, 1] (a fraction of the bound)", args.screen)));
    }
    if !(args.dist_tolerance > 0.0 && args.dist_tolerance.is_finite()) {
        return Err(Error::Usage(format!("--dist-tolerance {} must be a positive number", args.dist_tolerance)));
    }
    if !(args.k > 1.0 && args.k <= MAX_BOUND) {
        return Err(Error::Usage(format!(
            "-K {} must be a number in (1, {:e}] (K of a regular tet is 1; beyond {:e} rounding, not the bound, decides which tets pass)",
            args.k, MAX_BOUND, MAX_BOUND
        )));
    }
    let method = args.method.unwrap_or(if boundary == BoundaryMode::Slide { improve::Method::Fast } else { improve::Method::Qp });
    let mut settings = ImproveSettings {
        boundary,
        slide: tetbound::slide::SlideSettings { max_deviation: args.max_deviation, feature_angle: args.feature_angle },
        method,
        finish: args.finish,
        require_bijective: !args.allow_self_intersection,
        fast: projection::fast::FastSettings { aim, window: args.anderson, ..Default::default() },
        projection: projection::Settings {
            k: args.k,
            margin: args.margin,
            constraints: args.constraints,
            screen: args.screen,
            dist_tolerance: args.dist_tolerance,
            ..Default::default()
        },
    };
    if let Some(n) = args.max_iterations {
        settings.projection.max_iterations = n;
        settings.fast.max_iterations = n;
    }
    Ok(settings)
}

/// `--fewest-flips`: undoes the flips of a certified run as far as the bound allows,
/// one line per round and a summary on stderr.
fn restore(args: &ImproveArgs, run: &mut improve::Improvement, input: &tetbound::Mesh, topo: &tetbound::mesh::Topology, flips: &tetbound::flip::Flips, settings: &ImproveSettings) {
    let quiet = args.quiet;
    let line = |r: &tetbound::unflip::Round| {
        if !quiet {
            eprintln!(
                "tetbound: undo round {}: {} free, {} by local projection{}, {} flips left ({} iterations, {:.2} s)",
                r.n,
                r.free,
                r.local,
                if r.tried == 0 { String::new() } else { format!(", {} tried {}", r.tried, if r.accepted { "and kept certified" } else { "and refused" }) },
                r.left,
                r.iterations,
                r.seconds
            );
        }
    };
    let Some(r) = improve::restore_connectivity(run, input, topo, flips, settings, line) else { return };
    if quiet {
        return;
    }
    match (r.used, r.kept) {
        (false, _) => eprintln!("tetbound: the map with {} flips undone failed its final check; the flipped mesh is kept", r.undone),
        (true, 0) => eprintln!("tetbound: all {} flips undone: the output has the input's connectivity", r.undone),
        (true, n) => eprintln!(
            "tetbound: {} of {} flips undone; {} kept: the output's connectivity differs from the input's only around {} interior edge{} ({} tets instead of {})",
            r.undone,
            r.undone + n,
            n,
            n,
            if n == 1 { "" } else { "s" },
            run.mesh.tets.len(),
            input.tets.len()
        ),
    }
}

/// The opt-in connectivity changes (`--flip-valence3` or `--fewest-flips`, then
/// `--split-boundary-tets`), each announced on stderr; the flips made, if any.
fn reconnect(args: &ImproveArgs, mut mesh: tetbound::Mesh, mut topo: tetbound::mesh::Topology) -> (tetbound::Mesh, tetbound::mesh::Topology, Option<tetbound::flip::Flips>) {
    let mut made = None;
    if args.flip_valence3 || args.fewest_flips {
        let (flipped, f) = tetbound::flip::flip_valence3_edges(&mesh);
        if !args.quiet {
            eprintln!(
                "tetbound: {} 3-2 flips of the {} interior edges shared by three tets ({} such edges remain); the mesh now has {} tets instead of {}, worst K {:.4} -> {:.4} (connectivity changed, vertices and boundary surface unchanged)",
                f.flips, f.candidates, f.remaining, flipped.tets.len(), mesh.tets.len(), f.k_before, f.k_after
            );
        }
        topo = flipped.topology();
        mesh = flipped;
        made = Some(f);
    }
    if args.split_boundary_tets {
        let (split, s) = tetbound::split::split_boundary_tets(&mesh, &topo);
        if !args.quiet {
            eprintln!(
                "tetbound: split {} interior edges of {} of the {} tets with all four vertices on the boundary ({} such tets remain); the mesh now has {} vertices and {} tets (connectivity changed, boundary surface unchanged)",
                s.edges, s.splittable, s.boundary_tets, s.remaining, split.vertices.len(), split.tets.len()
            );
        }
        topo = split.topology();
        mesh = split;
    }
    (mesh, topo, made)
}

/// One progress line per iteration on stderr (the fast method runs hundreds of cheap
/// iterations: the first few, then every 25th), nothing when `quiet`.
fn progress_printer(quiet: bool, method: improve::Method) -> impl FnMut(&projection::Iteration) {
    move |it| {
        let shown = method == improve::Method::Qp || it.n <= 5 || it.n % 25 == 0;
        if quiet || !shown {
            return;
        }
        if it.n == 1 {
            eprintln!("{:>4}  {:>10}  {:>12}  {:>8}  {:>8}  {:>8}", "iter", "Dist", "max K", "over K", "inverted", "seconds");
        }
        let c = &it.certificate;
        eprintln!("{:>4}  {:>10.3e}  {:>12.6}  {:>8}  {:>8}  {:>8.2}", it.n, it.dist, c.max_k, c.over_bound, c.inverted, it.seconds);
    }
}

/// The per-iteration log (`--log`) and the Table-1 row (`--report`), when asked for.
fn write_reports(args: &ImproveArgs, run: &improve::Improvement, boundary: BoundaryMode) -> Result<()> {
    let name = report::mesh_name(&args.input);
    if let Some(log) = &args.log {
        let rows: Vec<_> = run.outcome.history.iter().map(|it| report::IterationRow::new(&name, it)).collect();
        io::write_atomic(log, |w| report::write_csv(w, &rows))?;
    }
    if let Some(r) = &args.report {
        let mode = format!("{:?}", boundary).to_lowercase();
        report::append_csv(r, &[report::ImproveRow::new(&name, run, args.k, &mode)])?;
    }
    Ok(())
}

/// The before/after quality, the boundary's fidelity and bijectivity, on stderr.
fn print_summary(run: &improve::Improvement, boundary: &[[u32; 3]]) {
    eprintln!(
        "tetbound: K {:.4} -> {:.4}, dihedral [{:.2}, {:.2}] -> [{:.2}, {:.2}] deg, {} iterations, {:.2} s, boundary moved up to {:.3}% of the bbox diagonal, volume {:+.3}%",
        run.before.k_max, run.after.k_max, run.before.dihedral_min, run.before.dihedral_max, run.after.dihedral_min,
        run.after.dihedral_max, run.outcome.history.len(), run.seconds, 100.0 * run.boundary_displacement, 100.0 * run.volume_change
    );
    let f = &run.fidelity;
    eprintln!(
        "tetbound: output boundary vs input surface (% of the bbox diagonal): max {:.4}%, mean {:.4}%, Hausdorff {:.4}% (sampled, within {:.3}%)",
        100.0 * f.max_deviation, 100.0 * f.mean_deviation, 100.0 * f.hausdorff, 100.0 * f.resolution
    );
    report_bijectivity(run, boundary);
}

/// Writes the certified mesh; otherwise writes the best iterate if `--best` asks for it
/// and returns the not-reached error (with the flip hint where it applies).
fn conclude(args: &ImproveArgs, run: &improve::Improvement) -> Result<()> {
    if run.outcome.ending == Ending::Certified {
        return write_with_quality(&args.output, &run.mesh, args.to);
    }
    let why = run.outcome.ending.reason();
    if let Some(best) = &args.best {
        let mut m = run.mesh.clone();
        m.vertices = run.outcome.best.clone();
        write_with_quality(best, &m, args.to)?;
        eprintln!("tetbound: wrote the best iterate (NOT certified: max K {:.4}, {} inverted) to {}", run.outcome.best_certificate.max_k, run.outcome.best_certificate.inverted, best.display());
    }
    // (a run refused up front, e.g. below a pinned floor, has other causes)
    let iterated = !run.outcome.history.is_empty();
    let hint = if args.flip_valence3 || args.fewest_flips || !iterated { None } else { flip_hint(&run.mesh, args.k) };
    Err(Error::NotReached(format!("{}; no output written to {}{}", why, args.output.display(), hint.unwrap_or_default())))
}

/// When tets over the bound `k` in `mesh` (the final map) lie around interior edges of
/// valence 3 (most of the stubborn tets on TetGen meshes do), the remedy to suggest.
fn flip_hint(mesh: &tetbound::Mesh, k: f64) -> Option<String> {
    let (n, over) = tetbound::flip::over_bound_around_valence3(mesh, k);
    (n > 0).then(|| {
        format!(
            "\ntetbound: {} of the {} tets still over the bound lie around interior edges shared by three tets; --flip-valence3 flips such edges away first (it changes the connectivity), which let TetGen meshes that stall here reach K = 5, and --fewest-flips then undoes every flip it can (on TetGen meshes all but a few)",
            n, over
        )
    })
}

/// Says up front what bounds the reachable K: the tets with all four vertices on the
/// boundary, and for a sliding boundary how its vertices were classified.
fn announce(plan: &improve::Plan) {
    let b = &plan.boundary_tets;
    if !b.tets.is_empty() {
        eprintln!(
            "tetbound: {} tets have all four vertices on the boundary (worst K {:.4}{}); no interior vertex can fix them: pinned they are a floor, sliding they change only as far as their vertices slide",
            b.tets.len(),
            b.k,
            if b.inverted > 0 { format!(", {} flat or inverted", b.inverted) } else { String::new() }
        );
    }
    if let Some((delta, c)) = plan.slide() {
        eprintln!(
            "tetbound: sliding boundary within {:.4e} of the input surface: {} vertices in curved patches, {} on flat faces, {} on {} feature lines ({} feature edges), {} corners fixed",
            delta, c.band, c.plane, c.line, c.chains, c.feature_edges, c.fixed
        );
    }
}

/// Theorem 3 on stderr: bijective, or which boundary triangles intersect.
fn report_bijectivity(run: &improve::Improvement, boundary: &[[u32; 3]]) {
    let b = &run.bijectivity;
    if b.bijective {
        eprintln!("tetbound: bijective=true (no tet inverted, output boundary embedded: Theorem 3)");
        return;
    }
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
        "tetbound: bijective=false ({} tets inverted, {} pairs of boundary triangles intersect{}{})",
        b.inverted,
        b.crossings.len(),
        if shown.is_empty() { "" } else { "; by 1-based vertex numbers: " },
        shown.join(", ")
    );
}

/// Writes a mesh with its per-tet quality (kept by formats that can hold it).
fn write_with_quality(path: &Path, mesh: &tetbound::Mesh, format: Option<io::Format>) -> Result<()> {
    let q = quality::mesh_quality(mesh);
    let k: Vec<f64> = q.iter().map(|t| t.k).collect();
    let dmin: Vec<f64> = q.iter().map(|t| t.dihedral_min).collect();
    let dmax: Vec<f64> = q.iter().map(|t| t.dihedral_max).collect();
    let inv: Vec<bool> = q.iter().map(|t| t.inverted()).collect();
    let cells = CellData { k: &k, dihedral_min: &dmin, dihedral_max: &dmax, inverted: &inv };
    io::write(path, mesh, format, Some(&cells))
}

/// `tetbound convert`: read, then write in the output's format (VTK gets quality data).
fn convert_cmd(args: &ConvertArgs) -> Result<()> {
    let outputs = io::check_mesh_output(&args.output, args.to, "--to")?;
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    let (mesh, _) = load(&args.input, args.from)?;
    write_with_quality(&args.output, &mesh, args.to)
}

/// Checks, before any input is read, that every output can be written and that none is
/// an input file or another output (by identity: links followed, TetGen sets whole).
fn check_files(inputs: &[(&Path, Option<io::Format>)], outputs: Vec<std::path::PathBuf>) -> Result<()> {
    for out in &outputs {
        io::atomic::check_writable(out)?;
    }
    let read: Vec<_> = inputs.iter().flat_map(|&(p, f)| io::files::input_files(p, f)).collect();
    io::files::refuse_clashes(&read, &outputs)
}
