//! Mesh file formats, one module each, picked by extension (or `--format`).
//!
//! | format | read | write | extension |
//! |---|---|---|---|
//! | TetGen `.node`/`.ele`/`.face` | yes | yes | `.node`, `.ele`, `.face` or the prefix |
//! | Medit `.mesh` (as CGAL Mesh_3 writes it) | yes | yes | `.mesh` |
//! | legacy VTK unstructured grid, ASCII | yes | yes, with per-tet quality | `.vtk` |
//! | Gmsh `.msh` 4.1 ASCII (and 2.2 ASCII read) | yes | 4.1 | `.msh` |
//!
//! Every reader returns tets in tetbound's orientation (positive determinant, see
//! `crate::mesh`); all four formats share it natively. When most tets of a file are
//! negative, the file is taken as consistently inverted: every tet is flipped and a
//! warning says so. Every write goes to a temporary file beside the destination,
//! renamed into place only once complete, so a failed run leaves no partial output.

pub mod atomic;
pub mod files;
pub mod gmsh;
pub mod medit;
pub mod picture;
pub mod pins;
pub mod tetgen;
pub mod text;
pub mod trimesh;
pub mod vtk;
pub mod vtu;

use std::path::Path;

pub use atomic::{commit, stage, write_atomic};

use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TetGen .node/.ele (+ .face).
    Tetgen,
    /// Medit .mesh (ASCII), as written by CGAL Mesh_3.
    Medit,
    /// Legacy VTK unstructured grid (ASCII).
    Vtk,
    /// Gmsh .msh, 4.1 ASCII (2.2 ASCII is read too).
    Gmsh,
    /// VTK XML unstructured grid (.vtu, ASCII): written, not read.
    Vtu,
}

/// Per-tet quality written alongside the mesh by formats that can hold cell data (VTK).
pub struct CellData<'a> {
    /// Aspect-ratio distortion K per tet.
    pub k: &'a [f64],
    /// Smallest dihedral angle per tet, degrees.
    pub dihedral_min: &'a [f64],
    /// Largest dihedral angle per tet, degrees.
    pub dihedral_max: &'a [f64],
    /// Whether the tet is inverted or degenerate (det <= 0).
    pub inverted: &'a [bool],
}

/// A mesh read from a file, with what the reader wants the user to know.
pub struct Loaded {
    pub mesh: Mesh,
    /// Non-fatal findings (e.g. "consistently inverted, flipped on read").
    pub warnings: Vec<String>,
}

impl Format {
    /// The format named by `path`'s extension, or None.
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "node" | "ele" | "face" => Some(Format::Tetgen),
            "mesh" => Some(Format::Medit),
            "vtk" => Some(Format::Vtk),
            "msh" => Some(Format::Gmsh),
            "vtu" => Some(Format::Vtu),
            _ => None,
        }
    }

    /// The format for reading `path`: the override, else the extension, else a TetGen
    /// prefix (`mesh.1` with `mesh.1.node` beside it).
    fn for_reading(path: &Path, format: Option<Format>) -> Result<Format> {
        if let Some(f) = format.or_else(|| Format::from_path(path)) {
            return Ok(f);
        }
        if tetgen::with_ext(path, "node").exists() {
            return Ok(Format::Tetgen);
        }
        Err(Error::Usage(format!(
            "{}: cannot tell the mesh format from the name (use .node/.ele or a TetGen prefix, .mesh, .vtk, .msh, or --format / --from)",
            path.display()
        )))
    }
}

impl Format {
    /// The format for writing `path`: the override, else the extension; a name whose
    /// extension is a number (`mesh.1`, as TetGen names its outputs) is a TetGen prefix.
    /// `flag` names the override in the error (`--to`).
    pub(crate) fn for_writing(path: &Path, format: Option<Format>, flag: &str) -> Result<Format> {
        if let Some(f) = format.or_else(|| Format::from_path(path)) {
            return Ok(f);
        }
        let numbered = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| !e.is_empty() && e.bytes().all(|b| b.is_ascii_digit()));
        if numbered {
            return Ok(Format::Tetgen);
        }
        Err(Error::Usage(format!(
            "{}: cannot tell the output format from the name (use .node/.ele or a TetGen prefix such as mesh.1, .mesh, .vtk, .msh, or {} FORMAT)",
            path.display(),
            flag
        )))
    }
}

/// Checks, before any work, that a mesh can be written to `path` in `format`: the
/// format is known, and every file it will write can be created (their directory exists
/// and is writable, none is a directory). Returns the files it will write.
pub fn check_mesh_output(path: &Path, format: Option<Format>, flag: &str) -> Result<Vec<std::path::PathBuf>> {
    let format = Format::for_writing(path, format, flag)?;
    let written = files::mesh_files(path, format);
    for f in &written {
        atomic::check_writable(f)?;
    }
    Ok(written)
}

/// Reads a mesh, checks it (`Mesh::validate`) and normalises its orientation.
pub fn read(path: &Path, format: Option<Format>) -> Result<Loaded> {
    let (mut loaded, shown) = read_checked(path, format)?;
    if let Some(w) = normalise_orientation(&mut loaded.mesh) {
        loaded.warnings.push(format!("{}: {}", shown.display(), w));
    }
    Ok(loaded)
}

/// A map's pair of meshes (`tetbound project`): both read and checked as `read` does, with
/// their tets' vertex order as written, since a map's orientation is relative to its rest
/// mesh (a mirrored map is all inverted, not a file to flip). When the rest mesh is
/// consistently inverted, both are flipped alike, so that they stay one map.
pub fn read_map(rest: &Path, mapped: &Path, format: Option<Format>) -> Result<(Loaded, Loaded)> {
    let (mut r, shown) = read_checked(rest, format)?;
    let (mut m, _) = read_checked(mapped, format)?;
    if let Some(w) = normalise_orientation(&mut r.mesh) {
        m.mesh.flip_all();
        r.warnings.push(format!("{}: {} (and so was every tet of {})", shown.display(), w, mapped.display()));
    }
    Ok((r, m))
}

/// Reads and validates a mesh; returns it with the file to name in messages.
fn read_checked(path: &Path, format: Option<Format>) -> Result<(Loaded, std::path::PathBuf)> {
    let format = Format::for_reading(path, format)?;
    let mut warnings = Vec::new();
    let w = &mut warnings;
    let (mesh, shown) = match format {
        Format::Tetgen => {
            let m = tetgen::read(path, w)?;
            (m, tetgen::with_ext(path, "ele"))
        }
        Format::Medit => (medit::read(path, &read_text(path)?, w)?, path.to_path_buf()),
        Format::Vtu => {
            return Err(Error::Usage(format!(
                "{}: tetbound writes VTU (XML) files but does not read them; give it the mesh as .vtk, .mesh, .msh or TetGen .node/.ele",
                path.display()
            )))
        }
        other => {
            // binary VTK/Gmsh files start with an ASCII header that the readers refuse
            // clearly; lossy decoding lets them see it
            let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
            let text = String::from_utf8_lossy(&bytes);
            let m = match other {
                Format::Vtk => vtk::read(path, &text, w)?,
                _ => gmsh::read(path, &text, w)?,
            };
            (m, path.to_path_buf())
        }
    };
    mesh.validate(&shown)?;
    Ok((Loaded { mesh, warnings }, shown))
}

/// Reads a whole file as text, naming the file on failure.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    String::from_utf8(bytes).map_err(|e| {
        let line = e.as_bytes()[..e.utf8_error().valid_up_to()].iter().filter(|b| **b == b'\n').count() + 1;
        Error::parse(path, line, "not a text file (invalid UTF-8)")
    })
}

/// Flips every tet when most are negatively oriented; returns a warning if it did.
fn normalise_orientation(mesh: &mut Mesh) -> Option<String> {
    use rayon::prelude::*;
    let negative = (0..mesh.tets.len())
        .into_par_iter()
        .filter(|&t| crate::measure::quality::signed_volume(&mesh.tet_points(t)) < 0.0)
        .count();
    if negative * 2 <= mesh.tets.len() {
        return None;
    }
    mesh.flip_all();
    Some(format!(
        "{} of {} tets are negatively oriented: the file looks consistently inverted; every tet was flipped on read",
        negative,
        mesh.tets.len()
    ))
}

/// Writes `mesh` with its per-tet quality (K, dihedral angles, inverted) as cell data,
/// in formats that can hold it (VTK). A VTK file holds the tets alone unless `faces`
/// asks for the listed triangles too; the other formats always keep them (in sections of
/// their own, which viewers show apart from the tets).
pub fn write_with_quality(path: &Path, mesh: &Mesh, format: Option<Format>, faces: bool) -> Result<()> {
    write_with_tet_quality(path, mesh, &crate::measure::quality::mesh_quality(mesh), format, faces)
}

/// `write_with_quality` with the mesh's per-tet quality `q` already computed
/// (`crate::measure::quality::mesh_quality` of this mesh, one entry per tet).
pub fn write_with_tet_quality(
    path: &Path,
    mesh: &Mesh,
    q: &[crate::measure::quality::TetQuality],
    format: Option<Format>,
    faces: bool,
) -> Result<()> {
    let k: Vec<f64> = q.iter().map(|t| t.k).collect();
    let dmin: Vec<f64> = q.iter().map(|t| t.dihedral_min).collect();
    let dmax: Vec<f64> = q.iter().map(|t| t.dihedral_max).collect();
    let inv: Vec<bool> = q.iter().map(|t| t.inverted()).collect();
    let cells = CellData { k: &k, dihedral_min: &dmin, dihedral_max: &dmax, inverted: &inv };
    write_as(path, mesh, format, Some(&cells), faces)
}

/// Writes a map's output mesh with `k` as each tet's K (a map's distortion relative to
/// its rest tet, `tetbound project`) and the mesh's own dihedral angles and orientation.
pub fn write_with_map_quality(path: &Path, mesh: &Mesh, k: &[f64], format: Option<Format>, faces: bool) -> Result<()> {
    let q = crate::measure::quality::mesh_quality(mesh);
    let dmin: Vec<f64> = q.iter().map(|t| t.dihedral_min).collect();
    let dmax: Vec<f64> = q.iter().map(|t| t.dihedral_max).collect();
    let inv: Vec<bool> = q.iter().map(|t| t.inverted()).collect();
    let cells = CellData { k, dihedral_min: &dmin, dihedral_max: &dmax, inverted: &inv };
    write_as(path, mesh, format, Some(&cells), faces)
}

/// Writes `mesh` to `path` in `format` (default: from the extension). `cells` adds
/// per-tet quality where the format can carry it.
pub fn write(path: &Path, mesh: &Mesh, format: Option<Format>, cells: Option<&CellData>) -> Result<()> {
    write_as(path, mesh, format, cells, true)
}

/// `write`, with the choice of VTK's triangles.
fn write_as(path: &Path, mesh: &Mesh, format: Option<Format>, cells: Option<&CellData>, faces: bool) -> Result<()> {
    match Format::for_writing(path, format, "--to")? {
        Format::Tetgen => tetgen::write(path, mesh),
        Format::Medit => write_atomic(path, |w| medit::write(w, mesh)),
        Format::Vtk => write_atomic(path, |w| vtk::write(w, mesh, cells, faces)),
        Format::Gmsh => write_atomic(path, |w| gmsh::write(w, mesh)),
        Format::Vtu => write_atomic(path, |w| vtu::write(w, mesh, cells, faces)),
    }
}
