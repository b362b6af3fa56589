//! `tetbound quality`: one row per mesh, as CSV, JSON or a table, with optional per-tet
//! rows and histograms.

use std::io::Write;

use crate::cli::QualityArgs;
use crate::{check_files, check_picture, emit, load, print, write_picture};
use tetbound::measure::quality;
use tetbound::report::{self, QualityRow};
use tetbound::{io, Error, Result};

/// `tetbound quality`: one row per mesh; nothing is written unless every mesh reads.
pub(crate) fn quality_cmd(args: &QualityArgs) -> Result<()> {
    if let Some(b) = args.bound.filter(|b| !(*b >= 1.0)) {
        return Err(Error::Usage(format!("--bound {} must be a number >= 1 (K of a regular tet is 1)", b)));
    }
    if (args.plot.is_some() || args.render.is_some()) && args.meshes.len() != 1 {
        return Err(Error::Usage("--plot and --render draw one mesh: give one mesh with them".into()));
    }
    check_picture("--plot", args.plot.as_deref())?;
    check_picture("--render", args.render.as_deref())?;
    let inputs: Vec<_> = args.meshes.iter().map(|m| (m.as_path(), args.format)).collect();
    check_files(
        &inputs,
        [&args.out, &args.per_tet, &args.plot, &args.render].into_iter().flatten().cloned().collect(),
    )?;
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
            write_picture(plot, &svg)?;
        }
        if let Some(render) = &args.render {
            let label = path.file_name().map_or(name.clone(), |f| f.to_string_lossy().into_owned());
            let svg = tetbound::render::render_svg(&name, &[(&label, &mesh)], args.bound.unwrap_or(5.0));
            write_picture(render, &svg)?;
        }
    }
    if let Some(p) = &args.per_tet {
        let bytes = per_tet.into_inner().map_err(|e| Error::io(p, e.into_error()))?;
        io::write_atomic(p, |w| w.write_all(&bytes))?;
    }
    emit(args.out.as_deref(), args.json, &|w: &mut dyn Write, format| {
        if args.table {
            report::write_table(w, &rows)
        } else {
            report::write_rows(w, &rows, format)
        }
    })
}
