//! Medit `.mesh` ASCII files, as CGAL Mesh_3 writes them (`CGAL::IO::write_MEDIT`).
//!
//! Sections read: `MeshVersionFormatted`, `Dimension`, `Vertices` (x y z ref),
//! `Triangles` (a b c ref), `Tetrahedra` (a b c d ref), `End`. Non-empty sections of
//! other volume cells (`Hexahedra`, `Prisms`, `Pentahedra`, `Pyramids`, `TetrahedraP2`,
//! `HexahedraQ2`) are an error that counts them, since reading the tets alone would drop
//! part of the mesh; non-empty sections of lower-dimensional cells (`Edges`,
//! `Quadrilaterals`, `EdgesP2`, `TrianglesP2`, `QuadrilateralsQ2`) are skipped with a
//! warning that counts them; any other section (Corners, Ridges, RequiredVertices,
//! Normals, ...) holds no cells and is skipped without a word.
//!
//! Truncation: a declared count the data does not fill is an error naming the line.
//! CGAL and tetbound end their files with `End` and a newline: a last line carrying data
//! without a newline is an error (a number cut short still parses); `End` (or a comment)
//! without a newline, and a file with no `End` at all, are warnings. Coordinates are read
//! with every digit written, whatever precision `MeshVersionFormatted` announces: CGAL
//! heads its files "1" (single precision) but prints 17 significant digits, and
//! honouring the header would move pinned vertices. Indices are 1-based.
//!
//! Written files say `MeshVersionFormatted 2` (double precision), which is what the
//! shortest round-trip digits tetbound prints are.

use std::io::Write;
use std::path::Path;

use super::text::{and_list, capacity, check_distinct_at, check_final_newline, count_of, Tokens};
use crate::error::Result;
use crate::mesh::Mesh;

/// Sections of cells tetbound does not read: keyword, singular, plural, and whether the
/// cells are volume cells (refused) rather than lower-dimensional ones (skipped, said).
const OTHER_CELLS: [(&str, &str, &str, bool); 11] = [
    ("Hexahedra", "hexahedron", "hexahedra", true),
    ("Prisms", "prism", "prisms", true),
    ("Pentahedra", "pentahedron", "pentahedra", true),
    ("Pyramids", "pyramid", "pyramids", true),
    ("TetrahedraP2", "second-order tet", "second-order tets", true),
    ("HexahedraQ2", "second-order hexahedron", "second-order hexahedra", true),
    ("Edges", "edge", "edges", false),
    ("Quadrilaterals", "quadrilateral", "quadrilaterals", false),
    ("EdgesP2", "second-order edge", "second-order edges", false),
    ("TrianglesP2", "second-order triangle", "second-order triangles", false),
    ("QuadrilateralsQ2", "second-order quadrilateral", "second-order quadrilaterals", false),
];

/// Non-empty sections of `OTHER_CELLS` met: (index in the table, count, line).
type Others = Vec<(usize, usize, usize)>;

/// Reads a Medit mesh from `text` (the contents of `path`); findings that do not stop
/// the read are pushed onto `warnings`.
pub fn read(path: &Path, text: &str, warnings: &mut Vec<String>) -> Result<Mesh> {
    let mut t = Tokens::new(path, text, Some('#'));
    let mut mesh = Mesh::default();
    let mut others = Others::new();
    let mut seen_end = false;
    let mut seen_tetrahedra = false;
    let mut seen_version = false;
    while let Some(word) = t.next_opt() {
        match word {
            "MeshVersionFormatted" => {
                t.i64("the format version")?;
                seen_version = true;
            }
            _ if !seen_version => {
                return Err(t.err(format!("not a Medit file: expected 'MeshVersionFormatted', found '{}'", word)))
            }
            "Dimension" => {
                let d = t.i64("the dimension")?;
                if d != 3 {
                    return Err(t.err(format!("dimension is {}, tetbound reads 3-D meshes only", d)));
                }
            }
            "Vertices" => read_vertices(&mut t, text.len(), &mut mesh)?,
            "Triangles" => {
                let nv = n_known(&mesh);
                read_cells::<3>(&mut t, text.len(), "triangle", &mut mesh.faces, &mut mesh.face_markers, nv)?
            }
            "Tetrahedra" => {
                seen_tetrahedra = true;
                let nv = n_known(&mesh);
                read_cells::<4>(&mut t, text.len(), "tetrahedron", &mut mesh.tets, &mut mesh.regions, nv)?
            }
            "End" => {
                seen_end = true;
                break;
            }
            other if other.starts_with(|c: char| c.is_ascii_alphabetic()) => {
                let line = t.line();
                if let Some(k) = OTHER_CELLS.iter().position(|c| c.0 == other) {
                    let n = t.count(&format!("the number of {}", OTHER_CELLS[k].2), u32::MAX as usize)?;
                    if n > 0 {
                        others.push((k, n, line));
                    }
                }
                skip_section(&mut t)
            }
            other => return Err(t.err(format!("expected a section keyword, found '{}'", other))),
        }
    }
    if !seen_version {
        return Err(t.err("empty file: expected 'MeshVersionFormatted'"));
    }
    check_final_newline(path, text, Some('#'), |l| l == "End", warnings)?;
    if !seen_tetrahedra {
        // named at the last line: a file cut before its Tetrahedra section ends there
        return Err(t.err("no Tetrahedra section before the end of the file: tetbound reads tetrahedral meshes"));
    }
    check_others(path, &others, mesh.tets.len(), warnings)?;
    if !seen_end {
        let line = text.lines().count();
        warnings.push(format!(
            "{}:{}: the file has no 'End' keyword: its writers always end with one, so check that the file is complete",
            path.display(),
            line
        ));
    }
    Ok(mesh)
}

/// Refuses the volume cells in `others`, with their counts; says which
/// lower-dimensional cells were skipped.
fn check_others(path: &Path, others: &Others, n_tets: usize, warnings: &mut Vec<String>) -> Result<()> {
    let list = |volume: bool| -> (Vec<String>, Option<usize>) {
        let picked: Vec<_> = others.iter().filter(|o| OTHER_CELLS[o.0].3 == volume).collect();
        let parts = picked
            .iter()
            .map(|&&(k, n, _)| {
                format!("{} (section {})", count_of(n, OTHER_CELLS[k].1, OTHER_CELLS[k].2), OTHER_CELLS[k].0)
            })
            .collect();
        (parts, picked.first().map(|o| o.2))
    };
    if let (parts, Some(line)) = list(true) {
        return Err(super::text::other_volume_cells(path, line, &and_list(&parts), n_tets));
    }
    if let (parts, Some(line)) = list(false) {
        warnings.push(super::text::skipped_cells(path, line, &and_list(&parts)));
    }
    Ok(())
}

/// The vertex count when Vertices came first (so indices can be checked with their line).
fn n_known(mesh: &Mesh) -> Option<usize> {
    (!mesh.vertices.is_empty()).then_some(mesh.vertices.len())
}

/// Reads the Vertices section: a count, then x y z ref per vertex.
fn read_vertices(t: &mut Tokens, len: usize, mesh: &mut Mesh) -> Result<()> {
    if !mesh.vertices.is_empty() {
        return Err(t.err("a second Vertices section"));
    }
    let n = t.count("the number of vertices", u32::MAX as usize)?;
    mesh.vertices.reserve(capacity(n, len, 8));
    mesh.vertex_refs.reserve(capacity(n, len, 8));
    for _ in 0..n {
        mesh.vertices.push([t.f64("x")?, t.f64("y")?, t.f64("z")?]);
        mesh.vertex_refs.push(t.label("a vertex reference")?);
    }
    Ok(())
}

/// Reads a cell section of N-vertex cells, each followed by its reference label.
fn read_cells<const N: usize>(
    t: &mut Tokens,
    len: usize,
    kind: &str,
    cells: &mut Vec<[u32; N]>,
    labels: &mut Vec<i32>,
    n_vertices: Option<usize>,
) -> Result<()> {
    let n = t.count(&format!("the number of {} cells", kind), u32::MAX as usize)?;
    cells.reserve(capacity(n, len, 2 * N + 2));
    labels.reserve(capacity(n, len, 2 * N + 2));
    for _ in 0..n {
        let mut cell = [0u32; N];
        for v in cell.iter_mut() {
            *v = t.vertex(1, n_vertices)?;
        }
        check_distinct_at(t.file(), t.line(), kind, &cell, 1)?;
        cells.push(cell);
        labels.push(t.label("a reference label")?);
    }
    Ok(())
}

/// Skips an unknown section: everything up to the next keyword.
fn skip_section(t: &mut Tokens) {
    while let Some(tok) = t.peek() {
        if tok.starts_with(|c: char| c.is_ascii_alphabetic()) {
            return;
        }
        t.next_opt();
    }
}

/// Writes `mesh` as a Medit mesh (1-based, double precision, with references).
pub fn write(w: &mut dyn Write, mesh: &Mesh) -> std::io::Result<()> {
    writeln!(w, "MeshVersionFormatted 2\nDimension 3\nVertices\n{}", mesh.vertices.len())?;
    for (p, r) in mesh.vertices.iter().zip(&mesh.vertex_refs) {
        writeln!(w, "{:?} {:?} {:?} {}", p[0], p[1], p[2], r)?;
    }
    if !mesh.faces.is_empty() {
        writeln!(w, "Triangles\n{}", mesh.faces.len())?;
        for (f, m) in mesh.faces.iter().zip(&mesh.face_markers) {
            writeln!(w, "{} {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1, m)?;
        }
    }
    writeln!(w, "Tetrahedra\n{}", mesh.tets.len())?;
    for (c, r) in mesh.tets.iter().zip(&mesh.regions) {
        writeln!(w, "{} {} {} {} {}", c[0] + 1, c[1] + 1, c[2] + 1, c[3] + 1, r)?;
    }
    writeln!(w, "End")
}
