//! Shared test helpers: real surfaces from Debian's libcgal-demo, meshed by Debian's tetgen.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The archive of CGAL's sample data shipped by Debian's libcgal-demo.
pub const CGAL_DATA: &str = "/usr/share/doc/libcgal-dev/data.tar.gz";

/// A fresh scratch directory for one test, under cargo's target tmpdir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// Extracts `data/meshes/<name>.off` from libcgal-demo's archive into `dir`.
pub fn surface(name: &str, dir: &Path) -> PathBuf {
    assert!(Path::new(CGAL_DATA).exists(), "{} missing: apt-get install libcgal-demo", CGAL_DATA);
    let out = dir.join(format!("{}.off", name));
    let member = format!("data/meshes/{}.off", name);
    let bytes = Command::new("tar").args(["xzf", CGAL_DATA, "-O", &member]).output().expect("run tar");
    assert!(bytes.status.success() && !bytes.stdout.is_empty(), "cannot extract {}", member);
    std::fs::write(&out, bytes.stdout).expect("write surface");
    out
}

/// Whether TetGen and libcgal-demo's surfaces are installed. When they are not, a test
/// that needs them is skipped with a message naming the packages, unless
/// TETBOUND_TOOLS=required (as `.ci/run` sets it), where their absence fails the test.
pub fn have_meshing_tools(test: &str) -> bool {
    let tetgen = Command::new("tetgen").arg("-h").output().is_ok();
    let cgal = Path::new(CGAL_DATA).exists();
    if tetgen && cgal {
        return true;
    }
    let missing = "needs tetgen and libcgal-demo: apt-get install -y tetgen libcgal-dev libcgal-demo";
    assert!(std::env::var("TETBOUND_TOOLS").as_deref() != Ok("required"), "{}: {}", test, missing);
    eprintln!("skipped {}: {}", test, missing);
    false
}

/// Meshes libcgal-demo's surface `name` with `tetgen <switches>` in a scratch dir and
/// returns the output prefix (`<dir>/<name>.1`).
pub fn tetgen_mesh(name: &str, switches: &str, test: &str) -> PathBuf {
    let dir = scratch(test);
    let off = surface(name, &dir);
    let status = Command::new("tetgen")
        .arg(format!("-Q{}", switches.trim_start_matches('-')))
        .arg(&off)
        .status()
        .expect("tetgen not found: apt-get install tetgen");
    assert!(status.success(), "tetgen {} {} failed", switches, off.display());
    dir.join(format!("{}.1", name))
}

/// The CGAL Mesh_3 fixtures committed under tests/data/cgal.
pub fn cgal_fixtures() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/data/cgal")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
        .collect();
    v.sort();
    assert!(!v.is_empty(), "no CGAL fixtures in {}", dir.display());
    v
}

/// A small deterministic random generator (SplitMix64) for property tests.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Uniform index below n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// Max K over the tets of `mesh` by the signed SVD of P R^-1 (independent of the
/// certificate's cofactor formula), and the number of tets with det <= 0.
pub fn independent_k(mesh: &tetbound::Mesh) -> (f64, usize) {
    let mut worst: f64 = 1.0;
    let mut inverted = 0;
    for t in 0..mesh.tets.len() {
        let k = independent_tet_k(mesh, t);
        inverted += (k == f64::INFINITY) as usize;
        worst = worst.max(k);
    }
    (worst, inverted)
}

/// K of tet `t` of `mesh` the same way (infinite when det <= 0).
#[allow(dead_code)]
pub fn independent_tet_k(mesh: &tetbound::Mesh, t: usize) -> f64 {
    use tetbound::measure::quality::{edge_matrix, regular_edges_inverse};
    let p = edge_matrix(&mesh.tet_points(t));
    let s = tetbound::linalg::ssvd::ssvd(&(p * regular_edges_inverse())).sigma;
    if p.determinant() > 0.0 && s[2] > 0.0 {
        s[0] / s[2]
    } else {
        f64::INFINITY
    }
}

/// The first Python interpreter that can import `module`: `python3` on the PATH, else
/// Debian's own (/usr/bin/python3, where apt puts python3-meshio and python3-numpy when
/// another Python comes first on the PATH).
pub fn python_with(module: &str) -> &'static str {
    for py in ["python3", "/usr/bin/python3"] {
        let has = Command::new(py).args(["-c", &format!("import {}", module)]).output();
        if has.is_ok_and(|o| o.status.success()) {
            return py;
        }
    }
    panic!("this test needs Python's {} module: apt-get install -y python3-meshio (brings python3-numpy)", module);
}

/// Runs benchmarks/check_map.py (the independent checker of `tetbound project` outputs)
/// with `args`; returns whether the output passed and the checker's line. A crash of the
/// checker itself fails the test.
pub fn check_map(args: &[String]) -> (bool, String) {
    let o = Command::new(python_with("numpy"))
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/benchmarks/check_map.py"))
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.code().is_some_and(|c| c <= 1), "checker crashed: {}", String::from_utf8_lossy(&o.stderr));
    (o.status.success(), String::from_utf8_lossy(&o.stdout).trim().to_string())
}
