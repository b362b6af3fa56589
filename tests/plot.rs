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
    // a name that is neither .svg nor .png is refused before any work
    let jpg = dir.join("hand.jpg");
    let start = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["improve", input, "-o", out.to_str().unwrap(), "--plot", jpg.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(start.elapsed().as_secs_f64() < 1.0 && !jpg.exists());
}

/// A PNG decoder of its own (zlib, then PNG's five row filters), in Python with numpy, so
/// the test reads the pixels without the crate that wrote them. It prints the size, then,
/// for each colour given as hex, how many pixels of that colour (within 3 per channel) lie
/// in the left and in the right half ("red": red exceeding green and blue by 80).
const PNG_PIXELS: &str = r#"
import sys, struct, zlib, numpy as np
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n'
pos, idat = 8, b''
while pos < len(data):
    n, kind = struct.unpack('>I4s', data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b'IHDR':
        w, h, depth, colour = struct.unpack('>IIBB', body[:10])
        assert depth == 8 and colour in (2, 6), (depth, colour)
        bpp = 4 if colour == 6 else 3
    elif kind == b'IDAT':
        idat += body
    pos += 12 + n
raw = zlib.decompress(idat)
stride = w * bpp
img = np.zeros((h, stride), dtype=np.int64)
prev = np.zeros(stride, dtype=np.int64)
for y in range(h):
    f, row = raw[y * (stride + 1)], np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int64)
    out = row.copy()
    if f == 1 or f == 3 or f == 4:
        for x in range(stride):
            a = out[x - bpp] if x >= bpp else 0
            b, c = prev[x], (prev[x - bpp] if x >= bpp else 0)
            if f == 1: pred = a
            elif f == 3: pred = (a + b) // 2
            else:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            out[x] = (row[x] + pred) & 255
    elif f == 2:
        out = (row + prev) & 255
    img[y], prev = out, out
rgb = img.reshape(h, w, bpp)[:, :, :3]
print(w, h)
for hexcode in sys.argv[2:]:
    if hexcode == 'red':
        hit = rgb[:, :, 0] - rgb[:, :, 1:].max(axis=2) > 80
    else:
        c = np.array([int(hexcode[i:i + 2], 16) for i in (0, 2, 4)])
        hit = (np.abs(rgb - c) <= 3).all(axis=2)
    print(int(hit[:, :w // 2].sum()), int(hit[:, w // 2:].sum()))
"#;

/// The pixels of `png` by [`PNG_PIXELS`]: (width, height) and, per colour, the counts in
/// the left and right halves.
fn png_pixels(png: &std::path::Path, colours: &[&str]) -> ((usize, usize), Vec<(usize, usize)>) {
    let py =
        Command::new(common::python_with("numpy")).arg("-c").arg(PNG_PIXELS).arg(png).args(colours).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let numbers: Vec<usize> =
        String::from_utf8_lossy(&py.stdout).split_whitespace().map(|x| x.parse().unwrap()).collect();
    ((numbers[0], numbers[1]), numbers[2..].chunks(2).map(|c| (c[0], c[1])).collect())
}

/// `--plot FILE.png` and `--render FILE.png`: PNGs twice the SVG's size, read by a decoder
/// of the test's own. The histograms have one panel each for K and the dihedral angles, so
/// both series' bar colours (70% opaque over white) show in both halves; the render has
/// the red of the tets over the bound in its "before" (left) half.
#[test]
fn the_pictures_are_written_as_png_too() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot-png");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let input = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cgal/hand-odt.mesh");
    let (out, plot, render) = (dir.join("hand.vtk"), dir.join("hist.PNG"), dir.join("render.png"));
    let o = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["improve", input, "-q", "-o"])
        .arg(&out)
        .arg("--plot")
        .arg(&plot)
        .arg("--render")
        .arg(&render)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // before: #9e9e9e, after: #1f6fd1, each at opacity 0.7 over white
    let ((w, h), counts) = png_pixels(&plot, &["bbbbbb", "629adf"]);
    assert_eq!((w, h), (1920, 800));
    for (colour, (left, right)) in ["before", "after"].iter().zip(&counts) {
        assert!(*left > 2000 && *right > 2000, "{colour}: {left} {right}");
    }
    let ((w, h), counts) = png_pixels(&render, &["ffffff", "red"]);
    let blank = counts[0].0 + counts[0].1;
    assert!(w > 400 && h > 200 && blank < w * h * 9 / 10, "{w}x{h}, {blank} white");
    let (red_before, red_after) = counts[1];
    assert!(red_before > 1000 && red_after < red_before / 10, "{red_before} {red_after}");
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
