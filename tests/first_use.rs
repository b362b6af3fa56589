//! What a new user meets: the default method, the opening line, honest lines on a failed
//! run, hints that fit what is left over, and help with examples.

use std::process::{Command, Output};

fn tetbound(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tetbound")).args(args).output().unwrap()
}

#[test]
fn the_default_run_is_the_fast_method_and_says_so_first() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("h.vtk");
    let row = dir.path().join("r.csv");
    let r = tetbound(&[
        "improve",
        "tests/data/cgal/femur-default.mesh",
        "-o",
        out.to_str().unwrap(),
        "--report",
        row.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{}", stderr);
    let first = stderr.lines().next().unwrap();
    assert!(
        first.starts_with("tetbound: tests/data/cgal/femur-default.mesh: 1")
            && first.ends_with("tets; improving to K <= 5 (fast method, free boundary)"),
        "{}",
        first
    );
    // Algorithm 1 certifies this mesh in 4-10 QPs; the fast method runs tens of cheap iterations
    let csv = std::fs::read_to_string(&row).unwrap();
    let iterations: usize = csv.lines().nth(1).unwrap().split(',').nth(15).unwrap().parse().unwrap();
    assert!(iterations > 15, "{}", csv);
}

#[test]
fn a_failed_run_says_its_lines_describe_no_result_and_hints_only_what_fits() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("h.vtk");
    let r = tetbound(&["improve", "tests/data/cgal/hand-odt.mesh", "-o", out.to_str().unwrap(), "-K", "1.3"]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(3), "{}", stderr);
    assert!(!out.exists());
    for line in stderr.lines().filter(|l| l.contains("bijective=") || l.contains("Hausdorff") || l.contains(" -> ")) {
        assert!(line.contains("NOT certified, the last map: "), "{}", line);
    }
    assert!(stderr.contains("tetbound: hint: K = 1.3 is close to 1"), "{}", stderr);
    assert!(!stderr.contains("--flip-valence3") && !stderr.contains("--split-boundary-tets"), "{}", stderr);
    assert!(!stderr.contains("NaN"), "{}", stderr);
}

#[test]
fn help_teaches_with_examples_and_each_command_lists_its_own_exit_codes() {
    for cmd in ["quality", "improve", "convert"] {
        let help = String::from_utf8(tetbound(&[cmd, "--help"]).stdout).unwrap();
        assert!(help.contains(&format!("Examples:\n  tetbound {} ", cmd)), "{}", help);
        assert_eq!(help.contains("\n  3  "), cmd == "improve", "{}: {}", cmd, help);
    }
}

#[test]
fn quality_takes_from_like_the_other_commands() {
    let r = tetbound(&["quality", "--from", "medit", "tests/data/cgal/femur-default.mesh"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stdout).contains("femur-default.mesh"));
}

/// The figures live in benchmarks/results, written by scripts; benchmarks/README.md's index
/// of them (date, revision, command) is generated, and must not lag behind the files.
#[test]
fn the_benchmarks_index_matches_the_results_files() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benchmarks/index.py");
    let o = Command::new("python3").args(["-B", script, "--check"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
