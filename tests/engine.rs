//! The projection engine on real meshes: free boundary to K = 5, pinned boundary above
//! its floor, quadratic convergence, and quick,
//! honest failure on infeasible requests. Every certificate here is re-checked with
//! an independent computation (the signed SVD of P R^-1), not the engine's own.
#![allow(clippy::needless_range_loop)] // loops over vertex and tet numbers

mod common;

use std::path::Path;
use std::process::Command;
use tetbound::boundary::BoundaryMode;
use tetbound::improve::{improve, ImproveOptions, Method, Observer};
use tetbound::io;
use tetbound::measure::quality::dihedral_angles;
use tetbound::mesh::Mesh;
use tetbound::projection::{Ending, Frozen, Settings, StopReason};

/// Extreme dihedral angles of K <= 5 tets (see tests/quality_closed_forms.rs).
const K5_DIHEDRAL_MIN: f64 = 16.098933951056782;
const K5_DIHEDRAL_MAX: f64 = 148.4136619034721;

fn settings(k: f64, boundary: BoundaryMode) -> ImproveOptions {
    ImproveOptions {
        boundary,
        method: Some(Method::Qp),
        require_bijective: false,
        projection: Settings { k, ..Default::default() },
        ..Default::default()
    }
}

/// Counts the QPs of a run.
struct Count(usize);

impl Observer for Count {
    fn iteration(&mut self, _: &tetbound::projection::Iteration) {
        self.0 += 1;
    }
}

/// Asserts a certified output really is: K <= bound, no inversion, same connectivity.
fn assert_certified(input: &Mesh, output: &Mesh, bound: f64) {
    assert_eq!(input.tets, output.tets, "connectivity changed");
    assert_eq!(input.regions, output.regions);
    assert_eq!(input.faces, output.faces);
    let (k, inverted) = common::independent_k(output);
    assert_eq!(inverted, 0);
    assert!(k <= bound * (1.0 + 1e-12), "independent max K {} > {}", k, bound);
}

#[test]
fn free_boundary_tetgen_hand_reaches_k5_with_quadratic_convergence() {
    if !common::have_meshing_tools("free_boundary_tetgen_hand_reaches_k5_with_quadratic_convergence") {
        return;
    }
    let prefix = common::tetgen_mesh("hand", "pq1.2Y", "engine_hand_free");
    let mesh = io::read(&prefix, None).unwrap().mesh;
    assert!(common::independent_k(&mesh).0 > 100.0, "the input should be poor");
    // a tight Dist tolerance, so the last iterations show the rate of convergence
    let mut s = settings(5.0, BoundaryMode::Free);
    s.projection.dist_tolerance = 1e-6;
    let run = improve(&mesh, &s, &mut ()).unwrap();
    assert_eq!(run.outcome.ending, Ending::Certified);
    assert_certified(&mesh, &run.mesh, 5.0);
    for t in 0..run.mesh.tets.len() {
        for d in dihedral_angles(&run.mesh.tet_points(t)) {
            assert!((K5_DIHEDRAL_MIN - 1e-9..=K5_DIHEDRAL_MAX + 1e-9).contains(&d), "dihedral {}", d);
        }
    }
    let h: Vec<f64> = run.outcome.history.iter().map(|it| it.dist).collect();
    assert!(h.len() <= 12, "{} iterations", h.len());
    // the order of convergence as the paper plots it (Section 5.5): the slope of
    // log Dist(Psi^{n+1}, Psi^n) against log Dist(Psi^n, Psi^{n-1}), 2 for quadratic, here
    // fitted by least squares over the last three pairs, which are Algorithm 1's own full
    // steps (the step control leaves them alone)
    let n = h.len();
    assert!(run.outcome.history[n - 4..].iter().all(|it| it.step == 1.0));
    let pairs: Vec<(f64, f64)> = (n - 3..n).map(|i| (h[i - 1].ln(), h[i].ln())).collect();
    let (mx, my) = (pairs.iter().map(|p| p.0).sum::<f64>() / 3.0, pairs.iter().map(|p| p.1).sum::<f64>() / 3.0);
    let order = pairs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pairs.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!(order > 1.6, "order of convergence {} from Dist {:?}", order, h);
    // the surface moved (the paper's free boundary) and the report says by how much
    assert!(run.boundary_displacement > 0.0 && run.boundary_displacement < 0.5);
}

#[test]
fn pinned_boundary_cgal_hand_reaches_a_bound_just_above_its_floor() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh");
    let mesh = io::read(&path, None).unwrap().mesh;
    let topo = mesh.topology();
    let run = improve(&mesh, &settings(16.0, BoundaryMode::Pin), &mut ()).unwrap();
    assert!(run.floor.k > 15.0 && run.floor.k < 16.0, "floor {}", run.floor.k);
    assert_eq!(run.outcome.ending, Ending::Certified, "{:?}", run.outcome.ending);
    assert_certified(&mesh, &run.mesh, 16.0);
    let on = Mesh::boundary_vertices(&topo.boundary, mesh.vertices.len());
    for v in 0..mesh.vertices.len() {
        if on[v] {
            assert_eq!(
                mesh.vertices[v].map(f64::to_bits),
                run.mesh.vertices[v].map(f64::to_bits),
                "boundary vertex {} moved",
                v
            );
        }
    }
}

/// A unit cube as an OFF surface (12 outward triangles), for TetGen.
const BOX_OFF: &str = "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n\
3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";

#[test]
fn pinned_boundary_tetgen_box_reaches_k10_and_refuses_k5_up_front() {
    if !common::have_meshing_tools("pinned_boundary_tetgen_box_reaches_k10_and_refuses_k5_up_front") {
        return;
    }
    let dir = common::scratch("engine_box");
    let off = dir.join("box.off");
    std::fs::write(&off, BOX_OFF).unwrap();
    let ok = Command::new("tetgen").arg("-Qpq1.2a0.0005").arg(&off).status().expect("tetgen");
    assert!(ok.success());
    let mesh = io::read(&dir.join("box.1"), None).unwrap().mesh;
    let run = improve(&mesh, &settings(10.0, BoundaryMode::Pin), &mut ()).unwrap();
    assert_eq!(run.outcome.ending, Ending::Certified, "{:?}", run.outcome.ending);
    assert_certified(&mesh, &run.mesh, 10.0);
    // below the floor, connectivity kept: refused before any QP, naming the frozen tets
    // and their worst K
    let mut qps = Count(0);
    let keep = ImproveOptions { keep_connectivity: true, ..settings(5.0, BoundaryMode::Pin) };
    let refused = improve(&mesh, &keep, &mut qps).unwrap();
    match &refused.outcome.ending {
        Ending::NotReached(why @ StopReason::BelowFloor { k, floor, tets, frozen: Frozen::Pinned }) => {
            assert!(*k == 5.0 && *floor > 5.0 && *tets > 0, "{:?}", why);
            assert!(why.to_string().contains("floor") && why.to_string().contains("tets"), "{}", why);
        }
        other => panic!("expected a refusal, got {:?}", other),
    }
    assert_eq!(qps.0, 0);
    assert!(refused.outcome.history.is_empty());
    assert_eq!(refused.mesh.vertices, mesh.vertices);
}

/// Runs the binary; returns (exit code, stderr).
fn tetbound(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tetbound")).args(args).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn infeasible_requests_fail_quickly_with_exit_3_and_no_output() {
    let dir = common::scratch("engine_infeasible");
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh");
    let out = dir.join("out.mesh");
    let log = dir.join("log.csv");
    let (code, err) = tetbound(&[
        "improve",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-K",
        "1.2",
        "-q",
        "--log",
        log.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(3), "{}", err);
    assert!(err.contains("not certified"), "{}", err);
    assert!(!out.exists(), "an uncertified mesh was written");
    let iterations = std::fs::read_to_string(&log).unwrap().lines().count() - 1;
    assert!(iterations <= 12, "gave up only after {} QPs", iterations);
    // pinned with a floor above the bound: refused before any QP
    let (code, err) = tetbound(&[
        "improve",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-K",
        "5",
        "--pin-boundary",
        "--keep-connectivity",
    ]);
    assert_eq!(code, Some(3));
    assert!(err.contains("below the floor") && !err.contains("iter"), "{}", err);
    assert!(!out.exists());
    // --best writes the best iterate, still with exit code 3
    let best = dir.join("best.vtk");
    let (code, _) = tetbound(&[
        "improve",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-K",
        "1.2",
        "-q",
        "--best",
        best.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(3));
    assert!(best.exists() && !out.exists());
}

#[test]
fn screening_rows_changes_the_result_only_within_solver_tolerance() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/femur-default.mesh");
    let mesh = io::read(&path, None).unwrap().mesh;
    let mut results = Vec::new();
    for screen in [0.0, 0.5] {
        let mut s = settings(5.0, BoundaryMode::Free);
        s.projection.screen = screen;
        let run = improve(&mesh, &s, &mut ()).unwrap();
        assert_eq!(run.outcome.ending, Ending::Certified);
        assert_certified(&mesh, &run.mesh, 5.0);
        let rows: Vec<usize> = run.outcome.history.iter().map(|it| it.qp_rows).collect();
        results.push((run.outcome.dist_to_source, rows));
    }
    let (d_all, rows_all) = &results[0];
    let (d_screened, rows_screened) = &results[1];
    assert!((d_all - d_screened).abs() <= 1e-6 * d_all, "Dist {} vs {}", d_all, d_screened);
    assert!(rows_screened[0] < rows_all[0] / 2, "screening kept {:?} of {:?} rows", rows_screened, rows_all);
}

/// A tet split 1-4 by an interior point, its bottom face a needle: with the boundary pinned
/// no tet has four pinned vertices, but every tet on the needle is at least as distorted as
/// it. Below the needle's K the run is refused up front, naming the triangle and its K (the
/// floor checked against K of that triangle by its own Gram matrix here); just above it, the
/// face floor lets the run start.
#[test]
fn pinned_triangles_over_the_bound_refuse_it_up_front() {
    let outer = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.05, 0.0], [0.5, 0.3, 1.0]];
    let centre = [0.5, 0.1, 0.25];
    let mut mesh = Mesh {
        vertices: outer.iter().copied().chain([centre]).collect(),
        vertex_refs: vec![0; 5],
        ..Default::default()
    };
    for skip in 0..4u32 {
        let mut t: Vec<u32> = (0..4).filter(|&v| v != skip).collect();
        t.insert(skip as usize, 4);
        let p: Vec<[f64; 3]> = t.iter().map(|&v| mesh.vertices[v as usize]).collect();
        let d = |a: &[f64; 3], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let (u, v, w) = (d(&p[1], &p[0]), d(&p[2], &p[0]), d(&p[3], &p[0]));
        let det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]);
        if det < 0.0 {
            t.swap(0, 1);
        }
        mesh.tets.push([t[0], t[1], t[2], t[3]]);
        mesh.regions.push(1);
    }
    // K of the needle (0, 1, 2): the 3x2 map onto it from the equilateral triangle, by its
    // Gram matrix's eigenvalues
    let s3 = 3f64.sqrt();
    let (e1, e2) = ([1.0, 0.0, 0.0], [0.5, 0.05, 0.0]);
    let c2: Vec<f64> = (0..3).map(|k| -e1[k] / s3 + 2.0 * e2[k] / s3).collect();
    let (g11, g22) = (1.0, c2.iter().map(|x| x * x).sum::<f64>());
    let g12 = c2[0];
    let disc = ((g11 - g22) * (g11 - g22) + 4.0 * g12 * g12).sqrt();
    let needle = ((g11 + g22 + disc) / (g11 + g22 - disc)).sqrt();
    assert!(needle > 10.0, "{}", needle);
    let keep = |k: f64| ImproveOptions { keep_connectivity: true, ..settings(k, BoundaryMode::Pin) };
    let refused = improve(&mesh, &keep(5.0), &mut ()).unwrap();
    match &refused.outcome.ending {
        Ending::NotReached(why @ StopReason::BelowFaceFloor { k, floor, faces, frozen: Frozen::Pinned, .. }) => {
            assert!(*k == 5.0 && *faces >= 1, "{:?}", why);
            assert!((floor - needle).abs() < 1e-9 * needle, "floor {} against the needle's K {}", floor, needle);
            assert!(why.to_string().contains("triangle") && why.to_string().contains("faces"), "{}", why);
        }
        other => panic!("expected the face floor to refuse K = 5, got {:?}", other),
    }
    assert!(refused.outcome.history.is_empty());
    let above = improve(&mesh, &keep(needle * 1.01), &mut ()).unwrap();
    assert!(
        !matches!(above.outcome.ending, Ending::NotReached(StopReason::BelowFaceFloor { .. })),
        "{:?}",
        above.outcome.ending
    );
    assert!(!above.outcome.history.is_empty());
}

/// When the first try and the second (interior vertices in the all-boundary tets, 3-2
/// flips) both fail, the result is the first, and its reason gives both: the unit cube's
/// six tets, pinned, at K = 1.2. The first is refused by its tets (all four vertices
/// pinned); the second splits them and is refused by the cube's own face triangles
/// (right isosceles, K well above 1.2), which no interior vertex can change.
#[test]
fn when_both_tries_fail_the_reason_names_both() {
    let mesh = Mesh::unit_cube(1);
    let run = improve(&mesh, &settings(1.2, BoundaryMode::Pin), &mut ()).unwrap();
    assert!(matches!(run.outcome.ending, Ending::NotReached(StopReason::BelowFloor { .. })), "{:?}", run.outcome);
    assert!(
        matches!(run.second_try, Some(Ending::NotReached(StopReason::BelowFaceFloor { .. }))),
        "{:?}",
        run.second_try
    );
    assert_eq!(run.mesh.tets, mesh.tets, "the first try is the result");
    // the time is both tries', so at least the sum of both tries' stages
    assert_eq!(run.phases.to_string().matches("reconnect").count(), 2, "{}", run.phases);
    assert!(run.seconds >= run.phases.total(), "{} s for stages {}", run.seconds, run.phases);
    let reason = run.reason();
    let (first, second) = reason.split_once("the second try").expect(&reason);
    assert!(first.contains("tets") && second.contains("triangle"), "{}", reason);
}
