//! The sliding boundary on real meshes: whenever it reports success, every tet is
//! certified (checked with an independent K), no tet is inverted, and every boundary
//! vertex lies within the deviation bound of the input surface (checked by brute force
//! over every input boundary triangle, not with the R-tree the code uses). On a CAD part
//! (fandisk, meshed by TetGen with -Y so its surface is the input's), flat faces stay flat
//! and sharp edges stay on their lines, checked from the input geometry alone.
#![allow(clippy::needless_range_loop)] // loops over vertex and tet numbers

mod common;

use std::process::Command;
use tetbound::boundary::slide::SlideSettings;
use tetbound::boundary::BoundaryMode;
use tetbound::improve::{improve, Event, ImproveOptions, Method, Observer};
use tetbound::io;
use tetbound::mesh::{Mesh, Point};
use tetbound::projection::fast::FastSettings;
use tetbound::projection::{Ending, Settings};

fn sub(a: &Point, b: &Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: &Point, b: &Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &Point, b: &Point) -> Point {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: &Point) -> f64 {
    dot(a, a).sqrt()
}

/// Distance from p to segment [a, b].
fn segment_distance(p: &Point, a: &Point, b: &Point) -> f64 {
    let ab = sub(b, a);
    let t = (dot(&sub(p, a), &ab) / dot(&ab, &ab)).clamp(0.0, 1.0);
    norm(&sub(p, &[a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]]))
}

/// Distance from p to triangle (a, b, c): the distance to the plane when the foot lies
/// inside (all three edge functions agree in sign with the normal), else the nearest edge.
fn triangle_distance(p: &Point, a: &Point, b: &Point, c: &Point) -> f64 {
    let n = cross(&sub(b, a), &sub(c, a));
    let len = norm(&n);
    let edges = segment_distance(p, a, b).min(segment_distance(p, b, c)).min(segment_distance(p, c, a));
    if !(len > 0.0) {
        return edges;
    }
    let inside = [(a, b), (b, c), (c, a)].iter().all(|(u, v)| dot(&cross(&sub(v, u), &sub(p, u)), &n) >= 0.0);
    if inside {
        (dot(&sub(p, a), &n) / len).abs()
    } else {
        edges
    }
}

/// The largest distance of an output boundary vertex to the input boundary, by brute force.
fn max_deviation(input: &Mesh, output: &Mesh, boundary: &[[u32; 3]]) -> f64 {
    let on = Mesh::boundary_vertices(boundary, input.vertices.len());
    let tri: Vec<[Point; 3]> = boundary.iter().map(|f| f.map(|v| input.vertices[v as usize])).collect();
    // vertices past the input's were added inside (splits)
    (0..output.vertices.len())
        .filter(|&v| on.get(v).copied().unwrap_or(false))
        .map(|v| {
            tri.iter()
                .map(|t| triangle_distance(&output.vertices[v], &t[0], &t[1], &t[2]))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

fn settings(deviation: f64) -> ImproveOptions {
    ImproveOptions {
        boundary: BoundaryMode::Slide,
        slide: SlideSettings { max_deviation: deviation, ..Default::default() },
        method: Some(Method::Fast),
        fast: FastSettings { aim: Some(tetbound::projection::fast::DEFAULT_AIM), ..Default::default() },
        require_bijective: false,
        projection: Settings { k: 5.0, ..Default::default() },
        ..Default::default()
    }
}

/// Improves with a sliding boundary and checks everything a success promises.
fn slide_and_check(path: &std::path::Path, deviation: f64) -> (Mesh, Mesh, Vec<[u32; 3]>) {
    let mesh = io::read(path, None).unwrap().mesh;
    let topo = mesh.topology();
    let run = improve(&mesh, &settings(deviation), &mut ()).unwrap();
    assert_eq!(run.outcome.ending, Ending::Certified, "{}: {:?}", path.display(), run.outcome.ending);
    assert_eq!(run.mesh.tets, mesh.tets, "connectivity changed");
    let (k, inverted) = common::independent_k(&run.mesh);
    assert_eq!(inverted, 0, "{}", path.display());
    assert!(k <= 5.0 * (1.0 + 1e-12), "{}: independent max K {}", path.display(), k);
    let bound = deviation * mesh.bbox_diagonal();
    let worst = max_deviation(&mesh, &run.mesh, &topo.boundary);
    assert!(
        worst <= bound,
        "{}: a boundary vertex ended {:.3e} from the input surface (bound {:.3e})",
        path.display(),
        worst,
        bound
    );
    // the reported fidelity agrees with the brute force
    let reported = run.fidelity.max_deviation * mesh.bbox_diagonal();
    assert!((reported - worst).abs() <= 1e-9 * mesh.bbox_diagonal(), "reported {} brute force {}", reported, worst);
    (mesh, run.mesh, topo.boundary)
}

#[test]
fn cgal_meshes_slide_to_k5_within_half_a_percent() {
    for path in common::cgal_fixtures() {
        slide_and_check(&path, 0.005);
    }
}

#[test]
fn tighter_band_keeps_the_surface_closer() {
    // the CGAL hand at 0.2% of the diagonal: still certified, and the brute-force
    // deviation respects the tighter bound (checked inside)
    let hand = common::cgal_fixtures().into_iter().find(|p| p.to_string_lossy().contains("hand")).unwrap();
    slide_and_check(&hand, 0.002);
}

/// Unit normal of an input boundary face.
fn face_normal(m: &Mesh, f: &[u32; 3]) -> Point {
    let [a, b, c] = f.map(|v| m.vertices[v as usize]);
    let n = cross(&sub(&b, &a), &sub(&c, &a));
    let l = norm(&n);
    n.map(|x| x / l)
}

#[test]
fn fandisk_keeps_flat_faces_flat_and_edges_on_their_lines() {
    if !common::have_meshing_tools("fandisk_keeps_flat_faces_flat_and_edges_on_their_lines") {
        return;
    }
    let prefix = common::tetgen_mesh("fandisk", "pq2Y", "slide_fandisk");
    let (input, output, boundary) = slide_and_check(&prefix, 0.005);
    let diag = input.bbox_diagonal();
    let n = input.vertices.len();
    // per vertex its incident boundary faces; per edge its two faces
    let mut faces_at: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut edge_faces: std::collections::HashMap<(u32, u32), Vec<usize>> = Default::default();
    for (i, f) in boundary.iter().enumerate() {
        for k in 0..3 {
            faces_at[f[k] as usize].push(i);
            let (a, b) = (f[k], f[(k + 1) % 3]);
            edge_faces.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    let normals: Vec<Point> = boundary.iter().map(|f| face_normal(&input, f)).collect();
    // flat: a vertex whose incident faces share one plane stays on it
    let mut flat = 0;
    for v in 0..n {
        let fs = &faces_at[v];
        if fs.is_empty() || !fs.iter().all(|&f| dot(&normals[f], &normals[fs[0]]) > 1.0 - 1e-12) {
            continue;
        }
        flat += 1;
        let off = dot(&sub(&output.vertices[v], &input.vertices[v]), &normals[fs[0]]).abs();
        assert!(off <= 1e-9 * diag, "vertex {} left its flat face by {:.3e} of the diagonal", v, off / diag);
    }
    assert!(flat > 100, "fandisk should have many vertices inside flat faces, found {}", flat);
    // sharp edges: faces meeting at more than 75 degrees (the default feature angle)
    let cos = 75f64.to_radians().cos();
    let sharp: Vec<(u32, u32)> = edge_faces
        .iter()
        .filter(|(_, fs)| fs.len() == 2 && dot(&normals[fs[0]], &normals[fs[1]]) < cos)
        .map(|(e, _)| *e)
        .collect();
    let mut degree = vec![0usize; n];
    for &(a, b) in &sharp {
        degree[a as usize] += 1;
        degree[b as usize] += 1;
    }
    let (mut on_lines, mut corners) = (0, 0);
    for v in 0..n {
        match degree[v] {
            0 => {}
            2 => {
                on_lines += 1;
                let p = &output.vertices[v];
                let d = sharp
                    .iter()
                    .map(|&(a, b)| segment_distance(p, &input.vertices[a as usize], &input.vertices[b as usize]))
                    .fold(f64::INFINITY, f64::min);
                assert!(d <= 1e-9 * diag, "vertex {} left its feature line by {:.3e} of the diagonal", v, d / diag);
            }
            _ => {
                corners += 1;
                assert_eq!(output.vertices[v], input.vertices[v], "corner {} moved", v);
            }
        }
    }
    assert!(on_lines > 100 && corners >= 8, "fandisk: {} line vertices, {} corners", on_lines, corners);
}

#[test]
fn cli_slide_writes_its_fidelity_and_bijectivity() {
    let dir = common::scratch("slide_cli");
    let hand = common::cgal_fixtures().into_iter().find(|p| p.to_string_lossy().contains("hand")).unwrap();
    let out = dir.join("hand.vtk");
    let report = dir.join("table1.csv");
    let run = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args([
            "improve",
            hand.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--boundary",
            "slide",
            "--max-deviation",
            "0.005",
            "--report",
            report.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{}", stderr);
    assert!(
        stderr.contains("have all four vertices on the boundary") && stderr.contains("bijective=true"),
        "{}",
        stderr
    );
    let mut rd = csv::Reader::from_path(&report).unwrap();
    let header = rd.headers().unwrap().clone();
    let row = rd.records().next().unwrap().unwrap();
    let col = |name: &str| {
        row.get(header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {}", name)))
            .unwrap()
            .to_string()
    };
    assert_eq!(col("boundary"), "slide");
    assert_eq!(col("status"), "certified");
    assert_eq!(col("bijective"), "true");
    assert_eq!(col("deviation_bound").parse::<f64>().unwrap(), 0.005);
    let dev: f64 = col("max_deviation").parse().unwrap();
    let haus: f64 = col("hausdorff").parse().unwrap();
    assert!(dev > 0.0 && dev <= 0.005, "max_deviation {}", dev);
    assert!(haus >= dev - 1e-12, "the Hausdorff distance {} cannot be below the vertex deviation {}", haus, dev);
}

#[test]
fn splitting_boundary_tets_lowers_the_pinned_floor_on_the_cgal_hand() {
    // measured: pinned, the CGAL hand's all-boundary tets set a floor of 15.59; with their
    // interior edges split it reaches K = 12 with the boundary bit for bit in place
    let hand = common::cgal_fixtures().into_iter().find(|p| p.to_string_lossy().contains("hand")).unwrap();
    let mesh = io::read(&hand, None).unwrap().mesh;
    let topo = mesh.topology();
    let mut s = settings(0.005);
    s.boundary = BoundaryMode::Pin;
    s.projection.k = 12.0;
    s.fast.max_iterations = 1500;
    s.keep_connectivity = true; // this test makes the split itself
    let plain = improve(&mesh, &s, &mut ()).unwrap();
    assert!(plain.floor.k > 12.0 && plain.outcome.history.is_empty(), "floor {}", plain.floor.k);
    let (split, summary) = tetbound::remesh::split::split_boundary_tets(&mesh, &topo);
    assert_eq!(summary.remaining, 0, "{:?}", summary);
    let split_topo = split.topology();
    let key = |f: &[u32; 3]| {
        let mut k = *f;
        k.sort_unstable();
        k
    };
    let surface = |b: &[[u32; 3]]| b.iter().map(key).collect::<std::collections::BTreeSet<_>>();
    assert_eq!(surface(&topo.boundary), surface(&split_topo.boundary), "the boundary triangulation changed");
    let run = improve(&split, &s, &mut ()).unwrap();
    assert_eq!(run.outcome.ending, Ending::Certified, "{:?}", run.outcome.ending);
    let (k, inverted) = common::independent_k(&run.mesh);
    assert!(k <= 12.0 * (1.0 + 1e-12) && inverted == 0, "K {} inverted {}", k, inverted);
    let on = Mesh::boundary_vertices(&topo.boundary, mesh.vertices.len());
    for v in (0..mesh.vertices.len()).filter(|&v| on[v]) {
        assert_eq!(run.mesh.vertices[v], mesh.vertices[v], "boundary vertex {} moved", v);
    }
}

#[test]
fn slide_output_is_bit_identical_with_one_and_two_threads() {
    let dir = common::scratch("slide_threads");
    let hand = common::cgal_fixtures().into_iter().find(|p| p.to_string_lossy().contains("hand")).unwrap();
    let run = |threads: &str| {
        let out = dir.join(format!("hand-{}.mesh", threads));
        let st = Command::new(env!("CARGO_BIN_EXE_tetbound"))
            .args([
                "--threads",
                threads,
                "improve",
                hand.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--boundary",
                "slide",
                "-q",
            ])
            .status()
            .unwrap();
        assert!(st.success());
        std::fs::read(&out).unwrap()
    };
    assert!(run("1") == run("2"), "the output differs between 1 and 2 threads");
}

#[test]
fn cli_rejects_bad_slide_flags_before_reading_the_mesh() {
    let dir = common::scratch("slide_bad_flags");
    let out = dir.join("out.vtk");
    for (flag, value, boundary) in [
        ("--max-deviation", "0", "slide"),
        ("--max-deviation", "nan", "slide"),
        ("--feature-angle", "200", "slide"),
        ("--refine-surface", "", "pin"),
        ("--max-surface-distance", "0.001", "slide"),
    ] {
        let mut args = vec!["improve", "no-such-file.mesh", "-o", out.to_str().unwrap(), "--boundary", boundary, flag];
        args.extend((!value.is_empty()).then_some(value));
        let run = Command::new(env!("CARGO_BIN_EXE_tetbound")).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{} {}: {}", flag, value, stderr);
        assert!(stderr.contains(flag), "{} {}: the message should name the flag: {}", flag, value, stderr);
        assert!(!out.exists());
    }
}

/// TetGen -pq1.2Y of fandisk (its poor input surface kept): sliding within 0.5% on its own
/// connectivity ends over K = 5 (stuck around valence-3 edges); the default second try,
/// with an interior vertex in each all-boundary tet over the bound and 3-2 flips, is
/// certified. Checked independently: K by SVD, no inverted tet, every boundary vertex
/// within the bound of the input surface by brute force, the boundary triangulation
/// unchanged, and the output bijective.
#[test]
fn a_held_boundary_run_that_stalls_is_tried_again_with_connectivity_help() {
    if !common::have_meshing_tools("a_held_boundary_run_that_stalls_is_tried_again_with_connectivity_help") {
        return;
    }
    /// Hears whether the second try began, and why.
    struct Retries(Vec<String>);
    impl Observer for Retries {
        fn event(&mut self, event: &Event) {
            if let Event::Retrying { reason } = event {
                self.0.push(reason.clone());
            }
        }
    }
    let prefix = common::tetgen_mesh("fandisk", "-pq1.2Y", "slide_retry_fandisk");
    let mesh = io::read(&prefix, None).unwrap().mesh;
    let topo = mesh.topology();
    let options = ImproveOptions { require_bijective: true, ..settings(0.005) };
    let mut retries = Retries(Vec::new());
    let run = improve(&mesh, &options, &mut retries).unwrap();
    assert_eq!(retries.0.len(), 1, "{:?}", retries.0);
    assert!(retries.0[0].contains("stuck"), "{}", retries.0[0]);
    assert_eq!(run.outcome.ending, Ending::Certified, "{:?}", run.outcome.ending);
    assert!(!run.keeps_connectivity() && run.vertices_added() + run.flips_kept() > 0);
    assert_eq!(run.mesh.vertices.len(), mesh.vertices.len() + run.vertices_added());
    check_reconnected(&mesh, &topo, &run.mesh);
    assert!(run.bijectivity.bijective);
}

/// TetGen -pq1.2Y of eight slides to K = 5 on its own connectivity with every boundary
/// vertex within 0.5% of the input surface. (It did not while the local finish let the
/// held sliding vertices of each neighbourhood move and then put them back, under tets
/// certified with them moved.) But that surface has triangles 15% of the diagonal long,
/// and a vertex that slides 3% along it leaves the input surface more than 1% from the
/// output's: the run is refused as SurfaceMoved, its map kept as the best iterate. Checked
/// on that map apart from the library: K by SVD, nothing inverted, every vertex within
/// 0.5% by brute force (check_reconnected), and an input boundary vertex farther than the
/// allowed 2 x 0.5% from every output boundary triangle (brute force), which is what the
/// refusal claims.
#[test]
fn tetgen_eight_pq12y_is_within_the_bound_but_its_surface_moved() {
    if !common::have_meshing_tools("tetgen_eight_pq12y_is_within_the_bound_but_its_surface_moved") {
        return;
    }
    let prefix = common::tetgen_mesh("eight", "-pq1.2Y", "slide_keep_eight");
    let mesh = io::read(&prefix, None).unwrap().mesh;
    let topo = mesh.topology();
    let keep = ImproveOptions { require_bijective: true, keep_connectivity: true, ..settings(0.005) };
    let run = improve(&mesh, &keep, &mut ()).unwrap();
    match &run.outcome.ending {
        Ending::NotReached(tetbound::projection::StopReason::SurfaceMoved { hausdorff, allowed, .. }) => {
            assert!(hausdorff > allowed && (*allowed - 0.01).abs() < 1e-15, "{} {}", hausdorff, allowed)
        }
        other => panic!("{:?}", other),
    }
    let best = Mesh { vertices: run.outcome.best.clone(), ..mesh.clone() };
    check_reconnected(&mesh, &topo, &best);
    let output: Vec<[Point; 3]> = topo.boundary.iter().map(|f| f.map(|v| best.vertices[v as usize])).collect();
    let on = Mesh::boundary_vertices(&topo.boundary, mesh.vertices.len());
    let farthest = (0..mesh.vertices.len())
        .filter(|&v| on[v])
        .map(|v| {
            output
                .iter()
                .map(|t| triangle_distance(&mesh.vertices[v], &t[0], &t[1], &t[2]))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    assert!(farthest > 0.01 * mesh.bbox_diagonal(), "farthest input vertex {}", farthest / mesh.bbox_diagonal());
}

/// What a certified run that added interior vertices and flips promises: K <= 5 by an
/// independent SVD, nothing inverted, the boundary triangulation of the input (as sets
/// of vertex triples), every boundary vertex within 0.5% of the input surface by brute
/// force.
fn check_reconnected(mesh: &Mesh, topo: &tetbound::mesh::Topology, out: &Mesh) {
    let (k, inverted) = common::independent_k(out);
    assert!(inverted == 0 && k <= 5.0 * (1.0 + 1e-12), "K {} inverted {}", k, inverted);
    let key = |f: &[u32; 3]| {
        let mut k = *f;
        k.sort_unstable();
        k
    };
    let mut before: Vec<[u32; 3]> = topo.boundary.iter().map(key).collect();
    let mut after: Vec<[u32; 3]> = out.topology().boundary.iter().map(key).collect();
    before.sort_unstable();
    after.sort_unstable();
    assert_eq!(before, after, "the boundary triangulation changed");
    let worst = max_deviation(mesh, out, &topo.boundary);
    assert!(worst <= 0.005 * mesh.bbox_diagonal(), "deviation {}", worst / mesh.bbox_diagonal());
}

/// TetGen -pq1.2Y homer (its input surface has 0.51-degree triangles): with the splits
/// and flips of the second try, every tet reaches K 5 while, without the fold guard, 43
/// pairs of boundary triangles came to cross (the boundary folded within the band). With
/// the guard (on whenever a sliding run changes the connectivity) the result is certified
/// and bijective; K by SVD, the deviation by brute force, the boundary triangulation
/// unchanged.
#[test]
fn the_fold_guard_keeps_homers_reconnected_boundary_embedded() {
    if !common::have_meshing_tools("the_fold_guard_keeps_homers_reconnected_boundary_embedded") {
        return;
    }
    let prefix = common::tetgen_mesh("homer", "-pq1.2Y", "slide_fold_guard_homer");
    let mesh = io::read(&prefix, None).unwrap().mesh;
    let topo = mesh.topology();
    let options = ImproveOptions {
        require_bijective: true,
        split_boundary_tets: tetbound::remesh::split::SplitBoundaryTets::OverBound,
        flip_valence3: true,
        ..settings(0.005)
    };
    assert!(options.slide_settings().guard_folds);
    let run = improve(&mesh, &options, &mut ()).unwrap();
    assert_eq!(run.outcome.ending, Ending::Certified, "{:?}", run.outcome.ending);
    check_reconnected(&mesh, &topo, &run.mesh);
    assert!(run.bijectivity.bijective, "{:?}", run.bijectivity);
}

/// K of triangle (a, b, c) against an equilateral one, from K + 1/K = (sum of squared
/// edges) / (2 sqrt3 area): written here apart from the library's.
fn triangle_k(a: &Point, b: &Point, c: &Point) -> f64 {
    let e2 = |p: &Point, q: &Point| dot(&sub(p, q), &sub(p, q));
    let area = 0.5 * norm(&cross(&sub(b, a), &sub(c, a)));
    let r = (e2(a, b) + e2(b, c) + e2(c, a)) / (2.0 * 3f64.sqrt() * area);
    0.5 * (r + (r * r - 4.0).max(0.0).sqrt())
}

/// `--refine-surface` on TetGen -pq1.2Y femur, whose one boundary triangle with three
/// fixed corners (K 8.54) refused every sliding run at K = 5: the split leaves no
/// boundary triangle over 5 whose three vertices are fixed (the fixed set recomputed on
/// the refined mesh, K by the formula above), every tet positive by exact orient3d, the
/// volume and the surface area unchanged, and every new boundary vertex on the input
/// surface (brute-force distance). On hand, the frozen triangle's narrowest corner lies
/// between two feature lines (8.3 degrees): no split can widen it, and none is made.
#[test]
fn refine_surface_splits_the_frozen_corner_triangles_it_can_help() {
    if !common::have_meshing_tools("refine_surface_splits_the_frozen_corner_triangles_it_can_help") {
        return;
    }
    use tetbound::boundary::slide::Slide;
    use tetbound::remesh::surface_split::split_frozen_triangles;
    let frozen_over = |m: &Mesh, k: f64| {
        let topo = m.topology();
        let fixed = Slide::new(m, &topo, &SlideSettings::default()).fixed();
        let p = |v: u32| m.vertices[v as usize];
        topo.boundary
            .iter()
            .filter(|f| f.iter().all(|&v| fixed[v as usize]) && triangle_k(&p(f[0]), &p(f[1]), &p(f[2])) > k)
            .count()
    };
    let volume = |m: &Mesh| -> f64 {
        m.tets
            .iter()
            .map(|t| {
                let [a, b, c, d] = t.map(|v| m.vertices[v as usize]);
                dot(&sub(&b, &a), &cross(&sub(&c, &a), &sub(&d, &a))) / 6.0
            })
            .sum()
    };
    let area = |m: &Mesh| -> f64 {
        m.topology()
            .boundary
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| m.vertices[v as usize]);
                0.5 * norm(&cross(&sub(&b, &a), &sub(&c, &a)))
            })
            .sum()
    };
    let femur = io::read(&common::tetgen_mesh("femur", "-pq1.2Y", "refine_surface_femur"), None).unwrap().mesh;
    let topo = femur.topology();
    assert_eq!(frozen_over(&femur, 5.0), 1);
    let (refined, s) = split_frozen_triangles(&femur, &topo, &SlideSettings::default(), 5.0);
    assert_eq!((s.frozen, s.edges, s.wedged), (1, 1, 0), "{:?}", s);
    assert_eq!(frozen_over(&refined, 5.0), 0);
    assert_eq!(refined.vertices.len(), femur.vertices.len() + 1);
    for t in &refined.tets {
        let [a, b, c, d] = t.map(|v| refined.vertices[v as usize]);
        assert!(tetbound::geom::predicates::orient3d(a, b, c, d) > 0.0, "a split tet is not positive");
    }
    assert!((volume(&refined) / volume(&femur) - 1.0).abs() < 1e-12);
    assert!((area(&refined) / area(&femur) - 1.0).abs() < 1e-12);
    let input_triangles: Vec<[Point; 3]> =
        topo.boundary.iter().map(|f| f.map(|v| femur.vertices[v as usize])).collect();
    let new_on_boundary: Vec<u32> =
        refined.topology().boundary.iter().flatten().copied().filter(|&v| v as usize >= femur.vertices.len()).collect();
    assert!(!new_on_boundary.is_empty(), "the new vertex is not on the boundary");
    for v in new_on_boundary {
        let p = refined.vertices[v as usize];
        let d =
            input_triangles.iter().map(|t| triangle_distance(&p, &t[0], &t[1], &t[2])).fold(f64::INFINITY, f64::min);
        assert!(d <= 1e-12 * femur.bbox_diagonal(), "new boundary vertex {} lies {} off the input surface", v, d);
    }
    let hand = io::read(&common::tetgen_mesh("hand", "-pq1.2Y", "refine_surface_hand"), None).unwrap().mesh;
    let (same, s) = split_frozen_triangles(&hand, &hand.topology(), &SlideSettings::default(), 5.0);
    assert_eq!((s.frozen, s.edges, s.wedged), (1, 0, 1), "{:?}", s);
    assert_eq!(same.tets, hand.tets);
}

/// A second try gives up at its third failed local finish (one at each neighbourhood
/// width) rather than creep on: TetGen -pq1.2 helmet, slide at K = 5, whose second try
/// crept from 53 to 3 tets over the bound through eight failed finishes before the stall
/// rule ended it, now ends at the third, at iteration 150; its first try still stops at
/// its first failed finish.
#[test]
fn a_second_try_gives_up_at_its_third_failed_finish() {
    if !common::have_meshing_tools("a_second_try_gives_up_at_its_third_failed_finish") {
        return;
    }
    use tetbound::projection::StopReason;
    let mesh = io::read(&common::tetgen_mesh("helmet", "-pq1.2", "second_try_helmet"), None).unwrap().mesh;
    let run = improve(&mesh, &ImproveOptions { require_bijective: true, ..settings(0.005) }, &mut ()).unwrap();
    assert!(!run.certified());
    match &run.outcome.ending {
        Ending::NotReached(StopReason::Resisting { iteration: 50, .. }) => {}
        other => panic!("the first try ended {:?}", other),
    }
    match &run.second_try {
        Some(Ending::NotReached(StopReason::Resisting { iteration: 150, finishes: 3, valence3: false, .. })) => {}
        other => panic!("the second try ended {:?}", other),
    }
}

/// Both tries that fall too slowly end at iteration 100: TetGen -p eight (no interior
/// vertex, 1.5K tets), slide at K = 5. Its first try went from 1145 tets over the bound or
/// inverted to 936 by iteration 100 and crept on to its 300-iteration cap; its second try
/// went from 3660 to 2350 and crept on to iteration 500. Each now ends at iteration 100,
/// over a third of its start (the count is checked against the reason's numbers).
#[test]
fn tries_that_fall_too_slowly_end_at_iteration_100() {
    if !common::have_meshing_tools("tries_that_fall_too_slowly_end_at_iteration_100") {
        return;
    }
    use tetbound::projection::StopReason;
    let mesh = io::read(&common::tetgen_mesh("eight", "-p", "second_try_pace_eight"), None).unwrap().mesh;
    let run = improve(&mesh, &ImproveOptions { require_bijective: true, ..settings(0.005) }, &mut ()).unwrap();
    assert!(!run.certified());
    let slow = |ending: Option<&Ending>, which: &str| match ending {
        Some(Ending::NotReached(StopReason::SlowPace { iteration: 100, start, now, fraction, .. })) => {
            assert!(*now as f64 > fraction * *start as f64 && *start > 0, "{}: {} of {}", which, now, start)
        }
        other => panic!("the {} ended {:?}", which, other),
    };
    slow(Some(&run.outcome.ending), "first try");
    slow(run.second_try.as_ref(), "second try");
}

/// Corners that come from the mesh itself are named as such. A flat tet hangs on the rest
/// of the mesh by its six edges alone (a further tet on each edge, as in CGAL's cow, whose
/// floor is such a tet): every edge has four boundary faces, so its four vertices are
/// fixed corners of a sliding boundary at any feature angle. The refusal gives the tet's K
/// as the floor (K checked with nalgebra's SVD of its edges against a regular tet's, not
/// with the library's), says no --feature-angle releases it, and says the same at 180.
#[test]
fn corners_of_non_manifold_edges_are_not_blamed_on_the_feature_angle() {
    use tetbound::projection::{Frozen, StopReason};
    let h = 3f64.sqrt() / 2.0;
    let mut vertices: Vec<Point> = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, h, 0.0], [0.5, h / 3.0, 0.1]];
    let centre: Point = std::array::from_fn(|k| vertices.iter().map(|p| p[k]).sum::<f64>() / 4.0);
    let mut tets: Vec<[u32; 4]> = vec![[0, 1, 2, 3]];
    for (a, b) in [(0u32, 1u32), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        let (pa, pb) = (vertices[a as usize], vertices[b as usize]);
        let mid: Point = std::array::from_fn(|k| 0.5 * (pa[k] + pb[k]));
        let out = sub(&mid, &centre);
        let out: Point = out.map(|c| c / norm(&out));
        let across = cross(&sub(&pb, &pa), &out);
        let across: Point = across.map(|c| c / norm(&across));
        let n = vertices.len() as u32;
        vertices.push(std::array::from_fn(|k| mid[k] + 0.5 * out[k] + 0.3 * across[k]));
        vertices.push(std::array::from_fn(|k| mid[k] + 0.5 * out[k] - 0.3 * across[k]));
        let [p, q, r, s] = [a, b, n, n + 1].map(|v| vertices[v as usize]);
        let positive = dot(&sub(&q, &p), &cross(&sub(&r, &p), &sub(&s, &p))) > 0.0;
        tets.push(if positive { [a, b, n, n + 1] } else { [a, b, n + 1, n] });
    }
    let mesh =
        Mesh { vertex_refs: vec![0; vertices.len()], regions: vec![1; tets.len()], vertices, tets, ..Mesh::default() };
    let edges = |p: &[Point; 4]| nalgebra::Matrix3::from_fn(|r, c| p[c + 1][r] - p[0][r]);
    let regular = nalgebra::Matrix3::new(1.0, 0.5, 0.5, 0.0, h, h / 3.0, 0.0, 0.0, (2.0f64 / 3.0).sqrt());
    let sv = (edges(&mesh.tet_points(0)) * regular.try_inverse().unwrap()).singular_values();
    let k_flat = sv.max() / sv.min();
    assert!(k_flat > 5.0, "{}", k_flat);
    for angle in [SlideSettings::default().feature_angle, 180.0] {
        let options = ImproveOptions {
            keep_connectivity: true,
            slide: SlideSettings { feature_angle: angle, ..settings(0.005).slide },
            ..settings(0.005)
        };
        let run = improve(&mesh, &options, &mut ()).unwrap();
        match &run.outcome.ending {
            Ending::NotReached(
                why @ StopReason::BelowFloor {
                    floor,
                    tets: 1,
                    frozen: Frozen::Corners { without_features: Some(f) },
                    ..
                },
            ) => {
                assert!((floor - k_flat).abs() < 1e-9 * k_flat, "floor {} against K {}", floor, k_flat);
                assert_eq!(f, floor);
                let text = why.to_string();
                assert!(
                    text.contains("no --feature-angle releases") && !text.contains("raise --feature-angle"),
                    "{}",
                    text
                );
            }
            other => panic!("feature angle {}: expected the flat tet's floor, got {:?}", angle, other),
        }
    }
}
