//! The attribute sections of a legacy VTK file: `CELL_DATA` / `POINT_DATA` headers,
//! `SCALARS` and `FIELD` arrays (the `label` and `vertex_ref` arrays kept, every other
//! array skipped with its values counted).

use super::*;

/// Starts a `CELL_DATA n` or `POINT_DATA n` section; n must match the cell or point count.
pub(super) fn start_attributes(t: &mut Tokens, grid: &mut Grid, attr: Attr) -> Result<()> {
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
pub(super) fn current_attr(t: &Tokens, grid: &Grid, word: &str) -> Result<(Attr, usize)> {
    grid.attr.ok_or_else(|| t.err(format!("{} before CELL_DATA or POINT_DATA", word)))
}

/// Reads `SCALARS name type [ncomp]`, an optional `LOOKUP_TABLE name`, and the values.
pub(super) fn read_scalars(t: &mut Tokens, grid: &mut Grid, len: usize) -> Result<()> {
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
pub(super) fn array(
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
pub(super) fn label(t: &mut Tokens, name: &str) -> Result<i32> {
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
pub(super) fn skip_values(t: &mut Tokens, count: Option<usize>, ty: &str) -> Result<()> {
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
pub(super) fn skip_attribute(t: &mut Tokens, grid: &Grid, word: &str) -> Result<()> {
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
pub(super) fn read_field(t: &mut Tokens, grid: &mut Grid, len: usize) -> Result<()> {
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
