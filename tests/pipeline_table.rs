//! Checks the table written by `make -C pipelines small` (pipelines/results/small/table1.csv):
//! every expected row is present with a status, every certified row is bijective, and every
//! certified free-boundary row has K after <= K and its dihedral angles inside the K = 5
//! range. The CGAL rows are expected to certify; the TetGen -pq1.2Y hand reaches K = 5 with
//! a free boundary only by folding its surface through itself, which is a failure (status
//! self_intersecting); the -p and -pq1.2Y femur rows are known not to reach the bound and
//! must say so (a status and a reason); every row links its histograms. Skipped when the table is absent unless
//! TETBOUND_PIPELINE_TABLE=required (CI runs `make -C pipelines small` first and sets it).

use std::collections::HashMap;
use std::path::Path;

fn split_csv_line(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted, mut chars) = (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

#[test]
fn small_pipeline_table_is_complete_and_honest() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines/results/small/table1.csv");
    if !path.exists() {
        assert!(
            std::env::var("TETBOUND_PIPELINE_TABLE").as_deref() != Ok("required"),
            "{} missing: run `make -C pipelines small` first",
            path.display()
        );
        eprintln!("skipped: {} absent (run `make -C pipelines small`)", path.display());
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = split_csv_line(lines.next().expect("header"));
    let rows: Vec<HashMap<String, String>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| header.iter().cloned().zip(split_csv_line(l)).collect())
        .collect();
    let by_case: HashMap<&str, &HashMap<String, String>> = rows.iter().map(|r| (r["case"].as_str(), r)).collect();
    for s in ["hand", "femur"] {
        for g in ["tg-pq12Y", "tg-p", "cgal-odt", "cgal-default"] {
            let case = format!("{s}__{g}");
            let r = by_case.get(case.as_str()).unwrap_or_else(|| panic!("row {case} missing"));
            assert!(!r["status"].is_empty(), "{case}: empty status");
            if r["status"] != "certified" {
                assert!(!r["reason"].is_empty(), "{case}: {} without a reason", r["status"]);
            }
        }
    }
    for case in ["hand__cgal-odt", "hand__cgal-default", "femur__cgal-odt", "femur__cgal-default"] {
        assert_eq!(by_case[case]["status"], "certified", "{case} expected to certify");
    }
    assert_eq!(by_case["hand__tg-pq12Y"]["status"], "self_intersecting", "hand__tg-pq12Y: its free surface folds");
    for r in &rows {
        if r["status"] == "certified" {
            assert_eq!(r["bijective"], "true", "{}: certified but not bijective", r["case"]);
        }
        if r["status"] == "certified" && r["boundary"] == "free" {
            let num = |c: &str| r[c].parse::<f64>().unwrap_or_else(|_| panic!("{}: bad {c}", r["case"]));
            assert!(num("k_after") <= num("bound"), "{}: K after {} > bound", r["case"], r["k_after"]);
            assert!(num("inverted_after") == 0.0, "{}: inverted tets", r["case"]);
            if num("bound") <= 5.0 {
                assert!(
                    num("dihedral_min_after") >= 16.09 && num("dihedral_max_after") <= 148.42,
                    "{}: dihedral range",
                    r["case"]
                );
            }
        }
    }
    // every row that ran to the end links its histograms (improve --plot) and its mesh
    // picture (--render, PNG), beside the table
    let md = std::fs::read_to_string(path.with_file_name("table1.md")).unwrap();
    for r in rows.iter().filter(|r| r["status"] != "timeout" && r["status"] != "error") {
        let link = format!("plots/{}.svg", r["case"]);
        assert!(md.contains(&format!("({})", link)), "{}: no histograms linked in table1.md", r["case"]);
        let svg = std::fs::read_to_string(path.with_file_name(&link)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("<g id=\"k\">"), "{}: not our histograms", r["case"]);
        let link = format!("plots/{}-mesh.png", r["case"]);
        assert!(md.contains(&format!("({})", link)), "{}: no mesh picture linked in table1.md", r["case"]);
        let png = std::fs::read(path.with_file_name(&link)).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000, "{}: not a PNG picture", r["case"]);
    }
}
