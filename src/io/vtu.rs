//! VTK XML unstructured grids (`.vtu`), ASCII, the format current ParaView opens first.
//!
//! Written only (tetbound reads legacy `.vtk`, Medit, TetGen and Gmsh): VTKFile version
//! 1.0, one Piece, points as Float64, the tets (then the listed triangles, when asked
//! for) as connectivity / offsets / types, and the same cell and point arrays as the
//! legacy writer: `label` (region or marker), with quality `K` (the active scalars),
//! `dihedral_min`, `dihedral_max` and `inverted` (a triangle carries the values of the
//! worst tet it bounds), and the point array `vertex_ref`. Reals are printed in shortest
//! round-trip decimal; VTK's ASCII parser cannot read inf or nan, so a non-finite value
//! is written as ±DBL_MAX, as in the legacy files.

use std::io::Write;

use super::vtk::{check_cell_data, worst_bounded_tet, Real, VTK_TETRA, VTK_TRIANGLE};
use super::CellData;
use crate::mesh::Mesh;

/// Writes `mesh` as an ASCII VTU file, with per-tet quality arrays when `cells` is given
/// and the listed triangles after the tets when `faces` is set.
pub fn write(w: &mut dyn Write, mesh: &Mesh, cells: Option<&CellData>, faces: bool) -> std::io::Result<()> {
    check_cell_data(mesh, cells)?;
    let (nt, nf) = (mesh.tets.len(), if faces { mesh.faces.len() } else { 0 });
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "<UnstructuredGrid>")?;
    writeln!(w, "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">", mesh.vertices.len(), nt + nf)?;
    writeln!(w, "<Points>")?;
    open(w, "Float64", "Points", 3)?;
    for p in &mesh.vertices {
        writeln!(w, "{} {} {}", Real(p[0]), Real(p[1]), Real(p[2]))?;
    }
    writeln!(w, "</DataArray>\n</Points>\n<Cells>")?;
    open(w, "Int64", "connectivity", 1)?;
    for c in &mesh.tets {
        writeln!(w, "{} {} {} {}", c[0], c[1], c[2], c[3])?;
    }
    for f in &mesh.faces[..nf] {
        writeln!(w, "{} {} {}", f[0], f[1], f[2])?;
    }
    writeln!(w, "</DataArray>")?;
    let offsets = (1..=nt).map(|i| 4 * i).chain((1..=nf).map(|i| 4 * nt + 3 * i));
    lines(w, "Int64", "offsets", offsets)?;
    lines(w, "UInt8", "types", (0..nt).map(|_| VTK_TETRA).chain((0..nf).map(|_| VTK_TRIANGLE)))?;
    writeln!(w, "</Cells>")?;
    write_cell_data(w, mesh, cells, nf)?;
    writeln!(w, "<PointData>")?;
    lines(w, "Int32", "vertex_ref", (0..mesh.vertices.len()).map(|i| mesh.vertex_refs.get(i).copied().unwrap_or(0)))?;
    writeln!(w, "</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>")
}

/// The cell arrays: `label`, then the quality arrays when given (`K` active).
fn write_cell_data(w: &mut dyn Write, mesh: &Mesh, cells: Option<&CellData>, nf: usize) -> std::io::Result<()> {
    let nt = mesh.tets.len();
    let region = |i: usize| mesh.regions.get(i).copied().unwrap_or(0);
    let marker = |i: usize| mesh.face_markers.get(i).copied().unwrap_or(0);
    let labels = (0..nt).map(region).chain((0..nf).map(marker));
    let Some(c) = cells else {
        writeln!(w, "<CellData Scalars=\"label\">")?;
        lines(w, "Int32", "label", labels)?;
        return writeln!(w, "</CellData>");
    };
    writeln!(w, "<CellData Scalars=\"K\">")?;
    let worst = if nf > 0 { worst_bounded_tet(mesh, c.k) } else { Vec::new() };
    for (name, values) in [("K", c.k), ("dihedral_min", c.dihedral_min), ("dihedral_max", c.dihedral_max)] {
        let on_faces = worst.iter().map(|t| t.map_or(0.0, |t| values[t]));
        lines(w, "Float64", name, values.iter().copied().chain(on_faces).map(Real))?;
    }
    let faces_inverted = worst.iter().map(|t| t.is_some_and(|t| c.inverted[t]));
    lines(w, "Int8", "inverted", c.inverted.iter().copied().chain(faces_inverted).map(i32::from))?;
    lines(w, "Int32", "label", labels)?;
    writeln!(w, "</CellData>")
}

/// Opens a DataArray element (NumberOfComponents only when not 1, VTK's default, so
/// that readers such as meshio give scalars as flat arrays).
fn open(w: &mut dyn Write, kind: &str, name: &str, components: usize) -> std::io::Result<()> {
    let n = if components == 1 { String::new() } else { format!(" NumberOfComponents=\"{}\"", components) };
    writeln!(w, "<DataArray type=\"{}\" Name=\"{}\"{} format=\"ascii\">", kind, name, n)
}

/// One single-component DataArray, a value per line.
fn lines<T: std::fmt::Display>(
    w: &mut dyn Write,
    kind: &str,
    name: &str,
    values: impl Iterator<Item = T>,
) -> std::io::Result<()> {
    open(w, kind, name, 1)?;
    for v in values {
        writeln!(w, "{}", v)?;
    }
    writeln!(w, "</DataArray>")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One tet and its four faces: the offsets count 4 per tet then 3 per triangle, the
    /// types are 10 then 5, each triangle carries its tet's K, and inf becomes DBL_MAX.
    #[test]
    fn a_tet_with_its_faces_is_written_with_offsets_types_and_quality() {
        let mesh = Mesh {
            vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            tets: vec![[0, 1, 2, 3]],
            regions: vec![7],
            faces: vec![[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]],
            face_markers: vec![1, 2, 3, 4],
            ..Default::default()
        };
        let cells = CellData { k: &[f64::INFINITY], dihedral_min: &[45.0], dihedral_max: &[90.0], inverted: &[false] };
        let mut out = Vec::new();
        write(&mut out, &mesh, Some(&cells), true).unwrap();
        let text = String::from_utf8(out).unwrap();
        let array = |name: &str| -> Vec<String> {
            let start = text.find(&format!("Name=\"{}\"", name)).unwrap();
            let body = &text[start..];
            let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
            body.split_whitespace().map(str::to_string).collect()
        };
        assert_eq!(array("offsets"), ["4", "7", "10", "13", "16"]);
        assert_eq!(array("types"), ["10", "5", "5", "5", "5"]);
        assert_eq!(array("label"), ["7", "1", "2", "3", "4"]);
        assert_eq!(array("K"), vec![format!("{:e}", f64::MAX); 5]);
        assert_eq!(array("connectivity").len(), 4 + 12);
        assert!(text.contains("NumberOfPoints=\"4\" NumberOfCells=\"5\""));
        assert!(text.trim_end().ends_with("</VTKFile>"));
    }
}
