//! The `tetbound` binary: parses arguments (`cli`), builds the library's options, calls
//! the library, writes, and maps the outcome to an exit code. `print` says what happens
//! on stderr. No numerics here.

mod cli;
mod print;
mod process;

use clap::Parser;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use cli::{format, Cli, Command, ConvertArgs, ImproveArgs, ProjectArgs, QualityArgs};
use tetbound::improve::{self, ImproveOptions, Improvement};
use tetbound::io;
use tetbound::measure::quality;
use tetbound::report::{self, QualityRow};
use tetbound::{Error, Result};

fn main() -> ExitCode {
    process::clean_up_on_signals();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // a reader that stopped early (`tetbound quality ... | head`) is not an error
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tetbound: error: {}", e);
            process::exit_code(&e)
        }
    }
}

/// Sets up the thread pool and dispatches the subcommand.
fn run(cli: Cli) -> Result<()> {
    if let Some(n) = cli.threads {
        process::thread_pool(n)?;
    }
    match cli.command {
        Command::Quality(args) => quality_cmd(&args),
        Command::Convert(args) => convert_cmd(&args),
        Command::Improve(args) => improve_cmd(&args),
        Command::Project(args) => project_cmd(&args),
    }
}

/// Reads a mesh and prints the reader's warnings on stderr.
fn load(path: &Path, from: Option<cli::Format>) -> Result<tetbound::Mesh> {
    let loaded = io::read(path, format(from))?;
    for w in &loaded.warnings {
        eprintln!("tetbound: warning: {}", w);
    }
    Ok(loaded.mesh)
}

/// Checks, before any input is read, that every output can be written and that none is
/// an input file or another output (by identity: links followed, TetGen sets whole).
fn check_files(inputs: &[(&Path, Option<cli::Format>)], outputs: Vec<PathBuf>) -> Result<()> {
    for out in &outputs {
        io::atomic::check_writable(out)?;
    }
    let read: Vec<_> = inputs.iter().flat_map(|&(p, f)| io::files::input_files(p, format(f))).collect();
    io::files::refuse_clashes(&read, &outputs)
}

/// `tetbound quality`: one row per mesh; nothing is written unless every mesh reads.
fn quality_cmd(args: &QualityArgs) -> Result<()> {
    if let Some(b) = args.bound.filter(|b| !(*b >= 1.0)) {
        return Err(Error::Usage(format!("--bound {} must be a number >= 1 (K of a regular tet is 1)", b)));
    }
    let inputs: Vec<_> = args.meshes.iter().map(|m| (m.as_path(), args.format)).collect();
    check_files(&inputs, [&args.out, &args.per_tet].into_iter().flatten().cloned().collect())?;
    let (mut rows, mut per_tet) = (Vec::new(), csv::Writer::from_writer(Vec::new()));
    for path in &args.meshes {
        let mesh = load(path, args.format)?;
        let topo = mesh.topology();
        print::topology_warnings(path, &topo);
        let q = quality::mesh_quality(&mesh);
        let name = report::mesh_name(path);
        if args.per_tet.is_some() {
            report::write_tet_rows(&mut per_tet, &name, &mesh, &q).map_err(|e| Error::io(path, e))?;
        }
        rows.push(QualityRow::new(&name, &mesh, &topo, &q, args.bound));
    }
    if let Some(p) = &args.per_tet {
        let bytes = per_tet.into_inner().map_err(|e| Error::io(p, e.into_error()))?;
        io::write_atomic(p, |w| w.write_all(&bytes))?;
    }
    let format = match &args.out {
        _ if args.json => report::ReportFormat::Json,
        Some(p) => report::ReportFormat::of(p),
        None => report::ReportFormat::Csv,
    };
    let render = |w: &mut dyn Write| {
        if args.table {
            report::write_table(w, &rows)
        } else {
            report::write_rows(w, &rows, format)
        }
    };
    match &args.out {
        Some(p) => io::write_atomic(p, render),
        None => render(&mut std::io::stdout().lock()).map_err(|e| Error::io(Path::new("<stdout>"), e)),
    }
}

/// `tetbound improve`: the library's pipeline; the mesh is written only when certified.
fn improve_cmd(args: &ImproveArgs) -> Result<()> {
    let options = args.options();
    options.validate()?;
    let mut outputs = io::check_mesh_output(&args.output, format(args.to), "--to")?;
    if let Some(best) = &args.best {
        outputs.extend(io::check_mesh_output(best, format(args.to), "--to")?);
    }
    outputs.extend([&args.report, &args.log].into_iter().flatten().cloned());
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    let mesh = load(&args.input, args.from)?;
    let mut printer = print::Printer::new(&args.input, args.quiet, options.method());
    printer.started(&mesh, &options);
    let run = improve::improve(&mesh, &options, &mut printer)?;
    write_reports(args, &run, &options)?;
    if !args.quiet && !run.outcome.history.is_empty() {
        print::summary(&run);
    }
    conclude(args, &run, &options)
}

/// The per-iteration log (`--log`) and the Table-1 row (`--report`), when asked for.
fn write_reports(args: &ImproveArgs, run: &Improvement, options: &ImproveOptions) -> Result<()> {
    let name = report::mesh_name(&args.input);
    if let Some(log) = &args.log {
        let rows: Vec<_> = run.outcome.history.iter().map(|it| report::IterationRow::new(&name, it)).collect();
        io::write_atomic(log, |w| report::write_csv(w, &rows))?;
    }
    if let Some(r) = &args.report {
        let written = if run.certified() { Some(args.output.as_path()) } else { args.best.as_deref() };
        report::append(r, &[report::ImproveRow::new(&name, run, options, written)])?;
    }
    Ok(())
}

/// Writes the certified mesh; otherwise writes the best iterate if `--best` asks for it
/// and returns the not-reached error (with the flip hint where it applies).
fn conclude(args: &ImproveArgs, run: &Improvement, options: &ImproveOptions) -> Result<()> {
    if run.certified() {
        return io::write_with_quality(&args.output, &run.mesh, format(args.to), args.faces);
    }
    if let Some(best) = &args.best {
        let mut m = run.mesh.clone();
        m.vertices = run.outcome.best.clone();
        io::write_with_quality(best, &m, format(args.to), args.faces)?;
        let c = &run.outcome.best_certificate;
        eprintln!(
            "tetbound: wrote the best iterate (NOT certified: max K {:.4}, {} inverted) to {}",
            c.max_k,
            c.inverted,
            best.display()
        );
    }
    let hint = print::hints(&improve::hints(run, options));
    Err(Error::NotReached(format!(
        "{}; no output written to {}{}",
        run.outcome.ending.reason(),
        args.output.display(),
        hint
    )))
}

/// `tetbound convert`: read, then write in the output's format (VTK gets quality data).
fn convert_cmd(args: &ConvertArgs) -> Result<()> {
    let outputs = io::check_mesh_output(&args.output, format(args.to), "--to")?;
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    let mesh = load(&args.input, args.from)?;
    print::topology_warnings(&args.input, &mesh.topology());
    io::write_with_quality(&args.output, &mesh, format(args.to), args.faces)
}

/// `tetbound project`: the map REST -> MAPPED projected onto the K-bounded injective maps.
fn project_cmd(args: &ProjectArgs) -> Result<()> {
    let mut options = args.options();
    options.validate()?;
    if io::trimesh::is_triangle_mesh(&args.rest) && io::trimesh::is_triangle_mesh(&args.mapped) {
        return project_planar_cmd(args, options);
    }
    let mut outputs = io::check_mesh_output(&args.output, format(args.to), "--to")?;
    if let Some(best) = &args.best {
        outputs.extend(io::check_mesh_output(best, format(args.to), "--to")?);
    }
    outputs.extend(args.report.iter().cloned());
    let mut inputs = vec![(args.rest.as_path(), args.from), (args.mapped.as_path(), args.from)];
    if let Some(pin) = &args.pin {
        inputs.push((pin.as_path(), None));
    }
    check_files(&inputs, outputs)?;
    let rest = load(&args.rest, args.from)?;
    let mapped = load(&args.mapped, args.from)?;
    if let Some(m) = tetbound::project::compare(&rest, &mapped) {
        return Err(Error::Usage(format!("{} and {}: {}", args.rest.display(), args.mapped.display(), m)));
    }
    if let Some(pin) = &args.pin {
        options.pins = io::pins::read(pin, mapped.vertices.len())?;
    }
    let mut printer = print::Printer::new(&args.mapped, args.quiet, options.method);
    printer.started_projection(&mapped, &options);
    let p = tetbound::project::project(&rest, &mapped, &options, &mut printer)?;
    if let Some(r) = &args.report {
        let written = if p.certified() { Some(args.output.as_path()) } else { args.best.as_deref() };
        let row = report::ProjectRow::new(
            &report::mesh_name(&args.rest),
            &report::mesh_name(&args.mapped),
            &p,
            &options,
            written,
        );
        report::append(r, &[row])?;
    }
    if !args.quiet {
        print::projection_summary(&p);
    }
    if p.certified() {
        return io::write_with_map_quality(&args.output, &p.mesh, &p.k_per_tet, format(args.to), args.faces);
    }
    if let Some(best) = &args.best {
        let mut m = p.mesh.clone();
        m.vertices = p.outcome.best.clone();
        io::write_with_map_quality(best, &m, &p.best_k_per_tet, format(args.to), args.faces)?;
        eprintln!("tetbound: wrote the best map (NOT certified at K {}) to {}", options.k(), best.display());
    }
    let lowest = match p.lowest_k {
        Some(k) => format!("; the lowest bound reached with these constraints is K {:.4}", k),
        None if p.steps.len() > 1 => {
            format!("; no bound up to K {} was reached either", p.steps.iter().map(|s| s.0).fold(0.0, f64::max))
        }
        None => String::new(),
    };
    Err(Error::NotReached(format!(
        "{}{}; no output written to {}",
        p.outcome.ending.reason(),
        lowest,
        args.output.display()
    )))
}

/// `tetbound project` on triangle meshes: a planar map (Section 5.4).
fn project_planar_cmd(args: &ProjectArgs, mut options: tetbound::project::ProjectOptions) -> Result<()> {
    io::trimesh::check_output(&args.output)?;
    if let Some(best) = &args.best {
        io::trimesh::check_output(best)?;
    }
    let mut outputs = vec![args.output.clone()];
    outputs.extend(args.best.iter().cloned());
    outputs.extend(args.report.iter().cloned());
    let mut inputs = vec![(args.rest.as_path(), None), (args.mapped.as_path(), None)];
    if let Some(pin) = &args.pin {
        inputs.push((pin.as_path(), None));
    }
    check_files(&inputs, outputs)?;
    let rest = io::trimesh::read(&args.rest)?;
    let mapped = io::trimesh::read(&args.mapped)?;
    if let Some(pin) = &args.pin {
        options.pins = io::pins::read(pin, mapped.vertices.len())?;
    }
    if !args.quiet {
        eprintln!(
            "tetbound: {}: {} vertices, {} triangles; projecting the planar map to {} <= {} (fast method)",
            args.mapped.display(),
            mapped.vertices.len(),
            mapped.triangles.len(),
            if options.projection.measure == tetbound::linalg::bounded::Measure::Isometric { "S" } else { "K" },
            options.k()
        );
    }
    let quiet = args.quiet;
    let p = tetbound::planar::project(&rest, &mapped, &options, |n, c| {
        if !quiet && (n <= 5 || n % 25 == 0) {
            eprintln!("{:>4}  max {:>12.6}  over {:>8}  inverted {:>8}", n, c.max_k, c.over_bound, c.inverted);
        }
    })
    .map_err(|e| match e {
        Error::Usage(m) => Error::Usage(format!("{} and {}: {}", args.rest.display(), args.mapped.display(), m)),
        other => other,
    })?;
    if let Some(r) = &args.report {
        let written = if p.certified() { Some(args.output.as_path()) } else { args.best.as_deref() };
        let row = report::ProjectRow::planar(
            &report::mesh_name(&args.rest),
            &report::mesh_name(&args.mapped),
            &p,
            &options,
            written,
        );
        report::append(r, &[row])?;
    }
    if !args.quiet {
        let k = |x: f64| if x.is_finite() { format!("{:.4}", x) } else { "inf".into() };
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
    if p.certified() {
        return io::trimesh::write(&args.output, &p.mesh);
    }
    if let Some(best) = &args.best {
        let m = tetbound::planar::TriMesh { vertices: p.best.clone(), ..p.mesh.clone() };
        io::trimesh::write(best, &m)?;
        eprintln!("tetbound: wrote the best map (NOT certified at {}) to {}", options.k(), best.display());
    }
    let lowest =
        p.lowest_k.map_or(String::new(), |k| format!("; the lowest bound reached with these constraints is {:.4}", k));
    let cone = match p.worst_angle_sum {
        Some((v, sum)) if !(0.75..=1.5).contains(&(sum / 360.0)) => format!(
            "; rest vertex {} has an angle sum of {:.1} degrees, which a planar map must make 360 (cut the patch there, or allow a larger bound)",
            v + 1,
            sum
        ),
        _ => String::new(),
    };
    Err(Error::NotReached(format!(
        "{}{}{}; no output written to {}",
        p.ending.reason(),
        lowest,
        cone,
        args.output.display()
    )))
}
