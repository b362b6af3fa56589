//! Tests of the legacy VTK reader and writer.

use std::path::Path;

use super::read::*;
use super::write::*;
use crate::error::{Error, Result};
use crate::io::CellData;
use crate::mesh::Mesh;

/// Reads `text` as if it came from "t.vtk".
fn parse(text: &str) -> Result<Mesh> {
    read(Path::new("t.vtk"), text, &mut Vec::new())
}

/// The line an error names, with its message (panics on Ok or another error kind).
fn err_line(r: Result<Mesh>) -> (usize, String) {
    match r {
        Err(Error::Parse { line, msg, .. }) => (line, msg),
        Err(e) => panic!("unexpected error kind: {}", e),
        Ok(_) => panic!("expected an error"),
    }
}

/// Classic layout: a line cell skipped, SCALARS and FIELD arrays, other arrays skipped.
const CLASSIC: &str = "# vtk DataFile Version 3.0
made by hand
ASCII

DATASET UNSTRUCTURED_GRID
FIELD FieldData 1
TIME 1 1 double
0.5
POINTS 5 float
0 0 0  1 0 0  0 1 0
0 0 1
1 1 1.5e0
CELLS 4 17
4 0 1 2 3
2 0 4
4 1 2 3 4
3 0 1 2
CELL_TYPES 4
10
3
10
5
CELL_DATA 4
SCALARS quality float
LOOKUP_TABLE default
1 2 3 4
VECTORS v double
0 0 0 1 1 1 2 2 2 3 3 3
SCALARS label int 1
LOOKUP_TABLE default
7
99
-2
5
POINT_DATA 5
FIELD attrs 2
name 1 5 string
a
b b
c
d
e
vertex_ref 1 5 int
1 2 3 4 5
";

#[test]
fn reads_classic_layout() {
    let m = parse(CLASSIC).unwrap();
    assert_eq!(m.vertices, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.5]]);
    assert_eq!(m.vertex_refs, vec![1, 2, 3, 4, 5]);
    assert_eq!(m.tets, vec![[0, 1, 2, 3], [1, 2, 3, 4]]);
    assert_eq!(m.regions, vec![7, -2]);
    assert_eq!(m.faces, vec![[0, 1, 2]]);
    assert_eq!(m.face_markers, vec![5]);
    assert_eq!(m.generator.as_deref(), Some("made by hand"));
}

/// VTK 5.1 layout, as VTK 9 writes it, with a METADATA block and no labels.
const V51: &str = "# vtk DataFile Version 5.1
vtk output
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 4 double
0 0 0 1 0 0 0 1 0
0 0 1
METADATA
INFORMATION 1
NAME L2_NORM_RANGE LOCATION vtkDataArray
DATA 2 0 1

CELLS 3 7
OFFSETS vtktypeint64
0 4 7
CONNECTIVITY vtktypeint64
0 1 2 3
1 2 3
CELL_TYPES 2
10
5
CELL_DATA 2
FIELD FieldData 1
label 1 2 vtktypeint32
3 4
";

#[test]
fn reads_vtk51_layout() {
    let m = parse(V51).unwrap();
    assert_eq!(m.vertices.len(), 4);
    assert_eq!(m.vertex_refs, vec![0; 4]);
    assert_eq!(m.tets, vec![[0, 1, 2, 3]]);
    assert_eq!(m.regions, vec![3]);
    assert_eq!(m.faces, vec![[1, 2, 3]]);
    assert_eq!(m.face_markers, vec![4]);
    assert_eq!(m.generator.as_deref(), Some("vtk output"));
}

/// A small mesh with awkward coordinates and labels.
fn sample() -> Mesh {
    Mesh {
        vertices: vec![
            [0.1, -0.0, 1e-300],
            [std::f64::consts::PI, 123456.789, -7.25],
            [1.0 / 3.0, 2.0f64.sqrt(), 1e300],
            [-5e-324, 0.2 + 0.1, 42.0],
            [9.0, 8.0, 7.0],
        ],
        vertex_refs: vec![0, -1, 2, i32::MAX, i32::MIN],
        tets: vec![[0, 1, 2, 3], [1, 2, 3, 4]],
        regions: vec![0, -3],
        faces: vec![[0, 1, 2], [2, 3, 4]],
        face_markers: vec![11, 0],
        generator: Some("tetbound".into()),
    }
}

/// Writes `mesh` (with quality when `with_quality`) to a string.
fn written(mesh: &Mesh, with_quality: bool) -> String {
    let q = CellData {
        k: &[1.5, f64::INFINITY],
        dihedral_min: &[30.0, f64::NAN],
        dihedral_max: &[100.0, 180.0],
        inverted: &[false, true],
    };
    let mut out = Vec::new();
    write(&mut out, mesh, with_quality.then_some(&q), true).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn write_then_read_is_exact() {
    let m = sample();
    for with_quality in [false, true] {
        let back = parse(&written(&m, with_quality)).unwrap();
        assert_eq!(back, m);
        for (a, b) in back.vertices.iter().zip(&m.vertices) {
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        }
    }
}

#[test]
fn writes_quality_arrays_readable_by_vtk() {
    let text = written(&sample(), true);
    assert!(
        text.starts_with("# vtk DataFile Version 3.0\ntetbound\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 5 double\n")
    );
    assert!(text.contains("CELLS 4 18\n4 0 1 2 3\n"));
    // each triangle carries its tet's values: [0 1 2] bounds tet 0, [2 3 4] tet 1
    assert!(text.contains("FIELD quality 4\nK 1 4 double\n1.5\n1.7976931348623157e308\n1.5\n1.7976931348623157e308\n"));
    assert!(text.contains("dihedral_min 1 4 double\n30\n1.7976931348623157e308\n30\n1.7976931348623157e308\n"));
    assert!(text.contains("inverted 1 4 int\n0\n1\n0\n1\nPOINT_DATA 5\nSCALARS vertex_ref int 1\n"));
    assert!(!text.contains("inf") && !text.contains("NaN"));
}

#[test]
fn without_faces_the_file_holds_the_tets_alone() {
    let m = sample();
    let q =
        CellData { k: &[1.5, 2.0], dihedral_min: &[30.0, 40.0], dihedral_max: &[100.0, 90.0], inverted: &[false; 2] };
    let mut out = Vec::new();
    write(&mut out, &m, Some(&q), false).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("CELLS 2 10\n4 0 1 2 3\n4 1 2 3 4\nCELL_TYPES 2\n10\n10\nCELL_DATA 2\n"), "{}", text);
    assert!(text.contains("K 1 2 double\n1.5\n2\n"));
    let back = parse(&text).unwrap();
    assert_eq!((back.tets, back.faces.len()), (m.tets, 0));
}

#[test]
fn a_triangle_shared_by_two_tets_carries_the_worse() {
    let mut m = sample();
    m.faces = vec![[3, 2, 1], [0, 1, 4], [1, 2, 3]]; // [1 2 3] (listed twice) is a face of both tets; [0 1 4] of none
    m.face_markers = vec![7, 8, 9];
    for (k, want) in [([1.5, 2.0], "2"), ([3.0, 2.0], "3")] {
        let q = CellData { k: &k, dihedral_min: &[1.0, 2.0], dihedral_max: &[3.0, 4.0], inverted: &[true, false] };
        let mut out = Vec::new();
        write(&mut out, &m, Some(&q), true).unwrap();
        let text = String::from_utf8(out).unwrap();
        let inv = if want == "3" { "1" } else { "0" };
        assert!(text.contains(&format!("K 1 5 double\n{}\n{}\n{}\n0\n{}\n", k[0], k[1], want, want)), "{}", text);
        assert!(text.contains(&format!("inverted 1 5 int\n1\n0\n{}\n0\n{}\n", inv, inv)), "{}", text);
    }
}

#[test]
fn binary_is_refused() {
    let (line, msg) = err_line(parse("# vtk DataFile Version 3.0\nx\nBINARY\nDATASET UNSTRUCTURED_GRID\n"));
    assert_eq!(line, 3);
    assert!(msg.contains("binary VTK is not supported"), "{}", msg);
}

#[test]
fn malformed_inputs_name_their_line() {
    let cases: &[(&str, usize, &str)] = &[
        ("hello\n", 1, "not a legacy VTK file"),
        ("# vtk DataFile Version 2.0\n\nASCII\nDATASET POLYDATA\n", 4, "UNSTRUCTURED_GRID"),
        ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 2 float\n0 0 0\n1 x 0\n", 7, "'x'"),
        ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\n", 6, "no CELLS"),
        ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nCELLS 1 5\n4 0 0 0\n", 8, "end of file"),
        ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nCELLS 1 3\n4 0 0 0 0\n", 8, "overruns"),
        ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nBOGUS\n", 7, "'BOGUS'"),
        ("# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nSCALARS a int\n", 5, "before CELL_DATA"),
    ];
    for &(text, line, needle) in cases {
        let (l, msg) = err_line(parse(text));
        assert_eq!(l, line, "{}", msg);
        assert!(msg.contains(needle), "{} does not contain {}", msg, needle);
    }
}

#[test]
fn bad_point_index_names_its_line() {
    let text = CLASSIC.replace("4 1 2 3 4\n", "4 1 2 3\n5\n");
    let (line, msg) = err_line(parse(&text));
    assert_eq!(line, 17, "{}", msg);
    assert!(msg.contains("point 5"), "{}", msg);
    let text = CLASSIC.replace("10\n3\n10\n5\n", "10\n3\n5\n5\n");
    let (line, msg) = err_line(parse(&text));
    assert_eq!(line, 21, "{}", msg);
    assert!(msg.contains("lists 4 points"), "{}", msg);
    let text = CLASSIC.replace("7\n99\n", "7\n9.5\n");
    let (line, msg) = err_line(parse(&text));
    assert_eq!(line, 32, "{}", msg);
}

#[test]
fn counts_must_agree() {
    let text = CLASSIC.replace("CELL_TYPES 4", "CELL_TYPES 3");
    assert_eq!(err_line(parse(&text)).0, 18);
    let text = CLASSIC.replace("CELL_DATA 4", "CELL_DATA 5");
    assert_eq!(err_line(parse(&text)).0, 23);
    let text = V51.replace("0 4 7", "0 5 7");
    assert!(parse(&text).is_err());
    let text = V51.replace("0 4 7", "0 4 6");
    assert_eq!(err_line(parse(&text)).0, 15);
}

#[test]
fn huge_counts_do_not_allocate() {
    let text = "# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4294967294 float\n0 0 0\n";
    assert_eq!(err_line(parse(text)).0, 6);
    let text = "# vtk DataFile Version 2.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 0 float\nCELLS 4294967295 9223372036854775807\n";
    assert!(parse(text).is_err());
}

#[test]
fn truncated_or_garbled_input_never_panics() {
    let full = written(&sample(), true);
    for inputs in [CLASSIC, V51, full.as_str()] {
        for end in (0..=inputs.len()).filter(|&e| inputs.is_char_boundary(e)) {
            let _ = parse(&inputs[..end]);
        }
    }
    let words = [
        "POINTS",
        "CELLS",
        "CELL_TYPES",
        "CELL_DATA",
        "POINT_DATA",
        "SCALARS",
        "FIELD",
        "OFFSETS",
        "CONNECTIVITY",
        "LOOKUP_TABLE",
        "label",
        "vertex_ref",
        "METADATA",
        "\n",
        "\n\n",
        "0",
        "1",
        "4",
        "10",
        "5",
        "-1",
        "3",
        "99999999999",
        "int",
        "1.5",
        "NULL_ARRAY",
        "string",
        "VECTORS",
        "COLOR_SCALARS",
    ];
    let mut seed = 12345u64;
    for _ in 0..3000 {
        let mut text = String::from("# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n");
        for _ in 0..40 {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            text.push_str(words[(seed >> 33) as usize % words.len()]);
            text.push(' ');
        }
        let _ = parse(&text);
    }
}
