//! The README example's VTK output, read by an independent reader (Python's meshio, Debian
//! package python3-meshio): tets only, K as cell data, and K recomputed from the points
//! by numpy's SVD matches what tetbound wrote.

use std::process::{Command, Output};

/// Runs a Python script on `file` with the first interpreter that has meshio: `python3`
/// on the PATH, else Debian's own (/usr/bin/python3, where apt puts python3-meshio when
/// another Python comes first on the PATH).
fn python(script: &str, file: &std::path::Path) -> Output {
    for py in ["python3", "/usr/bin/python3"] {
        let has = Command::new(py).args(["-c", "import meshio"]).output();
        if has.is_ok_and(|o| o.status.success()) {
            return Command::new(py).arg("-c").arg(script).arg(file).output().unwrap();
        }
    }
    panic!("this test reads the output with meshio: apt-get install -y python3-meshio");
}

const CHECK: &str = r#"
import sys
import meshio, numpy as np
m = meshio.read(sys.argv[1])
types = [c.type for c in m.cells]
assert types == ["tetra"], types
t, p = m.cells[0].data, m.points
k_file = np.asarray(m.cell_data["K"][0], dtype=float)
# edges of a regular tet with unit edges, from its first vertex, as columns
R = np.array([[1.0, 0.5, 0.5], [0.0, np.sqrt(3) / 2, np.sqrt(3) / 6], [0.0, 0.0, np.sqrt(2.0 / 3.0)]])
E = np.stack([p[t[:, j]] - p[t[:, 0]] for j in (1, 2, 3)], axis=2)
s = np.linalg.svd(E @ np.linalg.inv(R), compute_uv=False)
k = s[:, 0] / s[:, 2]
assert np.linalg.det(E).min() > 0, "inverted tet"
assert np.allclose(k, k_file, rtol=1e-9, atol=0), np.abs(k - k_file).max()
print(len(t), k.max())
"#;

/// Runs README's example with the output named `name` in `dir`; returns its path.
fn readme_example(dir: &std::path::Path, name: &str) -> std::path::PathBuf {
    let out = dir.join(name);
    let run = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["improve", "tests/data/cgal/hand-odt.mesh", "-o"])
        .arg(&out)
        .args(["-K", "5", "-q"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    out
}

#[test]
fn readme_example_vtk_holds_tets_with_k_that_meshio_reads() {
    let dir = tempfile::tempdir().unwrap();
    let out = readme_example(dir.path(), "hand-k5.vtk");
    let py = python(CHECK, &out);
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let stdout = String::from_utf8_lossy(&py.stdout);
    let mut words = stdout.split_whitespace();
    let tets: usize = words.next().unwrap().parse().unwrap();
    let k_max: f64 = words.next().unwrap().parse().unwrap();
    assert_eq!(tets, 6049);
    assert!(k_max <= 5.0 && k_max > 4.0, "{}", k_max);
}

#[test]
fn faces_flag_appends_the_boundary_triangles_with_their_tets_quality() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hand.vtk");
    let run = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["convert", "tests/data/cgal/hand-odt.mesh"])
        .arg(&out)
        .arg("--faces")
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let script = r#"
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
print(" ".join(f"{c.type}:{len(c.data)}" for c in m.cells))
k = [np.asarray(a) for a in m.cell_data["K"]]
print(int((k[1] > 0).all()), int(k[1].max() <= k[0].max()))
"#;
    let py = python(script, &out);
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let stdout = String::from_utf8_lossy(&py.stdout);
    assert_eq!(stdout.trim(), "tetra:6049 triangle:4644\n1 1", "{}", stdout);
}

/// The same run written as VTK XML (.vtu): meshio reads the tets alone, K recomputed by
/// numpy matches, and the other arrays are there; reading a .vtu back is refused clearly.
#[test]
fn readme_example_as_vtu_holds_tets_with_k_that_meshio_reads() {
    let dir = tempfile::tempdir().unwrap();
    let out = readme_example(dir.path(), "hand-k5.vtu");
    let py = python(CHECK, &out);
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let tets: usize = String::from_utf8_lossy(&py.stdout).split_whitespace().next().unwrap().parse().unwrap();
    assert_eq!(tets, 6049);
    let arrays = r#"
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
print(" ".join(sorted(m.cell_data)), int(np.asarray(m.cell_data["inverted"][0]).max()))
d = np.asarray(m.cell_data["dihedral_min"][0])
print(int(d.min() > 16.0))
"#;
    let py = python(arrays, &out);
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    assert_eq!(String::from_utf8_lossy(&py.stdout).trim(), "K dihedral_max dihedral_min inverted label 0\n1");
    let back = Command::new(env!("CARGO_BIN_EXE_tetbound")).arg("quality").arg(&out).output().unwrap();
    assert_eq!(back.status.code(), Some(2));
    let err = String::from_utf8_lossy(&back.stderr);
    assert!(err.contains("hand-k5.vtu") && err.contains("does not read"), "{}", err);
}
