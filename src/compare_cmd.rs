//! `tetbound compare`: one row saying what changed from a mesh to an improved version.

use std::io::Write;

use crate::cli::CompareArgs;
use crate::{check_files, emit, load, print};
use tetbound::measure::compare::compare;
use tetbound::report::{self, CompareRow};
use tetbound::{Error, Result};

/// `tetbound compare`: reads both meshes, measures, prints or writes the row.
pub(crate) fn compare_cmd(args: &CompareArgs) -> Result<()> {
    let inputs = [(args.input.as_path(), args.format), (args.output.as_path(), args.format)];
    check_files(&inputs, args.out.iter().cloned().collect())?;
    let mut meshes = Vec::new();
    for (path, format) in inputs {
        let mesh = load(path, format)?;
        if mesh.tets.is_empty() {
            return Err(Error::Usage(format!("{}: no tets to compare (compare reads tet meshes)", path.display())));
        }
        print::topology_warnings(path, &mesh.topology());
        meshes.push(mesh);
    }
    let row = CompareRow::new(
        &report::mesh_name(&args.input),
        &report::mesh_name(&args.output),
        &compare(&meshes[0], &meshes[1]),
    );
    emit(args.out.as_deref(), args.json, &|w: &mut dyn Write, format| {
        if args.table {
            report::write_fields(w, &row)
        } else {
            report::write_rows(w, &[&row], format)
        }
    })
}
