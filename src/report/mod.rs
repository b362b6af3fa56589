//! Reports: the per-mesh quality row (the "before" half of the paper's Table 1), the
//! per-tet rows, and their CSV and aligned-table renderings. Column order is fixed by
//! the struct field order, so pipelines can rely on it.

use serde::Serialize;
use std::io::Write;
use std::path::Path;

mod rows;

pub use rows::*;

use crate::measure::quality::TetQuality;
use crate::mesh::Mesh;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReportFormat {
    Csv,
    Json,
    JsonLines,
}

impl ReportFormat {
    pub fn of(path: &Path) -> ReportFormat {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("json") => ReportFormat::Json,
            Some("jsonl" | "ndjson") => ReportFormat::JsonLines,
            _ => ReportFormat::Csv,
        }
    }
}

/// Writes serde rows in `format` (a JSON array is pretty-printed, one row per object).
pub fn write_rows<T: Serialize>(w: &mut dyn Write, rows: &[T], format: ReportFormat) -> std::io::Result<()> {
    match format {
        ReportFormat::Csv => write_csv(w, rows),
        ReportFormat::Json => {
            serde_json::to_writer_pretty(&mut *w, rows).map_err(std::io::Error::other)?;
            writeln!(w)
        }
        ReportFormat::JsonLines => {
            for r in rows {
                serde_json::to_writer(&mut *w, r).map_err(std::io::Error::other)?;
                writeln!(w)?;
            }
            Ok(())
        }
    }
}

/// Writes serde rows as CSV with a header line.
pub fn write_csv<T: Serialize>(w: &mut dyn Write, rows: &[T]) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(w);
    for r in rows {
        csv.serialize(r).map_err(std::io::Error::other)?;
    }
    csv.flush()
}

/// Writes the per-tet rows of one mesh.
pub fn write_tet_rows<W: Write>(
    csv: &mut csv::Writer<W>,
    name: &str,
    mesh: &Mesh,
    q: &[TetQuality],
) -> std::io::Result<()> {
    for (t, tq) in q.iter().enumerate() {
        let row = TetRow {
            mesh: name,
            tet: t,
            region: mesh.regions[t],
            k: tq.k,
            volume: tq.volume,
            dihedral_min: tq.dihedral_min,
            dihedral_max: tq.dihedral_max,
            inverted: tq.inverted(),
        };
        csv.serialize(row).map_err(std::io::Error::other)?;
    }
    Ok(())
}

/// Renders serde rows as a human-readable table with right-aligned columns.
pub fn write_table<T: Serialize>(w: &mut dyn Write, rows: &[T]) -> std::io::Result<()> {
    let mut buf = Vec::new();
    write_csv(&mut buf, rows)?;
    let mut reader = csv::ReaderBuilder::new().has_headers(false).from_reader(buf.as_slice());
    let cells: Vec<Vec<String>> =
        reader.records().filter_map(|r| r.ok()).map(|r| r.iter().map(shorten).collect()).collect();
    let cols = cells.iter().map(|r| r.len()).max().unwrap_or(0);
    let width: Vec<usize> = (0..cols)
        .map(|c| cells.iter().filter_map(|r| r.get(c)).map(|s| s.chars().count()).max().unwrap_or(0))
        .collect();
    for r in &cells {
        let line: Vec<String> = r.iter().enumerate().map(|(c, s)| format!("{:>w$}", s, w = width[c])).collect();
        writeln!(w, "{}", line.join("  "))?;
    }
    Ok(())
}

/// Writes one row for people: a line per field, its name then its value.
pub fn write_fields<T: Serialize>(w: &mut dyn Write, row: &T) -> std::io::Result<()> {
    let mut buf = Vec::new();
    write_csv(&mut buf, &[row])?;
    let mut reader = csv::ReaderBuilder::new().has_headers(false).from_reader(buf.as_slice());
    let lines: Vec<Vec<String>> =
        reader.records().filter_map(|r| r.ok()).map(|r| r.iter().map(String::from).collect()).collect();
    let (names, values) = match lines.as_slice() {
        [names, values] => (names, values),
        _ => return Ok(()),
    };
    let width = names.iter().map(|s| s.chars().count()).max().unwrap_or(0);
    for (name, value) in names.iter().zip(values) {
        // small lengths (deviations) keep their leading digits
        let value = match value.parse::<f64>() {
            Ok(v) if v != 0.0 && v.abs() < 1e-3 => format!("{:.3e}", v),
            _ => shorten(value),
        };
        writeln!(w, "{:<width$}  {}", name, value, width = width)?;
    }
    Ok(())
}

/// Shortens long decimals for the table (CSV keeps every digit).
fn shorten(s: &str) -> String {
    match s.parse::<f64>() {
        Ok(v) if s.contains('.') && v.is_finite() => format!("{:.4}", v),
        _ => s.to_string(),
    }
}

/// The display name of a mesh file in reports.
pub fn mesh_name(path: &Path) -> String {
    path.display().to_string()
}

/// Appends `rows` to the report at `path` in the format its extension names
/// (`ReportFormat`): CSV and JSON Lines get the rows appended, a JSON array is read and
/// written again with them, each under the file's lock so that concurrent runs (`make
/// -j`) all get their rows in.
pub fn append<T: Serialize>(path: &Path, rows: &[T]) -> crate::Result<()> {
    match ReportFormat::of(path) {
        ReportFormat::Csv => append_csv(path, rows),
        ReportFormat::JsonLines => append_json_lines(path, rows),
        ReportFormat::Json => append_json(path, rows),
    }
}

/// Appends one JSON object per row, with one locked write.
fn append_json_lines<T: Serialize>(path: &Path, rows: &[T]) -> crate::Result<()> {
    let err = |e| crate::Error::io(path, e);
    let mut fresh = Vec::new();
    write_rows(&mut fresh, rows, ReportFormat::JsonLines).map_err(err)?;
    if !std::fs::metadata(path).map_or(true, |m| m.is_file()) {
        return crate::io::write_atomic(path, |w| w.write_all(&fresh));
    }
    let mut file = std::fs::OpenOptions::new().append(true).create(true).open(path).map_err(err)?;
    file.lock().map_err(err)?;
    file.write_all(&fresh).and_then(|_| file.sync_data()).map_err(err)
}

/// Reads the JSON array at `path` (none or empty: no rows yet) and replaces the file,
/// atomically, by the array with `rows` appended. The lock is taken on the file found at
/// `path`; a run that waited on a file another run has since replaced tries again.
fn append_json<T: Serialize>(path: &Path, rows: &[T]) -> crate::Result<()> {
    use std::io::Read;
    use std::os::unix::fs::MetadataExt;
    let err = |e| crate::Error::io(path, e);
    let new: Vec<serde_json::Value> =
        rows.iter().map(serde_json::to_value).collect::<std::result::Result<_, _>>().map_err(|e| err(e.into()))?;
    if !std::fs::metadata(path).map_or(true, |m| m.is_file()) {
        return crate::io::write_atomic(path, |w| write_rows(w, &new, ReportFormat::Json));
    }
    loop {
        let mut file =
            std::fs::OpenOptions::new().read(true).write(true).create(true).truncate(false).open(path).map_err(err)?;
        file.lock().map_err(err)?;
        let (held, now) = (file.metadata().map_err(err)?, std::fs::metadata(path).map_err(err)?);
        if (held.dev(), held.ino()) != (now.dev(), now.ino()) {
            continue;
        }
        let mut text = String::new();
        file.read_to_string(&mut text).map_err(err)?;
        let mut all: Vec<serde_json::Value> = if text.trim().is_empty() {
            Vec::new()
        } else {
            serde_json::from_str(&text).map_err(|e| {
                crate::Error::Usage(format!(
                    "{}: is not a JSON array of report rows ({}); not appending",
                    path.display(),
                    e
                ))
            })?
        };
        all.extend(new);
        return crate::io::write_atomic(path, |w| write_rows(w, &all, ReportFormat::Json));
    }
}

/// Appends `rows` to the CSV at `path`, writing the header when the file is new. Runs
/// that append to one report at once (`make -j`) each get their rows in, and the header
/// is written once: the file is locked while its header is checked and the rows go in
/// with one write. A file whose header differs is refused rather than mixed. A FIFO or
/// device (e.g. /dev/stdout) gets the header and the rows.
fn append_csv<T: Serialize>(path: &Path, rows: &[T]) -> crate::Result<()> {
    use std::io::{Read, Seek};
    let err = |e| crate::Error::io(path, e);
    let mut fresh = Vec::new();
    write_csv(&mut fresh, rows).map_err(err)?;
    let regular = std::fs::metadata(path).map_or(true, |m| m.is_file());
    if !regular {
        return crate::io::write_atomic(path, |w| w.write_all(&fresh));
    }
    let mut file = std::fs::OpenOptions::new().read(true).append(true).create(true).open(path).map_err(err)?;
    file.lock().map_err(err)?;
    let mut old = Vec::new();
    file.seek(std::io::SeekFrom::Start(0)).and_then(|_| file.read_to_end(&mut old)).map_err(err)?;
    let header_end = fresh.iter().position(|&b| b == b'\n').map_or(fresh.len(), |i| i + 1);
    let mut body = Vec::new();
    if old.is_empty() {
        body.extend_from_slice(&fresh);
    } else if old.starts_with(&fresh[..header_end]) {
        if old.last() != Some(&b'\n') {
            body.push(b'\n');
        }
        body.extend_from_slice(&fresh[header_end..]);
    } else {
        return Err(crate::Error::Usage(format!("{}: exists with different columns; not appending", path.display())));
    }
    file.write_all(&body).and_then(|_| file.sync_data()).map_err(err)
}
