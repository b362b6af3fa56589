//! `--plot FILE.svg`: the README example's histograms, read back by Python's XML parser
//! (an independent reader): well-formed, two panels, every tet counted once in the K
//! panel and six times in the dihedral panel per series, and after a certified run no
//! tet to the right of the bound.

mod common;

use std::process::Command;

const CHECK: &str = r#"
import sys, xml.etree.ElementTree as ET
ns = {'s': 'http://www.w3.org/2000/svg'}
root = ET.parse(sys.argv[1]).getroot()
ids = [g.get('id') for g in root.findall('s:g', ns)]
assert ids == ['k', 'dihedral'], ids
bound = float([l for l in root.findall('s:line', ns) if l.get('class') == 'bound'][0].get('x1'))
# bars are in document order: the K panel's, then the dihedral panel's
children = list(root)
split = [i for i, c in enumerate(children) if c.get('id') == 'dihedral'][0]
def bars(part, series):
    return [c for c in part if (c.get('class') or '') == 'bar s%d' % series]
tets = int(sys.argv[2])
for series in (0, 1):
    k = bars(children[:split], series)
    d = bars(children[split:], series)
    assert sum(int(b.get('data-count')) for b in k) == tets
    assert sum(int(b.get('data-count')) for b in d) == 6 * tets
    # each bar sits at its slot's left edge plus its series' offset (series x width)
    right = sum(int(b.get('data-count')) for b in k if float(b.get('x')) - series * float(b.get('width')) >= bound - 0.01)
    print(series, right)
"#;

#[test]
fn the_histograms_count_every_tet_and_show_the_bound() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (out, svg) = (dir.join("hand.vtk"), dir.join("hand.svg"));
    let input = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cgal/hand-odt.mesh");
    let o = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["improve", input, "-o", out.to_str().unwrap(), "--plot", svg.to_str().unwrap(), "-q"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tets = tetbound::read(std::path::Path::new(input), None).unwrap().mesh.tets.len();
    let py = Command::new("python3").arg("-c").arg(CHECK).arg(&svg).arg(tets.to_string()).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let lines: Vec<String> = String::from_utf8_lossy(&py.stdout).lines().map(String::from).collect();
    // the input has tets over K 5 (right of the line); the certified output has none
    let right = |l: &str| l.split_whitespace().nth(1).unwrap().parse::<usize>().unwrap();
    assert!(right(&lines[0]) > 0, "{:?}", lines);
    assert_eq!(right(&lines[1]), 0, "{:?}", lines);
    // a name that is not .svg is refused before any work
    let png = dir.join("hand.png");
    let start = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["improve", input, "-o", out.to_str().unwrap(), "--plot", png.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(start.elapsed().as_secs_f64() < 1.0 && !png.exists());
}

/// `--render FILE.svg`: Python's XML parser reads the two panels; the red tets of the
/// "before" panel are exactly the input's tets with K > 3 by numpy's SVD (the input read
/// by meshio from a VTK copy), and each panel draws every boundary face once (faces that
/// only one tet has, counted by numpy).
#[test]
fn the_render_draws_the_tets_over_the_bound_in_red() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let input = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cgal/hand-odt.mesh");
    let (copy, svg, out) = (dir.join("in.vtk"), dir.join("hand.svg"), dir.join("out.vtk"));
    let o = Command::new(env!("CARGO_BIN_EXE_tetbound")).arg("convert").arg(input).arg(&copy).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // K 3 is out of reach in 20 iterations: exit 3, and the picture is drawn anyway
    let o = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["improve", input, "-K", "3", "--max-iterations", "20", "-q", "-o"])
        .arg(&out)
        .arg("--render")
        .arg(&svg)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let script = r#"
import sys, xml.etree.ElementTree as ET, meshio, numpy as np
ns = {'s': 'http://www.w3.org/2000/svg'}
root = ET.parse(sys.argv[1]).getroot()
panels = [g for g in root.findall('s:g', ns)]
assert [g.get('id') for g in panels] == ['panel0', 'panel1']
m = meshio.read(sys.argv[2]); t, p = m.cells_dict['tetra'], m.points
R = np.array([[1.0, 0.5, 0.5], [0.0, np.sqrt(3) / 2, np.sqrt(3) / 6], [0.0, 0.0, np.sqrt(2.0 / 3.0)]])
E = np.stack([p[t[:, j]] - p[t[:, 0]] for j in (1, 2, 3)], axis=2)
s = np.linalg.svd(E @ np.linalg.inv(R), compute_uv=False)
over = set(np.nonzero(s[:, 0] / s[:, 2] > 3.0)[0].tolist())
faces = np.sort(np.concatenate([t[:, [1, 2, 3]], t[:, [0, 2, 3]], t[:, [0, 1, 3]], t[:, [0, 1, 2]]]), axis=1)
_, counts = np.unique(faces, axis=0, return_counts=True)
boundary = int((counts == 1).sum())
for i, g in enumerate(panels):
    polys = g.findall('s:polygon', ns)
    red = [q for q in polys if q.get('class') == 'bad']
    tets = set(int(q.get('data-tet')) for q in red)
    assert len(red) == 4 * len(tets)
    assert sum(q.get('class') == 'surface' for q in polys) == boundary, i
    if i == 0:
        assert tets == over, (len(tets), len(over))
    print(len(tets))
"#;
    let py = Command::new(common::python_with("meshio")).arg("-c").arg(script).arg(&svg).arg(&copy).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let counts: Vec<usize> =
        String::from_utf8_lossy(&py.stdout).split_whitespace().map(|x| x.parse().unwrap()).collect();
    assert!(counts[0] > 1000 && counts[1] < counts[0], "{:?}", counts);
}
