//! The fast method (prefactored alternating projection with Anderson acceleration) and
//! its Algorithm-1 finish, against Algorithm 1 itself on a CGAL Mesh_3 mesh: all three
//! certified (re-checked independently), and the Dist to the input compared.

mod common;

use std::path::Path;
use std::process::Command;
use tetbound::boundary::BoundaryMode;
use tetbound::improve::{improve, ImproveOptions, Method};
use tetbound::io;
use tetbound::mesh::Mesh;
use tetbound::projection::fast::FastSettings;
use tetbound::projection::{Ending, Settings};

fn run(mesh: &Mesh, method: Method, finish: bool) -> (Mesh, f64, usize) {
    let settings = ImproveOptions {
        boundary: BoundaryMode::Free,
        method: Some(method),
        fast: FastSettings { aim: Some(tetbound::projection::fast::DEFAULT_AIM), ..Default::default() },
        finish,
        require_bijective: false,
        projection: Settings { k: 5.0, ..Default::default() },
        ..Default::default()
    };
    let run = improve(mesh, &settings, &mut ()).unwrap();
    assert_eq!(run.outcome.ending, Ending::Certified, "{:?} finish={}: {:?}", method, finish, run.outcome.ending);
    (run.mesh, run.outcome.dist_to_source, run.outcome.history.len())
}

#[test]
fn fast_and_finished_results_are_certified_and_close_to_algorithm_1() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/femur-default.mesh");
    let mesh = io::read(&path, None).unwrap().mesh;
    let (qp, d_qp, _) = run(&mesh, Method::Qp, false);
    let (fast, d_fast, n_fast) = run(&mesh, Method::Fast, false);
    let (finished, d_finished, _) = run(&mesh, Method::Fast, true);
    for m in [&qp, &fast, &finished] {
        let (k, inverted) = common::independent_k(m);
        assert!(k <= 5.0 * (1.0 + 1e-12) && inverted == 0, "K {} inverted {}", k, inverted);
        assert_eq!(m.tets, mesh.tets);
    }
    assert!(n_fast < 3000);
    assert!(d_fast <= 1.5 * d_qp, "fast Dist {} vs Algorithm 1 {}", d_fast, d_qp);
    assert!(d_finished <= 1.02 * d_qp, "finished Dist {} vs Algorithm 1 {}", d_finished, d_qp);
}

#[test]
fn fast_method_gives_the_same_bits_with_one_and_two_threads() {
    let dir = common::scratch("fast_threads");
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh");
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("out{}.mesh", threads));
        let status = Command::new(env!("CARGO_BIN_EXE_tetbound"))
            .args([
                "--threads",
                threads,
                "improve",
                input.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "-K",
                "5",
                "-q",
                "--method",
                "fast",
            ])
            .status()
            .unwrap();
        assert!(status.success());
        outputs.push(std::fs::read(&out).unwrap());
    }
    assert!(outputs[0] == outputs[1], "outputs differ between 1 and 2 threads");
}
