//! The engine in the paper's deformation setting (Sections 5.1, 5.5, Table 2): project
//! the map f(x,y,z) = (x, y + x^2 sin(5 pi x), z + x^2 cos(5 pi x)) of a unit-cube tet
//! mesh with K = 5, the rest mesh's own tets being the reference. Also the six-row
//! variant of Algorithm 1.

mod common;

use std::process::Command;
use tetbound::io;
use tetbound::linalg::bounded::closest_bounded;
use tetbound::linalg::ssvd::ssvd;
use tetbound::measure::quality::edge_matrix;
use tetbound::mesh::Point;
use tetbound::projection::qp::Constraints;
use tetbound::projection::reference::Reference;
use tetbound::projection::{project, Ending, Problem, Settings};

const BOX_OFF: &str = "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n\
3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";

/// The paper's Table-2 map.
fn f(p: &Point) -> Point {
    let (x, y, z) = (p[0], p[1], p[2]);
    let a = 5.0 * std::f64::consts::PI * x;
    [x, y + x * x * a.sin(), z + x * x * a.cos()]
}

/// Max over tets of K(P_j(w) R_j^-1), by the signed SVD, and the inverted count.
fn distortion(w: &[Point], rest: &[Point], tets: &[[u32; 4]]) -> (f64, usize) {
    let mut worst: f64 = 1.0;
    let mut inverted = 0;
    for t in tets {
        let p = edge_matrix(&t.map(|v| w[v as usize]));
        let r = edge_matrix(&t.map(|v| rest[v as usize]));
        let b = p * r.try_inverse().unwrap();
        let s = ssvd(&b).sigma;
        inverted += (b.determinant() <= 0.0) as usize;
        worst = worst.max(if s[2] > 0.0 { s[0] / s[2] } else { f64::INFINITY });
    }
    (worst, inverted)
}

/// sqrt( sum_j |t_j| ||A_j - Pr(A_j)||^2 / sum_j |t_j| ): the volume-weighted distance of
/// the source differentials A_j to their closest K-bounded matrices (Theorem 1).
fn per_tet_lower_bound(w: &[Point], rest: &[Point], tets: &[[u32; 4]], k: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for t in tets {
        let r = edge_matrix(&t.map(|v| rest[v as usize]));
        let a = edge_matrix(&t.map(|v| w[v as usize])) * r.try_inverse().unwrap();
        let vol = r.determinant() / 6.0;
        num += vol * (a - closest_bounded(&a, k)).norm_squared();
        den += vol;
    }
    (num / den).sqrt()
}

fn cube_mesh(test: &str, volume: &str) -> tetbound::Mesh {
    let dir = common::scratch(test);
    let off = dir.join("box.off");
    std::fs::write(&off, BOX_OFF).unwrap();
    assert!(Command::new("tetgen").arg(format!("-Qpq1.2a{}", volume)).arg(&off).status().unwrap().success());
    io::read(&dir.join("box.1"), None).unwrap().mesh
}

fn run(constraints: Constraints, n: usize) {
    let mesh = tetbound::Mesh::unit_cube(n);
    let rest = mesh.vertices.clone();
    let source: Vec<Point> = rest.iter().map(f).collect();
    let (k_source, _) = distortion(&source, &rest, &mesh.tets);
    assert!(k_source > 20.0, "the source map should be badly distorted (K {})", k_source);
    let reference = Reference::rest(&rest, &mesh.tets).expect("rest tets are positive");
    let pinned = vec![false; rest.len()];
    let problem = Problem { tets: &mesh.tets, reference: &reference, pinned: &pinned, slide: None };
    let settings = Settings { k: 5.0, constraints, ..Default::default() };
    let out = project(&problem, &source, &settings, |_| {});
    assert_eq!(out.ending, Ending::Certified, "{:?}", out.ending);
    let (k, inverted) = distortion(&out.vertices, &rest, &mesh.tets);
    assert_eq!(inverted, 0);
    assert!(k <= 5.0 * (1.0 + 1e-12), "independent K {}", k);
    // Theorem 1 bounds Dist from below: no map is closer to the source than the
    // per-tet closest K-bounded matrices; the projection should come within a small factor
    let lower = per_tet_lower_bound(&source, &rest, &mesh.tets, 5.0);
    assert!(out.dist_to_source >= lower * (1.0 - 1e-9), "Dist {} below the lower bound {}", out.dist_to_source, lower);
    assert!(out.dist_to_source < 3.0 * lower, "Dist {} far above the lower bound {}", out.dist_to_source, lower);
    assert!(out.history.len() <= 10, "{} iterations (the paper: 6)", out.history.len());
}

#[test]
fn table2_map_on_a_unit_cube_projects_to_k5_single_constraint() {
    run(Constraints::Single, 4);
}

#[test]
fn table2_map_on_a_unit_cube_projects_to_k5_all_six_constraints() {
    run(Constraints::All, 4);
}

/// The Table-2 map at 8K tets (N = 11), the paper's 8K row (6 QPs there): with every QP's
/// full step, Algorithm 1 took 18 QPs here, its max K jumping between 33 and 2434 on the way
/// (benchmarks/results/table2_qp.md); with the step control (the default) it takes 7.
#[test]
fn table2_map_at_8k_tets_takes_few_qps_with_step_control() {
    run(Constraints::Single, 11);
}

#[test]
fn an_already_bounded_map_is_certified_without_moving() {
    if !common::have_meshing_tools("an_already_bounded_map_is_certified_without_moving") {
        return;
    }
    let mesh = cube_mesh("rest_identity", "0.01");
    let reference = Reference::rest(&mesh.vertices, &mesh.tets).unwrap();
    let pinned = vec![false; mesh.vertices.len()];
    let problem = Problem { tets: &mesh.tets, reference: &reference, pinned: &pinned, slide: None };
    let out = project(&problem, &mesh.vertices, &Settings::default(), |_| {});
    assert_eq!(out.ending, Ending::Certified);
    assert!(out.dist_to_source < 1e-6, "Dist {}", out.dist_to_source);
}

#[test]
fn unit_cube_grid_is_positive_and_fills_the_cube() {
    for n in [1, 2, 5] {
        let mesh = tetbound::Mesh::unit_cube(n);
        assert_eq!(mesh.vertices.len(), (n + 1).pow(3));
        assert_eq!(mesh.tets.len(), 6 * n.pow(3));
        let vols: Vec<f64> =
            (0..mesh.tets.len()).map(|t| tetbound::measure::quality::signed_volume(&mesh.tet_points(t))).collect();
        assert!(vols.iter().all(|&v| v > 0.0), "a negative Kuhn tet");
        assert!((vols.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let topo = mesh.topology();
        assert_eq!(topo.non_manifold_faces, 0);
        assert_eq!(topo.boundary.len(), 12 * n * n);
    }
}

/// The fast method on the Table-2 map over the Kuhn grid of n^3 cubes, on a pool of
/// `threads` threads (None: the default pool), with the rest mesh; checks the outcome is
/// certified and, independently, that K <= 5 with no tet inverted.
fn fast_on_the_table2_map(n: usize, threads: Option<usize>) -> tetbound::projection::Outcome {
    use tetbound::projection::fast::{project_fast, FastSettings};
    let mesh = tetbound::Mesh::unit_cube(n);
    let rest = mesh.vertices.clone();
    let source: Vec<Point> = rest.iter().map(f).collect();
    let reference = Reference::rest(&rest, &mesh.tets).expect("rest tets are positive");
    let pinned = vec![false; rest.len()];
    let problem = Problem { tets: &mesh.tets, reference: &reference, pinned: &pinned, slide: None };
    let settings = Settings { k: 5.0, ..Default::default() };
    let project = || project_fast(&problem, &source, &settings, &FastSettings::default(), |_| {});
    let out = match threads {
        Some(t) => rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap().install(project),
        None => project(),
    };
    assert_eq!(out.ending, Ending::Certified, "{:?}", out.ending);
    let (k, inverted) = distortion(&out.vertices, &rest, &mesh.tets);
    assert_eq!(inverted, 0);
    assert!(k <= 5.0 * (1.0 + 1e-12), "independent K {}", k);
    out
}

/// The fast method on the Table-2 map at 20K tets: its last tets over the bound are
/// finished by Algorithm 1 on several clusters at once (two at this size), so the
/// result must not depend on which thread ran which cluster.
#[test]
fn fast_method_on_the_table2_map_is_certified_and_the_same_with_one_and_two_threads() {
    let (one, two) = (fast_on_the_table2_map(15, Some(1)), fast_on_the_table2_map(15, Some(2)));
    let bits = |w: &[Point]| w.iter().flat_map(|p| p.map(f64::to_bits)).collect::<Vec<u64>>();
    assert!(bits(&one.vertices) == bits(&two.vertices), "1 and 2 threads gave different vertices");
    assert_eq!(one.history.len(), two.history.len());
}

/// The fast method on the Table-2 map at 83K tets: at its first local finish (iteration
/// 50) one cluster of the neighbourhood is still folded and resists one ring; tried again
/// at once with a second ring (the other clusters' new positions kept), it is certified,
/// and so is the map. Before that retry the run waited for three more finishes, to
/// iteration 200. K and inversion are checked independently.
#[test]
fn fast_method_on_the_table2_map_at_83k_tets_certifies_at_its_first_local_finish() {
    let out = fast_on_the_table2_map(24, None);
    assert!(out.history.len() < 50, "{} iterations: the first local finish did not certify", out.history.len());
}
