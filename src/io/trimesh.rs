//! Triangle meshes (`tetbound project` in 2D, Section 5.4): Wavefront OBJ (`v x y [z]`,
//! `f a b c` with optional `/vt/vn` parts), OFF (triangles only) and Medit (`Triangles`,
//! `Dimension 2` or 3, no `Tetrahedra`). Vertices are kept in file order; 2D files get
//! z = 0. Errors name the file and line.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::text::parse_f64;
use crate::planar::TriMesh;

/// Which triangle-mesh format a path names, if any: .obj, .off, or a .mesh holding
/// triangles and no tets.
pub fn is_triangle_mesh(path: &Path) -> bool {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("obj") | Some("off") => true,
        Some("mesh") => std::fs::read_to_string(path)
            .map(|t| {
                let words = || t.split_ascii_whitespace().map(|w| w.to_ascii_lowercase());
                words().any(|w| w == "triangles") && !words().any(|w| w == "tetrahedra")
            })
            .unwrap_or(false),
        _ => false,
    }
}

/// Reads a triangle mesh.
pub fn read(path: &Path) -> Result<TriMesh> {
    let text = super::read_text(path)?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let mesh = match ext.as_str() {
        "obj" => read_obj(path, &text)?,
        "off" => read_off(path, &text)?,
        _ => read_medit(path, &text)?,
    };
    mesh.validate(path)?;
    Ok(mesh)
}

fn number(path: &Path, line: usize, tok: Option<&str>, what: &str) -> Result<f64> {
    let tok = tok.ok_or_else(|| Error::parse(path, line, format!("line ends before {}", what)))?;
    parse_f64(tok)
        .ok_or_else(|| Error::parse(path, line, format!("expected {} (a finite number), found '{}'", what, tok)))
}

fn index(path: &Path, line: usize, tok: &str, base: i64, n: usize) -> Result<u32> {
    let v: i64 = tok
        .split('/')
        .next()
        .unwrap_or("")
        .parse()
        .map_err(|_| Error::parse(path, line, format!("expected a vertex index, found '{}'", tok)))?;
    if v < base || v - base >= n as i64 {
        return Err(Error::parse(
            path,
            line,
            format!("vertex index {} is out of range ({} vertices, numbered from {})", v, n, base),
        ));
    }
    Ok((v - base) as u32)
}

fn read_obj(path: &Path, text: &str) -> Result<TriMesh> {
    let mut m = TriMesh::default();
    let mut planar = true;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut f = raw.split('#').next().unwrap_or("").split_ascii_whitespace();
        match f.next() {
            Some("v") => {
                let x = number(path, line, f.next(), "x")?;
                let y = number(path, line, f.next(), "y")?;
                let z = match f.next() {
                    Some(t) => {
                        planar = false;
                        number(path, line, Some(t), "z")?
                    }
                    None => 0.0,
                };
                m.vertices.push([x, y, z]);
            }
            Some("f") => {
                let ids: Vec<&str> = f.collect();
                if ids.len() != 3 {
                    return Err(Error::parse(
                        path,
                        line,
                        format!("a face with {} vertices: only triangles are read", ids.len()),
                    ));
                }
                let n = m.vertices.len();
                let t = [
                    index(path, line, ids[0], 1, n)?,
                    index(path, line, ids[1], 1, n)?,
                    index(path, line, ids[2], 1, n)?,
                ];
                m.triangles.push(t);
            }
            _ => {}
        }
    }
    m.planar = planar || m.vertices.iter().all(|p| p[2] == 0.0);
    Ok(m)
}

fn read_off(path: &Path, text: &str) -> Result<TriMesh> {
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (line, head) = rows.next().ok_or_else(|| Error::parse(path, 0, "empty file"))?;
    let mut words = head.split_ascii_whitespace().peekable();
    if words.peek().is_some_and(|w| w.eq_ignore_ascii_case("off")) {
        words.next();
    }
    let counts: Vec<&str> = words.collect();
    let (line, counts) = if counts.is_empty() {
        let (l, c) = rows.next().ok_or_else(|| Error::parse(path, line, "the counts line is missing"))?;
        (l, c.split_ascii_whitespace().collect::<Vec<_>>())
    } else {
        (line, counts)
    };
    let count = |k: usize| -> Result<usize> {
        counts
            .get(k)
            .and_then(|c| c.parse().ok())
            .ok_or_else(|| Error::parse(path, line, "expected the counts: vertices faces edges"))
    };
    let (nv, nf) = (count(0)?, count(1)?);
    let mut m = TriMesh::default();
    for _ in 0..nv {
        let (l, row) =
            rows.next().ok_or_else(|| Error::parse(path, 0, format!("the file ends before its {} vertices", nv)))?;
        let mut f = row.split_ascii_whitespace();
        m.vertices.push([
            number(path, l, f.next(), "x")?,
            number(path, l, f.next(), "y")?,
            number(path, l, f.next(), "z")?,
        ]);
    }
    for _ in 0..nf {
        let (l, row) =
            rows.next().ok_or_else(|| Error::parse(path, 0, format!("the file ends before its {} faces", nf)))?;
        let f: Vec<&str> = row.split_ascii_whitespace().collect();
        if f.first() != Some(&"3") || f.len() < 4 {
            return Err(Error::parse(path, l, "only triangles (faces starting with 3) are read"));
        }
        m.triangles.push([index(path, l, f[1], 0, nv)?, index(path, l, f[2], 0, nv)?, index(path, l, f[3], 0, nv)?]);
    }
    m.planar = m.vertices.iter().all(|p| p[2] == 0.0);
    Ok(m)
}

fn read_medit(path: &Path, text: &str) -> Result<TriMesh> {
    let mut tokens = crate::io::text::Tokens::new(path, text, Some('#'));
    let mut m = TriMesh::default();
    let mut dimension = 3;
    while let Some(word) = tokens.next_opt() {
        match word.to_ascii_lowercase().as_str() {
            "meshversionformatted" => {
                tokens.next("a version")?;
            }
            "dimension" => dimension = tokens.count("the dimension", 3)?,
            "vertices" => {
                let n = tokens.count("the number of vertices", 1 << 31)?;
                for _ in 0..n {
                    let x = tokens.f64("x")?;
                    let y = tokens.f64("y")?;
                    let z = if dimension == 3 { tokens.f64("z")? } else { 0.0 };
                    tokens.label("a vertex reference")?;
                    m.vertices.push([x, y, z]);
                }
            }
            "triangles" => {
                let n = tokens.count("the number of triangles", 1 << 31)?;
                for _ in 0..n {
                    let nv = Some(m.vertices.len());
                    let t = [tokens.vertex(1, nv)?, tokens.vertex(1, nv)?, tokens.vertex(1, nv)?];
                    tokens.label("a triangle reference")?;
                    m.triangles.push(t);
                }
            }
            "end" => break,
            "edges" | "corners" | "requiredvertices" | "ridges" | "requirededges" => {
                let n = tokens.count("a count", 1 << 31)?;
                let per = match word.to_ascii_lowercase().as_str() {
                    "edges" => 3,
                    _ => 1,
                };
                for _ in 0..n * per {
                    tokens.next("an entry")?;
                }
            }
            other => return Err(tokens.err(format!("unknown section '{}'", other))),
        }
    }
    m.planar = dimension == 2 || m.vertices.iter().all(|p| p[2] == 0.0);
    Ok(m)
}

/// Writes a triangle mesh in the format its extension names (.obj, .off, .mesh; a planar
/// mesh is written 2D where the format has it: OBJ `v x y`, Medit `Dimension 2`).
pub fn write(path: &Path, m: &TriMesh) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    super::write_atomic(path, |w| match ext.as_str() {
        "obj" => {
            for p in &m.vertices {
                if m.planar {
                    writeln!(w, "v {:?} {:?}", p[0], p[1])?;
                } else {
                    writeln!(w, "v {:?} {:?} {:?}", p[0], p[1], p[2])?;
                }
            }
            for t in &m.triangles {
                writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
            }
            Ok(())
        }
        "off" => {
            writeln!(w, "OFF\n{} {} 0", m.vertices.len(), m.triangles.len())?;
            for p in &m.vertices {
                writeln!(w, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
            }
            for t in &m.triangles {
                writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
            }
            Ok(())
        }
        _ => {
            let d = if m.planar { 2 } else { 3 };
            writeln!(w, "MeshVersionFormatted 2\nDimension {}\nVertices\n{}", d, m.vertices.len())?;
            for p in &m.vertices {
                if m.planar {
                    writeln!(w, "{:?} {:?} 0", p[0], p[1])?;
                } else {
                    writeln!(w, "{:?} {:?} {:?} 0", p[0], p[1], p[2])?;
                }
            }
            writeln!(w, "Triangles\n{}", m.triangles.len())?;
            for t in &m.triangles {
                writeln!(w, "{} {} {} 0", t[0] + 1, t[1] + 1, t[2] + 1)?;
            }
            writeln!(w, "End")
        }
    })
}

/// Refuses an output name whose extension is not a triangle-mesh format.
pub fn check_output(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("obj") | Some("off") | Some("mesh") => super::atomic::check_writable(path),
        _ => Err(Error::Usage(format!(
            "{}: a triangle mesh is written as .obj, .off or .mesh (Medit); name the output so",
            path.display()
        ))),
    }
}
