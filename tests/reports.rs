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
