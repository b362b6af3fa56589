//! Legacy VTK files (`.vtk`), ASCII, `DATASET UNSTRUCTURED_GRID`.
//!
//! Read: `POINTS` (any numeric type name), `CELLS` in the classic layout (`CELLS n size`
//! then one `npts i0 i1 ...` row per cell) and in the VTK 5.1 layout (`CELLS nOffsets
//! nConn` then `OFFSETS` and `CONNECTIVITY` arrays), `CELL_TYPES`, and the attribute
//! sections `CELL_DATA` / `POINT_DATA`. Cells of type 10 (tetrahedron) become tets and
//! cells of type 5 (triangle) listed faces. Any other volume cell (hexahedron, wedge,
//! pyramid, voxel, quadratic or higher-order cells...) is an error that counts each type
//! found, since reading the tets alone would drop part of the mesh; 0-D, 1-D and other
//! 2-D cells (vertices, lines, quads, polygons...) are skipped with their data and a
//! warning that counts them; a cell type VTK does not define is an error. A cell of a
//! fixed-size type listing another number of points, and a tet or triangle listing a
//! point twice, are errors naming the line of the cell. Among the attribute arrays (`SCALARS` or arrays of a `FIELD`), an integer cell
//! array named `label` gives tet regions and triangle markers, an integer point array
//! named `vertex_ref` gives vertex references; all other arrays are skipped (`VECTORS`,
//! `NORMALS`, `TENSORS`, `TEXTURE_COORDINATES`, `COLOR_SCALARS`, `LOOKUP_TABLE`,
//! `GLOBAL_IDS`, `PEDIGREE_IDS` included). `METADATA` blocks (VTK 9 writes them after
//! arrays) are ignored. Keywords are case-insensitive, array names are not. Point indices
//! are 0-based. The title line (line 2) becomes `Mesh::generator` when not blank.
//! Binary files are refused with a clear error.
//!
//! Truncation and surplus: a declared count the data does not fill is an error naming
//! the line, and so is a value beyond a section's count (it stands where the next
//! section keyword belongs). VTK's writers end every file with a newline and the last
//! line of a legacy file always carries data, so a file without a final newline is an
//! error ("looks truncated"): a cut number (cell type 10 cut to 1) still parses. Legacy
//! VTK has no end marker: a file cut exactly between two sections reads as a shorter valid
//! file, except that a `CELL_DATA` / `POINT_DATA` header followed by no array is warned
//! about (writers never write one empty).
//!
//! Written files are version 3.0 (readable by every VTK and ParaView): points in
//! shortest round-trip decimal, the tets (then the listed triangles, when asked for), and
//! cell arrays `label` (region or marker, as SCALARS) and, with quality, a FIELD of `K`,
//! `dihedral_min`, `dihedral_max`, `inverted` (a triangle carries the values of the worst
//! tet it bounds; a FIELD because VTK's reader keeps only the first SCALARS array of a
//! section), plus the point array `vertex_ref`. The ASCII VTK
//! reader cannot parse `inf` or `nan`, so a non-finite value (the K of a degenerate
//! tet) is written as ±1.7976931348623157e308 (DBL_MAX; NaN as +DBL_MAX).

use std::borrow::Cow;
use std::io::Write;
use std::path::Path;

use super::text::{and_list, capacity, check_distinct_at, check_final_newline, count_of, parse_f64, Tokens};
use super::CellData;
use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// VTK cell type of a triangle.
const VTK_TRIANGLE: i64 = 5;
/// VTK cell type of a (linear) tetrahedron.
const VTK_TETRA: i64 = 10;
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

/// Starts a `CELL_DATA n` or `POINT_DATA n` section; n must match the cell or point count.
fn start_attributes(t: &mut Tokens, grid: &mut Grid, attr: Attr) -> Result<()> {
    let n = t.count("the number of tuples", usize::MAX >> 1)?;
    let known = match attr {
        Attr::Cell => n_cells(grid).map(|m| (m, "CELL_DATA", "CELLS has", "cells")),
        Attr::Point => grid.points.as_ref().map(|p| (p.len(), "POINT_DATA", "POINTS has", "points")),
    };
    if let Some((m, section, has, what)) = known.filter(|k| k.0 != n) {
        return Err(t.err(format!("{} lists {} values but {} {} {}", section, n, has, m, what)));
    }
    grid.attr = Some((attr, n));
    Ok(())
}

/// The current attribute section, or an error when `word` comes before any.
fn current_attr(t: &Tokens, grid: &Grid, word: &str) -> Result<(Attr, usize)> {
    grid.attr.ok_or_else(|| t.err(format!("{} before CELL_DATA or POINT_DATA", word)))
}

/// Reads `SCALARS name type [ncomp]`, an optional `LOOKUP_TABLE name`, and the values.
fn read_scalars(t: &mut Tokens, grid: &mut Grid, len: usize) -> Result<()> {
    let (attr, n) = current_attr(t, grid, "SCALARS")?;
    let name = t.next("the array name")?;
    let ty = t.next("the array data type")?;
    let ncomp = if t.at_line_end() { 1 } else { t.count("the number of components", 4)? };
    if t.peek().is_some_and(|w| w.eq_ignore_ascii_case("LOOKUP_TABLE")) {
        t.next_opt();
        t.next("the lookup table name")?;
    }
    array(t, grid, (attr, n), name, ty, ncomp, len)
}

/// Reads or skips one attribute array of `n` tuples of `ncomp` values, keeping it
/// when it is the cell `label` or point `vertex_ref` array.
fn array(
    t: &mut Tokens,
    grid: &mut Grid,
    at: (Attr, usize),
    name: &str,
    ty: &str,
    ncomp: usize,
    len: usize,
) -> Result<()> {
    let (attr, n) = at;
    let wanted = match (attr, name) {
        (Attr::Cell, "label") => grid.cell_labels.is_none(),
        (Attr::Point, "vertex_ref") => grid.point_refs.is_none(),
        _ => false,
    };
    if !wanted {
        return skip_values(t, n.checked_mul(ncomp), ty);
    }
    if ncomp != 1 {
        return Err(t.err(format!("array '{}' has {} components; expected 1", name, ncomp)));
    }
    let mut values = Vec::with_capacity(capacity(n, len, 2));
    for _ in 0..n {
        values.push(label(t, name)?);
    }
    match attr {
        Attr::Cell => grid.cell_labels = Some(values),
        Attr::Point => grid.point_refs = Some(values),
    }
    Ok(())
}

/// The next value of array `name` as a 32-bit integer label (integral reals accepted).
fn label(t: &mut Tokens, name: &str) -> Result<i32> {
    let tok = t.next(&format!("a value of array '{}'", name))?;
    let v = tok.parse::<i64>().ok().or_else(|| {
        let x = parse_f64(tok)?;
        (x.fract() == 0.0 && x.abs() < 1e15).then_some(x as i64)
    });
    v.and_then(|v| i32::try_from(v).ok())
        .ok_or_else(|| t.err(format!("array '{}': expected a 32-bit integer, found '{}'", name, excerpt(tok))))
}

/// Skips `count` values of data type `ty` (None: the count overflowed). String values
/// take a line each.
fn skip_values(t: &mut Tokens, count: Option<usize>, ty: &str) -> Result<()> {
    let count = count.ok_or_else(|| t.err("the array size overflows"))?;
    let strings = ty.eq_ignore_ascii_case("string") || ty.eq_ignore_ascii_case("utf8_string");
    for _ in 0..count {
        let tok = t.next("an array value")?;
        if strings {
            t.skip_line();
        } else if tok.parse::<f64>().is_err() && parse_f64(tok).is_none() {
            // a keyword where a number belongs: the array is shorter than declared
            let msg = format!(
                "expected an array value (a number), found '{}': the array holds fewer values than it declares",
                excerpt(tok)
            );
            return Err(t.err(msg));
        }
    }
    Ok(())
}

/// Skips an attribute array of a kind tetbound does not use (VECTORS, NORMALS...):
/// reads its header, whose shape depends on the kind, then its values.
fn skip_attribute(t: &mut Tokens, grid: &Grid, word: &str) -> Result<()> {
    let (_, n) = current_attr(t, grid, word)?;
    t.next("the array name")?;
    let count = match word.to_ascii_uppercase().as_str() {
        "TEXTURE_COORDINATES" => {
            let dim = t.count("the texture dimension", 3)?;
            n.checked_mul(dim)
        }
        "COLOR_SCALARS" => {
            let k = t.count("the number of color components", 4)?;
            return skip_values(t, n.checked_mul(k), "float");
        }
        "LOOKUP_TABLE" => {
            let size = t.count("the lookup table size", usize::MAX >> 3)?;
            return skip_values(t, size.checked_mul(4), "float");
        }
        "VECTORS" | "NORMALS" => n.checked_mul(3),
        "TENSORS" => n.checked_mul(9),
        "TENSORS6" => n.checked_mul(6),
        _ => Some(n),
    };
    let ty = t.next("the array data type")?;
    skip_values(t, count, ty)
}

/// Reads `FIELD name nArrays` and its arrays (`name ncomp ntuples type` then values);
/// in an attribute section, `label` / `vertex_ref` arrays are kept.
fn read_field(t: &mut Tokens, grid: &mut Grid, len: usize) -> Result<()> {
    t.next("the field name")?;
    let n_arrays = t.count("the number of arrays", usize::MAX >> 1)?;
    for _ in 0..n_arrays {
        let name = t.next("an array name")?;
        if name == "NULL_ARRAY" {
            continue;
        }
        let ncomp = t.count("the number of components", usize::MAX >> 1)?;
        let ntuples = t.count("the number of tuples", usize::MAX >> 1)?;
        let ty = t.next("the array data type")?;
        match grid.attr {
            Some((attr, n)) if n == ntuples => array(t, grid, (attr, n), name, ty, ncomp, len)?,
            _ => skip_values(t, ncomp.checked_mul(ntuples), ty)?,
        }
    }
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
        return Err(super::text::other_volume_cells(path, line, &what, n_tets));
    }
    if let (what, Some(line)) = describe(false) {
        warnings.push(super::text::skipped_cells(path, line, &what));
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
fn check_cell_data(mesh: &Mesh, cells: Option<&CellData>) -> std::io::Result<()> {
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
fn worst_bounded_tet(mesh: &Mesh, k: &[f64]) -> Vec<Option<usize>> {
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
struct Real(f64);

impl std::fmt::Display for Real {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            x if x.is_finite() => write!(f, "{}", x),
            x if x < 0.0 => write!(f, "{:e}", -f64::MAX),
            _ => write!(f, "{:e}", f64::MAX),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads `text` as if it came from "t.vtk".
    fn parse(text: &str) -> Result<Mesh> {
        read(Path::new("t.vtk"), text, &mut Vec::new())
    }

    /// The line an error names, with its message (panics on Ok or another error kind).
    fn err_line(r: Result<Mesh>) -> (usize, String) {
        match r {
            Err(Error::Parse { line, msg, .. }) => (line, msg),
            Err(e) => panic!("unexpected error kind: {}", e),
            Ok(_) => panic!("expected an error"),
        }
    }

    /// Classic layout: a line cell skipped, SCALARS and FIELD arrays, other arrays skipped.
    const CLASSIC: &str = "# vtk DataFile Version 3.0
made by hand
ASCII

DATASET UNSTRUCTURED_GRID
FIELD FieldData 1
TIME 1 1 double
0.5
POINTS 5 float
0 0 0  1 0 0  0 1 0
0 0 1
1 1 1.5e0
CELLS 4 17
4 0 1 2 3
2 0 4
4 1 2 3 4
3 0 1 2
CELL_TYPES 4
10
3
10
5
CELL_DATA 4
SCALARS quality float
LOOKUP_TABLE default
1 2 3 4
VECTORS v double
0 0 0 1 1 1 2 2 2 3 3 3
SCALARS label int 1
LOOKUP_TABLE default
7
99
-2
5
POINT_DATA 5
FIELD attrs 2
name 1 5 string
a
b b
c
d
e
vertex_ref 1 5 int
1 2 3 4 5
";

    #[test]
    fn reads_classic_layout() {
        let m = parse(CLASSIC).unwrap();
        assert_eq!(
            m.vertices,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.5]]
        );
        assert_eq!(m.vertex_refs, vec![1, 2, 3, 4, 5]);
        assert_eq!(m.tets, vec![[0, 1, 2, 3], [1, 2, 3, 4]]);
        assert_eq!(m.regions, vec![7, -2]);
        assert_eq!(m.faces, vec![[0, 1, 2]]);
        assert_eq!(m.face_markers, vec![5]);
        assert_eq!(m.generator.as_deref(), Some("made by hand"));
    }

    /// VTK 5.1 layout, as VTK 9 writes it, with a METADATA block and no labels.
    const V51: &str = "# vtk DataFile Version 5.1
vtk output
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 4 double
0 0 0 1 0 0 0 1 0
0 0 1
METADATA
INFORMATION 1
NAME L2_NORM_RANGE LOCATION vtkDataArray
DATA 2 0 1

CELLS 3 7
OFFSETS vtktypeint64
0 4 7
CONNECTIVITY vtktypeint64
0 1 2 3
1 2 3
CELL_TYPES 2
10
5
CELL_DATA 2
FIELD FieldData 1
label 1 2 vtktypeint32
3 4
";

    #[test]
    fn reads_vtk51_layout() {
        let m = parse(V51).unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.vertex_refs, vec![0; 4]);
        assert_eq!(m.tets, vec![[0, 1, 2, 3]]);
        assert_eq!(m.regions, vec![3]);
        assert_eq!(m.faces, vec![[1, 2, 3]]);
        assert_eq!(m.face_markers, vec![4]);
        assert_eq!(m.generator.as_deref(), Some("vtk output"));
    }

    /// A small mesh with awkward coordinates and labels.
    fn sample() -> Mesh {
        Mesh {
            vertices: vec![
                [0.1, -0.0, 1e-300],
                [std::f64::consts::PI, 123456.789, -7.25],
                [1.0 / 3.0, 2.0f64.sqrt(), 1e300],
                [-5e-324, 0.2 + 0.1, 42.0],
                [9.0, 8.0, 7.0],
            ],
            vertex_refs: vec![0, -1, 2, i32::MAX, i32::MIN],
            tets: vec![[0, 1, 2, 3], [1, 2, 3, 4]],
            regions: vec![0, -3],
            faces: vec![[0, 1, 2], [2, 3, 4]],
            face_markers: vec![11, 0],
            generator: Some("tetbound".into()),
        }
    }

    /// Writes `mesh` (with quality when `with_quality`) to a string.
    fn written(mesh: &Mesh, with_quality: bool) -> String {
        let q = CellData {
            k: &[1.5, f64::INFINITY],
            dihedral_min: &[30.0, f64::NAN],
            dihedral_max: &[100.0, 180.0],
            inverted: &[false, true],
        };
        let mut out = Vec::new();
        write(&mut out, mesh, with_quality.then_some(&q), true).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn write_then_read_is_exact() {
        let m = sample();
        for with_quality in [false, true] {
            let back = parse(&written(&m, with_quality)).unwrap();
            assert_eq!(back, m);
            for (a, b) in back.vertices.iter().zip(&m.vertices) {
                assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
            }
        }
    }

    #[test]
    fn writes_quality_arrays_readable_by_vtk() {
        let text = written(&sample(), true);
        assert!(text
            .starts_with("# vtk DataFile Version 3.0\ntetbound\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 5 double\n"));
        assert!(text.contains("CELLS 4 18\n4 0 1 2 3\n"));
        // each triangle carries its tet's values: [0 1 2] bounds tet 0, [2 3 4] tet 1
        assert!(
            text.contains("FIELD quality 4\nK 1 4 double\n1.5\n1.7976931348623157e308\n1.5\n1.7976931348623157e308\n")
        );
        assert!(text.contains("dihedral_min 1 4 double\n30\n1.7976931348623157e308\n30\n1.7976931348623157e308\n"));
        assert!(text.contains("inverted 1 4 int\n0\n1\n0\n1\nPOINT_DATA 5\nSCALARS vertex_ref int 1\n"));
        assert!(!text.contains("inf") && !text.contains("NaN"));
    }

    #[test]
    fn without_faces_the_file_holds_the_tets_alone() {
        let m = sample();
        let q = CellData {
            k: &[1.5, 2.0],
            dihedral_min: &[30.0, 40.0],
            dihedral_max: &[100.0, 90.0],
            inverted: &[false; 2],
        };
        let mut out = Vec::new();
        write(&mut out, &m, Some(&q), false).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("CELLS 2 10\n4 0 1 2 3\n4 1 2 3 4\nCELL_TYPES 2\n10\n10\nCELL_DATA 2\n"), "{}", text);
        assert!(text.contains("K 1 2 double\n1.5\n2\n"));
        let back = parse(&text).unwrap();
        assert_eq!((back.tets, back.faces.len()), (m.tets, 0));
    }

    #[test]
    fn a_triangle_shared_by_two_tets_carries_the_worse() {
        let mut m = sample();
        m.faces = vec![[3, 2, 1], [0, 1, 4], [1, 2, 3]]; // [1 2 3] (listed twice) is a face of both tets; [0 1 4] of none
        m.face_markers = vec![7, 8, 9];
        for (k, want) in [([1.5, 2.0], "2"), ([3.0, 2.0], "3")] {
            let q = CellData { k: &k, dihedral_min: &[1.0, 2.0], dihedral_max: &[3.0, 4.0], inverted: &[true, false] };
            let mut out = Vec::new();
            write(&mut out, &m, Some(&q), true).unwrap();
            let text = String::from_utf8(out).unwrap();
            let inv = if want == "3" { "1" } else { "0" };
            assert!(text.contains(&format!("K 1 5 double\n{}\n{}\n{}\n0\n{}\n", k[0], k[1], want, want)), "{}", text);
            assert!(text.contains(&format!("inverted 1 5 int\n1\n0\n{}\n0\n{}\n", inv, inv)), "{}", text);
        }
    }

    #[test]
    fn binary_is_refused() {
        let (line, msg) = err_line(parse("# vtk DataFile Version 3.0\nx\nBINARY\nDATASET UNSTRUCTURED_GRID\n"));
        assert_eq!(line, 3);
        assert!(msg.contains("binary VTK is not supported"), "{}", msg);
    }

    #[test]
    fn malformed_inputs_name_their_line() {
        let cases: &[(&str, usize, &str)] = &[
            ("hello\n", 1, "not a legacy VTK file"),
            ("# vtk DataFile Version 2.0\n\nASCII\nDATASET POLYDATA\n", 4, "UNSTRUCTURED_GRID"),
            ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 2 float\n0 0 0\n1 x 0\n", 7, "'x'"),
            ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\n", 6, "no CELLS"),
            ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nCELLS 1 5\n4 0 0 0\n", 8, "end of file"),
            ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nCELLS 1 3\n4 0 0 0 0\n", 8, "overruns"),
            ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nBOGUS\n", 7, "'BOGUS'"),
            ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nSCALARS a int\n", 5, "before CELL_DATA"),
        ];
        for &(text, line, needle) in cases {
            let (l, msg) = err_line(parse(text));
            assert_eq!(l, line, "{}", msg);
            assert!(msg.contains(needle), "{} does not contain {}", msg, needle);
        }
    }

    #[test]
    fn bad_point_index_names_its_line() {
        let text = CLASSIC.replace("4 1 2 3 4\n", "4 1 2 3\n5\n");
        let (line, msg) = err_line(parse(&text));
        assert_eq!(line, 17, "{}", msg);
        assert!(msg.contains("point 5"), "{}", msg);
        let text = CLASSIC.replace("10\n3\n10\n5\n", "10\n3\n5\n5\n");
        let (line, msg) = err_line(parse(&text));
        assert_eq!(line, 21, "{}", msg);
        assert!(msg.contains("lists 4 points"), "{}", msg);
        let text = CLASSIC.replace("7\n99\n", "7\n9.5\n");
        let (line, msg) = err_line(parse(&text));
        assert_eq!(line, 32, "{}", msg);
    }

    #[test]
    fn counts_must_agree() {
        let text = CLASSIC.replace("CELL_TYPES 4", "CELL_TYPES 3");
        assert_eq!(err_line(parse(&text)).0, 18);
        let text = CLASSIC.replace("CELL_DATA 4", "CELL_DATA 5");
        assert_eq!(err_line(parse(&text)).0, 23);
        let text = V51.replace("0 4 7", "0 5 7");
        assert!(parse(&text).is_err());
        let text = V51.replace("0 4 7", "0 4 6");
        assert_eq!(err_line(parse(&text)).0, 15);
    }

    #[test]
    fn huge_counts_do_not_allocate() {
        let text = "# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4294967294 float\n0 0 0\n";
        assert_eq!(err_line(parse(text)).0, 6);
        let text = "# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 0 float\nCELLS 4294967295 9223372036854775807\n";
        assert!(parse(text).is_err());
    }

    #[test]
    fn truncated_or_garbled_input_never_panics() {
        let full = written(&sample(), true);
        for inputs in [CLASSIC, V51, full.as_str()] {
            for end in (0..=inputs.len()).filter(|&e| inputs.is_char_boundary(e)) {
                let _ = parse(&inputs[..end]);
            }
        }
        let words = [
            "POINTS",
            "CELLS",
            "CELL_TYPES",
            "CELL_DATA",
            "POINT_DATA",
            "SCALARS",
            "FIELD",
            "OFFSETS",
            "CONNECTIVITY",
            "LOOKUP_TABLE",
            "label",
            "vertex_ref",
            "METADATA",
            "\n",
            "\n\n",
            "0",
            "1",
            "4",
            "10",
            "5",
            "-1",
            "3",
            "99999999999",
            "int",
            "1.5",
            "NULL_ARRAY",
            "string",
            "VECTORS",
            "COLOR_SCALARS",
        ];
        let mut seed = 12345u64;
        for _ in 0..3000 {
            let mut text = String::from("# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n");
            for _ in 0..40 {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                text.push_str(words[(seed >> 33) as usize % words.len()]);
                text.push(' ');
            }
            let _ = parse(&text);
        }
    }
}
