//! The legacy VTK reader (see the module docs of `crate::io::vtk`).

use std::borrow::Cow;
use std::path::Path;

use super::{VTK_TETRA, VTK_TRIANGLE};
use crate::error::{Error, Result};
use crate::io::text::{and_list, capacity, check_distinct_at, check_final_newline, count_of, parse_f64, Tokens};
use crate::mesh::Mesh;

mod attributes;
use attributes::*;

/// Stands for a point index that was out of range where it was read (see `Cells::bad`).
const BAD_INDEX: u32 = u32::MAX;

/// The cells of a `CELLS` section, in either layout.
#[derive(Default)]
struct Cells {
    /// Cell i lists `conn[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<usize>,
    /// Point indices; `BAD_INDEX` where the file's value was out of range.
    conn: Vec<u32>,
    /// Out-of-range entries: (position in `conn`, line, value as written). Kept aside
    /// because only kept cells (tets, triangles) must refer to valid points.
    bad: Vec<(usize, usize, i64)>,
    /// The line each cell's point list starts on.
    lines: Vec<usize>,
}

/// Which data set an attribute section describes.
#[derive(Clone, Copy, PartialEq)]
enum Attr {
    Point,
    Cell,
}

/// Everything read so far.
#[derive(Default)]
struct Grid {
    points: Option<Vec<[f64; 3]>>,
    cells: Option<Cells>,
    /// Cell types with the line each was read on.
    types: Option<Vec<(i64, usize)>>,
    /// The `label` cell array (one value per cell, all types).
    cell_labels: Option<Vec<i32>>,
    /// The `vertex_ref` point array.
    point_refs: Option<Vec<i32>>,
    /// The attribute section being read, with its tuple count.
    attr: Option<(Attr, usize)>,
    /// The last section keyword read and its line, to explain a surplus value.
    last: Option<(String, usize)>,
}

/// Reads a legacy ASCII VTK unstructured grid from `text` (the contents of `path`);
/// findings that do not stop the read are pushed onto `warnings`.
pub fn read(path: &Path, text: &str, warnings: &mut Vec<String>) -> Result<Mesh> {
    let original = text;
    let text = strip_metadata(text);
    let mut t = Tokens::new(path, &text, None);
    let title = header(&mut t, &text)?;
    dataset(&mut t)?;
    let mut grid = Grid::default();
    let mut empty = None;
    while let Some(word) = t.next_opt() {
        let line = t.line();
        section(&mut t, &mut grid, word, text.len())?;
        let upper = word.to_ascii_uppercase();
        empty = no_array(path, empty, &upper, line, warnings);
        grid.last = Some((upper, line));
    }
    if let Some((section, line)) = empty {
        warnings.push(empty_attributes(path, &section, line));
    }
    check_final_newline(path, original, None, |_| false, warnings)?;
    grid.into_mesh(path, title, t.line(), warnings)
}

/// Tracks attribute sections (`CELL_DATA n`, `POINT_DATA n`) that no array follows:
/// `open` is the last such section while no array came after it, `word` the keyword just
/// read (at `line`). Returns what stays open, pushing a warning for a section closed empty.
fn no_array(
    path: &Path,
    open: Option<(String, usize)>,
    word: &str,
    line: usize,
    warnings: &mut Vec<String>,
) -> Option<(String, usize)> {
    const ARRAYS: [&str; 11] = [
        "SCALARS",
        "FIELD",
        "VECTORS",
        "NORMALS",
        "TENSORS",
        "TENSORS6",
        "TEXTURE_COORDINATES",
        "COLOR_SCALARS",
        "LOOKUP_TABLE",
        "GLOBAL_IDS",
        "PEDIGREE_IDS",
    ];
    if ARRAYS.contains(&word) {
        return None;
    }
    if let Some((section, at)) = open {
        warnings.push(empty_attributes(path, &section, at));
    }
    (word == "CELL_DATA" || word == "POINT_DATA").then(|| (word.to_string(), line))
}

/// The warning for an attribute section without arrays: VTK's writers never write one,
/// so the file may have been cut right after it (legacy VTK has no end marker).
fn empty_attributes(path: &Path, section: &str, line: usize) -> String {
    format!(
        "{}:{}: {} is followed by no array; VTK writers never write an empty one, so check that the file is complete (labels and vertex refs after it would be lost)",
        path.display(),
        line,
        section
    )
}

/// Blanks `METADATA` blocks (from the keyword line to the next blank line), keeping
/// line numbers: their content is free-form and of no use to tetbound.
fn strip_metadata(text: &str) -> Cow<'_, str> {
    if !text.contains("METADATA") && !text.contains("metadata") {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut inside = false;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if inside {
            inside = !l.is_empty();
        } else if i >= 2 && l.eq_ignore_ascii_case("METADATA") {
            inside = true;
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    Cow::Owned(out)
}

/// Reads lines 1-3: the `# vtk DataFile Version` line, the title (returned, trimmed,
/// None when blank) and `ASCII`.
fn header(t: &mut Tokens, text: &str) -> Result<Option<String>> {
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    let ok = first.trim_start().get(..22).is_some_and(|s| s.eq_ignore_ascii_case("# vtk DataFile Version"));
    if !ok {
        let msg = format!("not a legacy VTK file: expected '# vtk DataFile Version x.y', found '{}'", excerpt(first));
        return Err(Error::parse(t.file(), 1, msg));
    }
    t.next_opt();
    t.skip_line();
    let title = lines.next().unwrap_or("").trim_matches(|c: char| c.is_ascii_whitespace());
    if !title.is_empty() {
        t.next_opt();
        t.skip_line();
    }
    let encoding = t.next("'ASCII' (line 3)")?;
    if encoding.eq_ignore_ascii_case("BINARY") {
        return Err(t.err("binary VTK is not supported: save the file as ASCII legacy VTK"));
    }
    if !encoding.eq_ignore_ascii_case("ASCII") {
        return Err(t.err(format!("expected 'ASCII' or 'BINARY', found '{}'", excerpt(encoding))));
    }
    Ok((!title.is_empty()).then(|| title.to_string()))
}

/// At most 60 characters of `s`, for quoting in an error message.
fn excerpt(s: &str) -> String {
    s.chars().take(60).collect()
}

/// Reads `DATASET UNSTRUCTURED_GRID`, the only data set type tetbound reads.
fn dataset(t: &mut Tokens) -> Result<()> {
    keyword(t, "DATASET")?;
    let kind = t.next("the data set type")?;
    if !kind.eq_ignore_ascii_case("UNSTRUCTURED_GRID") {
        return Err(t.err(format!("only DATASET UNSTRUCTURED_GRID holds tetrahedra; found DATASET {}", kind)));
    }
    Ok(())
}

/// Expects the keyword `word` next, in any letter case.
fn keyword(t: &mut Tokens, word: &str) -> Result<()> {
    let tok = t.next(word)?;
    if !tok.eq_ignore_ascii_case(word) {
        return Err(t.err(format!("expected '{}', found '{}'", word, tok)));
    }
    Ok(())
}

/// Dispatches one top-level keyword `word` (already read).
fn section(t: &mut Tokens, grid: &mut Grid, word: &str, len: usize) -> Result<()> {
    match word.to_ascii_uppercase().as_str() {
        "POINTS" => read_points(t, grid, len),
        "CELLS" => read_cells(t, grid, len),
        "CELL_TYPES" => read_types(t, grid, len),
        "CELL_DATA" => start_attributes(t, grid, Attr::Cell),
        "POINT_DATA" => start_attributes(t, grid, Attr::Point),
        "FIELD" => read_field(t, grid, len),
        "SCALARS" => read_scalars(t, grid, len),
        "VECTORS" | "NORMALS" | "TENSORS" | "TENSORS6" | "TEXTURE_COORDINATES" | "COLOR_SCALARS"
        | "LOOKUP_TABLE" | "GLOBAL_IDS" | "PEDIGREE_IDS" => skip_attribute(t, grid, word),
        _ if parse_f64(word).is_some() => Err(t.err(surplus(grid, word))),
        _ => Err(t.err(format!(
            "expected a section keyword (POINTS, CELLS, CELL_TYPES, CELL_DATA, POINT_DATA, SCALARS, FIELD...), found '{}'",
            excerpt(word)
        ))),
    }
}

/// The message for a number found where a section keyword belongs.
fn surplus(grid: &Grid, word: &str) -> String {
    match &grid.last {
        Some((section, line)) => format!(
            "found the value '{}' where a section keyword belongs: the {} section (line {}) holds more values than it declares",
            excerpt(word),
            section,
            line
        ),
        None => format!("found the value '{}' where a section keyword belongs", excerpt(word)),
    }
}

/// Reads `POINTS n type` and its 3n coordinates.
fn read_points(t: &mut Tokens, grid: &mut Grid, len: usize) -> Result<()> {
    if grid.points.is_some() {
        return Err(t.err("a second POINTS section"));
    }
    let n = t.count("the number of points", u32::MAX as usize - 1)?;
    t.next("the point data type")?;
    let mut points = Vec::with_capacity(capacity(n, len, 6));
    for _ in 0..n {
        points.push([t.f64("a point coordinate")?, t.f64("a point coordinate")?, t.f64("a point coordinate")?]);
    }
    grid.points = Some(points);
    Ok(())
}

/// Reads `CELLS a b` in whichever layout follows: `OFFSETS` next means VTK 5.1.
fn read_cells(t: &mut Tokens, grid: &mut Grid, len: usize) -> Result<()> {
    if grid.cells.is_some() {
        return Err(t.err("a second CELLS section"));
    }
    let a = t.count("the number of cells", u32::MAX as usize)?;
    let b = t.count("the size of the cell list", usize::MAX >> 1)?;
    let n_points = grid.points.as_ref().map(Vec::len);
    let cells = match t.peek() {
        Some(w) if w.eq_ignore_ascii_case("OFFSETS") => cells_51(t, a, b, n_points, len)?,
        _ => cells_classic(t, a, b, n_points, len)?,
    };
    grid.cells = Some(cells);
    Ok(())
}

/// Reads `n` classic cell rows (`npts i0 i1 ...`) holding `size` numbers in all.
fn cells_classic(t: &mut Tokens, n: usize, size: usize, n_points: Option<usize>, len: usize) -> Result<Cells> {
    let mut cells = Cells { offsets: Vec::with_capacity(capacity(n, len, 2) + 1), ..Cells::default() };
    cells.conn.reserve(capacity(size, len, 2));
    cells.offsets.push(0);
    let mut used = 0usize;
    for i in 0..n {
        let npts = t.count("the number of points of a cell", usize::MAX >> 1)?;
        cells.lines.push(t.line());
        used = used.saturating_add(npts).saturating_add(1);
        if used > size {
            return Err(t.err(format!("cell {} overruns the CELLS size {} (it lists {} points)", i, size, npts)));
        }
        for _ in 0..npts {
            point_index(t, &mut cells, n_points)?;
        }
        cells.offsets.push(cells.conn.len());
    }
    if used != size {
        return Err(t.err(format!("CELLS declares size {} but its {} cells hold {} numbers", size, n, used)));
    }
    Ok(cells)
}

/// Reads the VTK 5.1 layout: `OFFSETS type` with `n_offsets` values, then
/// `CONNECTIVITY type` with `n_conn` point indices.
fn cells_51(t: &mut Tokens, n_offsets: usize, n_conn: usize, n_points: Option<usize>, len: usize) -> Result<Cells> {
    keyword(t, "OFFSETS")?;
    t.next("the offsets data type")?;
    let mut cells = Cells { offsets: Vec::with_capacity(capacity(n_offsets, len, 2)), ..Cells::default() };
    for i in 0..n_offsets {
        let last = cells.offsets.last().copied().unwrap_or(0);
        let v = t.count("a cell offset", n_conn)?;
        if (i == 0 && v != 0) || v < last {
            return Err(t.err(format!("cell offset {} is out of order (offsets start at 0 and never decrease)", v)));
        }
        cells.offsets.push(v);
    }
    let end = cells.offsets.last().copied().unwrap_or(0);
    if end != n_conn {
        return Err(
            t.err(format!("the last cell offset is {} but CELLS declares {} connectivity entries", end, n_conn))
        );
    }
    if cells.offsets.is_empty() {
        cells.offsets.push(0);
    }
    keyword(t, "CONNECTIVITY")?;
    t.next("the connectivity data type")?;
    cells.conn.reserve(capacity(n_conn, len, 2));
    cells.lines.reserve(cells.offsets.len() - 1);
    for k in 0..n_conn {
        point_index(t, &mut cells, n_points)?;
        while cells.lines.len() + 1 < cells.offsets.len() && cells.offsets[cells.lines.len()] == k {
            cells.lines.push(t.line());
        }
    }
    while cells.lines.len() + 1 < cells.offsets.len() {
        cells.lines.push(t.line());
    }
    Ok(cells)
}

/// Reads one point index into `cells`, recording it aside when out of range.
fn point_index(t: &mut Tokens, cells: &mut Cells, n_points: Option<usize>) -> Result<()> {
    let v = t.i64("a point index")?;
    let limit = n_points.map_or(BAD_INDEX as i64, |n| n as i64);
    if (0..limit).contains(&v) {
        cells.conn.push(v as u32);
    } else {
        cells.bad.push((cells.conn.len(), t.line(), v));
        cells.conn.push(BAD_INDEX);
    }
    Ok(())
}

/// The number of cells read so far, if `CELLS` came.
fn n_cells(grid: &Grid) -> Option<usize> {
    grid.cells.as_ref().map(|c| c.offsets.len() - 1)
}

/// Reads `CELL_TYPES n` and one type per cell.
fn read_types(t: &mut Tokens, grid: &mut Grid, len: usize) -> Result<()> {
    if grid.types.is_some() {
        return Err(t.err("a second CELL_TYPES section"));
    }
    let n = t.count("the number of cell types", u32::MAX as usize)?;
    if let Some(m) = n_cells(grid).filter(|&m| m != n) {
        return Err(t.err(format!("CELL_TYPES lists {} cells but CELLS has {}", n, m)));
    }
    let mut types = Vec::with_capacity(capacity(n, len, 2));
    for _ in 0..n {
        let ty = t.i64("a cell type")?;
        types.push((ty, t.line()));
    }
    grid.types = Some(types);
    Ok(())
}

impl Grid {
    /// Builds the mesh: keeps tets and triangles, attaches labels, checks counts.
    /// Missing sections are named at `last`, the file's last line: a file cut between
    /// sections ends there.
    fn into_mesh(
        self,
        path: &Path,
        generator: Option<String>,
        last: usize,
        warnings: &mut Vec<String>,
    ) -> Result<Mesh> {
        let missing = |what: &str| Error::parse(path, last, format!("{} before the end of the file", what));
        let points = self.points.ok_or_else(|| missing("no POINTS section"))?;
        let cells = self.cells.ok_or_else(|| missing("no CELLS section"))?;
        let types = self.types.ok_or_else(|| missing("CELLS without CELL_TYPES"))?;
        let n = cells.offsets.len() - 1;
        if types.len() != n {
            return Err(Error::parse(path, 0, format!("CELL_TYPES lists {} cells but CELLS has {}", types.len(), n)));
        }
        check_types(path, &cells, &types, warnings)?;
        let labels = check_len(path, self.cell_labels, n, "cell array 'label'")?;
        let refs = check_len(path, self.point_refs, points.len(), "point array 'vertex_ref'")?;
        let mut mesh =
            Mesh { vertex_refs: refs.unwrap_or_else(|| vec![0; points.len()]), generator, ..Mesh::default() };
        mesh.vertices = points;
        for (i, &(ty, line)) in types.iter().enumerate() {
            let label = labels.as_ref().and_then(|l| l.get(i)).copied().unwrap_or(0);
            if ty == VTK_TETRA {
                mesh.tets.push(cell::<4>(path, &cells, i, line)?);
                mesh.regions.push(label);
            } else if ty == VTK_TRIANGLE {
                mesh.faces.push(cell::<3>(path, &cells, i, line)?);
                mesh.face_markers.push(label);
            }
        }
        Ok(mesh)
    }
}

/// What tetbound knows of a VTK cell type: its dimension, its name (singular, plural)
/// and its number of points when fixed.
struct Kind {
    dim: u8,
    singular: &'static str,
    plural: &'static str,
    points: Option<usize>,
}

/// The kind of VTK cell type `ty` (vtkCellType.h), None for a type VTK does not define.
fn kind(ty: i64) -> Option<Kind> {
    let k = |dim, singular, plural, points| Some(Kind { dim, singular, plural, points });
    match ty {
        0 => k(0, "empty cell", "empty cells", Some(0)),
        1 => k(0, "vertex", "vertices", Some(1)),
        2 => k(0, "poly-vertex", "poly-vertices", None),
        3 => k(1, "line", "lines", Some(2)),
        4 => k(1, "polyline", "polylines", None),
        5 => k(2, "triangle", "triangles", Some(3)),
        6 => k(2, "triangle strip", "triangle strips", None),
        7 => k(2, "polygon", "polygons", None),
        8 => k(2, "pixel", "pixels", Some(4)),
        9 => k(2, "quad", "quads", Some(4)),
        10 => k(3, "tet", "tets", Some(4)),
        11 => k(3, "voxel", "voxels", Some(8)),
        12 => k(3, "hexahedron", "hexahedra", Some(8)),
        13 => k(3, "wedge", "wedges", Some(6)),
        14 => k(3, "pyramid", "pyramids", Some(5)),
        15 => k(3, "pentagonal prism", "pentagonal prisms", Some(10)),
        16 => k(3, "hexagonal prism", "hexagonal prisms", Some(12)),
        21 | 35 | 51 | 60 | 68 | 75 => k(1, "higher-order curve", "higher-order curves", None),
        22 | 23 | 28 | 30 | 34 | 36 | 52..=54 | 61..=63 | 69 | 70 | 76 | 77 => {
            k(2, "higher-order surface cell", "higher-order surface cells", None)
        }
        24 => k(3, "quadratic tet", "quadratic tets", Some(10)),
        71 | 78 | 64 => k(3, "higher-order tet", "higher-order tets", None),
        25..=27 | 29 | 31..=33 | 37 | 41 | 42 | 55 | 56 | 65..=67 | 72..=74 | 79..=81 => {
            k(3, "higher-order or polyhedral volume cell", "higher-order or polyhedral volume cells", None)
        }
        _ => None,
    }
}

/// Refuses unknown cell types, cells of a fixed-size type with another point count, and
/// volume cells other than tets (counting each type); says which other cells are skipped.
fn check_types(path: &Path, cells: &Cells, types: &[(i64, usize)], warnings: &mut Vec<String>) -> Result<()> {
    let mut found: std::collections::BTreeMap<i64, (usize, usize)> = Default::default();
    for (i, &(ty, line)) in types.iter().enumerate() {
        let k = kind(ty).ok_or_else(|| {
            Error::parse(
                path,
                line,
                format!("cell {} has type {}, which VTK does not define: tetbound cannot tell what it holds", i, ty),
            )
        })?;
        let npts = cells.offsets[i + 1] - cells.offsets[i];
        if k.points.is_some_and(|p| p != npts) && ty != VTK_TETRA && ty != VTK_TRIANGLE {
            let msg = format!("cell {} is a {} (type {}) but lists {} points", i, k.singular, ty, npts);
            return Err(Error::parse(path, line, msg));
        }
        found.entry(ty).or_insert((0, line)).0 += 1;
    }
    let n_tets = found.get(&VTK_TETRA).map_or(0, |f| f.0);
    let describe = |volume: bool| {
        let picked: Vec<_> = found
            .iter()
            .filter_map(|(&ty, &f)| kind(ty).map(|k| (ty, f, k)))
            .filter(|(ty, _, k)| *ty != VTK_TETRA && *ty != VTK_TRIANGLE && (k.dim == 3) == volume)
            .collect();
        let parts: Vec<String> = picked
            .iter()
            .enumerate()
            .map(|(j, (ty, f, k))| {
                format!("{} ({}type {})", count_of(f.0, k.singular, k.plural), if j == 0 { "VTK " } else { "" }, ty)
            })
            .collect();
        (and_list(&parts), picked.iter().map(|p| p.1 .1).min())
    };
    if let (what, Some(line)) = describe(true) {
        return Err(crate::io::text::other_volume_cells(path, line, &what, n_tets));
    }
    if let (what, Some(line)) = describe(false) {
        warnings.push(crate::io::text::skipped_cells(path, line, &what));
    }
    Ok(())
}

/// Checks that an optional array read has `n` values.
fn check_len(path: &Path, values: Option<Vec<i32>>, n: usize, what: &str) -> Result<Option<Vec<i32>>> {
    match values {
        Some(v) if v.len() != n => {
            Err(Error::parse(path, 0, format!("{} has {} values, expected {}", what, v.len(), n)))
        }
        other => Ok(other),
    }
}

/// Cell `i` as an N-point cell (tet or triangle), whose type was read at `line`.
fn cell<const N: usize>(path: &Path, cells: &Cells, i: usize, line: usize) -> Result<[u32; N]> {
    let kind = if N == 4 { "tetrahedron (type 10)" } else { "triangle (type 5)" };
    let (start, end) = (cells.offsets[i], cells.offsets[i + 1]);
    let ids = &cells.conn[start..end];
    let out: [u32; N] = ids.try_into().map_err(|_| {
        Error::parse(path, line, format!("cell {} is a {} but lists {} points, not {}", i, kind, ids.len(), N))
    })?;
    if let Some(k) = out.iter().position(|&v| v == BAD_INDEX) {
        let (line, v) = bad_entry(cells, start + k);
        let msg =
            format!("cell {}, a {}, refers to point {}, which does not exist (points are numbered from 0)", i, kind, v);
        return Err(Error::parse(path, line, msg));
    }
    let at = cells.lines.get(i).copied().unwrap_or(line);
    check_distinct_at(path, at, &format!("cell {}, a {},", i, kind), &out, 0)?;
    Ok(out)
}

/// Line and value of the out-of-range entry at position `pos` of the connectivity.
fn bad_entry(cells: &Cells, pos: usize) -> (usize, i64) {
    match cells.bad.binary_search_by_key(&pos, |b| b.0) {
        Ok(k) => (cells.bad[k].1, cells.bad[k].2),
        Err(_) => (0, BAD_INDEX as i64),
    }
}
