//! A downstream program's view: only the crate root's re-exports, improving a CGAL
//! Mesh_3 mesh with a pinned and with a sliding boundary and reading the typed outcome.

use tetbound::{improve, mesh_quality, read, summarize, BoundaryMode, Ending, ImproveOptions, Method, StopReason};

fn hand() -> tetbound::Mesh {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh");
    read(&path, None).expect("the bundled CGAL hand").mesh
}

#[test]
fn a_pinned_boundary_below_its_floor_is_refused_and_above_it_certified() {
    let mesh = hand();
    let below = ImproveOptions { boundary: BoundaryMode::Pin, method: Some(Method::Fast), ..Default::default() };
    let run = improve(&mesh, &below, &mut ()).unwrap();
    // the hand's all-boundary tets set a floor of K 15.59 with the boundary pinned
    match &run.outcome.ending {
        Ending::NotReached(StopReason::BelowFloor { floor, .. }) => {
            assert!(*floor > 15.0 && *floor < 16.0, "{}", floor)
        }
        other => panic!("expected the floor to refuse K = 5, got {:?}", other),
    }
    let mut above = below.clone();
    above.projection.k = 16.0;
    let run = improve(&mesh, &above, &mut ()).unwrap();
    assert_eq!(run.outcome.ending, Ending::Certified);
    // the phase split names the stages in the order they ran, and no stage is negative
    let names: Vec<&str> = run.phases.0.iter().map(|p| p.0).collect();
    let order = ["topology", "quality", "reference", "setup", "iterations", "bijectivity", "measures", "fidelity"];
    let at: Vec<usize> = order.iter().map(|n| names.iter().position(|m| m == n).expect(n)).collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{:?}", names);
    assert!(run.phases.0.iter().all(|p| p.1 >= 0.0) && run.phases.total() > 0.0);
    let on = tetbound::Mesh::boundary_vertices(&run.topology.boundary, mesh.vertices.len());
    assert!(
        (0..mesh.vertices.len()).filter(|&v| on[v]).all(|v| run.mesh.vertices[v] == mesh.vertices[v]),
        "a pinned vertex moved"
    );
    let after = summarize(&mesh_quality(&run.mesh));
    assert!(after.k_max <= 16.0 && after.inverted == 0);
}

#[test]
fn a_sliding_boundary_is_certified_within_its_deviation() {
    let mesh = hand();
    let options = ImproveOptions { boundary: BoundaryMode::Slide, ..Default::default() };
    assert!(options.validate().is_ok());
    let run = improve(&mesh, &options, &mut ()).unwrap();
    assert!(run.certified(), "{}", run.outcome.ending.reason());
    assert!(run.bijectivity.bijective);
    assert!(run.fidelity.max_deviation <= options.slide.max_deviation);
    assert!(summarize(&mesh_quality(&run.mesh)).k_max <= 5.0);
    // an impossible option is a typed error, before any work
    let bad = ImproveOptions { fewest_flips: true, ..options };
    assert!(matches!(improve(&mesh, &bad, &mut ()), Err(tetbound::Error::Options(_))));
}
