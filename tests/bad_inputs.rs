//! A corpus of malformed inputs: each must give a clear error that names the file, the
//! line and the problem; through the binary, exit code 2 and no output file.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const NODE: &str = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
const ELE: &str = "1 4 0\n1 1 2 3 4\n";
const MEDIT: &str = "MeshVersionFormatted 1\nDimension 3\nVertices\n4\n0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\nTetrahedra\n1\n1 2 3 4 1\nEnd\n";

/// Case name, files to write (name, contents), the file to read, and what the error
/// must contain (message fragment and "file:line").
struct Case {
    name: &'static str,
    files: Vec<(&'static str, String)>,
    read: &'static str,
    fragment: &'static str,
    location: &'static str,
}

fn case(
    name: &'static str,
    files: Vec<(&'static str, String)>,
    read: &'static str,
    fragment: &'static str,
    location: &'static str,
) -> Case {
    Case { name, files, read, fragment, location }
}

fn corpus() -> Vec<Case> {
    let tg = |node: &str, ele: &str| vec![("m.node", node.to_string()), ("m.ele", ele.to_string())];
    let md = |text: &str| vec![("m.mesh", text.to_string())];
    vec![
        case("tetgen empty node", tg("", ELE), "m.node", "empty file", "m.node"),
        case(
            "tetgen truncated node",
            tg("4 3 0 0\n1 0 0 0\n2 1 0 0\n", ELE),
            "m.node",
            "file ends after 2 of 4 points",
            "m.node:",
        ),
        case(
            "tetgen non-numeric coordinate",
            tg("4 3 0 0\n1 0 0 0\n2 1 zero 0\n3 0 1 0\n4 0 0 1\n", ELE),
            "m.node",
            "found 'zero'",
            "m.node:3",
        ),
        case(
            "tetgen NaN coordinate",
            tg("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 nan 0\n4 0 0 1\n", ELE),
            "m.node",
            "finite number",
            "m.node:4",
        ),
        case(
            "tetgen inf coordinate",
            tg("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 inf\n", ELE),
            "m.node",
            "finite number",
            "m.node:5",
        ),
        case(
            "tetgen short row",
            tg("4 3 0 0\n1 0 0 0\n2 1 0\n3 0 1 0\n4 0 0 1\n", ELE),
            "m.node",
            "expected z",
            "m.node:3",
        ),
        case(
            "tetgen wrong point count",
            tg("5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n", ELE),
            "m.node",
            "4 of 5 points",
            "m.node:",
        ),
        case(
            "tetgen index out of range",
            tg(NODE, "1 4 0\n1 1 2 3 5\n"),
            "m.ele",
            "vertex index 5 is out of range",
            "m.ele:2",
        ),
        case(
            "tetgen zero index in 1-based file",
            tg(NODE, "1 4 0\n1 0 2 3 4\n"),
            "m.ele",
            "vertex index 0 is out of range",
            "m.ele:2",
        ),
        case("tetgen repeated vertex", tg(NODE, "1 4 0\n1 1 2 3 3\n"), "m.ele", "lists vertex 3 twice", "m.ele:2"),
        case("tetgen truncated ele", tg(NODE, "2 4 0\n1 1 2 3 4\n"), "m.ele", "1 of 2 tetrahedra", "m.ele:"),
        case(
            "tetgen 2-D node file",
            tg("4 2 0 0\n1 0 0\n2 1 0\n3 0 1\n4 1 1\n", ELE),
            "m.node",
            "dimension is 2",
            "m.node:1",
        ),
        case("tetgen missing ele", vec![("m.node", NODE.to_string())], "m.node", "No such file", "m.ele"),
        case("tetgen no tets", tg(NODE, "0 4 0\n"), "m.ele", "no tetrahedra", "m.ele"),
        case("medit empty", md(""), "m.mesh", "empty file", "m.mesh"),
        case("medit not medit", md("hello world\n"), "m.mesh", "not a Medit file", "m.mesh:1"),
        case(
            "medit truncated",
            md(&MEDIT[..MEDIT.find("Tetrahedra").unwrap() + 14]),
            "m.mesh",
            "unexpected end of file",
            "m.mesh:",
        ),
        case("medit non-numeric", md(&MEDIT.replace("1 0 0 1\n", "1 O 0 1\n")), "m.mesh", "found 'O'", "m.mesh:6"),
        case("medit NaN", md(&MEDIT.replace("0 1 0 1\n", "0 NaN 0 1\n")), "m.mesh", "finite number", "m.mesh:7"),
        case(
            "medit index out of range",
            md(&MEDIT.replace("1 2 3 4 1", "1 2 3 9 1")),
            "m.mesh",
            "vertex index 9 is out of range",
            "m.mesh:11",
        ),
        case(
            "medit repeated vertex",
            md(&MEDIT.replace("1 2 3 4 1", "1 2 2 4 1")),
            "m.mesh",
            "lists vertex 2 twice",
            "m.mesh:11",
        ),
        case(
            "medit wrong count",
            md(&MEDIT.replace("Tetrahedra\n1\n", "Tetrahedra\n2\n")),
            "m.mesh",
            "found 'End'",
            "m.mesh:12",
        ),
        case(
            "medit negative count",
            md(&MEDIT.replace("Vertices\n4", "Vertices\n-4")),
            "m.mesh",
            "out of range",
            "m.mesh:4",
        ),
        case("unknown extension", vec![("m.xyz", "1 2 3".into())], "m.xyz", "cannot tell the mesh format", "m.xyz"),
        case("missing file", vec![], "absent.mesh", "No such file", "absent.mesh"),
    ]
}

/// Writes a case's files into a fresh directory and returns the path to read.
fn materialise(c: &Case, i: usize) -> (PathBuf, PathBuf) {
    let dir = common::scratch(&format!("bad_inputs_{}", i));
    for (name, text) in &c.files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    (dir.join(c.read), dir)
}

#[test]
fn every_bad_input_gives_its_clear_error() {
    for (i, c) in corpus().iter().enumerate() {
        let (path, _dir) = materialise(c, i);
        let msg = match tetbound::io::read(&path, None) {
            Ok(_) => panic!("{}: read succeeded", c.name),
            Err(e) => e.to_string(),
        };
        assert!(msg.contains(c.fragment), "{}: '{}' lacks '{}'", c.name, msg, c.fragment);
        assert!(msg.contains(c.location), "{}: '{}' lacks location '{}'", c.name, msg, c.location);
    }
}

#[test]
fn the_binary_exits_2_and_writes_nothing_on_bad_input() {
    for (i, c) in corpus().iter().enumerate() {
        let (path, dir) = materialise(c, 1000 + i);
        let out = dir.join("report.csv");
        let converted = dir.join("out.vtk");
        let q = Command::new(env!("CARGO_BIN_EXE_tetbound"))
            .arg("quality")
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(q.status.code(), Some(2), "{}: quality exit code", c.name);
        let stderr = String::from_utf8_lossy(&q.stderr);
        assert!(stderr.contains(c.fragment), "{}: stderr '{}'", c.name, stderr);
        assert!(!out.exists(), "{}: a report was written", c.name);
        let v =
            Command::new(env!("CARGO_BIN_EXE_tetbound")).arg("convert").arg(&path).arg(&converted).output().unwrap();
        assert_eq!(v.status.code(), Some(2), "{}: convert exit code", c.name);
        assert!(!converted.exists(), "{}: a mesh was written", c.name);
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{}: temporary files left behind", c.name);
    }
}

#[test]
fn a_good_file_passes_so_the_corpus_is_not_vacuous() {
    let dir = common::scratch("bad_inputs_good");
    std::fs::write(dir.join("m.node"), NODE).unwrap();
    std::fs::write(dir.join("m.ele"), ELE).unwrap();
    std::fs::write(dir.join("m.mesh"), MEDIT).unwrap();
    for p in ["m.node", "m.ele", "m", "m.mesh"] {
        let loaded = tetbound::io::read(&dir.join(p), None).unwrap_or_else(|e| panic!("{}: {}", p, e));
        assert_eq!(loaded.mesh.tets.len(), 1);
        assert_eq!(loaded.mesh.vertices.len(), 4);
    }
}

#[test]
fn refuses_to_overwrite_its_input() {
    let dir = common::scratch("bad_inputs_overwrite");
    std::fs::write(dir.join("m.mesh"), MEDIT).unwrap();
    let p = dir.join("m.mesh");
    let r = Command::new(env!("CARGO_BIN_EXE_tetbound")).arg("convert").arg(&p).arg(&p).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&p).unwrap(), MEDIT, "input changed");
    let _ = Path::new(&p);
}

#[test]
fn fewest_flips_with_a_sliding_boundary_is_a_usage_error_and_writes_nothing() {
    let dir = common::scratch("bad_inputs_fewest_slide");
    std::fs::write(dir.join("m.mesh"), MEDIT).unwrap();
    let out = dir.join("out.vtk");
    let r = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .arg("improve")
        .arg(dir.join("m.mesh"))
        .args(["--fewest-flips", "--boundary", "slide", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--fewest-flips"));
    assert!(!out.exists());
}
