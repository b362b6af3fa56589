//! The `tetbound` binary: parses arguments (`cli`), builds the library's options, calls
//! the library, writes, and maps the outcome to an exit code. `print` says what happens
//! on stderr. No numerics here.

mod cli;
mod improve_cmd;
mod print;
mod process;
mod project_cmd;
mod quality_cmd;

use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use cli::{format, Cli, Command, ConvertArgs};
use tetbound::io;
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

/// Refuses a --plot or --render name that is not .svg, before any work.
pub(crate) fn check_svg(flag: &str, path: Option<&Path>) -> Result<()> {
    match path {
        Some(p) if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) => Err(Error::Usage(format!(
            "{}: {} writes SVG (name the file .svg; PNG is not written yet)",
            p.display(),
            flag
        ))),
        _ => Ok(()),
    }
}

/// `tetbound convert`: read, then write in the output's format (VTK gets quality data).
fn convert_cmd(args: &ConvertArgs) -> Result<()> {
    let outputs = io::check_mesh_output(&args.output, format(args.to), "--to")?;
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    let mesh = load(&args.input, args.from)?;
    print::topology_warnings(&args.input, &mesh.topology());
    io::write_with_quality(&args.output, &mesh, format(args.to), args.faces)
}
