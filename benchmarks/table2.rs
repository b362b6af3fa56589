//! The paper's Table 2 (Section 5.5): project the map
//! f(x, y, z) = (x, y + x^2 sin(5 pi x), z + x^2 cos(5 pi x)) of a Kuhn grid of the unit
//! cube onto the K-bounded maps (K = 5), the rest mesh's own tets being the reference.
//!
//! Usage: table2 N METHOD [K [CONSTRAINTS [STEPS]]]   (N cells per side: 6 N^3 tets;
//! METHOD qp | fast; K defaults to 5; CONSTRAINTS single (Section 4.5's one row per tet,
//! the default) or all (the six rows of Algorithm 1 as printed); STEPS controlled (the
//! default, `Settings::step_control`) or full (every QP's full step, as printed))
//! Prints one CSV row (no header): n, vertices, tets, method, status, iterations,
//! total_s, per_iteration_s, ssvd_s, solve_s, setup_s, max_k, dist_to_source, peak_rss_mib.
//! With TABLE2_TRACE set, each iteration's max K, tets over the bound, inverted tets and
//! Dist(Psi^{n+1}, Psi^n) go to stderr. One size per process, so the peak memory is that run's.

use std::time::Instant;
use tetbound::mesh::Point;
use tetbound::projection::fast::{project_fast, FastSettings};
use tetbound::projection::qp::Constraints;
use tetbound::projection::reference::Reference;
use tetbound::projection::{certificate::certify, project, Ending, Problem, Settings};

/// The paper's Table-2 map.
fn f(p: &Point) -> Point {
    let a = 5.0 * std::f64::consts::PI * p[0];
    [p[0], p[1] + p[0] * p[0] * a.sin(), p[2] + p[0] * p[0] * a.cos()]
}

/// Peak resident memory of this process (VmHWM), MiB.
fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: table2 N qp|fast [K [single|all [controlled|full]]]";
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).expect(usage);
    let method = args.get(2).map(String::as_str).unwrap_or("fast");
    let k: f64 = args.get(3).map_or(Some(5.0), |a| a.parse().ok()).expect(usage);
    let constraints = match args.get(4).map(String::as_str) {
        None | Some("single") => Constraints::Single,
        Some("all") => Constraints::All,
        Some(_) => panic!("{usage}"),
    };
    let step_control = match args.get(5).map(String::as_str) {
        None | Some("controlled") => true,
        Some("full") => false,
        Some(_) => panic!("{usage}"),
    };
    let start = Instant::now();
    let mesh = tetbound::Mesh::unit_cube(n);
    let source: Vec<Point> = mesh.vertices.iter().map(f).collect();
    let reference = Reference::rest(&mesh.vertices, &mesh.tets).expect("Kuhn tets are positive");
    let pinned = vec![false; mesh.vertices.len()];
    let problem = Problem { tets: &mesh.tets, reference: &reference, pinned: &pinned, slide: None };
    let settings = Settings { k, constraints, step_control, ..Default::default() };
    let setup = start.elapsed().as_secs_f64();
    let out = match method {
        "qp" => project(&problem, &source, &settings, |_| {}),
        _ => project_fast(&problem, &source, &settings, &FastSettings::default(), |_| {}),
    };
    let total = start.elapsed().as_secs_f64();
    let c = certify(&out.vertices, &mesh.tets, &reference, k);
    if std::env::var_os("TABLE2_TRACE").is_some() {
        for h in &out.history {
            let c = &h.certificate;
            eprintln!(
                "iteration {}: max K {:.4}, {} over, {} inverted, Dist {:.3e}",
                h.n, c.max_k, c.over_bound, c.inverted, h.dist
            );
        }
    }
    let iterations = out.history.len();
    let ssvd: f64 = out.history.iter().map(|h| h.ssvd_seconds).sum();
    let solve: f64 = out.history.iter().map(|h| h.solve_seconds).sum();
    let status = if out.ending == Ending::Certified && c.holds() { "certified" } else { "not_reached" };
    if status != "certified" {
        eprintln!("table2: N = {} {}: {}", n, method, out.ending.reason());
    }
    println!(
        "{},{},{},{},{},{},{:.3},{:.4},{:.3},{:.3},{:.3},{:.6},{:.6},{:.1}",
        n,
        mesh.vertices.len(),
        mesh.tets.len(),
        method,
        status,
        iterations,
        total,
        total / iterations.max(1) as f64,
        ssvd,
        solve,
        setup,
        c.max_k,
        out.dist_to_source,
        peak_rss_mib()
    );
}
