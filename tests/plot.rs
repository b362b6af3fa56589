//! `--plot FILE.svg`: the README example's histograms, read back by Python's XML parser
//! (an independent reader): well-formed, two panels, every tet counted once in the K
//! panel and six times in the dihedral panel per series, and after a certified run no
//! tet to the right of the bound.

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
