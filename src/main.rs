//! The `tetbound` binary: parses arguments (`cli`), calls the library, maps errors to
//! exit codes. No numerics here.

mod cli;

use clap::Parser;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use cli::{Cli, Command, ConvertArgs, QualityArgs};
use tetbound::io::{self, CellData};
use tetbound::report::{self, QualityRow};
use tetbound::{quality, Error, Result};

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tetbound: error: {}", e);
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// Sets up the thread pool and dispatches the subcommand.
fn run(cli: Cli) -> Result<()> {
    if let Some(n) = cli.threads {
        if n == 0 {
            return Err(Error::Usage("--threads must be at least 1".into()));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Error::Usage(format!("cannot set up {} threads: {}", n, e)))?;
    }
    match cli.command {
        Command::Quality(args) => quality_cmd(&args),
        Command::Convert(args) => convert_cmd(&args),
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
    refuse_overwrite_inputs(&args.meshes, [&args.out, &args.per_tet])?;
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

/// `tetbound convert`: read, then write in the output's format (VTK gets quality data).
fn convert_cmd(args: &ConvertArgs) -> Result<()> {
    refuse_overwrite_inputs(std::slice::from_ref(&args.input), [&Some(args.output.clone()), &None])?;
    let (mesh, _) = load(&args.input, args.from)?;
    let q = quality::mesh_quality(&mesh);
    let k: Vec<f64> = q.iter().map(|t| t.k).collect();
    let dmin: Vec<f64> = q.iter().map(|t| t.dihedral_min).collect();
    let dmax: Vec<f64> = q.iter().map(|t| t.dihedral_max).collect();
    let inv: Vec<bool> = q.iter().map(|t| t.inverted()).collect();
    let cells = CellData { k: &k, dihedral_min: &dmin, dihedral_max: &dmax, inverted: &inv };
    io::write(&args.output, &mesh, args.to, Some(&cells))
}

/// Refuses any output path that names an input file (tetbound never overwrites inputs).
fn refuse_overwrite_inputs(inputs: &[std::path::PathBuf], outputs: [&Option<std::path::PathBuf>; 2]) -> Result<()> {
    for out in outputs.into_iter().flatten() {
        for input in inputs {
            if io::same_file(input, out) {
                return Err(Error::Usage(format!("{}: refusing to overwrite an input file", out.display())));
            }
        }
    }
    Ok(())
}
