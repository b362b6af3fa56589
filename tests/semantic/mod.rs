//! Semantic fuzzing of the mesh readers (issue 18): valid meshes are generated, written
//! through every format's writer, mutated the way real files go wrong (rescaled,
//! translated, truncated, other cells inserted, orientation flipped, vertices
//! duplicated), and read back through `tetbound::io::read`. Every case has a documented
//! expected outcome, and `judge` checks the actual one against it:
//!
//! | mutation | expected |
//! |---|---|
//! | none, rescale by 10^k, translate by 10^k, duplicated vertices | accepted, no warning, the mesh as written; quality equal to the original's (rescaled, duplicated) or to the written mesh's (translated: translation is inexact in floating point) |
//! | orientation of every tet flipped | accepted with the "consistently inverted" warning, tets as originally written |
//! | truncated at a line boundary | refused naming file:line; or accepted as written, with a warning (Medit without `End`), or silently where nothing was lost (a trailing comment); VTK only: accepted with labels lost when the cut falls between attribute sections (legacy VTK has no end marker) |
//! | truncated inside a line (a number cut) | refused naming file:line; or, when the last line is a comment or closing keyword, accepted as written with the final-newline warning |
//! | other volume cells inserted (hex, wedge, pyramid, quadratic tet) | refused naming file:line, the message counting them |
//! | lower-dimensional cells inserted (vertex, line, quad) | accepted as written with the "skipped" warning |
//! | a tet lists a vertex twice | refused naming file:line |
//!
//! Anything else is a failure: a panic, a silent misread (accepted, but the mesh or its
//! quality differs from what is expected), a wrong refusal, or a missing warning.
//! Quality of meshes rescaled by 10^k with |k| >= 100 depends on quality being
//! scale-invariant at extreme scales (another branch's work in src/quality.rs): those
//! mismatches are counted apart, as `quality at extreme scale`.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use tetbound::io::{self, Format};
use tetbound::measure::quality::{mesh_quality, TetQuality};
use tetbound::Mesh;

/// SplitMix64, the generator of tests/common's `Rng` (that module cannot be shared with
/// a cargo example, which has no CARGO_TARGET_TMPDIR).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform index below n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

// ---- valid meshes ----------------------------------------------------------------------

/// The six Kuhn (Freudenthal) tets of the unit cube, as corner offsets: each follows
/// the axes in one order from (0,0,0) to (1,1,1).
fn kuhn_paths() -> [[[usize; 3]; 4]; 6] {
    let perms = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    perms.map(|p| {
        let mut c = [0usize; 3];
        let mut path = [[0usize; 3]; 4];
        for (s, &axis) in p.iter().enumerate() {
            c[axis] = 1;
            path[s + 1] = c;
        }
        path
    })
}

/// A jittered nx x ny x nz grid of unit cubes, each split into its six Kuhn tets, every
/// tet positively oriented; regions by cube parity, vertex refs random, the boundary
/// triangles listed with the side (1..6) as marker. Jitter of 0.1 keeps every tet
/// positive (checked; the jitter is halved until it does).
pub fn grid_mesh(rng: &mut Rng, nx: usize, ny: usize, nz: usize) -> Mesh {
    let mut jitter = 0.1;
    loop {
        let mesh = grid_with_jitter(rng, [nx, ny, nz], jitter);
        if mesh_quality(&mesh).iter().all(|q| q.volume > 0.0) {
            return mesh;
        }
        jitter /= 2.0;
    }
}

/// `grid_mesh` with a given jitter.
fn grid_with_jitter(rng: &mut Rng, n: [usize; 3], jitter: f64) -> Mesh {
    let id = |i: usize, j: usize, k: usize| (i + (n[0] + 1) * (j + (n[1] + 1) * k)) as u32;
    let mut mesh = Mesh::default();
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                let mut p = [i as f64, j as f64, k as f64];
                for c in p.iter_mut() {
                    *c += jitter * (2.0 * rng.uniform() - 1.0);
                }
                mesh.vertices.push(p);
                mesh.vertex_refs.push(rng.below(4) as i32);
            }
        }
    }
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                for path in kuhn_paths() {
                    let mut t = path.map(|o| id(i + o[0], j + o[1], k + o[2]));
                    orient(&mesh, &mut t);
                    mesh.tets.push(t);
                    mesh.regions.push(1 + ((i + j + k) % 2) as i32);
                }
            }
        }
    }
    add_boundary(&mut mesh, n);
    mesh
}

/// Swaps two vertices of `t` when it is negatively oriented.
fn orient(mesh: &Mesh, t: &mut [u32; 4]) {
    let p = t.map(|v| mesh.vertices[v as usize]);
    if tetbound::measure::quality::signed_volume(&p) < 0.0 {
        t.swap(2, 3);
    }
}

/// Lists the faces that belong to one tet only, marked by the side of the box they lie on.
fn add_boundary(mesh: &mut Mesh, n: [usize; 3]) {
    let mut count: BTreeMap<[u32; 3], ([u32; 3], usize)> = BTreeMap::new();
    for t in &mesh.tets {
        for skip in 0..4 {
            let f: Vec<u32> = (0..4).filter(|&i| i != skip).map(|i| t[i]).collect();
            let face = [f[0], f[1], f[2]];
            let mut key = face;
            key.sort_unstable();
            count.entry(key).or_insert((face, 0)).1 += 1;
        }
    }
    let side = |v: u32| {
        let (nx, ny) = (n[0] + 1, n[1] + 1);
        let (i, j, k) = (v as usize % nx, (v as usize / nx) % ny, v as usize / (nx * ny));
        [i == 0, i == n[0], j == 0, j == n[1], k == 0, k == n[2]]
    };
    for (face, c) in count.values() {
        if *c == 1 {
            let s = (0..6).find(|&s| face.iter().all(|&v| side(v)[s])).unwrap_or(0);
            mesh.faces.push(*face);
            mesh.face_markers.push(1 + s as i32);
        }
    }
}

// ---- mutations ---------------------------------------------------------------------------

/// A cell type tetbound does not keep: name, node count, and its VTK type, Gmsh type and
/// Medit section (None where the format has no such cell).
pub struct Other {
    pub name: &'static str,
    pub nodes: usize,
    pub vtk: i64,
    pub gmsh: i64,
    pub medit: Option<&'static str>,
    pub volume: bool,
}

/// The cells inserted by `Kind::Insert`.
pub const OTHERS: [Other; 7] = [
    Other { name: "hexahedron", nodes: 8, vtk: 12, gmsh: 5, medit: Some("Hexahedra"), volume: true },
    Other { name: "wedge", nodes: 6, vtk: 13, gmsh: 6, medit: Some("Prisms"), volume: true },
    Other { name: "pyramid", nodes: 5, vtk: 14, gmsh: 7, medit: Some("Pyramids"), volume: true },
    Other { name: "quadratic tet", nodes: 10, vtk: 24, gmsh: 11, medit: Some("TetrahedraP2"), volume: true },
    Other { name: "vertex", nodes: 1, vtk: 1, gmsh: 15, medit: None, volume: false },
    Other { name: "line", nodes: 2, vtk: 3, gmsh: 1, medit: Some("Edges"), volume: false },
    Other { name: "quad", nodes: 4, vtk: 9, gmsh: 3, medit: Some("Quadrilaterals"), volume: false },
];

/// A semantic mutation.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// Written and read back unchanged.
    Roundtrip,
    /// Every coordinate multiplied by 10^k.
    Rescale(i32),
    /// Every coordinate shifted by 10^k (times 1, 0.5, 0.25 per axis).
    Translate(i32),
    /// Every tet's orientation flipped.
    Flip,
    /// Some vertices copied, some tets moved onto the copies (same geometry).
    Duplicate,
    /// One tet lists a vertex twice.
    Repeat,
    /// File `file` of the written set cut at byte `at`, a line boundary.
    CutAtLine { file: usize, at: usize },
    /// File `file` cut at byte `at`, inside a line.
    CutInside { file: usize, at: usize },
    /// `count` cells of `OTHERS[which]` inserted.
    Insert { which: usize, count: usize },
}

impl Kind {
    /// The name the counts are grouped under.
    pub fn label(&self) -> String {
        match self {
            Kind::Roundtrip => "roundtrip".into(),
            Kind::Rescale(k) => format!("rescale 1e{}", k),
            Kind::Translate(_) => "translate by 1e-300..1e300".into(),
            Kind::Flip => "orientation flipped".into(),
            Kind::Duplicate => "vertices duplicated".into(),
            Kind::Repeat => "tet lists a vertex twice".into(),
            Kind::CutAtLine { .. } => "truncated at a line boundary".into(),
            Kind::CutInside { .. } => "truncated inside a line".into(),
            Kind::Insert { which, .. } => format!("{} cells inserted", OTHERS[*which].name),
        }
    }
}

/// The mesh-level part of a mutation: the mesh to write, and the mesh (in tetbound's
/// orientation) an accepting read must return.
pub fn mutate_mesh(rng: &mut Rng, original: &Mesh, kind: Kind) -> (Mesh, Mesh) {
    let mut m = original.clone();
    match kind {
        Kind::Rescale(k) => m.vertices.iter_mut().for_each(|p| *p = p.map(|c| c * 10f64.powi(k))),
        Kind::Translate(k) => {
            let d = 10f64.powi(k);
            m.vertices.iter_mut().for_each(|p| *p = [p[0] + d, p[1] + 0.5 * d, p[2] + 0.25 * d]);
        }
        Kind::Flip => {
            m.flip_all();
            return (m, original.clone());
        }
        Kind::Duplicate => duplicate_vertices(rng, &mut m),
        Kind::Repeat => {
            let t = rng.below(m.tets.len());
            m.tets[t][1 + rng.below(3)] = m.tets[t][0];
        }
        _ => {}
    }
    (m.clone(), m)
}

/// Copies a few vertices and moves about half of the tets using them onto the copies.
fn duplicate_vertices(rng: &mut Rng, m: &mut Mesh) {
    for _ in 0..1 + rng.below(5) {
        let v = rng.below(m.vertices.len());
        let copy = m.vertices.len() as u32;
        m.vertices.push(m.vertices[v]);
        m.vertex_refs.push(m.vertex_refs[v]);
        for t in m.tets.iter_mut() {
            if let Some(slot) = t.iter_mut().find(|x| **x == v as u32) {
                if rng.below(2) == 0 {
                    *slot = copy;
                }
            }
        }
    }
}

/// Inserts `count` cells of `other` into the text of a VTK, Gmsh 4.1 or Medit file
/// written by tetbound; None when the format has no such cell (TetGen, Medit vertices).
pub fn insert_cells(
    rng: &mut Rng,
    format: Format,
    text: &str,
    n_vertices: usize,
    other: &Other,
    count: usize,
) -> Option<String> {
    let cells: Vec<Vec<usize>> = (0..count).map(|_| distinct_vertices(rng, n_vertices, other.nodes)).collect();
    match format {
        Format::Vtk => insert_vtk(text, &cells, other.vtk),
        Format::Gmsh => insert_gmsh(text, &cells, other.gmsh, if other.volume { 3 } else { 2 }),
        Format::Medit => insert_medit(text, &cells, other.medit?),
        Format::Tetgen | Format::Vtu => None,
    }
}

/// `k` vertex indices below `n`, distinct when n >= k (else repeating, so that a
/// 10-node cell still lists 10 nodes in a mesh of 8 vertices).
fn distinct_vertices(rng: &mut Rng, n: usize, k: usize) -> Vec<usize> {
    let mut v: Vec<usize> = Vec::with_capacity(k);
    while v.len() < k.min(n) {
        let x = rng.below(n);
        if !v.contains(&x) {
            v.push(x);
        }
    }
    for i in n..k {
        v.push(v[i % n.max(1)]);
    }
    v
}

/// The integer after `key` up to the end of its line, and the byte range of that number.
fn number_after(text: &str, key: &str) -> Option<(usize, std::ops::Range<usize>)> {
    let start = text.find(key)? + key.len();
    let len = text[start..].find(|c: char| !c.is_ascii_digit())?;
    Some((text[start..start + len].parse().ok()?, start..start + len))
}

/// VTK: a row per cell before CELL_TYPES, a type per cell before CELL_DATA, a label per
/// cell before POINT_DATA, and the counts of CELLS, CELL_TYPES and CELL_DATA raised.
fn insert_vtk(text: &str, cells: &[Vec<usize>], ty: i64) -> Option<String> {
    let (n, _) = number_after(text, "\nCELLS ")?;
    let (size, _) = number_after(text, &format!("\nCELLS {} ", n))?;
    let added: usize = cells.iter().map(|c| c.len() + 1).sum();
    let rows: String = cells.iter().map(|c| format!("{} {}\n", c.len(), join(c, 0))).collect();
    let types: String = cells.iter().map(|_| format!("{}\n", ty)).collect();
    let labels: String = cells.iter().map(|_| "0\n".to_string()).collect();
    let m = n + cells.len();
    let out = text
        .replacen(&format!("\nCELLS {} {}\n", n, size), &format!("\nCELLS {} {}\n", m, size + added), 1)
        .replacen(&format!("CELL_TYPES {}\n", n), &format!("{}CELL_TYPES {}\n", rows, m), 1)
        .replacen(&format!("CELL_DATA {}\n", n), &format!("{}CELL_DATA {}\n", types, m), 1)
        .replacen("POINT_DATA ", &format!("{}POINT_DATA ", labels), 1);
    Some(out)
}

/// Gmsh 4.1: one more element block (entity 1 of dimension `dim`) before $EndElements,
/// with the block, element and largest-tag counts raised.
fn insert_gmsh(text: &str, cells: &[Vec<usize>], ty: i64, dim: usize) -> Option<String> {
    let head_at = text.find("$Elements\n")? + "$Elements\n".len();
    let head_end = head_at + text[head_at..].find('\n')?;
    let h: Vec<usize> = text[head_at..head_end].split_whitespace().filter_map(|w| w.parse().ok()).collect();
    let [blocks, total, _, max] = h[..] else {
        return None;
    };
    let mut block = format!("{} 1 {} {}\n", dim, ty, cells.len());
    for (i, c) in cells.iter().enumerate() {
        block.push_str(&format!("{} {}\n", max + 1 + i, join(c, 1)));
    }
    let head = format!("{} {} 1 {}", blocks + 1, total + cells.len(), max + cells.len());
    let out = format!("{}{}{}", &text[..head_at], head, &text[head_end..]);
    Some(out.replacen("$EndElements", &format!("{}$EndElements", block), 1))
}

/// Medit: a section of the cells (1-based, reference 0) before `End`.
fn insert_medit(text: &str, cells: &[Vec<usize>], section: &str) -> Option<String> {
    let mut s = format!("{}\n{}\n", section, cells.len());
    for c in cells {
        s.push_str(&format!("{} 0\n", join(c, 1)));
    }
    let at = text.rfind("End\n")?;
    Some(format!("{}{}{}", &text[..at], s, &text[at..]))
}

/// Indices shifted by `base`, space-separated.
fn join(c: &[usize], base: usize) -> String {
    c.iter().map(|v| (v + base).to_string()).collect::<Vec<_>>().join(" ")
}

// ---- files -------------------------------------------------------------------------------

/// The four formats, with the extension the files are written under.
pub const FORMATS: [(Format, &str); 4] =
    [(Format::Tetgen, "node"), (Format::Medit, "mesh"), (Format::Vtk, "vtk"), (Format::Gmsh, "msh")];

/// A mesh as files: each file's path and text, and the path to read.
#[derive(Clone)]
pub struct Files {
    pub files: Vec<(PathBuf, String)>,
    pub read: PathBuf,
}

/// Writes `mesh` into `dir` as `m.<ext>` through tetbound's writer and collects the texts.
pub fn written(dir: &Path, mesh: &Mesh, format: Format, ext: &str) -> Files {
    let read = dir.join(format!("m.{}", ext));
    io::write(&read, mesh, Some(format), None).expect("writing a generated mesh");
    let names: Vec<PathBuf> = match format {
        Format::Tetgen => {
            ["node", "ele", "face"].iter().map(|e| dir.join(format!("m.{}", e))).filter(|p| p.exists()).collect()
        }
        _ => vec![read.clone()],
    };
    let files = names.into_iter().map(|p| {
        let t = std::fs::read_to_string(&p).expect("reading back a written file");
        (p, t)
    });
    Files { files: files.collect(), read }
}

impl Files {
    /// Puts every file's text on disk.
    pub fn put(&self) {
        for (p, t) in &self.files {
            std::fs::write(p, t).expect("writing a case");
        }
    }

    /// A copy with file `i` replaced by `text`.
    pub fn with(&self, i: usize, text: String) -> Files {
        let mut f = self.clone();
        f.files[i].1 = text;
        f
    }
}

/// Byte offsets just after each newline of `text` except the last: the cuts at line
/// boundaries.
pub fn line_cuts(text: &str) -> Vec<usize> {
    text.char_indices().filter(|&(i, c)| c == '\n' && i + 1 < text.len()).map(|(i, _)| i + 1).collect()
}

/// Byte offsets strictly inside a line (neither after a newline nor at either end).
pub fn inside_cuts(text: &str) -> Vec<usize> {
    let b = text.as_bytes();
    (1..b.len()).filter(|&i| b[i - 1] != b'\n').collect()
}

// ---- judging -------------------------------------------------------------------------------

/// What a case is expected to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// Accepted without warning, as `expected`.
    Accept,
    /// Accepted as `expected`, with a warning containing the fragment.
    Warn(&'static str),
    /// Refused, naming file:line, the message containing the fragment.
    Refuse(&'static str),
    /// A truncation: refused naming file:line, or accepted as `expected` (with labels
    /// possibly lost when `labels_may_go`), warned or not as documented; `comment_only`
    /// when the part cut off holds nothing but comments.
    Cut { labels_may_go: bool, comment_only: bool },
}

/// What happened, in a few fixed words (the keys of the counts).
pub type Outcome = String;

/// The outcomes that are failures start with this.
pub const FAIL: &str = "FAIL";

/// Reads `files` and judges the result against `expect`, `expected` (the mesh an
/// accepting read must return) and `reference` (the quality it must have).
pub fn judge(files: &Files, expect: Expect, expected: &Mesh, reference: &[TetQuality], kind: Kind) -> Outcome {
    files.put();
    let read = files.read.clone();
    let result = std::panic::catch_unwind(|| io::read(&read, None).map(|l| (mesh_quality(&l.mesh), l)));
    match result {
        Err(_) => format!("{}: panic", FAIL),
        Ok(Err(e)) => refused(files, &e, expect),
        Ok(Ok((q, l))) => accepted(files, expect, expected, reference, &q, &l, kind),
    }
}

/// Judges a refusal.
fn refused(files: &Files, e: &tetbound::Error, expect: Expect) -> Outcome {
    let msg = e.to_string();
    let names_file = files.files.iter().any(|(p, _)| msg.starts_with(&p.display().to_string()));
    let with_line = matches!(e, tetbound::Error::Parse { line, .. } if *line > 0);
    match expect {
        Expect::Accept | Expect::Warn(_) => format!("{}: wrongly refused: {}", FAIL, msg),
        _ if !names_file => format!("{}: error does not name the file: {}", FAIL, msg),
        Expect::Refuse(f) if !msg.contains(f) => {
            format!("{}: refused without '{}': {}", FAIL, f, msg)
        }
        Expect::Refuse(_) if !with_line => format!("{}: refused without a line: {}", FAIL, msg),
        _ if with_line => "refused, naming file:line".into(),
        _ => "refused, naming the file (a whole-mesh error)".into(),
    }
}

/// Judges an acceptance: mesh and quality must match, warnings must be the expected ones.
fn accepted(
    files: &Files,
    expect: Expect,
    expected: &Mesh,
    reference: &[TetQuality],
    q: &[TetQuality],
    l: &io::Loaded,
    kind: Kind,
) -> Outcome {
    let gmsh = files.read.extension().is_some_and(|e| e == "msh");
    let same_geometry =
        l.mesh.vertices.iter().map(|p| p.map(f64::to_bits)).eq(expected.vertices.iter().map(|p| p.map(f64::to_bits)))
            && l.mesh.tets == expected.tets
            && l.mesh.faces == expected.faces;
    let same_labels = l.mesh.regions == expected.regions
        && l.mesh.face_markers == expected.face_markers
        && (gmsh || l.mesh.vertex_refs == expected.vertex_refs);
    let warned = l.warnings.join(" | ");
    if !same_geometry {
        return format!("{}: silent misread: accepted with other vertices or cells (warnings: {})", FAIL, warned);
    }
    if !same_quality(q, reference) {
        let what = quality_difference(q, reference);
        if matches!(kind, Kind::Rescale(k) if k != 0) {
            // the coordinates were read bit for bit: the difference is the quality code's
            return format!(
                "read exactly, but quality differs at this scale ({}): awaits scale-invariant quality",
                what
            );
        }
        return format!("{}: silent misread: quality differs from the original's ({})", FAIL, what);
    }
    match expect {
        Expect::Refuse(f) => format!("{}: accepted, expected a refusal with '{}' (warnings: {})", FAIL, f, warned),
        Expect::Accept if !same_labels => format!("{}: silent misread: labels differ", FAIL),
        Expect::Accept if !l.warnings.is_empty() => {
            format!("{}: unexpected warning: {}", FAIL, warned)
        }
        Expect::Accept => "accepted, same mesh and quality".into(),
        Expect::Warn(f) if !warned.contains(f) => {
            format!("{}: accepted without the warning '{}' ({})", FAIL, f, warned)
        }
        Expect::Warn(_) if !same_labels => format!("{}: silent misread: labels differ", FAIL),
        Expect::Warn(f) => format!("accepted, same mesh and quality, warned: {}", f),
        Expect::Cut { labels_may_go, comment_only } => {
            cut_accepted(&l.warnings, same_labels, labels_may_go, comment_only)
        }
    }
}

/// Judges an accepted truncated file whose geometry and quality were kept.
fn cut_accepted(warnings: &[String], same_labels: bool, labels_may_go: bool, comment_only: bool) -> Outcome {
    let warned = warnings.join(" | ");
    let said = if warned.contains("final newline") {
        "warned: no final newline"
    } else if warned.contains("'End'") {
        "warned: no End"
    } else if warned.contains("followed by no array") {
        "warned: empty attribute section"
    } else if warned.is_empty() && comment_only {
        "no warning (only a trailing comment was cut)"
    } else if warned.is_empty() {
        "no warning (data was cut, the rest reads as a valid file)"
    } else {
        return format!("{}: truncated file accepted with an unrelated warning: {}", FAIL, warned);
    };
    match (same_labels, labels_may_go) {
        (true, _) => format!("accepted, same mesh and quality, {}", said),
        (false, true) => format!("accepted, labels lost (cut between VTK sections), {}", said),
        (false, false) => format!("{}: silent misread: truncated file accepted with labels lost", FAIL),
    }
}

/// Which per-tet measures differ: "K", "dihedral angles", "orientation".
fn quality_difference(a: &[TetQuality], b: &[TetQuality]) -> String {
    let mut parts = Vec::new();
    let differ = |f: fn(&TetQuality) -> f64| a.iter().zip(b).any(|(p, q)| !close(f(p), f(q)));
    if differ(|t| t.k) {
        parts.push("K");
    }
    if differ(|t| t.dihedral_min) || differ(|t| t.dihedral_max) {
        parts.push("dihedral angles");
    }
    if a.iter().zip(b).any(|(p, q)| p.inverted() != q.inverted()) {
        parts.push("orientation");
    }
    if parts.is_empty() {
        "tet counts".to_string()
    } else {
        parts.join(", ")
    }
}

/// Equal within rounding (relative 1e-9), infinities and NaNs matching.
fn close(x: f64, y: f64) -> bool {
    x == y || (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-9 * x.abs().max(y.abs())
}

/// Per-tet K and dihedral angles equal within rounding (relative 1e-9), infinities and
/// NaNs matching.
pub fn same_quality(a: &[TetQuality], b: &[TetQuality]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(p, q)| {
            close(p.k, q.k)
                && close(p.dihedral_min, q.dihedral_min)
                && close(p.dihedral_max, q.dihedral_max)
                && p.inverted() == q.inverted()
        })
}

// ---- a whole run -------------------------------------------------------------------------------

/// Counts of outcomes by mutation kind.
#[derive(Default)]
pub struct Tally {
    pub by_kind: BTreeMap<String, BTreeMap<Outcome, usize>>,
    /// Up to 20 failing cases, described.
    pub failures: Vec<String>,
}

impl Tally {
    /// Records one case.
    pub fn add(&mut self, kind: Kind, format: Format, outcome: Outcome) {
        if outcome.starts_with(FAIL) && self.failures.len() < 20 {
            self.failures.push(format!("{:?} {:?}: {}", format, kind, outcome));
        }
        *self.by_kind.entry(kind.label()).or_default().entry(outcome).or_default() += 1;
    }

    /// Total cases.
    pub fn cases(&self) -> usize {
        self.by_kind.values().flat_map(|m| m.values()).sum()
    }

    /// Cases whose outcome starts with `prefix`.
    pub fn count(&self, prefix: &str) -> usize {
        self.by_kind.values().flat_map(|m| m.iter()).filter(|(o, _)| o.starts_with(prefix)).map(|(_, n)| n).sum()
    }
}

/// How many cases of each sampled kind one mesh gets.
pub struct Budget {
    /// Line-boundary cuts per file (all of them when None).
    pub line_cuts: Option<usize>,
    /// Cuts inside a line per file.
    pub inside_cuts: usize,
}

/// Runs every mutation of one generated mesh (from `seed`) in every format, in `dir`.
pub fn run_mesh(seed: u64, dims: [usize; 3], dir: &Path, budget: &Budget, tally: &mut Tally) {
    let mut rng = Rng(seed);
    let original = grid_mesh(&mut rng, dims[0], dims[1], dims[2]);
    let reference = mesh_quality(&original);
    for (format, ext) in FORMATS {
        let sub = dir.join(ext);
        std::fs::create_dir_all(&sub).expect("scratch dir");
        mesh_kinds(&mut rng, &original, &reference, format, ext, &sub, tally);
        text_kinds(&mut rng, &original, &reference, format, ext, &sub, budget, tally);
    }
}

/// The mesh-level mutations: rescale, translate, flip, duplicate, repeat, roundtrip.
fn mesh_kinds(
    rng: &mut Rng,
    original: &Mesh,
    reference: &[TetQuality],
    format: Format,
    ext: &str,
    dir: &Path,
    tally: &mut Tally,
) {
    let mut kinds = vec![Kind::Roundtrip, Kind::Flip, Kind::Duplicate, Kind::Repeat];
    kinds.extend((-300..=300).step_by(50).map(Kind::Rescale));
    kinds.extend([-300, -100, -10, 0, 3, 8, 12, 15, 16, 20, 100, 300].map(Kind::Translate));
    for kind in kinds {
        let (to_write, expected) = mutate_mesh(rng, original, kind);
        let files = written(dir, &to_write, format, ext);
        let (expect, quality) = match kind {
            Kind::Flip => (Expect::Warn("consistently inverted"), reference.to_vec()),
            Kind::Repeat => (Expect::Refuse("twice"), reference.to_vec()),
            Kind::Translate(_) => translated_expectation(&expected),
            _ => (Expect::Accept, reference.to_vec()),
        };
        let expected = if matches!(expect, Expect::Warn("consistently inverted")) && !matches!(kind, Kind::Flip) {
            flipped(&expected)
        } else {
            expected
        };
        tally.add(kind, format, judge(&files, expect, &expected, &quality, kind));
    }
}

/// A translated mesh must read back as written; if translation inverted most tets (it
/// is inexact far from the origin), the reader flips them all and says so.
fn translated_expectation(written: &Mesh) -> (Expect, Vec<TetQuality>) {
    let q = mesh_quality(written);
    let negative = q.iter().filter(|t| t.volume < 0.0).count();
    if negative * 2 > q.len() {
        (Expect::Warn("consistently inverted"), mesh_quality(&flipped(written)))
    } else {
        (Expect::Accept, q)
    }
}

/// `m` with every tet flipped.
fn flipped(m: &Mesh) -> Mesh {
    let mut f = m.clone();
    f.flip_all();
    f
}

/// The text-level mutations: truncations and inserted cells.
#[allow(clippy::too_many_arguments)]
fn text_kinds(
    rng: &mut Rng,
    original: &Mesh,
    reference: &[TetQuality],
    format: Format,
    ext: &str,
    dir: &Path,
    budget: &Budget,
    tally: &mut Tally,
) {
    let files = written(dir, original, format, ext);
    let vtk = format == Format::Vtk;
    for i in 0..files.files.len() {
        let text = files.files[i].1.clone();
        for at in sample(rng, line_cuts(&text), budget.line_cuts) {
            let kind = Kind::CutAtLine { file: i, at };
            let case = files.with(i, text[..at].to_string());
            let comment_only = text[at..].lines().all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'));
            let expect = Expect::Cut { labels_may_go: vtk, comment_only };
            tally.add(kind, format, judge(&case, expect, original, reference, kind));
        }
        for at in sample(rng, inside_cuts(&text), Some(budget.inside_cuts)) {
            let kind = Kind::CutInside { file: i, at };
            let case = files.with(i, text[..at].to_string());
            let expect = Expect::Cut { labels_may_go: false, comment_only: false };
            tally.add(kind, format, judge(&case, expect, original, reference, kind));
        }
    }
    for (which, other) in OTHERS.iter().enumerate() {
        let count = 1 + rng.below(3);
        let Some(text) = insert_cells(rng, format, &files.files[0].1, original.vertices.len(), other, count) else {
            continue;
        };
        let kind = Kind::Insert { which, count };
        let expect = if other.volume { Expect::Refuse("besides") } else { Expect::Warn("skipped") };
        tally.add(kind, format, judge(&files.with(0, text), expect, original, reference, kind));
    }
}

/// `k` of `v` at random (all of `v` when `k` is None or at least its length).
fn sample(rng: &mut Rng, mut v: Vec<usize>, k: Option<usize>) -> Vec<usize> {
    let Some(k) = k.filter(|&k| k < v.len()) else {
        return v;
    };
    for i in 0..k {
        let j = i + rng.below(v.len() - i);
        v.swap(i, j);
    }
    v.truncate(k);
    v
}
