//! The Gmsh 4.1 ASCII writer (see `crate::io::gmsh`).

use std::io::Write;

use super::{TET, TRIANGLE};
use crate::mesh::Mesh;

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
