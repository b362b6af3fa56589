//! `--flip-valence3`: 3-2 flips of interior valence-3 edges, checked against the input
//! geometry by independent counts (volumes, faces, edges), and a TetGen mesh certified
//! at K = 5 with it (without it, the fast method ends over K = 5.5 on this mesh: see
//! benchmarks/results/flip.md).

mod common;

use std::collections::{HashMap, HashSet};
use std::process::Command;
use tetbound::io;
use tetbound::measure::quality::signed_volume;
use tetbound::remesh::flip::flip_valence3_edges;
use tetbound::Mesh;

fn sorted<const N: usize>(mut a: [u32; N]) -> [u32; N] {
    a.sort_unstable();
    a
}

/// How many tets share each triangle.
fn face_counts(m: &Mesh) -> HashMap<[u32; 3], usize> {
    let mut c = HashMap::new();
    for t in &m.tets {
        for skip in 0..4 {
            let f: Vec<u32> = (0..4).filter(|&i| i != skip).map(|i| t[i]).collect();
            *c.entry(sorted([f[0], f[1], f[2]])).or_insert(0) += 1;
        }
    }
    c
}

/// Triangles owned by one tet, as sorted vertex triples.
fn boundary_faces(m: &Mesh) -> HashSet<[u32; 3]> {
    face_counts(m).into_iter().filter(|&(_, n)| n == 1).map(|(f, _)| f).collect()
}

/// Interior edges (not edges of a boundary triangle) shared by exactly three tets.
fn interior_valence3_edges(m: &Mesh) -> HashSet<[u32; 2]> {
    let surface: HashSet<[u32; 2]> =
        boundary_faces(m).iter().flat_map(|f| [[f[0], f[1]], [f[0], f[2]], [f[1], f[2]]]).collect();
    let mut valence: HashMap<[u32; 2], usize> = HashMap::new();
    for t in &m.tets {
        for i in 0..4 {
            for j in i + 1..4 {
                *valence.entry(sorted([t[i], t[j]])).or_insert(0) += 1;
            }
        }
    }
    valence.into_iter().filter(|(e, n)| *n == 3 && !surface.contains(e)).map(|(e, _)| e).collect()
}

fn interior_valence3(m: &Mesh) -> usize {
    interior_valence3_edges(m).len()
}

fn volume(m: &Mesh) -> f64 {
    (0..m.tets.len()).map(|t| signed_volume(&m.tet_points(t))).sum()
}

/// Three tets around the edge ab, a = (0,0,1), b = (0,0,-1), whose link triangle cde in
/// z = 0 has `offset` added to its x coordinates.
fn bipyramid(offset: f64) -> Mesh {
    tall_bipyramid(offset, 1.0)
}

/// `bipyramid` with its apexes at height +-`h`: the three tets around the axis have K
/// 2 sqrt(2) h (8.49 at h = 3) and the two of the flipped mesh 1.41 for h <= 2, 2.12 at 3.
fn tall_bipyramid(offset: f64, h: f64) -> Mesh {
    let s3 = 3f64.sqrt() / 2.0;
    let vertices = vec![
        [0.0, 0.0, h],
        [0.0, 0.0, -h],
        [1.0 + offset, 0.0, 0.0],
        [-0.5 + offset, s3, 0.0],
        [-0.5 + offset, -s3, 0.0],
    ];
    let mut tets = vec![[0, 1, 2, 3], [0, 1, 3, 4], [0, 1, 4, 2]];
    for t in tets.iter_mut() {
        let p = t.map(|v| vertices[v as usize]);
        if signed_volume(&p) < 0.0 {
            t.swap(2, 3);
        }
    }
    Mesh { vertex_refs: vec![0; 5], regions: vec![0; 3], vertices, tets, ..Mesh::default() }
}

#[test]
fn a_bipyramid_around_a_valence3_edge_becomes_two_tets_over_its_link_triangle() {
    // the edge ab is interior (no boundary triangle contains it) and has valence 3
    let m = bipyramid(0.0);
    assert_eq!(interior_valence3(&m), 1);
    let (out, f) = flip_valence3_edges(&m);
    assert_eq!((f.candidates, f.flips, f.remaining), (1, 1, 0));
    assert_eq!(out.tets.len(), 2);
    assert!((0..2).all(|t| signed_volume(&out.tet_points(t)) > 0.0));
    // the bipyramid's volume: two cones of height 1 over the triangle of side sqrt(3)
    let area = 3.0 * 3f64.sqrt() / 4.0;
    assert!((volume(&out) - 2.0 * area / 3.0).abs() < 1e-12);
    assert_eq!(boundary_faces(&out), boundary_faces(&m));
    assert_eq!(face_counts(&out).get(&[2, 3, 4]), Some(&2), "the link triangle is the new shared face");
    assert!(out.tets.iter().all(|t| !(t.contains(&0) && t.contains(&1))), "the edge ab is gone");
    // and K got better: the old tets are flatter than the two cones
    let (k0, _) = common::independent_k(&m);
    let (k1, _) = common::independent_k(&out);
    assert!(k1 < k0, "K {} -> {}", k0, k1);
}

#[test]
fn a_flip_that_would_invert_a_tet_is_not_made() {
    // ab misses the link triangle: the three tets overlap, and the two tets over cde
    // cannot both be positive
    let m = bipyramid(1.5);
    let (_, f) = flip_valence3_edges(&m);
    assert_eq!(f.flips, 0);
}

#[test]
fn flips_on_a_tetgen_mesh_keep_vertices_surface_and_volume_and_never_worsen_k() {
    if !common::have_meshing_tools("flips_on_a_tetgen_mesh_keep_vertices_surface_and_volume_and_never_worsen_k") {
        return;
    }
    let prefix = common::tetgen_mesh("fandisk", "pq1.2Y", "flip_fandisk");
    let m = io::read(&prefix, None).unwrap().mesh;
    let before = interior_valence3(&m);
    let (out, f) = flip_valence3_edges(&m);
    assert_eq!(f.candidates, before, "valence-3 interior edges by an independent count");
    assert!(f.flips > before / 2, "{} flips of {} edges", f.flips, before);
    assert_eq!(f.remaining, interior_valence3(&out));
    assert_eq!(out.tets.len(), m.tets.len() - f.flips);
    assert_eq!(out.vertices, m.vertices);
    assert_eq!(boundary_faces(&out), boundary_faces(&m));
    assert!(face_counts(&out).values().all(|&n| n <= 2), "a face shared by more than two tets");
    assert!((0..out.tets.len()).all(|t| signed_volume(&out.tet_points(t)) > 0.0));
    let (v0, v1) = (volume(&m), volume(&out));
    assert!((v1 - v0).abs() < 1e-10 * v0, "volume {} -> {}", v0, v1);
    let (k0, _) = common::independent_k(&m);
    let (k1, inverted) = common::independent_k(&out);
    assert_eq!(inverted, 0);
    assert!(k1 <= k0, "worst K {} -> {}", k0, k1);
}

#[test]
fn with_flips_tetgen_fandisk_pq12y_is_certified_at_k5() {
    if !common::have_meshing_tools("with_flips_tetgen_fandisk_pq12y_is_certified_at_k5") {
        return;
    }
    let prefix = common::tetgen_mesh("fandisk", "pq1.2Y", "flip_fandisk_cli");
    let out = prefix.with_file_name("fandisk-k5.vtk");
    let status = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["--threads", "2", "improve"])
        .arg(&prefix)
        .args(["-K", "5", "--method", "fast", "--flip-valence3", "-q", "-o"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "tetbound improve --flip-valence3 failed: {:?}", status);
    let m = io::read(&out, None).unwrap().mesh;
    let (k, inverted) = common::independent_k(&m);
    assert!(k <= 5.0 && inverted == 0, "K {} with {} inverted", k, inverted);
}

#[test]
fn a_run_that_stops_over_the_bound_names_the_valence3_remedy() {
    if !common::have_meshing_tools("a_run_that_stops_over_the_bound_names_the_valence3_remedy") {
        return;
    }
    let prefix = common::tetgen_mesh("fandisk", "pq1.2Y", "flip_fandisk_hint");
    let out = prefix.with_file_name("never.vtk");
    let run = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .arg("improve")
        .arg(&prefix)
        .args(["-K", "5", "--method", "fast", "--max-iterations", "5", "-q", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{}", stderr);
    assert!(!out.exists());
    let line =
        stderr.lines().find(|l| l.contains("--flip-valence3")).unwrap_or_else(|| panic!("no hint in: {}", stderr));
    // "N of the M tets still over the bound ...": N > 0 and N <= M
    let nums: Vec<usize> = line.split_whitespace().filter_map(|w| w.parse().ok()).take(2).collect();
    assert!(nums.len() == 2 && nums[0] > 0 && nums[0] <= nums[1], "{}", line);
}

#[test]
fn a_default_run_stuck_around_valence3_edges_stops_early_and_says_so() {
    if !common::have_meshing_tools("a_default_run_stuck_around_valence3_edges_stops_early_and_says_so") {
        return;
    }
    // default flags keep the connectivity; on this mesh the fast method leaves a few tets
    // around interior edges shared by three tets that no vertex motion fixes (with
    // --flip-valence3 it is certified: the test above)
    let prefix = common::tetgen_mesh("fandisk", "pq1.2Y", "flip_fandisk_stuck");
    let (out, best) = (prefix.with_file_name("never.vtk"), prefix.with_file_name("best.vtk"));
    let run = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .arg("improve")
        .arg(&prefix)
        .args(["-K", "5", "-q", "-o"])
        .arg(&out)
        .arg("--best")
        .arg(&best)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{}", stderr);
    assert!(!out.exists());
    let line = stderr.lines().find(|l| l.contains("error: not certified")).unwrap();
    assert!(
        line.contains("stuck: ") && line.contains("each next to an interior edge shared by three tets"),
        "{}",
        line
    );
    // "... resisted the local finish (...) at iteration N": the first finish (every 50
    // iterations once few tets are over the bound), long before the stall rule (80
    // iterations without a new low; 172 iterations here before the stuck rule)
    let at = line.split("at iteration ").nth(1).unwrap();
    let n: usize = at.split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap();
    assert!(n.is_multiple_of(50) && n <= 100, "{}", line);
    // what the rule claims, counted independently on the best map written: tets over the
    // bound, some of them around an interior edge shared by three tets
    let m = io::read(&best, None).unwrap().mesh;
    let edges = interior_valence3_edges(&m);
    let (k, _) = common::independent_k(&m);
    assert!(k > 5.0, "the best map is within the bound: K {}", k);
    let around = (0..m.tets.len()).filter(|&t| {
        let v = m.tets[t];
        common::independent_tet_k(&m, t) > 5.0
            && (0..4).any(|i| (i + 1..4).any(|j| edges.contains(&sorted([v[i], v[j]]))))
    });
    assert!(around.count() > 0, "no tet over the bound lies around an interior valence-3 edge");
}

#[test]
fn flipped_and_improved_output_is_the_same_with_one_and_two_threads() {
    if !common::have_meshing_tools("flipped_and_improved_output_is_the_same_with_one_and_two_threads") {
        return;
    }
    let prefix = common::tetgen_mesh("elephant", "pq1.2Y", "flip_elephant_threads");
    let run = |threads: &str| {
        let out = prefix.with_file_name(format!("out-{}.node", threads));
        let status = Command::new(env!("CARGO_BIN_EXE_tetbound"))
            .args(["--threads", threads, "improve"])
            .arg(&prefix)
            .args(["-K", "5", "--method", "fast", "--flip-valence3", "-q", "-o"])
            .arg(&out)
            .status()
            .unwrap();
        assert!(status.success());
        (std::fs::read(&out).unwrap(), std::fs::read(out.with_extension("ele")).unwrap())
    };
    assert!(run("1") == run("2"), "1 and 2 threads wrote different meshes");
}

#[test]
fn undoing_the_flips_of_a_bipyramid_gives_back_its_three_tets_in_their_order() {
    // the three old tets have K < 5 where they are, so the undo needs no projection
    let m = bipyramid(0.0);
    let (out, f) = flip_valence3_edges(&m);
    assert_eq!(f.made.len(), 1);
    let settings = tetbound::projection::Settings { k: 5.0, ..Default::default() };
    let fast = tetbound::projection::fast::FastSettings::default();
    let u = tetbound::remesh::unflip::undo_flips(&m, &out, &f.made, &[false; 5], &settings, &fast, |_| {});
    assert_eq!((u.undone, u.kept.len()), (1, 0));
    assert_eq!(u.tets, m.tets);
    assert_eq!(u.vertices, m.vertices, "a free undo moves no vertex");
}

#[test]
fn an_undo_over_the_bound_is_certified_by_moving_the_vertices_around_it() {
    // the flipped tall bipyramid is within K = 5 as it is; its three old tets are not
    // (K 8.49) until Algorithm 1 on their neighbourhood moves the vertices
    let m = tall_bipyramid(0.0, 3.0);
    let (out, f) = flip_valence3_edges(&m);
    assert_eq!(f.made.len(), 1);
    assert!(common::independent_k(&out).0 <= 5.0);
    assert!(common::independent_k(&m).0 > 8.0);
    let settings = tetbound::projection::Settings { k: 5.0, ..Default::default() };
    let fast = tetbound::projection::fast::FastSettings::default();
    let u = tetbound::remesh::unflip::undo_flips(&m, &out, &f.made, &[false; 5], &settings, &fast, |_| {});
    assert_eq!((u.undone, u.kept.len()), (1, 0));
    assert_eq!((u.rounds[0].free, u.rounds[0].local, u.rounds[0].tried), (0, 1, 0));
    assert_eq!(u.tets, m.tets);
    let undone = Mesh { vertices: u.vertices, ..m.clone() };
    let (k, inverted) = common::independent_k(&undone);
    assert!(k <= 5.0 && inverted == 0, "K {} inverted {}", k, inverted);
}

/// `tetbound improve PREFIX -K 5 --method fast --fewest-flips` with `threads` and `extra`
/// flags; the output mesh read back, and stderr.
fn fewest_flips(prefix: &std::path::Path, threads: &str, extra: &[&str]) -> (Mesh, String, Vec<u8>) {
    let out = prefix.with_file_name(format!("fewest-{}.node", threads));
    let run = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .args(["--threads", threads, "improve"])
        .arg(prefix)
        .args(["-K", "5", "--method", "fast", "--fewest-flips", "-o"])
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr).to_string();
    assert!(run.status.success(), "tetbound improve --fewest-flips failed: {}", stderr);
    let bytes = [std::fs::read(&out).unwrap(), std::fs::read(out.with_extension("ele")).unwrap()].concat();
    (io::read(&out, None).unwrap().mesh, stderr, bytes)
}

#[test]
fn fewest_flips_gives_tetgen_hand_back_its_own_connectivity_certified_and_thread_independent() {
    if !common::have_meshing_tools(
        "fewest_flips_gives_tetgen_hand_back_its_own_connectivity_certified_and_thread_independent",
    ) {
        return;
    }
    let prefix = common::tetgen_mesh("hand", "pq1.2Y", "fewest_flips_hand");
    let input = io::read(&prefix, None).unwrap().mesh;
    assert!(flip_valence3_edges(&input).1.flips > 100, "the test needs a mesh with many flips to undo");
    // with a free boundary this hand's surface folds through itself (a failure by default,
    // tests/bijectivity.rs); what is checked here is the undo of the flips
    let allow = ["--allow-self-intersection"];
    let (m, stderr, bytes) = fewest_flips(&prefix, "2", &allow);
    assert_eq!(m.tets, input.tets, "every tet the input's, in the input's order: {}", stderr);
    assert_eq!(m.regions, input.regions);
    let (k, inverted) = common::independent_k(&m);
    assert!(k <= 5.0 && inverted == 0, "K {} with {} inverted", k, inverted);
    assert!(bytes == fewest_flips(&prefix, "1", &allow).2, "1 and 2 threads wrote different meshes");
}

#[test]
fn fewest_flips_certifies_tetgen_fandisk_pq12y_changing_only_a_few_edges() {
    if !common::have_meshing_tools("fewest_flips_certifies_tetgen_fandisk_pq12y_changing_only_a_few_edges") {
        return;
    }
    // keeping its connectivity this mesh stalls over K = 5 (benchmarks/results/flip.md);
    // --flip-valence3 makes some 2500 flips
    let prefix = common::tetgen_mesh("fandisk", "pq1.2Y", "fewest_flips_fandisk");
    let input = io::read(&prefix, None).unwrap().mesh;
    let (m, stderr, _) = fewest_flips(&prefix, "2", &[]);
    let (k, inverted) = common::independent_k(&m);
    assert!(k <= 5.0 && inverted == 0, "K {} with {} inverted", k, inverted);
    let before: HashSet<[u32; 4]> = input.tets.iter().map(|&t| sorted(t)).collect();
    let after: HashSet<[u32; 4]> = m.tets.iter().map(|&t| sorted(t)).collect();
    let (gone, new) = (before.difference(&after).count(), after.difference(&before).count());
    // each kept flip replaces three input tets by two
    assert!(
        gone <= 15 && gone == 3 * (gone / 3) && new == 2 * gone / 3,
        "{} input tets gone, {} new: {}",
        gone,
        new,
        stderr
    );
    assert_eq!(m.tets.len(), input.tets.len() - gone / 3);
    assert!(
        m.tets[..input.tets.len() - gone]
            .iter()
            .zip(input.tets.iter().filter(|t| after.contains(&sorted(**t))))
            .all(|(a, b)| a == b),
        "the input's tets keep their order"
    );
}
