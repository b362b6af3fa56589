//! Reading real meshes (TetGen from Debian's package on libcgal-demo's surfaces, and
//! committed CGAL Mesh_3 fixtures) and round trips through every format.

mod common;

use std::path::Path;
use tetbound::io::{self, Format};
use tetbound::measure::quality;
use tetbound::mesh::Mesh;

/// The first line of a TetGen file: its declared counts.
fn header_counts(path: &Path) -> Vec<usize> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().next().unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect()
}

#[test]
fn tetgen_mesh_of_hand_reads_by_node_ele_and_prefix() {
    if !common::have_meshing_tools("tetgen_mesh_of_hand_reads_by_node_ele_and_prefix") {
        return;
    }
    let prefix = common::tetgen_mesh("hand", "pq1.2YA", "real_hand");
    let node = io::tetgen::with_ext(&prefix, "node");
    let ele = io::tetgen::with_ext(&prefix, "ele");
    let face = io::tetgen::with_ext(&prefix, "face");
    let by_prefix = io::read(&prefix, None).unwrap().mesh;
    assert_eq!(io::read(&node, None).unwrap().mesh, by_prefix);
    assert_eq!(io::read(&ele, None).unwrap().mesh, by_prefix);
    assert_eq!(by_prefix.vertices.len(), header_counts(&node)[0]);
    assert_eq!(by_prefix.tets.len(), header_counts(&ele)[0]);
    assert_eq!(by_prefix.faces.len(), header_counts(&face)[0]);
    assert!(by_prefix.generator.as_deref().unwrap_or("").starts_with("tetgen"), "{:?}", by_prefix.generator);
    // -Y keeps the input surface, so the boundary is exactly the .face file's triangles
    let topo = by_prefix.topology();
    assert_eq!(topo.boundary.len(), by_prefix.faces.len());
    assert_eq!(topo.non_manifold_faces, 0);
    let mut listed: Vec<[u32; 3]> = by_prefix.faces.iter().map(|f| sorted(*f)).collect();
    let mut found: Vec<[u32; 3]> = topo.boundary.iter().map(|f| sorted(*f)).collect();
    listed.sort();
    found.sort();
    assert_eq!(listed, found);
    let s = quality::summarize(&quality::mesh_quality(&by_prefix));
    assert_eq!(s.inverted, 0);
    assert!(s.k_max.is_finite() && s.k_max > 1.0 && s.dihedral_min > 0.0 && s.dihedral_max < 180.0);
}

fn sorted(mut f: [u32; 3]) -> [u32; 3] {
    f.sort();
    f
}

#[test]
fn boundary_faces_point_outward_so_the_enclosed_volume_is_the_mesh_volume() {
    if !common::have_meshing_tools("boundary_faces_point_outward_so_the_enclosed_volume_is_the_mesh_volume") {
        return;
    }
    // divergence theorem: sum over outward boundary triangles of (a . (b x c)) / 6 is the
    // enclosed volume, computed independently of the tets' own volumes
    let prefix = common::tetgen_mesh("hand", "pq1.2", "real_hand_outward");
    let mesh = io::read(&prefix, None).unwrap().mesh;
    let topo = mesh.topology();
    let enclosed: f64 = topo
        .boundary
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| nalgebra::Vector3::from(mesh.vertices[v as usize]));
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    let tets: f64 = quality::mesh_quality(&mesh).iter().map(|q| q.volume).sum();
    assert!(tets > 0.0);
    assert!((enclosed - tets).abs() < 1e-9 * tets, "{} vs {}", enclosed, tets);
}

#[test]
fn cgal_mesh3_fixtures_read_with_every_digit() {
    for path in common::cgal_fixtures() {
        let mesh = io::read(&path, None).unwrap().mesh;
        let text = std::fs::read_to_string(&path).unwrap();
        // the first vertex as printed, parsed independently
        let mut lines = text.lines().skip_while(|l| l.trim() != "Vertices").skip(2);
        let first: Vec<f64> = lines.next().unwrap().split_whitespace().take(3).map(|t| t.parse().unwrap()).collect();
        assert_eq!(mesh.vertices[0].to_vec(), first, "{}", path.display());
        let topo = mesh.topology();
        assert_eq!(topo.non_manifold_faces, 0);
        assert!(mesh.regions.iter().all(|&r| r > 0), "CGAL labels subdomains from 1");
        let s = quality::summarize(&quality::mesh_quality(&mesh));
        assert_eq!(s.inverted, 0, "{}", path.display());
        assert!(s.k_max.is_finite());
    }
}

/// Writes `mesh` in `format` and reads it back.
fn through(mesh: &Mesh, format: Format, dir: &Path, name: &str) -> Mesh {
    let ext = match format {
        Format::Tetgen => "node",
        Format::Medit => "mesh",
        Format::Vtk => "vtk",
        Format::Gmsh => "msh",
        Format::Vtu => unreachable!("VTU is written, not read"),
    };
    let path = dir.join(format!("{}.{}", name, ext));
    io::write(&path, mesh, None, None).unwrap();
    io::read(&path, None).unwrap().mesh
}

/// Asserts equality of everything a format can hold (Gmsh keeps no vertex labels).
fn assert_same(a: &Mesh, b: &Mesh, format: Format) {
    assert_eq!(a.vertices, b.vertices, "{:?}: vertices", format);
    assert_eq!(a.tets, b.tets, "{:?}: tets", format);
    assert_eq!(a.regions, b.regions, "{:?}: regions", format);
    assert_eq!(a.faces, b.faces, "{:?}: faces", format);
    assert_eq!(a.face_markers, b.face_markers, "{:?}: face markers", format);
    if format != Format::Gmsh {
        assert_eq!(a.vertex_refs, b.vertex_refs, "{:?}: vertex refs", format);
    }
}

#[test]
fn round_trips_across_all_formats_preserve_everything() {
    if !common::have_meshing_tools("round_trips_across_all_formats_preserve_everything") {
        return;
    }
    let dir = common::scratch("real_round_trip");
    let mut meshes = vec![io::read(&common::tetgen_mesh("femur", "pq1.4aA", "real_rt_femur"), None).unwrap().mesh];
    meshes.extend(common::cgal_fixtures().iter().map(|p| io::read(p, None).unwrap().mesh));
    for (i, original) in meshes.iter().enumerate() {
        let formats = [Format::Tetgen, Format::Medit, Format::Vtk, Format::Gmsh];
        for &f in &formats {
            assert_same(original, &through(original, f, &dir, &format!("m{}", i)), f);
        }
        // a chain through every format ends where it started
        let mut m = original.clone();
        for (j, &f) in formats.iter().chain(formats.iter().rev()).enumerate() {
            m = through(&m, f, &dir, &format!("chain{}_{}", i, j));
        }
        let mut expect = original.clone();
        expect.vertex_refs.iter_mut().for_each(|r| *r = 0); // lost in Gmsh
        m.generator = None;
        expect.generator = None;
        assert_eq!(m.vertex_refs.len(), expect.vertex_refs.len());
        assert_same(&expect, &m, Format::Medit);
    }
}
