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

pub mod gmsh;
pub mod medit;
pub mod tetgen;
pub mod text;
pub mod vtk;

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// TetGen .node/.ele (+ .face).
    Tetgen,
    /// Medit .mesh (ASCII), as written by CGAL Mesh_3.
    Medit,
    /// Legacy VTK unstructured grid (ASCII).
    Vtk,
    /// Gmsh .msh, 4.1 ASCII (2.2 ASCII is read too).
    Gmsh,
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
            "{}: cannot tell the mesh format from the name (use .node/.ele, .mesh, .vtk, .msh or --format)",
            path.display()
        )))
    }
}

/// Reads a mesh, checks it (`Mesh::validate`) and normalises its orientation.
pub fn read(path: &Path, format: Option<Format>) -> Result<Loaded> {
    let format = Format::for_reading(path, format)?;
    let mut warnings = Vec::new();
    let w = &mut warnings;
    let (mut mesh, shown) = match format {
        Format::Tetgen => {
            let m = tetgen::read(path, w)?;
            (m, tetgen::with_ext(path, "ele"))
        }
        Format::Medit => (medit::read(path, &read_text(path)?, w)?, path.to_path_buf()),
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
    if let Some(w) = normalise_orientation(&mut mesh) {
        warnings.push(format!("{}: {}", shown.display(), w));
    }
    Ok(Loaded { mesh, warnings })
}

/// Reads a whole file as text, naming the file on failure.
pub fn read_text(path: &Path) -> Result<String> {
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
        .filter(|&t| crate::quality::signed_volume(&mesh.tet_points(t)) < 0.0)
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

/// Writes `mesh` to `path` in `format` (default: from the extension). `cells` adds
/// per-tet quality where the format can carry it.
pub fn write(path: &Path, mesh: &Mesh, format: Option<Format>, cells: Option<&CellData>) -> Result<()> {
    let format = format.or_else(|| Format::from_path(path)).ok_or_else(|| {
        Error::Usage(format!(
            "{}: cannot tell the output format from the name (use .node/.ele, .mesh, .vtk, .msh or --format)",
            path.display()
        ))
    })?;
    match format {
        Format::Tetgen => tetgen::write(path, mesh),
        Format::Medit => write_atomic(path, |w| medit::write(w, mesh)),
        Format::Vtk => write_atomic(path, |w| vtk::write(w, mesh, cells)),
        Format::Gmsh => write_atomic(path, |w| gmsh::write(w, mesh)),
    }
}

/// Writes a file atomically: `fill` writes into a temporary file in the destination's
/// directory, which is renamed over `path` only once `fill` succeeded.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let tmp = stage(path, fill)?;
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// Fills a temporary file beside `path` and returns it, complete and synced, for the
/// caller to rename into place (several files can be staged, then renamed together).
pub fn stage<F>(path: &Path, fill: F) -> Result<tempfile::NamedTempFile>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = tempfile::NamedTempFile::new_in(&dir).map_err(|e| Error::io(path, e))?;
    let mut w = BufWriter::new(tmp);
    fill(&mut w).and_then(|_| w.flush()).map_err(|e| Error::io(path, e))?;
    let tmp = w.into_inner().map_err(|e| Error::io(path, e.into_error()))?;
    make_readable(&tmp).map_err(|e| Error::io(path, e))?;
    tmp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    Ok(tmp)
}

/// Gives a staged file the usual rw-r--r-- mode (temporary files start private).
#[cfg(unix)]
fn make_readable(tmp: &tempfile::NamedTempFile) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn make_readable(_: &tempfile::NamedTempFile) -> std::io::Result<()> {
    Ok(())
}

/// True when `output` would overwrite one of the files that make up the mesh `input`
/// (for TetGen, any of its .node/.ele/.face files).
pub fn same_file(input: &Path, output: &Path) -> bool {
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    let out = match canon(output) {
        Some(o) => o,
        None => return false,
    };
    let mut candidates = vec![input.to_path_buf()];
    if Format::from_path(input).is_none() || Format::from_path(input) == Some(Format::Tetgen) {
        candidates.extend(["node", "ele", "face"].map(|e| tetgen::with_ext(input, e)));
    }
    candidates.iter().filter_map(|c| canon(c)).any(|c| c == out)
}
