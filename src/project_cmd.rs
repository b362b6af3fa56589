//! `tetbound project` (3D and 2D) and `tetbound improve` on planar triangle meshes:
//! arguments to options, the library's pipeline, the outputs, the outcome as an error.

use std::path::Path;

use crate::cli::{format, ImproveArgs, ProjectArgs};
use crate::{check_files, print};
use tetbound::io;
use tetbound::report;
use tetbound::{Error, Result};

/// `tetbound project`: the map REST -> MAPPED projected onto the K-bounded injective maps.
pub fn project(args: &ProjectArgs) -> Result<()> {
    let mut options = args.options();
    options.validate()?;
    if io::trimesh::is_triangle_mesh(&args.rest) && io::trimesh::is_triangle_mesh(&args.mapped) {
        return project_planar(args, options);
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
    let (rest, mapped) = io::read_map(&args.rest, &args.mapped, crate::cli::format(args.from))?;
    for w in rest.warnings.iter().chain(&mapped.warnings) {
        eprintln!("tetbound: warning: {}", w);
    }
    let (rest, mapped) = (rest.mesh, mapped.mesh);
    if let Some(m) = tetbound::project::compare(&rest, &mapped) {
        return Err(Error::Usage(format!("{} and {}: {}", args.rest.display(), args.mapped.display(), m)));
    }
    if let Some(pin) = &args.pin {
        options.pins = io::pins::read(pin, mapped.vertices.len())?;
    }
    let mut printer = print::Printer::new(&args.mapped, args.quiet, options.method);
    printer.started_projection(&mapped, &options);
    let p = tetbound::project::project(&rest, &mapped, &options, &mut printer)?;
    printer.finish();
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
fn project_planar(args: &ProjectArgs, mut options: tetbound::project::ProjectOptions) -> Result<()> {
    let outputs = planar_outputs(&args.output, args.best.as_deref(), args.report.as_deref())?;
    let mut inputs = vec![(args.rest.as_path(), None), (args.mapped.as_path(), None)];
    if let Some(pin) = &args.pin {
        inputs.push((pin.as_path(), None));
    }
    check_files(&inputs, outputs)?;
    let rest = io::trimesh::read(&args.rest)?;
    let mapped = io::trimesh::read(&args.mapped)?;
    if let Some(pin) = &args.pin {
        options.pins = io::pins::read_planar(pin, mapped.vertices.len())?;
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
    let outputs =
        Outputs { output: &args.output, best: args.best.as_deref(), report: args.report.as_deref(), quiet: args.quiet };
    conclude_planar(&p, &outputs, &report::mesh_name(&args.rest), &report::mesh_name(&args.mapped), &options)
}

/// The files a planar run may write, each checked before any input is read.
fn planar_outputs(output: &Path, best: Option<&Path>, report: Option<&Path>) -> Result<Vec<std::path::PathBuf>> {
    io::trimesh::check_output(output)?;
    if let Some(b) = best {
        io::trimesh::check_output(b)?;
    }
    Ok([Some(output), best, report].into_iter().flatten().map(Path::to_path_buf).collect())
}

/// Where a planar run's results go.
struct Outputs<'a> {
    output: &'a Path,
    best: Option<&'a Path>,
    report: Option<&'a Path>,
    quiet: bool,
}

/// The report row, the summary, the output (certified) or the best map and the error.
fn conclude_planar(
    p: &tetbound::planar::PlanarProjection,
    out: &Outputs,
    rest_name: &str,
    mapped_name: &str,
    options: &tetbound::project::ProjectOptions,
) -> Result<()> {
    if let Some(r) = out.report {
        let written = if p.certified() { Some(out.output) } else { out.best };
        let row = report::ProjectRow::planar(rest_name, mapped_name, p, options, written);
        report::append(r, &[row])?;
    }
    if !out.quiet {
        print::planar_summary(p);
    }
    if p.certified() {
        return io::trimesh::write(out.output, &p.mesh);
    }
    if let Some(best) = out.best {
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
        out.output.display()
    )))
}

/// `tetbound improve` on a planar triangle mesh (Section 5.3 in 2D): equilateral
/// references; the boundary free or pinned.
pub fn improve_planar(args: &ImproveArgs) -> Result<()> {
    let o = args.options();
    let tet_only = [
        (o.boundary == tetbound::BoundaryMode::Slide, "--boundary slide"),
        (o.flip_valence3 || o.fewest_flips, "--flip-valence3 / --fewest-flips"),
        (o.split_boundary_tets != tetbound::remesh::split::SplitBoundaryTets::No, "--split-boundary-tets"),
        (o.method == Some(tetbound::Method::Qp) || o.finish, "--method qp / --finish"),
        (args.log.is_some(), "--log"),
    ];
    if let Some((_, flag)) = tet_only.iter().find(|(given, _)| *given) {
        return Err(Error::Usage(format!(
            "{}: {} works on tet meshes; a triangle mesh is improved with a free or pinned boundary by the fast method",
            args.input.display(),
            flag
        )));
    }
    let defaults = tetbound::project::ProjectOptions::default();
    let options = tetbound::project::ProjectOptions {
        projection: o.projection.clone(),
        fast: tetbound::projection::fast::FastSettings { aim: o.fast.aim, ..o.fast.clone() },
        pin_boundary: o.boundary == tetbound::BoundaryMode::Pin,
        require_bijective: o.require_bijective,
        ..defaults
    };
    options.validate()?;
    let outputs = planar_outputs(&args.output, args.best.as_deref(), args.report.as_deref())?;
    check_files(&[(args.input.as_path(), None)], outputs)?;
    let mesh = io::trimesh::read(&args.input)?;
    if !mesh.planar {
        return Err(Error::Usage(format!(
            "{}: a triangle mesh is improved in the plane; this one has z != 0 (a surface: improve the tet mesh it bounds instead)",
            args.input.display()
        )));
    }
    if !args.quiet {
        eprintln!(
            "tetbound: {}: {} vertices, {} triangles; improving to K <= {} (fast method, {} boundary)",
            args.input.display(),
            mesh.vertices.len(),
            mesh.triangles.len(),
            options.k(),
            if options.pin_boundary { "pinned" } else { "free" }
        );
    }
    let quiet = args.quiet;
    let p = tetbound::planar::improve(&mesh, &options, |n, c| {
        if !quiet && (n <= 5 || n % 25 == 0) {
            eprintln!("{:>4}  max K {:>12.6}  over {:>8}  flipped {:>8}", n, c.max_k, c.over_bound, c.inverted);
        }
    })?;
    let name = report::mesh_name(&args.input);
    let outputs =
        Outputs { output: &args.output, best: args.best.as_deref(), report: args.report.as_deref(), quiet: args.quiet };
    conclude_planar(&p, &outputs, &name, &name, &options)
}
