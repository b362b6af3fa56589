//! Positional constraints for `tetbound project --pin FILE` (paper Section 5.1): a CSV
//! file of target positions, one vertex per line.
//!
//! ```text
//! vertex,x,y,z
//! 1,0.5,0.25,0
//! 17,1.0,0.0,2.5
//! ```
//!
//! For a planar map (`read_planar`) the lines are `vertex,x,y` (a z, if given, must be 0).
//! `vertex` counts from 1 in the order the mapped mesh's file lists its vertices (as
//! Medit and Gmsh number them, and TetGen unless `-z`). The header is optional; blank
//! lines and lines starting with `#` are skipped; fields may be separated by commas or
//! white space. An index out of range, a vertex listed twice, a missing or extra field
//! and a coordinate that is not a finite number are errors naming the line.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::text::parse_f64;
use crate::mesh::Point;

/// One hard positional constraint: vertex `vertex` (0-based) ends at `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pin {
    pub vertex: u32,
    pub target: Point,
}

/// Reads a pin file for a mesh of `n_vertices` vertices.
pub fn read(path: &Path, n_vertices: usize) -> Result<Vec<Pin>> {
    parse(path, &super::read_text(path)?, n_vertices, 3)
}

/// Reads a pin file for a planar map: lines `vertex,x,y` (a fourth field z, if given,
/// must be 0).
pub fn read_planar(path: &Path, n_vertices: usize) -> Result<Vec<Pin>> {
    parse(path, &super::read_text(path)?, n_vertices, 2)
}

/// Parses the text of a pin file (`path` names it in errors) of `dimension` 2 or 3.
pub fn parse(path: &Path, text: &str, n_vertices: usize, dimension: usize) -> Result<Vec<Pin>> {
    let mut pins = Vec::new();
    let mut first_line = vec![0usize; n_vertices];
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> =
            l.split(|c: char| c == ',' || c.is_ascii_whitespace()).filter(|f| !f.is_empty()).collect();
        if pins.is_empty() && fields.first().is_some_and(|f| f.eq_ignore_ascii_case("vertex")) {
            continue; // the header
        }
        let err = |msg: String| Error::parse(path, line, msg);
        let want = if dimension == 2 { "3 fields (vertex, x, y)" } else { "4 fields (vertex, x, y, z)" };
        if !(fields.len() == 4 || (dimension == 2 && fields.len() == 3)) {
            return Err(err(format!("expected {}, found {}", want, fields.len())));
        }
        let index: i64 = fields[0]
            .parse()
            .map_err(|_| err(format!("expected a vertex index (an integer from 1), found '{}'", fields[0])))?;
        if index < 1 || index as u64 > n_vertices as u64 {
            return Err(err(format!(
                "vertex {} does not exist: the mapped mesh has {} vertices, numbered from 1",
                index, n_vertices
            )));
        }
        let v = (index - 1) as usize;
        if first_line[v] != 0 {
            return Err(err(format!("vertex {} is pinned twice (first on line {})", index, first_line[v])));
        }
        first_line[v] = line;
        let mut target = [0.0; 3];
        for (c, name) in ["x", "y", "z"].iter().enumerate().take(fields.len() - 1) {
            let tok = fields[c + 1];
            target[c] =
                parse_f64(tok).ok_or_else(|| err(format!("expected {} (a finite number), found '{}'", name, tok)))?;
        }
        if dimension == 2 && target[2] != 0.0 {
            return Err(err(format!("a planar map's pin has z = 0 (or no z), found z = {}", target[2])));
        }
        pins.push(Pin { vertex: v as u32, target });
    }
    Ok(pins)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<Vec<Pin>> {
        parse(Path::new("pins.csv"), text, 3, 3)
    }

    #[test]
    fn reads_a_header_comments_and_both_separators() {
        let pins = p("vertex,x,y,z\n# ends\n1,0.5,0,1e-3\n\n3 1 2 3\n").unwrap();
        assert_eq!(pins, vec![Pin { vertex: 0, target: [0.5, 0.0, 1e-3] }, Pin { vertex: 2, target: [1.0, 2.0, 3.0] }]);
    }

    #[test]
    fn names_the_line_of_every_problem() {
        let msg = |t: &str| p(t).unwrap_err().to_string();
        assert_eq!(
            msg("1,0,0,0\n4,0,0,0\n"),
            "pins.csv:2: vertex 4 does not exist: the mapped mesh has 3 vertices, numbered from 1"
        );
        assert_eq!(
            msg("0,0,0,0\n"),
            "pins.csv:1: vertex 0 does not exist: the mapped mesh has 3 vertices, numbered from 1"
        );
        assert_eq!(msg("2,0,0,0\n\n2,1,1,1\n"), "pins.csv:3: vertex 2 is pinned twice (first on line 1)");
        assert_eq!(msg("1,0,nan,0\n"), "pins.csv:1: expected y (a finite number), found 'nan'");
        assert_eq!(msg("1,0,0\n"), "pins.csv:1: expected 4 fields (vertex, x, y, z), found 3");
        let planar = |t: &str| parse(Path::new("pins.csv"), t, 3, 2);
        assert_eq!(planar("2,0.5,1\n").unwrap(), vec![Pin { vertex: 1, target: [0.5, 1.0, 0.0] }]);
        assert_eq!(
            planar("2,0.5,1,2\n").unwrap_err().to_string(),
            "pins.csv:1: a planar map's pin has z = 0 (or no z), found z = 2"
        );
        assert_eq!(planar("2,0.5\n").unwrap_err().to_string(), "pins.csv:1: expected 3 fields (vertex, x, y), found 2");
        assert_eq!(msg("a,0,0,0\n"), "pins.csv:1: expected a vertex index (an integer from 1), found 'a'");
        assert_eq!(msg("1,0,0,inf\n"), "pins.csv:1: expected z (a finite number), found 'inf'");
    }
}
