//! `tetbound compare` and `tetbound::compare`: each figure checked against a closed form
//! or a count made another way (the file headers, a brute-force loop).

mod common;

use std::process::Command;
use tetbound::{compare, read, Mesh};

fn hand() -> Mesh {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh");
    read(&path, None).expect("the bundled CGAL hand").mesh
}

#[test]
fn a_mesh_compared_with_itself_changed_nothing() {
    let m = hand();
    let c = compare(&m, &m);
    assert!(c.keeps_connectivity && c.vertices == c.vertices_after && c.tets == c.tets_after);
    assert_eq!((c.vertices_moved, c.vertices_added, c.tets_added, c.tets_removed), (0, 0, 0, 0));
    assert_eq!((c.boundary_displacement, c.volume_change), (0.0, 0.0));
    // a vertex's distance to a triangle it is a corner of, in floating point
    assert!(c.fidelity.max_deviation < 1e-15 && c.fidelity.hausdorff < 1e-15, "{:?}", c.fidelity);
    assert_eq!((c.inverted_after, c.self_intersections), (0, 0));
}

#[test]
fn scaling_about_the_box_centre_matches_closed_forms() {
    let m = hand();
    let s = 1.02;
    let (lo, hi) = m.bounding_box();
    let centre: Vec<f64> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let mut out = m.clone();
    for p in &mut out.vertices {
        for k in 0..3 {
            p[k] = centre[k] + s * (p[k] - centre[k]);
        }
    }
    let c = compare(&m, &out);
    // volumes scale by s^3
    assert!((c.volume_change - (s * s * s - 1.0)).abs() < 1e-12, "{}", c.volume_change);
    // each boundary vertex moved (s - 1) |p - centre|: the largest, by a loop over the
    // vertices of the faces owned by one tet, counted here without the library's topology
    let mut count = std::collections::HashMap::new();
    for t in &m.tets {
        for f in [[t[1], t[2], t[3]], [t[0], t[2], t[3]], [t[0], t[1], t[3]], [t[0], t[1], t[2]]] {
            let mut f = f;
            f.sort_unstable();
            *count.entry(f).or_insert(0) += 1;
        }
    }
    let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    let far = count
        .iter()
        .filter(|(_, &n)| n == 1)
        .flat_map(|(f, _)| f.to_vec())
        .map(|v| {
            let p = m.vertices[v as usize];
            (s - 1.0) * (0..3).map(|k| (p[k] - centre[k]).powi(2)).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max);
    assert!((c.boundary_displacement - far / diag).abs() < 1e-12, "{} vs {}", c.boundary_displacement, far / diag);
    assert!(c.keeps_connectivity && c.vertices_moved == m.vertices.len());
    // a vertex's distance to the old surface is at most how far it moved, and the
    // Hausdorff samples include the vertices
    assert!(c.fidelity.max_deviation > 0.0 && c.fidelity.max_deviation <= c.boundary_displacement + 1e-15);
    assert!(c.fidelity.hausdorff >= c.fidelity.max_deviation);
    assert_eq!((c.inverted_after, c.self_intersections), (0, 0));
}

#[test]
fn a_split_tet_an_inverted_tet_and_a_folded_boundary_are_counted() {
    let m = hand();
    // split tet 0 at its centroid: one vertex and four tets in, one tet out, volume kept
    let mut split = m.clone();
    let t = m.tets[0];
    let g = (0..3).map(|k| t.iter().map(|&v| m.vertices[v as usize][k]).sum::<f64>() / 4.0).collect::<Vec<_>>();
    split.vertices.push([g[0], g[1], g[2]]);
    split.vertex_refs.push(0);
    let n = (split.vertices.len() - 1) as u32;
    split.tets[0] = [n, t[1], t[2], t[3]];
    for tet in [[t[0], n, t[2], t[3]], [t[0], t[1], n, t[3]], [t[0], t[1], t[2], n]] {
        split.tets.push(tet);
        split.regions.push(m.regions[0]);
    }
    let c = compare(&m, &split);
    assert!(!c.keeps_connectivity);
    assert_eq!((c.vertices_added, c.vertices_removed, c.tets_added, c.tets_removed), (1, 0, 4, 1));
    assert_eq!((c.vertices_moved, c.boundary_displacement), (0, 0.0));
    assert!(c.fidelity.max_deviation < 1e-15 && c.fidelity.hausdorff < 1e-15, "{:?}", c.fidelity);
    assert!(c.volume_change.abs() < 1e-12 && c.inverted_after == 0);
    // two vertices of one tet swapped: the same vertex sets, one tet inverted
    let mut flipped = m.clone();
    flipped.tets[7].swap(0, 1);
    let c = compare(&m, &flipped);
    assert!(c.keeps_connectivity && c.inverted_after == 1, "{:?}", c);
    // a boundary vertex mirrored through the box centre: its faces cross the others
    let mut folded = m.clone();
    let (lo, hi) = m.bounding_box();
    let v = m.topology().boundary[0][0] as usize;
    for k in 0..3 {
        folded.vertices[v][k] = lo[k] + hi[k] - m.vertices[v][k];
    }
    let c = compare(&m, &folded);
    assert!(c.self_intersections > 0 && c.inverted_after > 0, "{:?}", c);
    assert!(c.boundary_displacement > 0.1 && c.fidelity.hausdorff > 0.01, "{:?}", c);
}

/// The count on the first line of a TetGen .node file.
fn node_count(path: &std::path::Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let line = text.lines().find(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty()).unwrap();
    line.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn tetgen_refining_its_own_mesh_adds_vertices_on_the_surface_it_was_given() {
    if !common::have_meshing_tools("compare: tetgen -r") {
        return;
    }
    let first = common::tetgen_mesh("elephant", "-pq2", "compare_tetgen_r");
    let dir = first.parent().unwrap();
    // refine to a smaller radius-edge ratio: TetGen adds points, inside and on the boundary
    let status = Command::new("tetgen").args(["-Qrq1.4", "elephant.1"]).current_dir(dir).status().unwrap();
    assert!(status.success());
    let second = dir.join("elephant.2");
    let out = dir.join("change.csv");
    let r = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .arg("compare")
        .arg(&first)
        .arg(&second)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let mut rows = csv::Reader::from_path(&out).unwrap();
    let header = rows.headers().unwrap().clone();
    let row = rows.records().next().unwrap().unwrap();
    let get = |name: &str| row.get(header.iter().position(|h| h == name).expect(name)).unwrap().to_string();
    let (n1, n2) = (node_count(&dir.join("elephant.1.node")), node_count(&dir.join("elephant.2.node")));
    assert!(n2 > n1, "tetgen -r added no point ({} -> {})", n1, n2);
    assert_eq!((get("vertices"), get("vertices_after")), (n1.to_string(), n2.to_string()));
    assert_eq!(get("vertices_added"), (n2 - n1).to_string());
    assert_eq!(get("keeps_connectivity"), "false");
    // TetGen keeps the input points first, unmoved, and puts its new boundary points on
    // the input surface, or a hair off it (measured: 5.5e-6 of the diagonal, the volume
    // changed by 8e-8; TetGen -r treats nearly coplanar faces as one facet)
    assert_eq!(get("vertices_moved"), "0");
    assert_eq!(get("boundary_displacement").parse::<f64>().unwrap(), 0.0);
    assert!(get("max_deviation").parse::<f64>().unwrap() < 1e-4, "{}", get("max_deviation"));
    assert!(get("hausdorff").parse::<f64>().unwrap() < 1e-4, "{}", get("hausdorff"));
    assert!(get("volume_change").parse::<f64>().unwrap().abs() < 1e-6);
    assert_eq!(get("bijective"), "true");
}

#[test]
fn a_bad_input_is_named_and_nothing_is_written() {
    let dir = common::scratch("compare_bad_input");
    let bad = dir.join("bad.mesh");
    std::fs::write(&bad, "MeshVersionFormatted 1\nDimension 3\nVertices\n2\n0 0 0 0\n1 1 x 0\nEnd\n").unwrap();
    let good = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh");
    let out = dir.join("row.csv");
    let r = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .arg("compare")
        .arg(&good)
        .arg(&bad)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{}", err);
    assert!(err.contains("bad.mesh:6"), "{}", err);
    assert!(!out.exists());
    // the row may not overwrite an input
    let r = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .arg("compare")
        .arg(&good)
        .arg(&good)
        .arg("-o")
        .arg(&good)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
}
