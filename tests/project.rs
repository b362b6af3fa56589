//! `tetbound project` end to end on maps of real meshes (CGAL Mesh_3 fixtures) and the
//! paper's Table-2 map, each output checked by benchmarks/check_map.py, which shares no
//! code with tetbound: exact orient3d (Python fractions), K by numpy's SVD, pins and held
//! boundary vertices compared bit for bit.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn tetbound(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tetbound")).args(args).output().unwrap()
}

/// Writes a rest/mapped pair with pipelines/tools/maps.py; returns the prefix.
fn maps(dir: &Path, args: &[&str], prefix: &str) -> String {
    let p = dir.join(prefix).display().to_string();
    let mut cmd = Command::new("python3");
    cmd.arg(format!("{}/pipelines/tools/maps.py", ROOT)).arg(args[0]);
    for x in &args[1..] {
        cmd.arg(x.replace("PREFIX", &p));
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "maps.py failed: {}", String::from_utf8_lossy(&o.stderr));
    p
}

fn fixture(name: &str) -> String {
    format!("{}/tests/data/cgal/{}.mesh", ROOT, name)
}

fn s(p: &str, ext: &str) -> String {
    format!("{}.{}", p, ext)
}

#[test]
fn the_table_2_map_is_projected_to_k5_by_both_methods() {
    let dir = common::scratch("project_table2");
    let p = maps(&dir, &["table2", "4", "PREFIX"], "cube4");
    for method in ["fast", "qp"] {
        let out = dir.join(format!("out-{}.mesh", method)).display().to_string();
        let o = tetbound(&["project", &s(&p, "rest.mesh"), &s(&p, "mapped.mesh"), "-o", &out, "--method", method]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (ok, line) = common::check_map(&[s(&p, "rest.mesh"), s(&p, "mapped.mesh"), out.clone(), "5".into()]);
        assert!(ok, "{}: {}", method, line);
    }
    // the source map itself is far outside the bound: the checker can fail
    let (ok, line) = common::check_map(&[s(&p, "rest.mesh"), s(&p, "mapped.mesh"), s(&p, "mapped.mesh"), "5".into()]);
    assert!(!ok && line.contains("max K"), "{}", line);
}

#[test]
fn a_tangled_map_is_untangled_with_its_boundary_kept_bit_for_bit() {
    let dir = common::scratch("project_tangle");
    let p = maps(&dir, &["tangle", &fixture("femur-default"), "PREFIX"], "femur");
    let (rest, mapped) = (s(&p, "rest.mesh"), s(&p, "mapped.mesh"));
    let (ok, line) =
        common::check_map(&[rest.clone(), mapped.clone(), mapped.clone(), "5".into(), "--pin-boundary".into()]);
    assert!(!ok && line.contains("inverted"), "the source must be tangled: {}", line);
    let out = dir.join("out.mesh").display().to_string();
    let report = dir.join("r.csv");
    let o = tetbound(&["project", &rest, &mapped, "-o", &out, "--pin-boundary", "--report", report.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, line) = common::check_map(&[rest, mapped, out, "5".into(), "--pin-boundary".into()]);
    assert!(ok, "{}", line);
    let csv = std::fs::read_to_string(report).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("status"), "certified");
    assert_eq!(col("inverted_after"), "0");
    assert!(col("inverted_before").parse::<usize>().unwrap() > 100);
    assert_eq!(col("k_before"), "inf");
}

#[test]
fn pinned_vertices_end_at_their_targets_bit_for_bit() {
    let dir = common::scratch("project_pins");
    // the ends twisted and pinned, the rest of the part left untwisted: the projection
    // carries the twist into it
    let p = maps(&dir, &["twist", &fixture("femur-default"), "PREFIX", "--interior", "rest"], "femur");
    let out = dir.join("out.vtk").display().to_string();
    let medit = dir.join("out.mesh").display().to_string();
    let pins = s(&p, "pins.csv");
    for o in [&out, &medit] {
        let r = tetbound(&["project", &s(&p, "rest.mesh"), &s(&p, "mapped.mesh"), "-o", o, "--pin", &pins, "-q"]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let (ok, line) =
        common::check_map(&[s(&p, "rest.mesh"), s(&p, "mapped.mesh"), medit, "5".into(), "--pins".into(), pins]);
    assert!(ok, "{}", line);
    assert!(line.contains("pinned_exact=1"), "{}", line);
}

#[test]
fn meshes_that_are_not_one_map_are_refused_before_any_work() {
    let dir = common::scratch("project_mismatch");
    let out = dir.join("out.mesh");
    let o = tetbound(&["project", &fixture("femur-default"), &fixture("hand-odt"), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("femur-default.mesh and") && err.contains("hand-odt.mesh") && err.contains("vertices"),
        "{}",
        err
    );
    // same vertices, one tet's vertices reordered
    let text = std::fs::read_to_string(fixture("hand-odt")).unwrap();
    let at = text.find("Tetrahedra").unwrap();
    let mut lines: Vec<String> = text[at..].lines().map(String::from).collect();
    let f: Vec<&str> = lines[3].split_whitespace().collect();
    lines[3] = format!("{} {} {} {} {}", f[1], f[0], f[2], f[3], f[4]);
    let swapped = dir.join("swapped.mesh");
    std::fs::write(&swapped, format!("{}{}\n", &text[..at], lines.join("\n"))).unwrap();
    let o = tetbound(&["project", &fixture("hand-odt"), swapped.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("tet 2 has vertices"), "{}", err);
    assert!(!out.exists());
}

#[test]
fn a_bad_pin_file_names_its_line_and_nothing_is_written() {
    let dir = common::scratch("project_bad_pins");
    let pins = dir.join("pins.csv");
    let out = dir.join("out.mesh");
    let hand = fixture("hand-odt");
    for (text, want) in [
        ("vertex,x,y,z\n1,0,0,0\n99999,0,0,0\n", "pins.csv:3: vertex 99999 does not exist"),
        ("1,0,0,0\n1,1,1,1\n", "pins.csv:2: vertex 1 is pinned twice (first on line 1)"),
        ("1,0,NaN,0\n", "pins.csv:1: expected y (a finite number), found 'NaN'"),
    ] {
        std::fs::write(&pins, text).unwrap();
        let o = tetbound(&["project", &hand, &hand, "-o", out.to_str().unwrap(), "--pin", pins.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{}", err);
        assert!(!out.exists());
    }
}

#[test]
fn a_bound_below_the_held_tets_fails_at_once_and_says_why() {
    let dir = common::scratch("project_floor");
    let p = maps(&dir, &["tangle", &fixture("femur-default"), "PREFIX"], "femur");
    let out = dir.join("out.mesh");
    let best = dir.join("best.mesh");
    let o = tetbound(&[
        "project",
        &s(&p, "rest.mesh"),
        &s(&p, "mapped.mesh"),
        "-o",
        out.to_str().unwrap(),
        "--pin-boundary",
        "-K",
        "1.2",
    ]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("below the floor") && err.contains("all on the pinned boundary"), "{}", err);
    assert!(!out.exists() && !best.exists());
}

#[test]
fn a_run_cut_short_reports_the_lowest_bound_it_certified() {
    // with few iterations allowed the bound is not reached; the continuation finds the
    // lowest bound it can certify, and --best gets that map, certified at that bound
    let dir = common::scratch("project_lowest");
    let p = maps(&dir, &["tangle", &fixture("femur-default"), "PREFIX"], "femur");
    let (rest, mapped) = (s(&p, "rest.mesh"), s(&p, "mapped.mesh"));
    let out = dir.join("out.mesh");
    let best: PathBuf = dir.join("best.mesh");
    let o = tetbound(&[
        "project",
        &rest,
        &mapped,
        "-o",
        out.to_str().unwrap(),
        "--pin-boundary",
        "--max-iterations",
        "6",
        "--best",
        best.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    let at = err.find("the lowest bound reached with these constraints is K ").expect("the lowest bound is named");
    let k: f64 = err[at + 53..].split(';').next().unwrap().trim().parse().unwrap();
    assert!(k > 5.0 && k < 100.0, "{}", k);
    assert!(!out.exists());
    let (ok, line) = common::check_map(&[
        rest.clone(),
        mapped.clone(),
        best.display().to_string(),
        format!("{}", k * (1.0 + 1e-4)),
        "--pin-boundary".into(),
    ]);
    assert!(ok, "{}", line);
    let (ok, _) = common::check_map(&[rest, mapped, best.display().to_string(), "5".into(), "--pin-boundary".into()]);
    assert!(!ok, "the best map is not within K 5");
}

#[test]
fn an_output_that_overlaps_itself_fails_unless_allowed() {
    // the hand's ends twisted 90 degrees and pinned, the rest left where it was: every
    // tet can be brought within K 5, but the surface then passes through itself
    let dir = common::scratch("project_overlap");
    let p = maps(&dir, &["twist", &fixture("hand-odt"), "PREFIX", "--interior", "rest"], "hand");
    let out = dir.join("out.mesh");
    let args = |extra: &[&'static str]| {
        let mut a = vec![
            "project".to_string(),
            s(&p, "rest.mesh"),
            s(&p, "mapped.mesh"),
            "-o".into(),
            out.display().to_string(),
            "--pin".into(),
            s(&p, "pins.csv"),
            "-q".into(),
        ];
        a.extend(extra.iter().map(|x| x.to_string()));
        a
    };
    let run = |a: Vec<String>| Command::new(env!("CARGO_BIN_EXE_tetbound")).args(a).output().unwrap();
    let o = run(args(&[]));
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("self-intersecting"));
    assert!(!out.exists());
    let o = run(args(&["--allow-self-intersection"]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, line) =
        common::check_map(&[s(&p, "rest.mesh"), s(&p, "mapped.mesh"), out.display().to_string(), "5".into()]);
    assert!(ok, "{}", line);
}

#[test]
fn bounded_isometric_distortion_puts_every_singular_value_in_its_range() {
    // Section 4.4 with S = 3 on the Table-2 map: checked by numpy's SVD, and K <= S^2
    let dir = common::scratch("project_isometric");
    let p = maps(&dir, &["table2", "7", "PREFIX"], "cube7");
    let out = dir.join("out.mesh").display().to_string();
    let o = tetbound(&["project", &s(&p, "rest.mesh"), &s(&p, "mapped.mesh"), "-o", &out, "--isometric", "3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, line) = common::check_map(&[
        s(&p, "rest.mesh"),
        s(&p, "mapped.mesh"),
        out.clone(),
        "9".into(),
        "--isometric".into(),
        "3".into(),
    ]);
    assert!(ok, "{}", line);
    // the K-bounded projection at K 5 leaves singular values far outside [1/3, 3]: the
    // check can fail
    let k5 = dir.join("k5.mesh").display().to_string();
    assert!(tetbound(&["project", &s(&p, "rest.mesh"), &s(&p, "mapped.mesh"), "-o", &k5, "-q"]).status.success());
    let (ok, line) = common::check_map(&[
        s(&p, "rest.mesh"),
        s(&p, "mapped.mesh"),
        k5,
        "9".into(),
        "--isometric".into(),
        "3".into(),
    ]);
    assert!(!ok && line.contains("sigma in"), "{}", line);
    // Algorithm 1 with the cube's rows (Section 4.4) gets there too, in a few QPs
    let qp = dir.join("qp.mesh").display().to_string();
    let o = tetbound(&[
        "project",
        &s(&p, "rest.mesh"),
        &s(&p, "mapped.mesh"),
        "-o",
        &qp,
        "--isometric",
        "3",
        "--method",
        "qp",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, line) = common::check_map(&[
        s(&p, "rest.mesh"),
        s(&p, "mapped.mesh"),
        qp,
        "9".into(),
        "--isometric".into(),
        "3".into(),
    ]);
    assert!(ok, "{}", line);
}

#[test]
fn improve_with_bounded_isometric_distortion_keeps_sizes_and_shapes_within_s() {
    // every tet of the output, mapped from a regular tet of its input tet's volume, has
    // singular values in [1/3, 3]: checked with nalgebra's SVD of P R^-1 (not the
    // formulas the certificate uses)
    let dir = common::scratch("improve_isometric");
    let input = fixture("hand-odt");
    let out = dir.join("hand-s3.mesh");
    let o = tetbound(&["improve", &input, "-o", out.to_str().unwrap(), "--isometric", "3", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = tetbound::read(Path::new(&input), None).unwrap().mesh;
    let b = tetbound::read(&out, None).unwrap().mesh;
    let edges = |p: &[[f64; 3]; 4]| nalgebra::Matrix3::from_fn(|r, c| p[c + 1][r] - p[0][r]);
    let regular = nalgebra::Matrix3::new(
        1.0,
        0.5,
        0.5,
        0.0,
        3f64.sqrt() / 2.0,
        3f64.sqrt() / 6.0,
        0.0,
        0.0,
        (2.0f64 / 3.0).sqrt(),
    );
    let range = |m: &tetbound::Mesh| {
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for t in 0..a.tets.len() {
            let volume = edges(&a.tet_points(t)).determinant() / 6.0;
            let r = regular * (volume / (regular.determinant() / 6.0)).cbrt();
            let b = edges(&m.tet_points(t)) * r.try_inverse().unwrap();
            assert!(b.determinant() > 0.0);
            let s = b.svd(false, false).singular_values;
            lo = lo.min(s.min());
            hi = hi.max(s.max());
        }
        (lo, hi)
    };
    let (lo, hi) = range(&b);
    assert!(lo >= 1.0 / 3.0 * (1.0 - 1e-9) && hi <= 3.0 * (1.0 + 1e-9), "sigma in [{}, {}]", lo, hi);
    let (lo, hi) = range(&a);
    assert!(lo < 1.0 / 3.0 || hi > 3.0, "the input is already within: [{}, {}]", lo, hi);
    let o = tetbound(&["improve", &input, "-o", out.to_str().unwrap(), "--isometric", "3", "--fewest-flips"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--fewest-flips undoes flips by K alone"));
}

#[test]
fn a_mirrored_map_is_read_as_written_and_untangled() {
    // every tet of the mirror image is inverted relative to the rest mesh: a map to
    // untangle, not a file whose tets should be flipped on read
    let dir = common::scratch("project_mirror");
    let p = maps(&dir, &["table2", "4", "PREFIX"], "cube4");
    let text = std::fs::read_to_string(s(&p, "mapped.mesh")).unwrap();
    let (mut out, mut in_vertices, mut count_next) = (String::new(), false, false);
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if count_next {
            count_next = false;
            in_vertices = true;
            out += line;
        } else if in_vertices && f.len() == 4 {
            let x: f64 = f[0].parse().unwrap();
            out += &format!("{:?} {} {} {}", -x, f[1], f[2], f[3]);
        } else {
            in_vertices = false;
            count_next = line.trim() == "Vertices";
            out += line;
        }
        out.push('\n');
    }
    let mirror = dir.join("mirror.mesh").display().to_string();
    std::fs::write(&mirror, out).unwrap();
    let res = dir.join("out.mesh").display().to_string();
    let o = tetbound(&[
        "project",
        &s(&p, "rest.mesh"),
        &mirror,
        "-o",
        &res,
        "--report",
        dir.join("r.csv").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("flipped on read"));
    let csv = std::fs::read_to_string(dir.join("r.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("inverted_before"), "384");
    let (ok, line) = common::check_map(&[s(&p, "rest.mesh"), mirror, res, "5".into()]);
    assert!(ok, "{}", line);
}
