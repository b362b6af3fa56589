//! Reports people and scripts read: the CSV row and the JSON row of one run hold the same
//! numbers, JSON reports append under concurrent runs, and the row says how it was made.

use std::process::Command;

fn improve(out: &std::path::Path, report: &std::path::Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["improve", "tests/data/cgal/femur-default.mesh", "-o"])
        .arg(out)
        .arg("--report")
        .arg(report)
        .arg("-q")
        .args(extra)
        .output()
        .unwrap()
}

/// The CSV report's rows as (header, fields) pairs.
fn csv_rows(path: &std::path::Path) -> Vec<Vec<(String, String)>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records().map(|rec| head.iter().cloned().zip(rec.unwrap().iter().map(String::from)).collect()).collect()
}

#[test]
fn json_and_csv_rows_of_a_run_hold_the_same_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.vtk");
    let (c, j) = (dir.path().join("r.csv"), dir.path().join("r.json"));
    // the same run twice: the output is bit-identical whatever the run, so the rows must agree
    assert!(improve(&out, &c, &[]).status.success());
    assert!(improve(&out, &j, &[]).status.success());
    let csv = &csv_rows(&c)[0];
    let json: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    let obj = json[0].as_object().unwrap();
    assert_eq!(obj.len(), csv.len());
    for (name, text) in csv {
        let v = &obj[name];
        match v {
            serde_json::Value::Number(n) if name != "seconds" => {
                assert_eq!(n.as_f64().unwrap(), text.parse::<f64>().unwrap(), "{}", name)
            }
            serde_json::Value::Bool(b) => assert_eq!(b.to_string(), *text, "{}", name),
            serde_json::Value::String(s) => assert_eq!(s, text, "{}", name),
            serde_json::Value::Null => assert!(text.is_empty() || text == "inf" || text == "NaN", "{}: {}", name, text),
            _ => {}
        }
    }
    assert_eq!(obj["method"], "fast");
    assert_eq!(obj["keeps_connectivity"], true);
    assert_eq!(obj["flips_kept"], 0);
    assert_eq!(obj["written"], out.display().to_string());
    assert_eq!(obj["version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn concurrent_runs_all_get_their_rows_into_one_json_report() {
    let dir = tempfile::tempdir().unwrap();
    let j = dir.path().join("all.json");
    let children: Vec<_> = (0..4)
        .map(|i| {
            Command::new(env!("CARGO_BIN_EXE_tetbound"))
                .args(["improve", "tests/data/cgal/femur-default.mesh", "-o"])
                .arg(dir.path().join(format!("f{}.vtk", i)))
                .arg("--report")
                .arg(&j)
                .args(["-q", "--threads", "1"])
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let json: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    let mut written: Vec<String> = json.iter().map(|r| r["written"].as_str().unwrap().to_string()).collect();
    written.sort();
    let want: Vec<String> = (0..4).map(|i| dir.path().join(format!("f{}.vtk", i)).display().to_string()).collect();
    assert_eq!(written, want);
}

#[test]
fn a_failed_run_reports_what_it_wrote_and_a_flipped_run_its_flips() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("r.csv");
    let best = dir.path().join("best.vtk");
    let out = dir.path().join("f.vtk");
    let r = improve(&out, &c, &["-K", "1.2", "--max-iterations", "20"]);
    assert_eq!(r.status.code(), Some(3));
    let r = improve(&out, &c, &["-K", "1.2", "--max-iterations", "20", "--best", best.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(3));
    let r = improve(&out, &c, &["-K", "5", "--flip-valence3"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rows = csv_rows(&c);
    let get = |row: &Vec<(String, String)>, k: &str| row.iter().find(|(h, _)| h == k).unwrap().1.clone();
    assert_eq!((get(&rows[0], "status").as_str(), get(&rows[0], "written").as_str()), ("not_reached", ""));
    assert_eq!(get(&rows[1], "written"), best.display().to_string());
    let flips: usize = get(&rows[2], "flips_kept").parse().unwrap();
    assert_eq!(get(&rows[2], "keeps_connectivity"), (flips == 0).to_string());
}

#[test]
fn quality_writes_json_with_the_csv_numbers() {
    let q = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_tetbound"))
            .args(["quality", "tests/data/cgal/hand-odt.mesh"])
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success());
        String::from_utf8(o.stdout).unwrap()
    };
    let json: Vec<serde_json::Value> = serde_json::from_str(&q(&["--json"])).unwrap();
    let csv = q(&[]);
    let mut r = csv::Reader::from_reader(csv.as_bytes());
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rec = r.records().next().unwrap().unwrap();
    let k = head.iter().position(|h| h == "k_max").unwrap();
    assert_eq!(json[0]["k_max"].as_f64().unwrap(), rec[k].parse::<f64>().unwrap());
    assert_eq!(json[0]["tets"], 6049);
}

#[test]
fn surface_columns_match_numpy_on_the_input_boundary() {
    let dir = tempfile::tempdir().unwrap();
    let c = dir.path().join("r.csv");
    assert!(improve(&dir.path().join("f.vtk"), &c, &[]).status.success());
    let row = &csv_rows(&c)[0];
    let get = |k: &str| row.iter().find(|(h, _)| h == k).unwrap().1.parse::<f64>().unwrap();
    // the boundary = faces of exactly one tet, from meshio's reading of the input; meshio
    // reads a MeshVersionFormatted 1 file in single precision, so it reads a VTK copy
    let copy = dir.path().join("in.vtk");
    let conv = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["convert", "tests/data/cgal/femur-default.mesh"])
        .arg(&copy)
        .output()
        .unwrap();
    assert!(conv.status.success());
    let script = r#"
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
t = m.get_cells_type("tetra")
f = np.sort(np.concatenate([t[:, [1, 2, 3]], t[:, [0, 2, 3]], t[:, [0, 1, 3]], t[:, [0, 1, 2]]]), axis=1)
u, n = np.unique(f, axis=0, return_counts=True)
b = u[n == 1]
p = m.points
a, bb, c = p[b[:, 0]], p[b[:, 1]], p[b[:, 2]]
def ang(p, q, r):
    u, v = q - p, r - p
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(u, v), axis=1), (u * v).sum(1)))
angles = np.stack([ang(a, bb, c), ang(bb, c, a), ang(c, a, bb)])
R = np.array([[1.0, 0.5], [0.0, np.sqrt(3) / 2]])
E = np.stack([bb - a, c - a], axis=2)
s = np.linalg.svd(E @ np.linalg.inv(R), compute_uv=False)
print(angles.min(), (s[:, 0] / s[:, 1]).max())
"#;
    let py = ["python3", "/usr/bin/python3"]
        .iter()
        .map(|py| Command::new(py).arg("-c").arg(script).arg(&copy).output())
        .find_map(|o| o.ok().filter(|o| o.status.success()))
        .expect("python3 with meshio (apt-get install -y python3-meshio)");
    let out = String::from_utf8(py.stdout).unwrap();
    let v: Vec<f64> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
    assert!((get("surface_angle_min_before") - v[0]).abs() < 1e-9, "{} vs {}", get("surface_angle_min_before"), v[0]);
    assert!((get("surface_k_before") / v[1] - 1.0).abs() < 1e-9, "{} vs {}", get("surface_k_before"), v[1]);
    assert!(get("surface_angle_min_after") > 0.0 && get("surface_k_after") >= 1.0);
}
