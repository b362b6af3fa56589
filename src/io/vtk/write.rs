//! The legacy VTK writer (see the module docs of `crate::io::vtk`).

use std::io::Write;

use super::{VTK_TETRA, VTK_TRIANGLE};
use crate::io::CellData;
use crate::mesh::Mesh;

/// Writes `mesh` as a legacy ASCII VTK unstructured grid, with per-tet quality arrays
/// when `cells` is given. With `faces`, the listed triangles follow the tets (lossless,
/// what `convert` round-trips); without, the file holds the tets alone, so that a viewer
/// colouring by `K` shows the tets' range and nothing else.
pub fn write(w: &mut dyn Write, mesh: &Mesh, cells: Option<&CellData>, faces: bool) -> std::io::Result<()> {
    check_cell_data(mesh, cells)?;
    let nf = if faces { mesh.faces.len() } else { 0 };
    writeln!(w, "# vtk DataFile Version 3.0\ntetbound\nASCII\nDATASET UNSTRUCTURED_GRID")?;
    writeln!(w, "POINTS {} double", mesh.vertices.len())?;
    for p in &mesh.vertices {
        writeln!(w, "{} {} {}", Real(p[0]), Real(p[1]), Real(p[2]))?;
    }
    write_cells(w, mesh, nf)?;
    write_cell_data(w, mesh, cells, nf)?;
    if !mesh.vertices.is_empty() {
        writeln!(w, "POINT_DATA {}", mesh.vertices.len())?;
        let refs = (0..mesh.vertices.len()).map(|i| mesh.vertex_refs.get(i).copied().unwrap_or(0));
        write_ints(w, "vertex_ref", refs)?;
    }
    Ok(())
}

/// Refuses quality arrays whose lengths do not match the tet count.
pub(crate) fn check_cell_data(mesh: &Mesh, cells: Option<&CellData>) -> std::io::Result<()> {
    let n = mesh.tets.len();
    match cells {
        Some(c) if [c.k.len(), c.dihedral_min.len(), c.dihedral_max.len(), c.inverted.len()] != [n; 4] => Err(
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "per-tet quality arrays do not match the tet count"),
        ),
        _ => Ok(()),
    }
}

/// Writes CELLS (tets, then the first `nf` listed triangles) and CELL_TYPES.
fn write_cells(w: &mut dyn Write, mesh: &Mesh, nf: usize) -> std::io::Result<()> {
    let nt = mesh.tets.len();
    writeln!(w, "CELLS {} {}", nt + nf, 5 * nt + 4 * nf)?;
    for c in &mesh.tets {
        writeln!(w, "4 {} {} {} {}", c[0], c[1], c[2], c[3])?;
    }
    for f in &mesh.faces[..nf] {
        writeln!(w, "3 {} {} {}", f[0], f[1], f[2])?;
    }
    writeln!(w, "CELL_TYPES {}", nt + nf)?;
    for _ in 0..nt {
        writeln!(w, "{}", VTK_TETRA)?;
    }
    for _ in 0..nf {
        writeln!(w, "{}", VTK_TRIANGLE)?;
    }
    Ok(())
}

/// Writes CELL_DATA: `label` for every cell as SCALARS (the active array, what
/// ParaView colours by), then the quality arrays when given in a FIELD: VTK's reader
/// keeps only the first SCALARS array of a section, but every FIELD array. A triangle
/// carries the quality of the worst tet (largest K) it bounds, so that the surface shows
/// where the bad tets stand; a listed triangle that bounds no tet gets zeros.
fn write_cell_data(w: &mut dyn Write, mesh: &Mesh, cells: Option<&CellData>, nf: usize) -> std::io::Result<()> {
    let nt = mesh.tets.len();
    if nt + nf == 0 {
        return Ok(());
    }
    writeln!(w, "CELL_DATA {}", nt + nf)?;
    let region = |i: usize| mesh.regions.get(i).copied().unwrap_or(0);
    let marker = |i: usize| mesh.face_markers.get(i).copied().unwrap_or(0);
    write_ints(w, "label", (0..nt).map(region).chain((0..nf).map(marker)))?;
    let Some(c) = cells else { return Ok(()) };
    let worst = if nf > 0 { worst_bounded_tet(mesh, c.k) } else { Vec::new() };
    let on_faces = |values: &[f64]| -> Vec<f64> { worst.iter().map(|t| t.map_or(0.0, |t| values[t])).collect() };
    writeln!(w, "FIELD quality 4")?;
    for (name, values) in [("K", c.k), ("dihedral_min", c.dihedral_min), ("dihedral_max", c.dihedral_max)] {
        writeln!(w, "{} 1 {} double", name, nt + nf)?;
        for &v in values.iter().chain(&on_faces(values)) {
            writeln!(w, "{}", Real(v))?;
        }
    }
    writeln!(w, "inverted 1 {} int", nt + nf)?;
    let faces_inverted = worst.iter().map(|t| t.is_some_and(|t| c.inverted[t]));
    for v in c.inverted.iter().copied().chain(faces_inverted).map(i32::from) {
        writeln!(w, "{}", v)?;
    }
    Ok(())
}

/// For each listed triangle, the tet with the largest K among those it is a face of
/// (None when it bounds no tet). Ties and NaN keep the first tet found. A triangle listed
/// twice (CGAL lists a facet once per side) gets the same tet both times.
pub(crate) fn worst_bounded_tet(mesh: &Mesh, k: &[f64]) -> Vec<Option<usize>> {
    let key = |mut f: [u32; 3]| {
        f.sort_unstable();
        f
    };
    let mut worst: std::collections::HashMap<[u32; 3], Option<usize>> =
        mesh.faces.iter().map(|f| (key(*f), None)).collect();
    for (t, c) in mesh.tets.iter().enumerate() {
        for f in [[c[1], c[2], c[3]], [c[0], c[2], c[3]], [c[0], c[1], c[3]], [c[0], c[1], c[2]]] {
            if let Some(w) = worst.get_mut(&key(f)) {
                if w.is_none_or(|u| k[t] > k[u]) {
                    *w = Some(t);
                }
            }
        }
    }
    mesh.faces.iter().map(|f| worst[&key(*f)]).collect()
}

/// Writes one int SCALARS array, a value per line.
fn write_ints(w: &mut dyn Write, name: &str, values: impl Iterator<Item = i32>) -> std::io::Result<()> {
    writeln!(w, "SCALARS {} int 1\nLOOKUP_TABLE default", name)?;
    for v in values {
        writeln!(w, "{}", v)?;
    }
    Ok(())
}

/// A real printed so VTK can read it back: shortest round-trip digits when finite,
/// ±DBL_MAX otherwise (VTK's ASCII reader cannot parse inf or nan).
pub(crate) struct Real(pub f64);

impl std::fmt::Display for Real {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            x if x.is_finite() => write!(f, "{}", x),
            x if x < 0.0 => write!(f, "{:e}", -f64::MAX),
            _ => write!(f, "{:e}", f64::MAX),
        }
    }
}
