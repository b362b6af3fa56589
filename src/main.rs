//! The `tetbound` binary: parses arguments (`cli`), builds the library's options, calls
//! the library, writes, and maps the outcome to an exit code. `print` says what happens
//! on stderr. No numerics here.

mod cli;
mod compare_cmd;
mod improve_cmd;
mod print;
mod process;
mod project_cmd;
mod quality_cmd;

use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use cli::{format, Cli, Command, ConvertArgs};
use tetbound::{io, report};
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
        Command::Quality(args) => quality_cmd::quality_cmd(&args),
        Command::Compare(args) => compare_cmd::compare_cmd(&args),
        Command::Convert(args) => convert_cmd(&args),
        Command::Improve(args) => improve_cmd::improve_cmd(&args),
        Command::Project(args) => project_cmd::project(&args),
    }
}

/// Reads a mesh and prints the reader's warnings on stderr.
pub(crate) fn load(path: &Path, from: Option<cli::Format>) -> Result<tetbound::Mesh> {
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

/// Refuses a --plot or --render name that is neither .svg nor .png, before any work.
pub(crate) fn check_picture(flag: &str, path: Option<&Path>) -> Result<()> {
    match path {
        Some(p) if io::picture::Picture::of(p).is_none() => {
            Err(Error::Usage(format!("{}: {} writes SVG or PNG (name the file .svg or .png)", p.display(), flag)))
        }
        _ => Ok(()),
    }
}

/// Writes report rows to `out` atomically (CSV, or JSON by the name or `json`), or to
/// stdout; `render` writes them in the format given.
pub(crate) fn emit(
    out: Option<&Path>,
    json: bool,
    render: &dyn Fn(&mut dyn std::io::Write, report::ReportFormat) -> std::io::Result<()>,
) -> Result<()> {
    let format = match out {
        _ if json => report::ReportFormat::Json,
        Some(p) => report::ReportFormat::of(p),
        None => report::ReportFormat::Csv,
    };
    match out {
        Some(p) => io::write_atomic(p, |w| render(w, format)),
        None => render(&mut std::io::stdout().lock(), format).map_err(|e| Error::io(Path::new("<stdout>"), e)),
    }
}

/// Writes a picture (SVG, or PNG by the name) and warns when a PNG had to go without its
/// labels.
pub(crate) fn write_picture(path: &Path, svg: &str) -> Result<()> {
    if io::picture::write_picture(path, svg)? == io::picture::Labels::NoFont {
        eprintln!(
            "tetbound: warning: {}: drawn without labels, as this system has no font (e.g. apt-get install fonts-dejavu-core)",
            path.display()
        );
    }
    Ok(())
}

/// `tetbound convert`: read, then write in the output's format (VTK gets quality data).
fn convert_cmd(args: &ConvertArgs) -> Result<()> {
    let outputs = io::check_mesh_output(&args.output, format(args.to), "--to")?;
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    let mesh = load(&args.input, args.from)?;
    print::topology_warnings(&args.input, &mesh.topology());
    io::write_with_quality(&args.output, &mesh, format(args.to), args.faces)
}
