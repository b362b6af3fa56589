//! Reports: the per-mesh quality row (the "before" half of the paper's Table 1), the
//! per-tet rows, and their CSV and aligned-table renderings. Column order is fixed by
//! the struct field order, so pipelines can rely on it.

use serde::Serialize;
use std::io::Write;
use std::path::Path;

use crate::mesh::{Mesh, Topology};
use crate::quality::{self, Summary, TetQuality};

/// One CSV row of `tetbound quality`: a mesh and its quality summary.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct QualityRow {
    /// The mesh file as given on the command line.
    pub mesh: String,
    /// The generator recorded in the file (e.g. "tetgen -pq1.2 hand.off"), or empty.
    pub generator: String,
    pub vertices: usize,
    pub tets: usize,
    /// Faces owned by exactly one tet.
    pub boundary_faces: usize,
    /// Tets with det <= 0.
    pub inverted: usize,
    /// Tets with infinite K.
    pub degenerate: usize,
    /// Largest aspect-ratio distortion K (paper, Section 3).
    pub k_max: f64,
    /// Mean K over tets with finite K.
    pub k_mean: f64,
    /// 99th percentile of K.
    pub k_p99: f64,
    /// Smallest dihedral angle of the mesh, degrees.
    pub dihedral_min: f64,
    /// Largest dihedral angle of the mesh, degrees.
    pub dihedral_max: f64,
    /// Tets with K above the `--bound` (inverted ones included); empty without `--bound`.
    pub tets_over_bound: Option<usize>,
}

impl QualityRow {
    /// Builds the row for `mesh` (named `name`) from its per-tet quality.
    pub fn new(name: &str, mesh: &Mesh, topo: &Topology, q: &[TetQuality], bound: Option<f64>) -> QualityRow {
        let s: Summary = quality::summarize(q);
        QualityRow {
            mesh: name.to_string(),
            generator: mesh.generator.clone().unwrap_or_default(),
            vertices: mesh.vertices.len(),
            tets: s.tets,
            boundary_faces: topo.boundary.len(),
            inverted: s.inverted,
            degenerate: s.degenerate,
            k_max: s.k_max,
            k_mean: s.k_mean,
            k_p99: s.k_p99,
            dihedral_min: s.dihedral_min,
            dihedral_max: s.dihedral_max,
            tets_over_bound: bound.map(|b| quality::tets_over_bound(q, b)),
        }
    }
}

/// One CSV row of `--per-tet`: one tet's quality.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TetRow<'a> {
    pub mesh: &'a str,
    /// 0-based tet index, in file order.
    pub tet: usize,
    pub region: i32,
    pub k: f64,
    pub volume: f64,
    pub dihedral_min: f64,
    pub dihedral_max: f64,
    pub inverted: bool,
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
pub fn write_tet_rows(csv: &mut csv::Writer<&mut dyn Write>, name: &str, mesh: &Mesh, q: &[TetQuality]) -> std::io::Result<()> {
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
    let cells: Vec<Vec<String>> = reader
        .records()
        .filter_map(|r| r.ok())
        .map(|r| r.iter().map(shorten).collect())
        .collect();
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
