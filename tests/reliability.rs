//! Regression tests for issue 18 (never lose a user's data, never panic): outputs checked
//! against inputs by identity, extreme coordinate scales, concurrent report appends,
//! symbolic-link and FIFO outputs, signals during the write, the thread cap, validation
//! before work, and flag ranges. Each failed on fca5a9d.

mod common;

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use tetbound::io::{self, Format};
use tetbound::measure::quality;
use tetbound::Mesh;

fn tetbound(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tetbound")).args(args).current_dir(dir).output().expect("run tetbound")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The CGAL Mesh_3 hand fixture (6049 tets).
fn hand() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh")
}

/// A small mesh that `improve -K 5` certifies at once: the unit cube, 3x3x3 Kuhn cells.
fn cube(dir: &Path) -> PathBuf {
    let p = dir.join("cube.mesh");
    io::write(&p, &Mesh::unit_cube(3), None, None).unwrap();
    p
}

/// The hand fixture with every coordinate multiplied by `s`, written as Medit.
fn scaled_hand(dir: &Path, s: f64) -> (Mesh, PathBuf) {
    let mut m = io::read(&hand(), None).unwrap().mesh;
    for p in &mut m.vertices {
        *p = p.map(|c| c * s);
    }
    let path = dir.join(format!("hand-{:e}.mesh", s));
    io::write(&path, &m, None, None).unwrap();
    (m, path)
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("tetbound-tmp") || n.starts_with(".tmp"))
        .collect()
}

#[test]
fn a_tetgen_prefix_output_never_overwrites_the_input() {
    let dir = common::scratch("rel_prefix");
    let mesh = io::read(&hand(), None).unwrap().mesh;
    io::write(&dir.join("sphere.1"), &mesh, Some(Format::Tetgen), None).unwrap();
    let before = std::fs::read(dir.join("sphere.1.node")).unwrap();
    std::os::unix::fs::symlink(dir.join("sphere.1.ele"), dir.join("alias.ele")).unwrap();
    let attempts: [&[&str]; 5] = [
        &["improve", "sphere.1.node", "-o", "sphere.1", "--to", "tetgen", "-q", "--method", "fast"],
        &["improve", "sphere.1.ele", "-o", "sphere.1", "-q", "--method", "fast"],
        &["convert", "sphere.1.ele", "sphere.1", "--to", "tetgen"],
        &["convert", "sphere.1", "./sphere.1.node"],
        &["convert", "sphere.1", "alias", "--to", "tetgen"],
    ];
    for args in attempts {
        let o = tetbound(args, &dir);
        assert_eq!(o.status.code(), Some(2), "{:?}: {}", args, stderr(&o));
        assert!(stderr(&o).contains("refusing to overwrite an input file"), "{:?}: {}", args, stderr(&o));
        assert_eq!(std::fs::read(dir.join("sphere.1.node")).unwrap(), before, "{:?} changed the input", args);
    }
    // the report, the log and --best are outputs too
    for flag in ["--report", "--log", "--best"] {
        let o = tetbound(&["improve", "sphere.1", "-o", "out.vtk", flag, "sphere.1.face", "-q"], &dir);
        assert_eq!(o.status.code(), Some(2), "{}: {}", flag, stderr(&o));
    }
    // two outputs naming one file
    let o = tetbound(&["improve", "sphere.1", "-o", "out.vtk", "--report", "out.vtk", "-q"], &dir);
    assert!(stderr(&o).contains("named for two different outputs"), "{}", stderr(&o));
    assert!(!dir.join("out.vtk").exists());
}

#[test]
fn extreme_coordinate_scales_are_measured_and_improved_as_the_unit_mesh() {
    let dir = common::scratch("rel_scales");
    let (unit, _) = scaled_hand(&dir, 1.0);
    let reference = quality::summarize(&quality::mesh_quality(&unit));
    for s in [1e-300, 1e-150, 1e150, 1e200, 1e300] {
        let (m, path) = scaled_hand(&dir, s);
        let q = quality::summarize(&quality::mesh_quality(&m));
        assert_eq!(q.inverted, 0, "scale {:e}", s);
        assert!((q.k_max / reference.k_max - 1.0).abs() < 1e-9, "scale {:e}: K {} vs {}", s, q.k_max, reference.k_max);
        assert!((q.dihedral_min - reference.dihedral_min).abs() < 1e-6, "scale {:e}", s);
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let out = format!("out-{:e}.mesh", s);
        let o = tetbound(&["improve", &name, "-o", &out, "--method", "fast", "-q"], &dir);
        assert_eq!(o.status.code(), Some(0), "scale {:e}: {}", s, stderr(&o));
        // the output is checked independently of the run, at the input's scale
        let got = io::read(&dir.join(&out), None).unwrap().mesh;
        let (k, inverted) = common::independent_k(&unit_scaled(&got, 1.0 / s));
        assert!(k <= 5.0 && inverted == 0, "scale {:e}: K {} with {} inverted", s, k, inverted);
        let largest = |m: &Mesh| m.vertices.iter().flatten().fold(0.0f64, |a, c| a.max(c.abs()));
        let ratio = largest(&got) / largest(&m);
        assert!(ratio > 0.5 && ratio < 2.0, "scale {:e}: output blown up by {}", s, ratio);
    }
}

/// `m` with every coordinate multiplied by `s` (to check a scaled output at unit size).
fn unit_scaled(m: &Mesh, s: f64) -> Mesh {
    let mut m = m.clone();
    for p in &mut m.vertices {
        *p = p.map(|c| c * s);
    }
    m
}

#[test]
fn concurrent_report_appends_keep_every_row_and_one_header() {
    let dir = common::scratch("rel_appends");
    cube(&dir);
    for round in 0..3 {
        let report = dir.join(format!("report{}.csv", round));
        let children: Vec<_> = (0..10)
            .map(|i| {
                Command::new(env!("CARGO_BIN_EXE_tetbound"))
                    .args(["improve", "cube.mesh", "-o", &format!("out{}.vtk", i), "-q", "--report"])
                    .arg(&report)
                    .current_dir(&dir)
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success());
        }
        let text = std::fs::read_to_string(&report).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 11, "round {}: {}", round, text);
        assert_eq!(lines.iter().filter(|l| l.starts_with("mesh,")).count(), 1, "round {}", round);
    }
}

#[test]
fn symbolic_link_and_fifo_outputs_are_written_through() {
    let dir = common::scratch("rel_links");
    cube(&dir);
    std::fs::write(dir.join("target.vtk"), "old").unwrap();
    std::os::unix::fs::symlink("target.vtk", dir.join("link.vtk")).unwrap();
    let o = tetbound(&["convert", "cube.mesh", "link.vtk"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(dir.join("link.vtk")).unwrap().file_type().is_symlink());
    assert!(io::read(&dir.join("target.vtk"), None).is_ok());

    let fifo = dir.join("stream.vtk");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = std::thread::spawn({
        let fifo = fifo.clone();
        move || std::fs::read(fifo).unwrap()
    });
    let o = tetbound(&["convert", "cube.mesh", "stream.vtk"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = reader.join().unwrap();
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");
    assert!(String::from_utf8_lossy(&bytes).contains("UNSTRUCTURED_GRID"));
    assert!(leftovers(&dir).is_empty());
}

#[test]
fn a_signal_during_the_write_leaves_no_temporary_file_and_no_partial_output() {
    let dir = common::scratch("rel_signals");
    let cube = dir.join("cube12.mesh");
    io::write(&cube, &Mesh::unit_cube(12), None, None).unwrap();
    let convert = |out: &Path| vec!["convert".into(), hand().into_os_string(), out.into()];
    let improve =
        |out: &Path| vec!["improve".into(), cube.clone().into_os_string(), "-o".into(), out.into(), "-q".into()];
    type Args<'a> = &'a dyn Fn(&Path) -> Vec<std::ffi::OsString>;
    let commands: [(&str, Args); 2] = [("convert", &convert), ("improve", &improve)];
    for (name, args) in commands {
        let complete = dir.join(format!("{}-complete.vtk", name));
        let t0 = std::time::Instant::now();
        assert!(Command::new(env!("CARGO_BIN_EXE_tetbound")).args(args(&complete)).output().unwrap().status.success());
        let whole = t0.elapsed().as_micros() as u64;
        let expected = std::fs::read(&complete).unwrap();
        for (i, signal) in (0..32).zip(["TERM", "INT"].iter().cycle()) {
            let out = dir.join(format!("{}{}.vtk", name, i));
            let mut child = Command::new(env!("CARGO_BIN_EXE_tetbound")).args(args(&out)).spawn().unwrap();
            // delays spread over the whole run, the write window included
            std::thread::sleep(std::time::Duration::from_micros(whole * i / 32 + 200));
            let _ = Command::new("kill").arg(format!("-{}", signal)).arg(child.id().to_string()).status();
            let status = child.wait().unwrap();
            if out.exists() {
                assert_eq!(std::fs::read(&out).unwrap(), expected, "{} delay {}: a partial output", name, i);
            } else {
                assert!(!status.success(), "{} delay {}: exit 0 without output", name, i);
            }
            assert!(leftovers(&dir).is_empty(), "{} delay {}: {:?}", name, i, leftovers(&dir));
        }
    }
}

#[test]
fn a_thread_count_far_beyond_the_cores_is_capped_and_said() {
    let dir = common::scratch("rel_threads");
    cube(&dir);
    let o = tetbound(&["--threads", "1000", "quality", "cube.mesh"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("--threads 1000"), "{}", stderr(&o));
    let o = tetbound(&["--threads", "1000000", "quality", "cube.mesh"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn outputs_are_validated_before_any_work() {
    let dir = common::scratch("rel_late");
    let input = hand();
    let input = input.to_str().unwrap();
    std::fs::create_dir_all(dir.join("adir.vtk")).unwrap();
    for (out, fragment) in
        [("missing/dir/out.vtk", "does not exist"), ("out.unknown", "--to FORMAT"), ("adir.vtk", "is a directory")]
    {
        let o = tetbound(&["improve", input, "-o", out], &dir);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{}: {}", out, e);
        assert!(e.contains(fragment) && e.contains(out), "{}: {}", out, e);
        assert!(
            !e.contains("iter") && !e.contains("tetbound-tmp") && !e.contains("--format"),
            "{}: work was done first: {}",
            out,
            e
        );
    }
    let o = tetbound(&["improve", input, "-o", "ok.vtk", "--report", "missing/r.csv"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).contains("iter"), "{}", stderr(&o));
    // a TetGen prefix is a valid output name
    let o = tetbound(&["convert", input, "out.1"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("out.1.node").exists() && dir.join("out.1.ele").exists());
}

#[test]
fn flags_out_of_range_are_usage_errors() {
    let dir = common::scratch("rel_flags");
    cube(&dir);
    for bad in
        [&["--screen", "-1"][..], &["--screen", "2"], &["--dist-tolerance", "-1"], &["-K", "1e308"], &["-K", "1"]]
    {
        let mut args = vec!["improve", "cube.mesh", "-o", "out.vtk", "-q"];
        args.extend_from_slice(bad);
        let o = tetbound(&args, &dir);
        assert_eq!(o.status.code(), Some(2), "{:?}: {}", bad, stderr(&o));
        assert!(!dir.join("out.vtk").exists());
    }
}
