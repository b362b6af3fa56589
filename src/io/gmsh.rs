//! Gmsh `.msh` files: MSH 4.1 ASCII read and written, MSH 2.2 ASCII read (2.0 and 2.1,
//! laid out the same, are read too).
//!
//! Read: `$MeshFormat` (binary files and other versions are refused with a clear error),
//! `$Entities` (4.1: the physical tags of each entity), `$Nodes` and `$Elements`;
//! `$PhysicalNames` and every other section are skipped. Node tags may be sparse and in
//! any order: they are mapped to 0-based indices in the order the nodes are listed.
//! Parametric node blocks are read, their extra coordinates dropped. Elements of type 4
//! (4-node tet) and 2 (3-node triangle) are kept. Any other volume element (hexahedra,
//! prisms, pyramids, second- and higher-order tets...) is an error that counts each type
//! found, since reading the tets alone would drop part of the mesh; points, lines and
//! other surface elements are skipped with a warning that counts them; an element type
//! tetbound does not know (not among gmsh's types 1-31, 92, 93) is an error. A tet or
//! triangle listing a node twice is an error naming its line.
//!
//! Truncation: every declared count (nodes, elements, blocks, entities) that the data
//! does not fill is an error naming the line, and so is a missing `$End...` keyword.
//! Gmsh ends its files with a newline: a last line carrying data without one is an error;
//! a last `$End...` keyword without one is a warning. The label of a kept element
//! is, in 4.1, the first physical tag of its entity, or the entity tag when the entity
//! has none; in 2.2, its first tag (physical) unless that is 0, then its second
//! (elementary). Tets and triangles are returned in element-tag order, which is file
//! order whenever tags increase through the file (as gmsh writes them); sorting makes
//! the order survive this module's writer, which groups elements by entity.
//!
//! Written (4.1 ASCII, loadable by gmsh): one volume entity per distinct region and one
//! surface entity per distinct face marker. Entity tags are 1, 2, ... in ascending order
//! of label, and each entity's single physical tag is the label itself, whatever its sign,
//! so the labels read back exactly, 0 and negative ones included (gmsh 4.8 loads such a
//! file and saves the physical tags back unchanged; other tools may ignore non-positive
//! physical groups). All nodes are in one block of volume entity 1 (tag = index + 1);
//! elements come in one block per entity, tets tagged index + 1, triangles after them.
//! MSH has no per-node label: `vertex_refs` are not stored and read back as 0.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use super::text::{and_list, capacity, check_final_newline, count_of, other_volume_cells, skipped_cells, Tokens};
use crate::error::Result;
use crate::mesh::Mesh;

/// Gmsh element type of a 3-node triangle.
const TRIANGLE: i64 = 2;
/// Gmsh element type of a 4-node tetrahedron.
const TET: i64 = 4;
/// A bound on counts that only have to be sane (the file runs out long before).
const MANY: usize = usize::MAX >> 2;

/// The layout of the file, from `$MeshFormat`.
#[derive(Clone, Copy, PartialEq)]
enum Version {
    /// MSH 2.x: one element per line with its own tags.
    V2,
    /// MSH 4.1: entity blocks.
    V41,
}

/// Nodes read: coordinates in file order and the map from node tag to index.
#[derive(Default)]
struct Nodes {
    coords: Vec<[f64; 3]>,
    index: HashMap<i64, u32>,
}

/// Kept elements as (element tag, vertices, label), before sorting by tag.
#[derive(Default)]
struct Elements {
    tets: Vec<(i64, [u32; 4], i32)>,
    faces: Vec<(i64, [u32; 3], i32)>,
    /// Elements not kept, by type: (count, line of the first).
    others: std::collections::BTreeMap<i64, (usize, usize)>,
}

/// First physical tag of each entity that has one, by dimension then entity tag (4.1).
#[derive(Default)]
struct Entities {
    physical: [HashMap<i64, i32>; 4],
}

/// Reads a Gmsh mesh from `text` (the contents of `path`); findings that do not stop
/// the read are pushed onto `warnings`.
pub fn read(path: &Path, text: &str, warnings: &mut Vec<String>) -> Result<Mesh> {
    let mut t = Tokens::new(path, text, None);
    let version = mesh_format(&mut t)?;
    let (nodes, elements) = read_sections(&mut t, version, text.len())?;
    check_final_newline(path, text, None, |l| l.starts_with("$End"), warnings)?;
    check_others(path, &elements, warnings)?;
    Ok(assemble(nodes, elements))
}

/// Refuses volume elements other than linear tets, counting each type; says which
/// lower-dimensional elements were skipped.
fn check_others(path: &Path, elements: &Elements, warnings: &mut Vec<String>) -> Result<()> {
    let describe = |volume: bool| {
        let picked: Vec<_> = elements
            .others
            .iter()
            .filter_map(|(&ty, &f)| kind(ty).map(|k| (ty, f, k)))
            .filter(|(_, _, k)| (k.0 == 3) == volume)
            .collect();
        let parts: Vec<String> = picked
            .iter()
            .enumerate()
            .map(|(j, (ty, f, k))| {
                format!("{} ({}type {})", count_of(f.0, k.1, k.2), if j == 0 { "Gmsh " } else { "" }, ty)
            })
            .collect();
        (and_list(&parts), picked.iter().map(|p| p.1 .1).min())
    };
    if let (what, Some(line)) = describe(true) {
        return Err(other_volume_cells(path, line, &what, elements.tets.len()));
    }
    if let (what, Some(line)) = describe(false) {
        warnings.push(skipped_cells(path, line, &what));
    }
    Ok(())
}

/// Dimension and name (singular, plural) of the gmsh element types tetbound knows.
fn kind(ty: i64) -> Option<(u8, &'static str, &'static str)> {
    Some(match ty {
        1 => (1, "line", "lines"),
        2 => (2, "triangle", "triangles"),
        3 => (2, "quadrangle", "quadrangles"),
        4 => (3, "tet", "tets"),
        5 => (3, "hexahedron", "hexahedra"),
        6 => (3, "prism", "prisms"),
        7 => (3, "pyramid", "pyramids"),
        8 | 26..=28 => (1, "higher-order line", "higher-order lines"),
        9 | 20..=25 => (2, "higher-order triangle", "higher-order triangles"),
        10 | 16 => (2, "higher-order quadrangle", "higher-order quadrangles"),
        11 => (3, "second-order tet (10 nodes)", "second-order tets (10 nodes)"),
        29..=31 => (3, "higher-order tet", "higher-order tets"),
        12 | 17 | 92 | 93 => (3, "higher-order hexahedron", "higher-order hexahedra"),
        13 | 18 => (3, "higher-order prism", "higher-order prisms"),
        14 | 19 => (3, "higher-order pyramid", "higher-order pyramids"),
        15 => (0, "point", "points"),
        _ => return None,
    })
}

/// Reads `$MeshFormat`: version, file type (0 = ASCII), data size.
fn mesh_format(t: &mut Tokens) -> Result<Version> {
    let first = t.next("'$MeshFormat'")?;
    if first == "$NOD" {
        return Err(t.err("MSH 1 files are not supported: re-save the mesh as MSH 4.1 or 2.2 ASCII"));
    }
    if first != "$MeshFormat" {
        return Err(t.err(format!("not a Gmsh .msh file: expected '$MeshFormat', found '{}'", excerpt(first))));
    }
    let version = t.next("the MSH version")?;
    let file_type = t.i64("the file type (0 for ASCII)")?;
    t.next("the data size")?;
    if file_type != 0 {
        return Err(t.err("binary .msh is not supported: re-save the mesh as ASCII (Mesh.Binary = 0)"));
    }
    let v = match version {
        "4.1" => Version::V41,
        "2" | "2.0" | "2.1" | "2.2" => Version::V2,
        _ => {
            let why = "tetbound reads 4.1 and 2.2 (re-save with -format msh41)";
            return Err(t.err(format!("MSH version {} is not supported: {}", excerpt(version), why)));
        }
    };
    t.expect("$EndMeshFormat")?;
    Ok(v)
}

/// At most 60 characters of `s`, for quoting in an error message.
fn excerpt(s: &str) -> String {
    s.chars().take(60).collect()
}

/// Reads the sections after `$MeshFormat` until the end of the file.
fn read_sections(t: &mut Tokens, version: Version, len: usize) -> Result<(Nodes, Elements)> {
    let mut entities = Entities::default();
    let mut nodes: Option<Nodes> = None;
    let mut elements: Option<Elements> = None;
    while let Some(section) = t.next_opt() {
        match section {
            "$Entities" if version == Version::V41 => entities = read_entities(t)?,
            "$Nodes" if nodes.is_some() => return Err(t.err("a second $Nodes section")),
            "$Nodes" if version == Version::V41 => nodes = Some(read_nodes41(t, len)?),
            "$Nodes" => nodes = Some(read_nodes2(t, len)?),
            "$Elements" if elements.is_some() => return Err(t.err("a second $Elements section")),
            "$Elements" => {
                let n = nodes.as_ref().ok_or_else(|| t.err("$Elements comes before $Nodes"))?;
                elements = Some(match version {
                    Version::V41 => read_elements41(t, n, &entities)?,
                    Version::V2 => read_elements2(t, n)?,
                });
            }
            s if s.starts_with('$') && !s.starts_with("$End") => skip_section(t, s)?,
            other => return Err(t.err(format!("expected a section such as '$Nodes', found '{}'", excerpt(other)))),
        }
    }
    // named at the last line: a file cut between sections ends there
    let nodes = nodes.ok_or_else(|| t.err("no $Nodes section before the end of the file"))?;
    let elements = elements.ok_or_else(|| t.err("no $Elements section before the end of the file"))?;
    Ok((nodes, elements))
}

/// Skips section `$Name` up to its `$EndName`.
fn skip_section(t: &mut Tokens, name: &str) -> Result<()> {
    let end = format!("$End{}", &name[1..]);
    while t.next(&format!("'{}'", end))? != end {}
    Ok(())
}

/// Reads a 4.1 `$Entities` section, keeping each entity's first physical tag.
fn read_entities(t: &mut Tokens) -> Result<Entities> {
    let mut counts = [0usize; 4];
    for c in counts.iter_mut() {
        *c = t.count("the number of entities", MANY)?;
    }
    let mut entities = Entities::default();
    for (dim, &n) in counts.iter().enumerate() {
        for _ in 0..n {
            if let Some((tag, p)) = entity(t, dim)? {
                entities.physical[dim].insert(tag, p);
            }
        }
    }
    t.expect("$EndEntities")?;
    Ok(entities)
}

/// Reads one entity of dimension `dim`: tag, coordinates or bounding box, physical
/// tags, bounding entities. Returns the tag and first physical tag, if any.
fn entity(t: &mut Tokens, dim: usize) -> Result<Option<(i64, i32)>> {
    let tag = t.i64("an entity tag")?;
    for _ in 0..if dim == 0 { 3 } else { 6 } {
        t.next("an entity coordinate")?;
    }
    let n_physical = t.count("the number of physical tags", MANY)?;
    let mut first = None;
    for _ in 0..n_physical {
        let p = t.label("a physical tag")?;
        first = first.or(Some(p));
    }
    if dim > 0 {
        for _ in 0..t.count("the number of bounding entities", MANY)? {
            t.i64("a bounding entity tag")?;
        }
    }
    Ok(first.map(|p| (tag, p)))
}

/// Reads a 4.1 `$Nodes` section: a header, then entity blocks of tags then coordinates.
fn read_nodes41(t: &mut Tokens, len: usize) -> Result<Nodes> {
    let n_blocks = t.count("the number of node blocks", MANY)?;
    let total = t.count("the number of nodes", u32::MAX as usize - 1)?;
    t.i64("the smallest node tag")?;
    t.i64("the largest node tag")?;
    let mut nodes = Nodes::with_capacity(capacity(total, len, 8));
    for _ in 0..n_blocks {
        node_block(t, &mut nodes, total)?;
    }
    if nodes.coords.len() != total {
        return Err(t.err(format!("$Nodes declares {} nodes but its blocks hold {}", total, nodes.coords.len())));
    }
    t.expect("$EndNodes")?;
    Ok(nodes)
}

impl Nodes {
    /// Empty, with room for `n` nodes.
    fn with_capacity(n: usize) -> Nodes {
        Nodes { coords: Vec::with_capacity(n), index: HashMap::with_capacity(n) }
    }

    /// Records node `tag` as the next index; a tag listed twice is an error.
    fn add_tag(&mut self, t: &Tokens, tag: i64, index: usize) -> Result<()> {
        if self.index.insert(tag, index as u32).is_some() {
            return Err(t.err(format!("node tag {} is listed twice", tag)));
        }
        Ok(())
    }
}

/// Reads one 4.1 node block (at most `total` nodes in all), skipping parametric
/// coordinates (one per dimension of the entity).
fn node_block(t: &mut Tokens, nodes: &mut Nodes, total: usize) -> Result<()> {
    let dim = t.count("the entity dimension", 3)?;
    t.i64("the entity tag")?;
    let parametric = t.count("the parametric flag (0 or 1)", 1)?;
    let start = nodes.coords.len();
    let n = t.count("the number of nodes in the block", total - start)?;
    for k in 0..n {
        let tag = t.i64("a node tag")?;
        nodes.add_tag(t, tag, start + k)?;
    }
    for _ in 0..n {
        nodes.coords.push(point(t)?);
        for _ in 0..parametric * dim {
            t.f64("a parametric coordinate")?;
        }
    }
    Ok(())
}

/// Reads x y z.
fn point(t: &mut Tokens) -> Result<[f64; 3]> {
    Ok([t.f64("x")?, t.f64("y")?, t.f64("z")?])
}

/// Reads a 2.2 `$Nodes` section: a count, then `tag x y z` per node.
fn read_nodes2(t: &mut Tokens, len: usize) -> Result<Nodes> {
    let n = t.count("the number of nodes", u32::MAX as usize - 1)?;
    let mut nodes = Nodes::with_capacity(capacity(n, len, 8));
    for i in 0..n {
        let tag = t.i64("a node tag")?;
        nodes.add_tag(t, tag, i)?;
        nodes.coords.push(point(t)?);
    }
    t.expect("$EndNodes")?;
    Ok(nodes)
}

/// Reads a 4.1 `$Elements` section: a header, then entity blocks.
fn read_elements41(t: &mut Tokens, nodes: &Nodes, entities: &Entities) -> Result<Elements> {
    let n_blocks = t.count("the number of element blocks", MANY)?;
    let total = t.count("the number of elements", MANY)?;
    t.i64("the smallest element tag")?;
    t.i64("the largest element tag")?;
    let mut elements = Elements::default();
    let mut seen = 0;
    for _ in 0..n_blocks {
        let dim = t.count("the entity dimension", 3)?;
        let entity = t.i64("the entity tag")?;
        let ty = t.i64("the element type")?;
        let n = t.count("the number of elements in the block", total - seen)?;
        seen += n;
        let label = entities.physical[dim].get(&entity).map_or(entity, |&p| p as i64);
        for _ in 0..n {
            let tag = t.i64("an element tag")?;
            element(t, nodes, ty, tag, label, &mut elements)?;
        }
    }
    if seen != total {
        return Err(t.err(format!("$Elements declares {} elements but its blocks hold {}", total, seen)));
    }
    t.expect("$EndElements")?;
    Ok(elements)
}

/// Reads a 2.2 `$Elements` section: a count, then `tag type ntags tags... nodes...`.
fn read_elements2(t: &mut Tokens, nodes: &Nodes) -> Result<Elements> {
    let n = t.count("the number of elements", MANY)?;
    let mut elements = Elements::default();
    for _ in 0..n {
        let tag = t.i64("an element tag")?;
        let ty = t.i64("the element type")?;
        let label = tags2(t)?;
        element(t, nodes, ty, tag, label, &mut elements)?;
    }
    t.expect("$EndElements")?;
    Ok(elements)
}

/// Reads a 2.2 element's tag list; its label is the physical tag (first), or the
/// elementary tag (second) when the physical one is 0.
fn tags2(t: &mut Tokens) -> Result<i64> {
    let n = t.count("the number of tags", MANY)?;
    let mut label = 0;
    for k in 0..n {
        let v = t.i64("an element tag value")?;
        if k < 2 && label == 0 {
            label = v;
        }
    }
    Ok(label)
}

/// Reads the nodes of one element of type `ty`: kept for tets and triangles, counted
/// (by type, see `check_others`) and skipped otherwise; an unknown type is refused.
fn element(t: &mut Tokens, nodes: &Nodes, ty: i64, tag: i64, label: i64, out: &mut Elements) -> Result<()> {
    match ty {
        TET => {
            let c = cell::<4>(t, nodes, tag, "tet")?;
            out.tets.push((tag, c, label32(t, label)?));
        }
        TRIANGLE => {
            let c = cell::<3>(t, nodes, tag, "triangle")?;
            out.faces.push((tag, c, label32(t, label)?));
        }
        _ => {
            let line = t.line();
            if kind(ty).is_none() {
                let why = "tetbound knows gmsh types 1 to 31, 92 and 93 and cannot tell what it holds";
                return Err(t.err(format!("element {} has type {}: {}", tag, ty, why)));
            }
            skip_nodes(t, ty)?;
            out.others.entry(ty).or_insert((0, line)).0 += 1;
        }
    }
    Ok(())
}

/// Reads the N node tags of element `tag` (a `kind`) as 0-based node indices; a node
/// listed twice is an error naming the line.
fn cell<const N: usize>(t: &mut Tokens, nodes: &Nodes, tag: i64, kind: &str) -> Result<[u32; N]> {
    let mut c = [0u32; N];
    for k in 0..N {
        c[k] = node(t, nodes)?;
        if let Some(j) = (0..k).find(|&j| c[j] == c[k]) {
            let listed = nodes.index.iter().find(|e| *e.1 == c[j]).map_or(0, |e| *e.0);
            return Err(t.err(format!("element {}, a {}, lists node {} twice", tag, kind, listed)));
        }
    }
    Ok(c)
}

/// The next node tag as a 0-based node index.
fn node(t: &mut Tokens, nodes: &Nodes) -> Result<u32> {
    let tag = t.i64("a node tag")?;
    nodes.index.get(&tag).copied().ok_or_else(|| t.err(format!("node tag {} is not listed in $Nodes", tag)))
}

/// A label that must fit in 32 bits.
fn label32(t: &Tokens, v: i64) -> Result<i32> {
    i32::try_from(v).map_err(|_| t.err(format!("label {} does not fit in 32 bits", v)))
}

/// Skips the node list of an element of type `ty`: by its node count when known, else
/// to the end of the line (gmsh writes one element per line).
fn skip_nodes(t: &mut Tokens, ty: i64) -> Result<()> {
    match nodes_per_element(ty) {
        Some(n) => {
            for _ in 0..n {
                t.next("a node tag")?;
            }
        }
        None => t.skip_line(),
    }
    Ok(())
}

/// The number of nodes of a gmsh element type, for the types gmsh documents by number.
fn nodes_per_element(ty: i64) -> Option<usize> {
    const COUNTS: [usize; 31] =
        [2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1, 8, 20, 15, 13, 9, 10, 12, 15, 15, 21, 4, 5, 6, 20, 35, 56];
    match ty {
        1..=31 => COUNTS.get(ty as usize - 1).copied(),
        92 => Some(64),
        93 => Some(125),
        _ => None,
    }
}

/// Builds the mesh from what was read, elements in tag order.
fn assemble(nodes: Nodes, mut elements: Elements) -> Mesh {
    sort_by_tag(&mut elements.tets);
    sort_by_tag(&mut elements.faces);
    let n = nodes.coords.len();
    Mesh {
        vertices: nodes.coords,
        vertex_refs: vec![0; n],
        tets: elements.tets.iter().map(|e| e.1).collect(),
        regions: elements.tets.iter().map(|e| e.2).collect(),
        faces: elements.faces.iter().map(|e| e.1).collect(),
        face_markers: elements.faces.iter().map(|e| e.2).collect(),
        generator: Some("gmsh".to_string()),
    }
}

/// Sorts elements by tag (stably), unless they already are.
fn sort_by_tag<T>(v: &mut [(i64, T, i32)]) {
    if v.windows(2).any(|w| w[0].0 > w[1].0) {
        v.sort_by_key(|e| e.0);
    }
}

/// Writes `mesh` as MSH 4.1 ASCII (see the module docs for the entity scheme).
pub fn write(w: &mut dyn Write, mesh: &Mesh) -> std::io::Result<()> {
    let regions: Vec<i32> = (0..mesh.tets.len()).map(|i| mesh.regions.get(i).copied().unwrap_or(0)).collect();
    let markers: Vec<i32> = (0..mesh.faces.len()).map(|i| mesh.face_markers.get(i).copied().unwrap_or(0)).collect();
    let (volumes, surfaces) = (distinct(&regions), distinct(&markers));
    writeln!(w, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    write_entities(w, mesh, &volumes, &surfaces)?;
    write_nodes(w, mesh)?;
    let blocks = volumes.len() + surfaces.len();
    let total = regions.len() + markers.len();
    writeln!(w, "$Elements\n{} {} {} {}", blocks, total, (total > 0) as usize, total)?;
    let tets: Vec<&[u32]> = mesh.tets.iter().map(|c| &c[..]).collect();
    write_blocks(w, 3, TET, &tets, &regions, &volumes, 1)?;
    let faces: Vec<&[u32]> = mesh.faces.iter().map(|c| &c[..]).collect();
    write_blocks(w, 2, TRIANGLE, &faces, &markers, &surfaces, tets.len() + 1)?;
    writeln!(w, "$EndElements")
}

/// The distinct values of `labels`, ascending: entity k + 1 holds label `[k]`.
fn distinct(labels: &[i32]) -> Vec<i32> {
    let mut v = labels.to_vec();
    v.sort_unstable();
    v.dedup();
    v
}

/// Writes `$Entities`: the surfaces and volumes, each with its label as physical tag.
/// There is always a volume entity 1, which holds the nodes.
fn write_entities(w: &mut dyn Write, mesh: &Mesh, volumes: &[i32], surfaces: &[i32]) -> std::io::Result<()> {
    let bbox = match mesh.vertices.is_empty() {
        true => "0 0 0 0 0 0".to_string(),
        false => {
            let (lo, hi) = mesh.bounding_box();
            format!("{} {} {} {} {} {}", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2])
        }
    };
    writeln!(w, "$Entities\n0 0 {} {}", surfaces.len(), volumes.len().max(1))?;
    for (k, label) in surfaces.iter().enumerate() {
        writeln!(w, "{} {} 1 {} 0", k + 1, bbox, label)?;
    }
    for (k, label) in volumes.iter().enumerate() {
        writeln!(w, "{} {} 1 {} 0", k + 1, bbox, label)?;
    }
    if volumes.is_empty() {
        writeln!(w, "1 {} 0 0", bbox)?;
    }
    writeln!(w, "$EndEntities")
}

/// Writes `$Nodes`: one block in volume entity 1, node tag = index + 1.
fn write_nodes(w: &mut dyn Write, mesh: &Mesh) -> std::io::Result<()> {
    let n = mesh.vertices.len();
    if n == 0 {
        return writeln!(w, "$Nodes\n0 0 0 0\n$EndNodes");
    }
    writeln!(w, "$Nodes\n1 {} 1 {}\n3 1 0 {}", n, n, n)?;
    for i in 1..=n {
        writeln!(w, "{}", i)?;
    }
    for p in &mesh.vertices {
        writeln!(w, "{} {} {}", p[0], p[1], p[2])?;
    }
    writeln!(w, "$EndNodes")
}

/// Writes one element block per entity of dimension `dim`: cell i (of `ty`) goes to
/// the entity of `labels[i]`, tagged `first_tag + i`, in increasing tag order.
fn write_blocks(
    w: &mut dyn Write,
    dim: usize,
    ty: i64,
    cells: &[&[u32]],
    labels: &[i32],
    entities: &[i32],
    first_tag: usize,
) -> std::io::Result<()> {
    let mut order: Vec<usize> = (0..cells.len()).collect();
    order.sort_by_key(|&i| labels[i]);
    for run in order.chunk_by(|&a, &b| labels[a] == labels[b]) {
        let entity = entities.binary_search(&labels[run[0]]).map_or(0, |k| k + 1);
        writeln!(w, "{} {} {} {}", dim, entity, ty, run.len())?;
        for &i in run {
            write!(w, "{}", first_tag + i)?;
            for v in cells[i] {
                write!(w, " {}", v + 1)?;
            }
            writeln!(w)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    /// Reads `text` as if it came from "t.msh".
    fn parse(text: &str) -> Result<Mesh> {
        read(Path::new("t.msh"), text, &mut Vec::new())
    }

    /// The line an error names, with its message (panics on Ok or another error kind).
    fn err_line(r: Result<Mesh>) -> (usize, String) {
        match r {
            Err(Error::Parse { line, msg, .. }) => (line, msg),
            Err(e) => panic!("unexpected error kind: {}", e),
            Ok(_) => panic!("expected an error"),
        }
    }

    /// MSH 4.1 with physical names, an unknown section, sparse node tags, a parametric
    /// block, a point element, out-of-order element tags, an entity without physical tag.
    const V41: &str = "$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
3 7 \"inner region\"
2 5 \"wall\"
$EndPhysicalNames
$Comments
anything $Nodes here
$EndComments
$Entities
1 0 1 2
1 0 0 0 0
10 0 0 0 1 1 1 1 5 0
1 0 0 0 1 1 1 2 7 8 1 10
2 0 0 0 1 1 1 0 1 -10
$EndEntities
$Nodes
3 6 10 60
0 1 0 1
10
0 0 0
2 10 1 2
30
20
1 0 0 0.5 0.5
0 1 0 0.25 0.75
3 1 0 3
40
50
60
0 0 1
1 1 1
2 2 2
$EndNodes
$Elements
4 5 1 9
0 1 15 1
9 10
2 10 2 1
5 10 20 30
3 1 4 2
3 10 20 30 40
1 20 30 40 50
3 2 4 1
2 20 30 40 60
$EndElements
";

    #[test]
    fn reads_msh41() {
        let m = parse(V41).unwrap();
        let v =
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
        assert_eq!(m.vertices, v);
        assert_eq!(m.vertex_refs, vec![0; 6]);
        assert_eq!(m.tets, vec![[2, 1, 3, 4], [2, 1, 3, 5], [0, 2, 1, 3]]);
        assert_eq!(m.regions, vec![7, 2, 7]);
        assert_eq!(m.faces, vec![[0, 2, 1]]);
        assert_eq!(m.face_markers, vec![5]);
        assert_eq!(m.generator.as_deref(), Some("gmsh"));
    }

    /// MSH 2.2: a point element skipped, a physical tag of 0 falling back to elementary.
    const V22: &str = "$MeshFormat
2.2 0 8
$EndMeshFormat
$Nodes
5
1 0 0 0
2 1 0 0
3 0 1 0
4 0 0 1
7 1 1 1
$EndNodes
$Elements
4
1 15 2 0 1 1
2 2 2 3 9 1 2 3
3 4 2 0 4 1 2 3 4
4 4 3 6 4 2 2 3 4 7
$EndElements
";

    #[test]
    fn reads_msh22() {
        let m = parse(V22).unwrap();
        assert_eq!(
            m.vertices,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]]
        );
        assert_eq!(m.vertex_refs, vec![0; 5]);
        assert_eq!(m.tets, vec![[0, 1, 2, 3], [1, 2, 3, 4]]);
        assert_eq!(m.regions, vec![4, 6]);
        assert_eq!(m.faces, vec![[0, 1, 2]]);
        assert_eq!(m.face_markers, vec![3]);
        assert_eq!(m.generator.as_deref(), Some("gmsh"));
    }

    /// A mesh with awkward coordinates and interleaved, zero and negative labels.
    fn sample() -> Mesh {
        Mesh {
            vertices: vec![
                [0.1, -0.0, 1e-300],
                [std::f64::consts::PI, 123456.789, -7.25],
                [1.0 / 3.0, 2.0f64.sqrt(), 1e300],
                [-5e-324, 0.2 + 0.1, 42.0],
                [9.0, 8.0, 7.0],
                [-1.0, -2.0, -3.0],
            ],
            vertex_refs: vec![0; 6],
            tets: vec![[0, 1, 2, 3], [1, 2, 3, 4], [2, 3, 4, 5], [0, 2, 4, 5], [0, 1, 3, 5]],
            regions: vec![0, -3, 0, 5, -3],
            faces: vec![[0, 1, 2], [2, 3, 4], [3, 4, 5]],
            face_markers: vec![11, 0, 11],
            generator: Some("gmsh".into()),
        }
    }

    /// Writes `mesh` to a string.
    fn written(mesh: &Mesh) -> String {
        let mut out = Vec::new();
        write(&mut out, mesh).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn write_then_read_is_exact() {
        let m = sample();
        let back = parse(&written(&m)).unwrap();
        assert_eq!(back, m);
        for (a, b) in back.vertices.iter().zip(&m.vertices) {
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        }
    }

    #[test]
    fn writes_one_block_per_entity_with_labels_as_physical_tags() {
        let text = written(&sample());
        assert!(text.starts_with("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 2 3\n"));
        assert!(text.contains("\n1 -1 -2 -7.25 9 123456.789 1000"), "{}", text);
        assert!(text.contains(" 1 -3 0\n2 ") && text.contains(" 1 0 0\n3 ") && text.contains(" 1 5 0\n$EndEntities"));
        assert!(text.contains("$Nodes\n1 6 1 6\n3 1 0 6\n1\n2\n"));
        let tets =
            "$Elements\n5 8 1 8\n3 1 4 2\n2 2 3 4 5\n5 1 2 4 6\n3 2 4 2\n1 1 2 3 4\n3 3 4 5 6\n3 3 4 1\n4 1 3 5 6\n";
        assert!(text.contains(tets), "{}", text);
        assert!(text.contains("2 1 2 1\n7 3 4 5\n2 2 2 2\n6 1 2 3\n8 4 5 6\n$EndElements\n"));
    }

    #[test]
    fn refuses_binary_other_versions_and_high_order() {
        let (line, msg) = err_line(parse("$MeshFormat\n4.1 1 8\n\u{1}\u{0}\n$EndMeshFormat\n"));
        assert_eq!(line, 2);
        assert!(msg.contains("binary .msh is not supported"), "{}", msg);
        let (line, msg) = err_line(parse("$MeshFormat\n4 0 8\n$EndMeshFormat\n"));
        assert_eq!(line, 2);
        assert!(msg.contains("MSH version 4 is not supported"), "{}", msg);
        let text = V22.replace("3 4 2 0 4 1 2 3 4\n", "3 11 2 0 4 1 2 3 4 1 2 3 4 1 2\n");
        let (line, msg) = err_line(parse(&text));
        assert_eq!(line, 16);
        assert!(msg.contains("1 second-order tet (10 nodes) (Gmsh type 11)"), "{}", msg);
    }

    #[test]
    fn malformed_inputs_name_their_line() {
        let cases: Vec<(String, usize, &str)> = vec![
            ("".into(), 0, "expected '$MeshFormat'"),
            ("$NOD\n".into(), 1, "MSH 1"),
            ("mesh\n".into(), 1, "not a Gmsh .msh file"),
            (V41.replace("1 20 30 40 50", "1 20 30 40 55"), 45, "node tag 55"),
            (V41.replace("\n50\n", "\n40\n"), 31, "listed twice"),
            (V41.replace("1 1 1\n2 2 2", "1 1 1\n2 z 2"), 35, "'z'"),
            (V41.replace("4 5 1 9", "4 6 1 9"), 47, "declares 6 elements"),
            (V41.replace("$EndNodes", "$EndNode"), 36, "expected '$EndNodes'"),
            (V22.replace("$EndElements\n", ""), 17, "end of file"),
            (V22.replace("4 4 3 6 4 2", "4 4 3 99999999999 4 2"), 17, "label 99999999999"),
            (V22.replace("$Nodes", "$Elements\n0\n$EndElements\n$Nodes"), 4, "before $Nodes"),
            (V22.replace("7 1 1 1\n", "7 1 1 1\n1 0 0 0\n"), 11, "expected '$EndNodes'"),
        ];
        for (text, line, needle) in cases {
            let (l, msg) = err_line(parse(&text));
            assert_eq!(l, line, "{}", msg);
            assert!(msg.contains(needle), "'{}' does not contain '{}'", msg, needle);
        }
    }

    #[test]
    fn missing_sections_are_reported() {
        let (_, msg) = err_line(parse("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"));
        assert!(msg.contains("no $Nodes"), "{}", msg);
        let (_, msg) = err_line(parse("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n0\n$EndNodes\n"));
        assert!(msg.contains("no $Elements"), "{}", msg);
    }

    #[test]
    fn huge_counts_do_not_allocate() {
        let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4294967294 1 4294967294\n3 1 0 4294967294\n";
        assert!(parse(text).is_err());
        let text = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4294967294\n1 0 0 0\n";
        assert!(parse(text).is_err());
    }

    #[test]
    fn truncated_or_garbled_input_never_panics() {
        let full = written(&sample());
        for input in [V41, V22, full.as_str()] {
            for end in (0..=input.len()).filter(|&e| input.is_char_boundary(e)) {
                let _ = parse(&input[..end]);
            }
        }
        let words = [
            "$Nodes",
            "$EndNodes",
            "$Elements",
            "$EndElements",
            "$Entities",
            "$EndEntities",
            "$Foo",
            "\n",
            "0",
            "1",
            "2",
            "3",
            "4",
            "11",
            "15",
            "-1",
            "1.5",
            "99999999999999999999",
            "x",
            "92",
            "100",
        ];
        let mut seed = 987654321u64;
        for round in 0..3000 {
            let head = if round % 2 == 0 { "4.1" } else { "2.2" };
            let mut text = format!("$MeshFormat\n{} 0 8\n$EndMeshFormat\n", head);
            for _ in 0..40 {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                text.push_str(words[(seed >> 33) as usize % words.len()]);
                text.push(' ');
            }
            let _ = parse(&text);
        }
    }
}
