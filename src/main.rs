//! The `tetbound` binary: parses arguments (`cli`), builds the library's options, calls
//! the library, writes, and maps the outcome to an exit code. `print` says what happens
//! on stderr. No numerics here.

mod cli;
mod print;
mod process;
mod project_cmd;

use clap::Parser;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use cli::{format, Cli, Command, ConvertArgs, ImproveArgs, QualityArgs};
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
        Command::Project(args) => project_cmd::project(&args),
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
pub(crate) fn check_files(inputs: &[(&Path, Option<cli::Format>)], outputs: Vec<PathBuf>) -> Result<()> {
    for out in &outputs {
        io::atomic::check_writable(out)?;
    }
    let read: Vec<_> = inputs.iter().flat_map(|&(p, f)| io::files::input_files(p, format(f))).collect();
    io::files::refuse_clashes(&read, &outputs)
}

/// Refuses a --plot name that is not .svg, before any work.
fn check_plot(plot: Option<&Path>) -> Result<()> {
    match plot {
        Some(p) if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) => Err(Error::Usage(format!(
            "{}: --plot writes SVG (name the file .svg; PNG is not written yet)",
            p.display()
        ))),
        _ => Ok(()),
    }
}

/// `tetbound quality`: one row per mesh; nothing is written unless every mesh reads.
fn quality_cmd(args: &QualityArgs) -> Result<()> {
    if let Some(b) = args.bound.filter(|b| !(*b >= 1.0)) {
        return Err(Error::Usage(format!("--bound {} must be a number >= 1 (K of a regular tet is 1)", b)));
    }
    if args.plot.is_some() && args.meshes.len() != 1 {
        return Err(Error::Usage("--plot draws one mesh: give one mesh with it".into()));
    }
    check_plot(args.plot.as_deref())?;
    let inputs: Vec<_> = args.meshes.iter().map(|m| (m.as_path(), args.format)).collect();
    check_files(&inputs, [&args.out, &args.per_tet, &args.plot].into_iter().flatten().cloned().collect())?;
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
        if let Some(plot) = &args.plot {
            let svg = tetbound::plot::histograms_svg(&name, &[tetbound::plot::Series::of(&name, &mesh)], args.bound);
            io::write_atomic(plot, |w| w.write_all(svg.as_bytes()))?;
        }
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
    if io::trimesh::is_triangle_mesh(&args.input) {
        return project_cmd::improve_planar(args);
    }
    let options = args.options();
    options.validate()?;
    let mut outputs = io::check_mesh_output(&args.output, format(args.to), "--to")?;
    if let Some(best) = &args.best {
        outputs.extend(io::check_mesh_output(best, format(args.to), "--to")?);
    }
    check_plot(args.plot.as_deref())?;
    outputs.extend([&args.report, &args.log, &args.plot].into_iter().flatten().cloned());
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    let mesh = load(&args.input, args.from)?;
    let mut printer = print::Printer::new(&args.input, args.quiet, options.method());
    printer.started(&mesh, &options);
    let run = improve::improve(&mesh, &options, &mut printer)?;
    printer.close();
    write_reports(args, &run, &options)?;
    if let Some(plot) = &args.plot {
        use tetbound::plot::{histograms_svg, Series};
        let after = if run.certified() { "after" } else { "last map (NOT certified)" };
        let series = [Series::of("before", &mesh), Series::of(after, &run.mesh)];
        let svg = histograms_svg(&report::mesh_name(&args.input), &series, Some(options.k()));
        io::write_atomic(plot, |w| w.write_all(svg.as_bytes()))?;
    }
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
