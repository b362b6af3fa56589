//! `tetbound improve`: options from the flags, outputs checked before any work, the
//! library's pipeline, then the reports, the pictures and the mesh (only when certified).

use crate::cli::{format, ImproveArgs};
use crate::{check_files, check_picture, load, print, project_cmd, write_picture};
use tetbound::improve::{self, ImproveOptions, Improvement};
use tetbound::report;
use tetbound::{io, Error, Result};

/// `tetbound improve`: the library's pipeline; the mesh is written only when certified.
pub(crate) fn improve_cmd(args: &ImproveArgs) -> Result<()> {
    if io::trimesh::is_triangle_mesh(&args.input) {
        if args.plot.is_some() || args.render.is_some() {
            return Err(Error::Usage("--plot and --render draw tet meshes, not triangle meshes".into()));
        }
        return project_cmd::improve_planar(args);
    }
    let options = args.options();
    options.validate()?;
    let mut outputs = io::check_mesh_output(&args.output, format(args.to), "--to")?;
    if let Some(best) = &args.best {
        outputs.extend(io::check_mesh_output(best, format(args.to), "--to")?);
    }
    check_picture("--plot", args.plot.as_deref())?;
    check_picture("--render", args.render.as_deref())?;
    outputs.extend([&args.report, &args.log, &args.plot, &args.render].into_iter().flatten().cloned());
    check_files(&[(args.input.as_path(), args.from)], outputs)?;
    let reading = std::time::Instant::now();
    let mesh = load(&args.input, args.from)?;
    let read_seconds = reading.elapsed().as_secs_f64();
    let mut printer = print::Printer::new(&args.input, args.quiet, options.method());
    printer.started(&mesh, &options);
    let run = improve::improve(&mesh, &options, &mut printer)?;
    printer.finish();
    write_reports(args, &run, &options)?;
    if let Some(plot) = &args.plot {
        use tetbound::plot::{histograms_svg, Series};
        let after = if run.certified() { "after" } else { "last map (NOT certified)" };
        let series = [Series::of("before", &mesh), Series::of(after, &run.mesh)];
        let svg = histograms_svg(&report::mesh_name(&args.input), &series, Some(options.k()));
        write_picture(plot, &svg)?;
    }
    if let Some(render) = &args.render {
        let after = if run.certified() { "after" } else { "last map (NOT certified)" };
        let panels = [("before", &mesh), (after, &run.mesh)];
        let svg = tetbound::render::render_svg(&report::mesh_name(&args.input), &panels, options.k());
        write_picture(render, &svg)?;
    }
    if !args.quiet && !run.outcome.history.is_empty() {
        print::summary(&run);
    }
    let writing = std::time::Instant::now();
    let result = conclude(args, &run, &options);
    if !args.quiet && !run.outcome.history.is_empty() {
        let write = writing.elapsed().as_secs_f64();
        eprintln!("tetbound: time: read {:.2} s, {}, write {:.2} s", read_seconds, run.phases, write);
    }
    result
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
        return io::write_with_tet_quality(&args.output, &run.mesh, &run.after_tets, format(args.to), args.faces);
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
    Err(Error::NotReached(format!("{}; no output written to {}{}", run.reason(), args.output.display(), hint)))
}
