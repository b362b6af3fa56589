//! Exact predicates against i128 determinants, and Theorem 3's check (`bijectivity`)
//! against an independent brute force in exact rational arithmetic on integer grids.
#![allow(clippy::needless_range_loop)] // loops over vertex and tet numbers

mod common;

use common::Rng;
use tetbound::geom::predicates::{orient2d, orient3d};
use tetbound::measure::bijectivity::{self, Bijectivity};
use tetbound::mesh::{Mesh, Point};

// ---------- exact integer reference ----------

type I3 = [i128; 3];

fn sub(a: I3, b: I3) -> I3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: I3, b: I3) -> I3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn dot(a: I3, b: I3) -> i128 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn scale(a: I3, s: i128) -> I3 {
    a.map(|x| x * s)
}
fn add(a: I3, b: I3) -> I3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// det[b - a, c - a, d - a] in i128.
fn det3(a: I3, b: I3, c: I3, d: I3) -> i128 {
    dot(sub(b, a), cross(sub(c, a), sub(d, a)))
}
fn sign(x: f64) -> i32 {
    (x > 0.0) as i32 - (x < 0.0) as i32
}
fn isign(x: i128) -> i32 {
    x.signum() as i32
}

// ---------- predicates ----------

#[test]
fn orient3d_has_the_sign_of_the_i128_determinant_on_scaled_grids() {
    let mut rng = Rng(1);
    let mut zeros = 0;
    for _ in 0..200_000 {
        // coarse integer grid (many exact degeneracies), each point shifted by its own
        // power of two, the whole set scaled by a common one: all coordinates exact doubles
        let g = rng.below(81) as i32 - 40;
        let pts: Vec<I3> = (0..4)
            .map(|_| {
                let shift = if rng.below(3) == 0 { rng.below(30) as u32 } else { 0 };
                [0; 3].map(|_| ((rng.below(9) as i128) - 4) << shift)
            })
            .collect();
        let f = |p: I3| p.map(|x| x as f64 * 2f64.powi(g));
        let exact = isign(det3(pts[0], pts[1], pts[2], pts[3]));
        let got = sign(orient3d(f(pts[0]), f(pts[1]), f(pts[2]), f(pts[3])));
        assert_eq!(got, exact, "{:?} scaled by 2^{}", pts, g);
        zeros += (exact == 0) as usize;
    }
    assert!(zeros > 1000, "too few coplanar cases to test the exact path: {}", zeros);
}

#[test]
fn orient2d_has_the_sign_of_the_i128_determinant_on_scaled_grids() {
    let mut rng = Rng(2);
    for _ in 0..200_000 {
        let g = rng.below(81) as i32 - 40;
        let pts: Vec<[i128; 2]> = (0..3)
            .map(|_| {
                let shift = if rng.below(3) == 0 { rng.below(40) as u32 } else { 0 };
                [0; 2].map(|_| ((rng.below(9) as i128) - 4) << shift)
            })
            .collect();
        let exact =
            (pts[1][0] - pts[0][0]) * (pts[2][1] - pts[0][1]) - (pts[1][1] - pts[0][1]) * (pts[2][0] - pts[0][0]);
        let f = |p: [i128; 2]| p.map(|x| x as f64 * 2f64.powi(g));
        assert_eq!(sign(orient2d(f(pts[0]), f(pts[1]), f(pts[2]))), isign(exact), "{:?}", pts);
    }
}

/// The textbook floating-point det[b - a, c - a, d - a].
fn naive_orient3d(a: Point, b: Point, c: Point, d: Point) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
    u[0] * (v[1] * w[2] - v[2] * w[1]) + u[1] * (v[2] * w[0] - v[0] * w[2]) + u[2] * (v[0] * w[1] - v[1] * w[0])
}

#[test]
fn orient3d_is_right_on_nearly_coplanar_points_where_naive_f64_is_wrong() {
    // b - a and c - a nearly parallel and large (~2^37), d = a + s (b - a) + t (c - a)
    // plus a perturbation of at most 1: the determinant is tiny next to its terms.
    // Coordinates are integers below 2^41 scaled by 2^-30, so exact doubles.
    let mut rng = Rng(3);
    let (mut naive_wrong, mut crate_volume_wrong, mut nonzero) = (0, 0, 0);
    for _ in 0..20_000 {
        let mut r = || rng.below(1 << 20) as i128 - (1 << 19);
        let dir = [r(), r(), r()];
        let a = [r() << 18, r() << 18, r() << 18];
        let m1 = (rng.below(1 << 17) + 1) as i128;
        let m2 = (rng.below(1 << 17) + 1) as i128;
        let mut small = || rng.below(17) as i128 - 8;
        let u = add(scale(dir, m1), [small(), small(), small()]);
        let v = add(scale(dir, m2), [small(), small(), small()]);
        let (s, t) = (rng.below(5) as i128 - 2, rng.below(5) as i128 - 2);
        let e = [0; 3].map(|_| rng.below(3) as i128 - 1);
        let (b, c) = (add(a, u), add(a, v));
        let d = add(add(a, add(scale(u, s), scale(v, t))), e);
        let exact = isign(det3(a, b, c, d));
        let f = |p: I3| p.map(|x| x as f64 / (1u64 << 30) as f64);
        let (fa, fb, fc, fd) = (f(a), f(b), f(c), f(d));
        assert_eq!(sign(orient3d(fa, fb, fc, fd)), exact, "{:?} {:?} {:?} {:?}", a, b, c, d);
        nonzero += (exact != 0) as usize;
        naive_wrong += (sign(naive_orient3d(fa, fb, fc, fd)) != exact) as usize;
        let vol = tetbound::measure::quality::signed_volume(&[fa, fb, fc, fd]);
        crate_volume_wrong += (sign(vol) != exact) as usize;
    }
    println!(
        "naive f64 wrong {} times, quality::signed_volume {} times, of 20000 ({} non-coplanar)",
        naive_wrong, crate_volume_wrong, nonzero
    );
    assert!(naive_wrong > 0, "the construction did not defeat naive f64");
    assert!(nonzero > 1000);
}

// ---------- independent brute force for triangle pairs, exact rationals ----------

/// A rational point N / D with D > 0.
type RPoint = (I3, i128);

/// The ends of closed segment pq ∩ closed non-degenerate triangle t, as rational points
/// (none, one, or the two ends of the clipped interval), by parametric clipping.
fn clip_segment(p: I3, q: I3, t: [I3; 3]) -> Vec<RPoint> {
    let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
    let (dp, dq) = (dot(n, sub(p, t[0])), dot(n, sub(q, t[0])));
    let inside = |x: RPoint| (0..3).all(|k| dot(n, cross(sub(t[(k + 1) % 3], t[k]), sub(x.0, scale(t[k], x.1)))) >= 0);
    let at = |num: i128, den: i128| -> RPoint { (add(scale(p, den), scale(sub(q, p), num)), den) };
    if dp == 0 && dq == 0 {
        // in the plane: t in [lo, hi] with g_k(t) = g0 + t g1 >= 0 for each edge
        let (mut lo, mut hi) = ((0i128, 1i128), (1i128, 1i128));
        for k in 0..3 {
            let e = sub(t[(k + 1) % 3], t[k]);
            let g0 = dot(n, cross(e, sub(p, t[k])));
            let g1 = dot(n, cross(e, sub(q, p)));
            if g1 == 0 {
                if g0 < 0 {
                    return vec![];
                }
            } else if g1 > 0 {
                let r = (-g0, g1);
                if r.0 * lo.1 > lo.0 * r.1 {
                    lo = r;
                }
            } else {
                let r = (g0, -g1);
                if r.0 * hi.1 < hi.0 * r.1 {
                    hi = r;
                }
            }
        }
        if lo.0 * hi.1 > hi.0 * lo.1 {
            return vec![];
        }
        return vec![at(lo.0, lo.1), at(hi.0, hi.1)];
    }
    if (dp > 0 && dq > 0) || (dp < 0 && dq < 0) {
        return vec![];
    }
    let (num, den) = if dp - dq > 0 { (dp, dp - dq) } else { (-dp, dq - dp) };
    let x = at(num, den);
    if inside(x) {
        vec![x]
    } else {
        vec![]
    }
}

/// Rational point x equals integer point s.
fn equals(x: RPoint, s: I3) -> bool {
    x.0 == scale(s, x.1)
}

/// Rational point x lies on the closed segment e0 e1.
fn on_segment(x: RPoint, e0: I3, e1: I3) -> bool {
    let (e, w) = (sub(e1, e0), sub(x.0, scale(e0, x.1)));
    cross(e, w) == [0; 3] && dot(e, w) >= 0 && dot(e, w) <= x.1 * dot(e, e)
}

fn degenerate(t: [I3; 3]) -> bool {
    cross(sub(t[1], t[0]), sub(t[2], t[0])) == [0; 3]
}

/// Do triangles ti, tj (vertex indices into v) meet other than in their shared vertices
/// and edge? The intersection is the convex hull of the clipped edge ends both ways, so
/// it stays inside the shared vertex or edge iff every clipped end does.
fn brute_cross(v: &[I3], ti: [u32; 3], tj: [u32; 3]) -> bool {
    let p = ti.map(|i| v[i as usize]);
    let q = tj.map(|i| v[i as usize]);
    let shared: Vec<u32> = ti.iter().copied().filter(|i| tj.contains(i)).collect();
    if shared.len() == 3 {
        return true;
    }
    let mut ends = vec![];
    for k in 0..3 {
        ends.extend(clip_segment(p[k], p[(k + 1) % 3], q));
        ends.extend(clip_segment(q[k], q[(k + 1) % 3], p));
    }
    let s: Vec<I3> = shared.iter().map(|&i| v[i as usize]).collect();
    match s.len() {
        0 => !ends.is_empty(),
        1 => ends.iter().any(|&x| !equals(x, s[0])),
        _ => ends.iter().any(|&x| !on_segment(x, s[0], s[1])),
    }
}

/// All crossing pairs of a triangle list by brute force, sorted, degenerate as (i, i).
fn brute_all(v: &[I3], tris: &[[u32; 3]]) -> Vec<(usize, usize)> {
    let deg: Vec<bool> = tris.iter().map(|t| degenerate(t.map(|i| v[i as usize]))).collect();
    let mut out = vec![];
    for i in 0..tris.len() {
        if deg[i] {
            out.push((i, i));
            continue;
        }
        for j in i + 1..tris.len() {
            if !deg[j] && brute_cross(v, tris[i], tris[j]) {
                out.push((i, j));
            }
        }
    }
    out
}

fn to_f64(v: &[I3], scale: f64, offset: f64) -> Vec<Point> {
    v.iter().map(|p| p.map(|x| (x as f64 + offset) * scale)).collect()
}

#[test]
fn brute_force_agrees_with_hand_made_cases() {
    // guards the reference itself: configurations whose answer is known by construction
    let v: Vec<I3> = vec![
        [0, 0, 0],
        [4, 0, 0],
        [0, 4, 0],
        [1, 1, 0],
        [5, 1, 0],
        [1, 5, 0],
        [1, 1, -2],
        [1, 1, 2],
        [4, 4, 0],
        [-4, 0, 0],
        [0, -4, 0],
    ];
    assert!(brute_cross(&v, [0, 1, 2], [3, 4, 5])); // coplanar overlap
    assert!(brute_cross(&v, [0, 1, 2], [6, 7, 4])); // pierces
    assert!(!brute_cross(&v, [0, 1, 2], [1, 2, 8])); // shared edge, opposite sides
    assert!(brute_cross(&v, [0, 1, 2], [1, 2, 3])); // shared edge, fold-over
    assert!(!brute_cross(&v, [0, 1, 2], [0, 9, 10])); // shared vertex, opposite corner
    assert!(brute_cross(&v, [0, 1, 2], [0, 3, 9])); // shared vertex, overlap
    assert!(!brute_cross(&v, [0, 1, 2], [0, 6, 9])); // shared vertex, out of plane
}

#[test]
fn coplanar_nested_triangles_cross_in_any_plane() {
    // a small triangle strictly inside a big one, no edges touching, in the plane z = 0
    // and the same pair turned into the planes x = 0 and y = 0 (where dropping z would
    // flatten them to segments)
    let big = [[0, 0, 0], [9, 0, 0], [0, 9, 0]];
    let small = [[1, 1, 0], [3, 1, 0], [1, 3, 0]];
    let far = [[1, 1, 5], [3, 1, 5], [1, 3, 5]];
    for turn in 0..3 {
        let r = |p: [i128; 3]| [p[(turn) % 3], p[(turn + 1) % 3], p[(turn + 2) % 3]].map(|x| x as f64);
        let v: Vec<Point> = big.iter().chain(&small).chain(&far).map(|&p| r(p)).collect();
        let tris = [[0, 1, 2], [3, 4, 5], [6, 7, 8]];
        assert_eq!(bijectivity::self_intersections(&v, &tris), vec![(0, 1)], "turn {}", turn);
    }
}

/// Random points on a small grid, or (`flat`) on a random lattice plane spanned by two
/// small integer vectors, so coplanar pairs come in every orientation.
fn random_points(rng: &mut Rng, flat: bool, n: usize) -> Vec<I3> {
    let mut c = |r: usize| rng.below(2 * r + 1) as i128 - r as i128;
    if !flat {
        return (0..n).map(|_| [c(2), c(2), c(2)]).collect();
    }
    let (e1, e2) = ([c(1), c(1), c(1)], [c(1), c(1), c(1)]);
    (0..n).map(|_| add(scale(e1, c(2)), scale(e2, c(2)))).collect()
}

#[test]
fn narrow_phase_matches_brute_force_on_random_grid_pairs() {
    let mut rng = Rng(4);
    // [shared count][crossing?]
    let mut seen = [[0usize; 2]; 3];
    let mut degenerate_seen = 0;
    for case in 0..60_000 {
        let flat = rng.below(3) == 0;
        let v = random_points(&mut rng, flat, 6);
        let shared = case % 3;
        // triangle 0 is (0, 1, 2); triangle 1 reuses `shared` of its indices in random slots
        let mut t1 = [3u32, 4, 5];
        let mut pool = vec![0u32, 1, 2];
        for k in 0..shared {
            t1[k] = pool.remove(rng.below(pool.len()));
        }
        for k in (1..3).rev() {
            t1.swap(k, rng.below(k + 1));
        }
        let tris = [[0, 1, 2], t1];
        let expected = brute_all(&v, &tris);
        // exact doubles off the integer grid: (x + offset) * 2^-k
        let s = 2f64.powi(-(rng.below(40) as i32));
        let offset = (rng.below(2048) as f64) * if rng.below(2) == 0 { 1.0 } else { 1.0 / 1024.0 };
        let got = bijectivity::self_intersections(&to_f64(&v, s, offset), &tris);
        assert_eq!(got, expected, "case {}: {:?} {:?}", case, v, tris);
        if expected.iter().any(|&(i, j)| i == j) {
            degenerate_seen += 1;
        } else {
            seen[shared][expected.len()] += 1;
        }
    }
    println!("shared 0/1/2 x (clear, crossing): {:?}, degenerate {}", seen, degenerate_seen);
    for row in seen {
        assert!(row[0] > 1000 && row[1] > 1000, "configurations not covered: {:?}", seen);
    }
    assert!(degenerate_seen > 100);
}

#[test]
fn broad_phase_finds_every_pair_of_a_triangle_soup() {
    let mut rng = Rng(5);
    for round in 0..40 {
        // a pool of vertices on a 9^3 grid, triangles drawn from it (so they share some)
        let v: Vec<I3> = (0..60).map(|_| [0; 3].map(|_| rng.below(9) as i128)).collect();
        let tris: Vec<[u32; 3]> = (0..150)
            .map(|_| loop {
                let t = [0; 3].map(|_| rng.below(v.len()) as u32);
                if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                    break t;
                }
            })
            .collect();
        let expected = brute_all(&v, &tris);
        assert!(expected.len() > 50, "round {}: too few crossings to test", round);
        assert_eq!(bijectivity::self_intersections(&to_f64(&v, 0.125, 0.0), &tris), expected, "round {}", round);
    }
}

#[test]
fn crossings_do_not_depend_on_the_thread_count() {
    let mut rng = Rng(6);
    let v: Vec<I3> = (0..300).map(|_| [0; 3].map(|_| rng.below(20) as i128)).collect();
    let tris: Vec<[u32; 3]> = (0..2000)
        .map(|_| [0; 3].map(|_| rng.below(v.len()) as u32))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    let pts = to_f64(&v, 1.0, 0.0);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| bijectivity::self_intersections(&pts, &tris))
    };
    let one = run(1);
    assert!(!one.is_empty());
    assert_eq!(run(2), one);
    assert_eq!(run(3), one);
}

// ---------- meshes ----------

/// The cube mesh's vertices times `n`, as integers (the Kuhn grid has coordinates i / n).
fn grid_integers(mesh: &Mesh, n: usize) -> Vec<I3> {
    mesh.vertices
        .iter()
        .map(|p| {
            p.map(|x| {
                let y = x * n as f64;
                assert_eq!(y, y.round(), "not on the grid");
                y as i128
            })
        })
        .collect()
}

#[test]
fn unit_cube_boundary_is_embedded_and_the_mesh_is_bijective() {
    let mesh = Mesh::unit_cube(4);
    let boundary = mesh.topology().boundary;
    assert_eq!(boundary.len(), 6 * 4 * 4 * 2);
    let result = bijectivity::check(&mesh, &boundary);
    assert_eq!(result, Bijectivity { bijective: true, inverted: 0, crossings: vec![] });
    // the reference agrees that no pair crosses
    assert!(brute_all(&grid_integers(&mesh, 4), &boundary).is_empty());
}

#[test]
fn a_vertex_pushed_through_the_far_face_makes_the_surface_cross_itself() {
    let mut mesh = Mesh::unit_cube(4);
    let boundary = mesh.topology().boundary;
    let v = mesh.vertices.iter().position(|p| *p == [0.0, 0.5, 0.5]).unwrap();
    mesh.vertices[v] = [2.0, 0.5, 0.5];
    let crossings = bijectivity::self_intersections(&mesh.vertices, &boundary);
    assert!(!crossings.is_empty());
    // every reported pair really crosses, and none is missed, by the exact reference
    let ints = grid_integers(&mesh, 4);
    for &(i, j) in &crossings {
        assert!(i < j && brute_cross(&ints, boundary[i], boundary[j]), "{:?} {:?}", boundary[i], boundary[j]);
    }
    assert_eq!(crossings, brute_all(&ints, &boundary));
    // one explicit witness: a triangle at the moved vertex meets a triangle of the face x = 1
    let at_v = |t: [u32; 3]| t.contains(&(v as u32));
    let on_far_face = |t: [u32; 3]| t.iter().all(|&k| mesh.vertices[k as usize][0] == 1.0);
    let witness = crossings.iter().find(|&&(i, j)| {
        (at_v(boundary[i]) && on_far_face(boundary[j])) || (at_v(boundary[j]) && on_far_face(boundary[i]))
    });
    assert!(witness.is_some(), "no crossing between the moved fan and the face x = 1");
    let result = bijectivity::check(&mesh, &boundary);
    assert!(!result.bijective && result.inverted > 0);
    assert_eq!(result.crossings, crossings);
}

/// Two tets glued on face (0, 1, 2): apex 3 above it, apex 4 below (or above when folded).
fn two_tets(apex4: Point) -> (Mesh, Vec<[u32; 3]>) {
    let mesh = Mesh {
        vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.2, 1.0], apex4],
        tets: vec![[0, 1, 2, 3], [0, 2, 1, 4]],
        vertex_refs: vec![0; 5],
        regions: vec![0; 2],
        ..Mesh::default()
    };
    let boundary = mesh.topology().boundary;
    (mesh, boundary)
}

#[test]
fn glued_tets_are_bijective_and_folded_ones_are_not() {
    let (mesh, boundary) = two_tets([0.3, 0.3, -1.0]);
    assert_eq!(boundary.len(), 6);
    let ok = bijectivity::check(&mesh, &boundary);
    assert_eq!(ok, Bijectivity { bijective: true, inverted: 0, crossings: vec![] });

    // the second apex folded over to the first one's side, inside the first tet: that
    // tet is inverted, while the surface stays embedded (the folded tet sits inside the
    // other, touching it only along the shared face's edges), so only the orientation
    // half of Theorem 3's test can catch this fold
    let (mesh, boundary) = two_tets([0.3, 0.3, 0.5]);
    let folded = bijectivity::check(&mesh, &boundary);
    assert_eq!(folded.inverted, 1);
    assert!(!folded.bijective);
    assert_eq!(folded.crossings, vec![]);
    // folded to a point beyond the first tet's face (1, 2, 3) and below its apex: neither
    // tet holds the other, and the face (0, 1, 4) in the plane z = y / 2 meets the face
    // (1, 2, 3) along a segment from vertex 1 towards (0.07, 0.71, 0.36)
    let (mesh, boundary) = two_tets([1.0, 1.0, 0.5]);
    let through = bijectivity::check(&mesh, &boundary);
    assert_eq!(through.inverted, 1);
    assert!(!through.crossings.is_empty());

    // an exactly flat tet (apex in the shared plane) counts as inverted as well
    let (mesh, boundary) = two_tets([0.3, 0.3, 0.0]);
    let flat = bijectivity::check(&mesh, &boundary);
    assert_eq!(flat.inverted, 1);
    assert!(!flat.bijective);
}

#[test]
fn degenerate_boundary_triangles_are_reported_with_themselves() {
    let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let got = bijectivity::self_intersections(&v, &[[0, 1, 3], [0, 1, 2], [1, 2, 3]]);
    assert_eq!(got, vec![(1, 1)]);
}

#[test]
fn tetgen_mesh_of_a_real_surface_has_an_embedded_boundary() {
    if !common::have_meshing_tools("tetgen_mesh_of_a_real_surface_has_an_embedded_boundary") {
        return;
    }
    let prefix = common::tetgen_mesh("hand", "pq1.2", "bij_hand");
    let mesh = tetbound::io::read(&prefix, None).unwrap().mesh;
    let boundary = mesh.topology().boundary;
    assert!(boundary.len() > 1000);
    let result = bijectivity::check(&mesh, &boundary);
    assert_eq!(result.inverted, 0);
    assert_eq!(result.crossings, vec![]);
    assert!(result.bijective);

    // and the same surface with one vertex dragged across the model is caught
    let mut moved = mesh.clone();
    let (lo, hi) = mesh.bounding_box();
    let v = boundary[0][0] as usize;
    let p = mesh.vertices[v];
    // reflect the vertex through the box centre: its fan now spans the whole model
    moved.vertices[v] = [0, 1, 2].map(|k| lo[k] + hi[k] - p[k]);
    assert!(!bijectivity::self_intersections(&moved.vertices, &boundary).is_empty());
}

/// A closed UV sphere with `rings` x `segments` quads split into triangles, outward.
fn uv_sphere(rings: usize, segments: usize) -> (Vec<Point>, Vec<[u32; 3]>) {
    let mut v = vec![[0.0, 0.0, 1.0]];
    for r in 1..rings {
        let th = std::f64::consts::PI * r as f64 / rings as f64;
        for s in 0..segments {
            let ph = 2.0 * std::f64::consts::PI * s as f64 / segments as f64;
            v.push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
        }
    }
    v.push([0.0, 0.0, -1.0]);
    let south = (v.len() - 1) as u32;
    let id = |r: usize, s: usize| (1 + (r - 1) * segments + s % segments) as u32;
    let mut t = vec![];
    for s in 0..segments {
        t.push([0, id(1, s), id(1, s + 1)]);
        t.push([south, id(rings - 1, s + 1), id(rings - 1, s)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            t.push([id(r, s), id(r + 1, s), id(r + 1, s + 1)]);
            t.push([id(r, s), id(r + 1, s + 1), id(r, s + 1)]);
        }
    }
    (v, t)
}

#[test]
#[ignore = "timing only: cargo test --release --test bijectivity -- --ignored --nocapture"]
fn timing_100k_triangles() {
    let (v, t) = uv_sphere(180, 280);
    let start = std::time::Instant::now();
    let crossings = bijectivity::self_intersections(&v, &t);
    println!("{} triangles: {:?}, {} crossings", t.len(), start.elapsed(), crossings.len());
    assert!(crossings.is_empty());
}

/// A self-intersecting output fails by default: TetGen -pq1.2Y hand improved with a free
/// boundary (fast method) ends with every tet within K = 5 but its surface moved through
/// itself. The run exits 3, writes nothing, says "self-intersecting" with the number of
/// crossing pairs, and `--best` gets that within-bound map; `--allow-self-intersection`
/// writes it and exits 0 (at fca5a9d this exited 0 without any flag).
#[test]
fn a_result_whose_surface_crosses_itself_fails_unless_allowed() {
    if !common::have_meshing_tools("a_result_whose_surface_crosses_itself_fails_unless_allowed") {
        return;
    }
    use std::process::Command;
    let prefix = common::tetgen_mesh("hand", "pq1.2Y", "bij_require");
    let dir = prefix.parent().unwrap().to_path_buf();
    let run = |out: &std::path::Path, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_tetbound"))
            .arg("improve")
            .arg(&prefix)
            .arg("-o")
            .arg(out)
            .args(["--method", "fast", "-q"])
            .args(extra)
            .output()
            .unwrap()
    };
    let allowed = dir.join("allowed.vtk");
    let o = run(&allowed, &["--allow-self-intersection"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written = tetbound::io::read(&allowed, None).unwrap().mesh;
    let (k, inverted) = common::independent_k(&written);
    assert!(k <= 5.0 && inverted == 0, "K {} inverted {}", k, inverted);
    let boundary = written.topology().boundary;
    let crossings = bijectivity::self_intersections(&written.vertices, &boundary).len();
    assert!(crossings > 0, "this case no longer crosses itself: pick another");

    let refused = dir.join("refused.vtk");
    let best = dir.join("best.vtk");
    let report = dir.join("report.csv");
    let o = run(&refused, &["--best", best.to_str().unwrap(), "--report", report.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{}", stderr);
    assert!(!refused.exists());
    assert!(stderr.contains("self-intersecting") && stderr.contains(&format!("{} pairs", crossings)), "{}", stderr);
    let kept = tetbound::io::read(&best, None).unwrap().mesh;
    assert_eq!(kept.vertices, written.vertices);
    let row = std::fs::read_to_string(&report).unwrap();
    assert!(row.lines().nth(1).unwrap().contains(",self_intersecting,"), "{}", row);
    // the old flag, now the default, is still accepted
    let o = run(&refused, &["--require-bijective"]);
    assert_eq!(o.status.code(), Some(3));

    // a bijective result passes
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cgal/hand-odt.mesh");
    let fine = dir.join("fine.vtk");
    let o = Command::new(env!("CARGO_BIN_EXE_tetbound"))
        .arg("improve")
        .arg(&fixture)
        .arg("-o")
        .arg(&fine)
        .args(["--method", "fast", "-q"])
        .output()
        .unwrap();
    assert!(o.status.success() && fine.exists(), "{}", String::from_utf8_lossy(&o.stderr));
}
