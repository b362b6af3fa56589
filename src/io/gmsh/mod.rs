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
use std::path::Path;

use super::text::{and_list, capacity, check_final_newline, count_of, other_volume_cells, skipped_cells, Tokens};
use crate::error::Result;
use crate::mesh::Mesh;

/// Gmsh element type of a 3-node triangle.
pub(super) const TRIANGLE: i64 = 2;
/// Gmsh element type of a 4-node tetrahedron.
pub(super) const TET: i64 = 4;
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

mod write;
pub use write::write;

#[cfg(test)]
mod tests;
