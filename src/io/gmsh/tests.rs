//! Tests of `gmsh`.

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
    let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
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
    assert_eq!(m.vertices, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]]);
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
    let tets = "$Elements\n5 8 1 8\n3 1 4 2\n2 2 3 4 5\n5 1 2 4 6\n3 2 4 2\n1 1 2 3 4\n3 3 4 5 6\n3 3 4 1\n4 1 3 5 6\n";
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
