//! Same input, same output, across changes that must not change behaviour (refactors, speed
//! work): the outputs of a fixed set of runs (every file they write, byte for byte, and the
//! report rows but for their `seconds` column) against the digests committed in
//! tests/data/identity.txt, and the small pipeline's table against the committed one.
//!
//! When a change is meant to change outputs, say so in its commit and regenerate the
//! digests: `TETBOUND_BLESS=1 cargo test --release --test identity`. To check that an
//! older revision wrote the same: `TETBOUND_BIN=its/tetbound cargo test --release --test
//! identity` (benchmarks/identity.sh builds one).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// name | arguments, run in a scratch folder that holds the inputs (so every path in an
/// output is relative). The inputs: the CGAL Mesh_3 fixtures, TetGen meshes of
/// libcgal-demo surfaces (hand -pq1.2Y, eight -pq1.2) and the paper's Table-2 map at N = 4.
/// Every thread count must give the same bytes; `NAME@1` runs NAME on one thread.
const CASES: &[&str] = &[
    "readme|improve hand-odt.mesh -o hand-k5.vtk -K 5 --report r.csv -q",
    "cgal-femur-pin-fast|improve femur-default.mesh -o f.mesh --boundary pin -K 18 --method fast --report r.csv -q",
    "cgal-hand-slide|improve hand-odt.mesh -o h.mesh --boundary slide --report r.json -q",
    "cgal-hand-pin-floor|improve hand-odt.mesh -o h.mesh --pin-boundary -K 4 --report r.csv -q",
    "cgal-femur-qp|improve femur-default.mesh -o f.vtu --method qp --report r.csv --log log.csv -q",
    "cgal-femur-fast-finish|improve femur-default.mesh -o f.msh --finish --report r.csv -q",
    "cgal-femur-isometric|improve femur-default.mesh -o f.mesh --isometric 3 --report r.csv -q",
    "tg-eight-flip|improve eight.1 -o e.1 --to tetgen --flip-valence3 --report r.csv -q",
    "tg-eight-fewest|improve eight.1 -o e.msh --fewest-flips --report r.csv -q",
    "tg-eight-slide|improve eight.1 -o e.vtk --boundary slide --faces --report r.csv -q",
    "tg-hand-split-pin|improve hand.1 -o h.mesh --split-boundary-tets --boundary pin -K 12 --report r.csv -q",
    "tg-hand-free-best|improve hand.1 -o h.vtk --best best.vtk --report r.csv -q",
    "project-fast|project cube4.rest.mesh cube4.mapped.mesh -o p.mesh --report r.csv -q",
    "project-qp|project cube4.rest.mesh cube4.mapped.mesh -o p.vtk --method qp --report r.csv -q",
    "convert-gmsh|convert femur-default.mesh f.msh",
    "convert-tetgen|convert hand-odt.mesh h.1 --to tetgen",
    "quality|quality hand-odt.mesh hand.1 eight.1 --bound 5 --out q.csv --per-tet t.csv",
    "compare|compare hand-odt.mesh hand-odt.mesh --out c.csv",
    // the same runs on one thread: NAME@1 must write what NAME writes
    "readme@1|--threads 1 improve hand-odt.mesh -o hand-k5.vtk -K 5 --report r.csv -q",
    "tg-eight-flip@1|--threads 1 improve eight.1 -o e.1 --to tetgen --flip-valence3 --report r.csv -q",
    "cgal-femur-qp@1|--threads 1 improve femur-default.mesh -o f.vtu --method qp --report r.csv --log log.csv -q",
];

/// FNV-1a, 64 bits: enough to tell two outputs apart, and no crate for it.
fn digest(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// A report or log without its timings: the CSV columns, or the JSON fields, named
/// `seconds` or `*_seconds`.
fn without_seconds(name: &str, bytes: &[u8]) -> Vec<u8> {
    let timing = |key: &str| key == "seconds" || key.ends_with("_seconds");
    let text = String::from_utf8_lossy(bytes);
    if name.ends_with(".json") {
        let key =
            |l: &str| l.trim_start().strip_prefix('"').and_then(|r| r.split('"').next()).unwrap_or("").to_string();
        return text.lines().filter(|l| !timing(&key(l))).collect::<Vec<_>>().join("\n").into();
    }
    let mut reader = csv::ReaderBuilder::new().has_headers(false).from_reader(bytes);
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("a CSV report")).collect();
    let keep: Vec<bool> = rows.first().map(|h| h.iter().map(|c| !timing(c)).collect()).unwrap_or_default();
    let mut out = csv::Writer::from_writer(Vec::new());
    for r in &rows {
        out.write_record(r.iter().zip(&keep).filter(|(_, k)| **k).map(|(c, _)| c)).unwrap();
    }
    out.into_inner().unwrap()
}

/// Makes the inputs in `dir`.
fn inputs(dir: &Path) {
    for f in ["hand-odt.mesh", "femur-default.mesh"] {
        std::fs::copy(Path::new(ROOT).join("tests/data/cgal").join(f), dir.join(f)).unwrap();
    }
    for (surface, switches) in [("hand", "-Qpq1.2Y"), ("eight", "-Qpq1.2")] {
        common::surface(surface, dir);
        let ok = Command::new("tetgen").arg(switches).arg(format!("{}.off", surface)).current_dir(dir).output();
        assert!(ok.map(|o| o.status.success()).unwrap_or(false), "tetgen {} {}.off failed", switches, surface);
    }
    let o = Command::new("python3")
        .arg(Path::new(ROOT).join("pipelines/tools/maps.py"))
        .args(["table2", "4", "cube4"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "maps.py: {}", String::from_utf8_lossy(&o.stderr));
}

/// Runs every case; returns its lines `case exit CODE` and `case FILE SIZE DIGEST`.
/// TETBOUND_BIN names another binary to run them with (one built from an older revision,
/// to check that the digests were its outputs too).
fn run_cases(dir: &Path) -> BTreeMap<String, String> {
    let bin = std::env::var("TETBOUND_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_tetbound").to_string());
    let mut lines = BTreeMap::new();
    for case in CASES {
        let (name, args) = case.split_once('|').unwrap();
        let out = dir.join(name);
        std::fs::create_dir_all(&out).unwrap();
        let before: Vec<PathBuf> = files(dir);
        let r = Command::new(&bin).args(args.split_whitespace()).current_dir(dir).output().unwrap();
        lines.insert(format!("{} exit", name), format!("{}", r.status.code().unwrap_or(-1)));
        // what the run wrote: every new file, moved into the case's folder
        for f in files(dir).into_iter().filter(|f| !before.contains(f)) {
            let file = f.file_name().unwrap().to_string_lossy().into_owned();
            let mut bytes = std::fs::read(&f).unwrap();
            if file.starts_with("r.") || file == "log.csv" {
                bytes = without_seconds(&file, &bytes);
            }
            lines.insert(format!("{} {}", name, file), format!("{} {:016x}", bytes.len(), digest(&bytes)));
            std::fs::rename(&f, out.join(&file)).unwrap();
        }
    }
    lines
}

/// The files directly in `dir`, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).collect();
    v.sort();
    v
}

#[test]
fn outputs_match_the_committed_digests() {
    if !common::have_meshing_tools("identity") {
        return;
    }
    let dir = common::scratch("identity");
    inputs(&dir);
    let now = run_cases(&dir);
    for (key, value) in now.iter().filter(|(k, _)| k.contains("@1 ")) {
        let many = key.replace("@1 ", " ");
        assert_eq!(now.get(&many), Some(value), "{} differs from {} (thread count changed an output)", key, many);
    }
    let golden = Path::new(ROOT).join("tests/data/identity.txt");
    let render = |m: &BTreeMap<String, String>| m.iter().map(|(k, v)| format!("{} {}\n", k, v)).collect::<String>();
    if std::env::var("TETBOUND_BLESS").as_deref() == Ok("1") {
        let head = "# tetbound outputs: case file bytes fnv1a64 (reports without seconds), and exit codes.\n\
                    # Written by TETBOUND_BLESS=1 cargo test --release --test identity (tests/identity.rs).\n";
        std::fs::write(&golden, format!("{}{}", head, render(&now))).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&golden).expect("tests/data/identity.txt");
    let committed: BTreeMap<String, String> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut w = l.splitn(3, ' ');
            let (case, file, rest) = (w.next().unwrap(), w.next().unwrap(), w.next().unwrap_or(""));
            (format!("{} {}", case, file), rest.to_string())
        })
        .collect();
    let mut diff = Vec::new();
    for key in committed.keys().chain(now.keys().filter(|k| !committed.contains_key(*k))) {
        let (a, b) = (committed.get(key), now.get(key));
        if a != b {
            diff.push(format!("  {}: committed {:?}, now {:?}", key, a, b));
        }
    }
    assert!(
        diff.is_empty(),
        "outputs changed (the runs' files are in {}):\n{}\nIf the change is meant, say so in the commit and run \
         TETBOUND_BLESS=1 cargo test --release --test identity",
        dir.display(),
        diff.join("\n")
    );
}

/// The rows of a Table-1 CSV, by case, each without its seconds column.
fn table_rows(text: &str) -> BTreeMap<String, Vec<(String, String)>> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            let row: Vec<(String, String)> = header
                .iter()
                .zip(r.iter())
                .filter(|(h, _)| *h != "seconds")
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect();
            (r.get(0).unwrap_or("").to_string(), row)
        })
        .collect()
}

#[test]
fn the_small_pipeline_table_is_the_committed_one() {
    let path = "pipelines/results/small/table1.csv";
    let committed = Command::new("git").args(["show", &format!("HEAD:{}", path)]).current_dir(ROOT).output();
    let committed = match committed {
        Ok(o) if o.status.success() => String::from_utf8(o.stdout).unwrap(),
        _ => {
            eprintln!("skipped: no git history to compare {} with", path);
            return;
        }
    };
    let now = match std::fs::read_to_string(Path::new(ROOT).join(path)) {
        Ok(t) => t,
        Err(_) => {
            assert!(
                std::env::var("TETBOUND_PIPELINE_TABLE").as_deref() != Ok("required"),
                "{} missing: run `make -C pipelines small` first",
                path
            );
            eprintln!("skipped: {} absent", path);
            return;
        }
    };
    if now == committed {
        // either `make -C pipelines small` was not run since the commit, or it wrote the
        // same table to the byte (seconds included: unlikely)
        eprintln!("{} is the committed file; run `make -C pipelines small` to regenerate and compare it", path);
    }
    let (a, b) = (table_rows(&committed), table_rows(&now));
    let mut diff = Vec::new();
    for case in a.keys().chain(b.keys().filter(|k| !a.contains_key(*k))) {
        match (a.get(case), b.get(case)) {
            (Some(x), Some(y)) => {
                for ((h, u), (_, v)) in x.iter().zip(y) {
                    if u != v {
                        diff.push(format!("  {} {}: committed {}, now {}", case, h, u, v));
                    }
                }
                if x.len() != y.len() {
                    diff.push(format!("  {}: {} columns committed, {} now", case, x.len(), y.len()));
                }
            }
            (x, y) => diff.push(format!("  {}: committed {}, now {}", case, x.is_some(), y.is_some())),
        }
    }
    assert!(
        diff.is_empty(),
        "the regenerated {} differs from the committed one:\n{}\nIf the change is meant, commit the regenerated table",
        path,
        diff.join("\n")
    );
}
