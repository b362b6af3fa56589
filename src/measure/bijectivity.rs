//! Global bijectivity of a tet mesh map, by the paper's Theorem 3.
//!
//! Theorem 3 (Aigerman & Lipman 2013, Section 4.3, proof in Appendix B): a simplicial
//! map Psi whose affine pieces all have det B_j > 0 (no tet inverted or flat), and that
//! maps the boundary of the mesh M bijectively onto the boundary of a domain Omega, is a
//! global bijection between M and Omega. On a mesh whose vertices are the map's output,
//! the two hypotheses become checks on the output mesh:
//!
//! 1. every tet is positively oriented (`orient3d > 0`, exactly; a flat tet fails), and
//! 2. the boundary surface is embedded: no two boundary triangles meet except in the
//!    vertex or edge they share in the connectivity.
//!
//! When both hold, the piecewise-affine map from any positively oriented mesh with the
//! same connectivity (e.g. the input) onto this one is a bijection onto the region the
//! boundary encloses (the proof counts pre-images by degree theory: one inside, none
//! outside). `check` runs both; `self_intersections` is the second alone.
//!
//! ## How the surface test works
//! Broad phase: an R-tree (`rstar`) over the triangles' bounding boxes; each triangle
//! queries the boxes that touch its own (in parallel), keeping pairs i < j. Narrow phase,
//! all with the exact predicates of `crate::geom::predicates`, so touching counts and the answer
//! does not depend on rounding:
//! - no shared vertex: a crossing when the closed triangles meet at all;
//! - one shared vertex s: a crossing when they meet anywhere but s;
//! - a shared edge: a crossing when the two are coplanar and on the same side of the edge
//!   (a fold-over); otherwise two triangles through one edge meet only in it;
//! - the same three vertices: always a crossing (the triangles coincide).
//!
//! Vertices are "shared" by index: two vertices at the same point under different
//! indices are a contact, and a contact is a crossing.
//!
//! Degenerate triangles (three exactly collinear corners, including repeated points) are
//! reported as the pair `(i, i)` and take no part in the pair tests: a triangle with no
//! area is not embedded, so the surface already fails, and the pair tests need a plane.
//!
//! Limitation: the test assumes the boundary is a closed 2-manifold (every edge in two
//! boundary triangles, no pinched vertex or edge), as Theorem 3's "boundary of a domain"
//! does. At a pinched edge or vertex the surface can fold into itself touching only what
//! is shared, which this test does not see.
//!
//! Its time on a 100,240-triangle UV sphere (each quad's two triangles are a
//! near-degenerate case for the filter) is measured by `timing_100k_triangles` in
//! `tests/bijectivity.rs`; the figure is in benchmarks/results/tuning.md.

use rayon::prelude::*;
use rstar::{RTree, RTreeObject, AABB};

use crate::geom::predicates::{orient2d, orient3d};
use crate::mesh::{Mesh, Point};

/// Two boundary triangles (indices into the triangle list) that intersect other than in what they share.
/// A degenerate triangle `i` is reported as `(i, i)`.
pub(crate) type Crossing = (usize, usize);

/// The outcome of Theorem 3's test on a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Bijectivity {
    /// No tet inverted or flat, and the boundary surface is embedded.
    pub bijective: bool,
    /// Tets with orient3d <= 0 (exactly).
    pub inverted: usize,
    /// Boundary triangle pairs that cross, sorted (see `self_intersections`).
    pub crossings: Vec<Crossing>,
}

/// Theorem 3's test on a mesh: `boundary` is its boundary triangles (from Mesh::topology().boundary).
/// Assumes `Mesh::validate` passed (indices in range, finite coordinates).
pub fn check(mesh: &Mesh, boundary: &[[u32; 3]]) -> Bijectivity {
    let inverted = inverted_tets(mesh);
    let crossings = self_intersections(&mesh.vertices, boundary);
    Bijectivity { bijective: inverted == 0 && crossings.is_empty(), inverted, crossings }
}

/// Number of tets whose exact orientation is not positive (det B_j <= 0 in the paper).
pub(crate) fn inverted_tets(mesh: &Mesh) -> usize {
    (0..mesh.tets.len())
        .into_par_iter()
        .filter(|&t| {
            let [a, b, c, d] = mesh.tet_points(t);
            !(orient3d(a, b, c, d) > 0.0)
        })
        .count()
}

/// Pairs of triangles that intersect improperly, sorted, deterministic whatever the thread count.
pub fn self_intersections(vertices: &[Point], triangles: &[[u32; 3]]) -> Vec<Crossing> {
    let corners: Vec<[Point; 3]> = triangles.iter().map(|t| t.map(|v| vertices[v as usize])).collect();
    let degenerate: Vec<bool> = corners.par_iter().map(is_degenerate).collect();
    let tree = RTree::bulk_load(
        (0..triangles.len()).filter(|&i| !degenerate[i]).map(|i| TriangleBox::new(i, &corners[i])).collect(),
    );
    let mut out: Vec<Crossing> = (0..triangles.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            if degenerate[i] {
                return vec![(i, i)];
            }
            let query = TriangleBox::new(i, &corners[i]).envelope;
            tree.locate_in_envelope_intersecting(&query)
                .map(|other| other.index)
                .filter(|&j| j > i && cross(triangles[i], triangles[j], &corners[i], &corners[j]))
                .map(|j| (i, j))
                .collect()
        })
        .collect();
    out.sort_unstable();
    out
}

/// A triangle's bounding box in the R-tree, with the triangle's index. The box is the
/// exact min/max of its corners, so touching triangles have touching boxes.
struct TriangleBox {
    index: usize,
    envelope: AABB<Point>,
}

impl TriangleBox {
    fn new(index: usize, t: &[Point; 3]) -> TriangleBox {
        let lo = [0, 1, 2].map(|k| t[0][k].min(t[1][k]).min(t[2][k]));
        let hi = [0, 1, 2].map(|k| t[0][k].max(t[1][k]).max(t[2][k]));
        TriangleBox { index, envelope: AABB::from_corners(lo, hi) }
    }
}

impl RTreeObject for TriangleBox {
    type Envelope = AABB<Point>;
    fn envelope(&self) -> AABB<Point> {
        self.envelope
    }
}

/// The narrow phase for two non-degenerate triangles given by vertex indices `ti`, `tj`
/// and corner points `p`, `q`: do they meet other than in what they share?
fn cross(ti: [u32; 3], tj: [u32; 3], p: &[Point; 3], q: &[Point; 3]) -> bool {
    let mut shared = [(0, 0); 3];
    let mut n = 0;
    for (a, &v) in ti.iter().enumerate() {
        if let Some(b) = tj.iter().position(|&w| w == v) {
            shared[n] = (a, b);
            n += 1;
        }
    }
    match &shared[..n] {
        [] => triangles_meet(p, q),
        [(a, b)] => meet_beyond_vertex(&rotate(p, *a), &rotate(q, *b)),
        [(a0, b0), (a1, b1)] => {
            // the corner of each triangle that is not on the shared edge
            let (a, b) = (3 - a0 - a1, 3 - b0 - b1);
            fold_over(p[*a0], p[*a1], p[a], q[b])
        }
        _ => true,
    }
}

/// The triangle's corners starting from corner `k` (same cyclic order).
fn rotate(t: &[Point; 3], k: usize) -> [Point; 3] {
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

/// The sign of x as -1, 0 or 1 (f64::signum maps +0 to 1, which is not what a predicate means).
fn sign(x: f64) -> i32 {
    (x > 0.0) as i32 - (x < 0.0) as i32
}

/// Three exactly collinear corners: every coordinate projection has zero signed area,
/// i.e. the cross product (b - a) x (c - a) is exactly zero.
fn is_degenerate(t: &[Point; 3]) -> bool {
    (0..3).all(|k| orient2d(drop_axis(t[0], k), drop_axis(t[1], k), drop_axis(t[2], k)) == 0.0)
}

/// The point with coordinate `k` removed: an exact projection onto a coordinate plane.
fn drop_axis(p: Point, k: usize) -> [f64; 2] {
    match k {
        0 => [p[1], p[2]],
        1 => [p[2], p[0]],
        _ => [p[0], p[1]],
    }
}

/// The coordinate to drop so that a non-degenerate triangle projects to a non-degenerate
/// one: the axis where its normal has the largest component. The components are the
/// exact-sign projected areas, so the chosen one is never zero. The projection preserves
/// orientation up to one global sign for everything in the triangle's plane.
fn projection_axis(t: &[Point; 3]) -> usize {
    let area = |k: usize| orient2d(drop_axis(t[0], k), drop_axis(t[1], k), drop_axis(t[2], k)).abs();
    let (a0, a1, a2) = (area(0), area(1), area(2));
    if a0 >= a1 && a0 >= a2 {
        0
    } else if a1 >= a2 {
        1
    } else {
        2
    }
}

/// Closed triangles with no shared vertex meet: some edge of one meets the other. (The
/// intersection of two triangles is convex and, along any line, ends on an edge of one of
/// them; if it is a whole coplanar region, its corners lie on edges too.)
fn triangles_meet(p: &[Point; 3], q: &[Point; 3]) -> bool {
    (0..3).any(|k| segment_meets_triangle(p[k], p[(k + 1) % 3], q))
        || (0..3).any(|k| segment_meets_triangle(q[k], q[(k + 1) % 3], p))
}

/// Closed segment xy meets the closed non-degenerate triangle t.
fn segment_meets_triangle(x: Point, y: Point, t: &[Point; 3]) -> bool {
    let sx = sign(orient3d(t[0], t[1], t[2], x));
    let sy = sign(orient3d(t[0], t[1], t[2], y));
    if sx == 0 && sy == 0 {
        let k = projection_axis(t);
        let t2 = t.map(|p| drop_axis(p, k));
        return segment_meets_triangle_2d(drop_axis(x, k), drop_axis(y, k), &t2);
    }
    if sx == sy {
        return false;
    }
    // the line xy crosses the plane once; it hits t iff it passes on the same side
    // (or on) each of t's edges
    let s = [0, 1, 2].map(|k| sign(orient3d(x, y, t[k], t[(k + 1) % 3])));
    !(s.contains(&1) && s.contains(&-1))
}

/// Closed segment xy meets closed triangle t in the plane: an end inside, or a crossing
/// with an edge.
fn segment_meets_triangle_2d(x: [f64; 2], y: [f64; 2], t: &[[f64; 2]; 3]) -> bool {
    point_in_triangle_2d(x, t)
        || point_in_triangle_2d(y, t)
        || (0..3).any(|k| segments_meet_2d(x, y, t[k], t[(k + 1) % 3]))
}

/// x lies in the closed non-degenerate triangle t: not strictly on both sides of edges.
fn point_in_triangle_2d(x: [f64; 2], t: &[[f64; 2]; 3]) -> bool {
    let s = [0, 1, 2].map(|k| sign(orient2d(t[k], t[(k + 1) % 3], x)));
    !(s.contains(&1) && s.contains(&-1))
}

/// Closed segments ab and cd (each of positive length) meet in the plane.
fn segments_meet_2d(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (o1, o2) = (sign(orient2d(a, b, c)), sign(orient2d(a, b, d)));
    let (o3, o4) = (sign(orient2d(c, d, a)), sign(orient2d(c, d, b)));
    if o1 == 0 && o2 == 0 {
        // all four on one line, where lexicographic order is the order along the line
        let lo = |p: [f64; 2], q: [f64; 2]| if lex_le(p, q) { p } else { q };
        let hi = |p: [f64; 2], q: [f64; 2]| if lex_le(p, q) { q } else { p };
        return lex_le(lo(a, b), hi(c, d)) && lex_le(lo(c, d), hi(a, b));
    }
    o1 * o2 <= 0 && o3 * o4 <= 0
}

/// Lexicographic p <= q.
fn lex_le(p: [f64; 2], q: [f64; 2]) -> bool {
    p[0] < q[0] || (p[0] == q[0] && p[1] <= q[1])
}

/// Triangles p = (s, a, b) and q = (s, c, d) sharing only the vertex s meet elsewhere
/// iff the edge opposite s of one meets the other. Why: take a common point X != s and
/// the ray from s through X. It leaves p at a point X1 of p's boundary other than s,
/// which is on ab (were it inside side sa, the ray would run along sa and leave at a),
/// and likewise leaves q at X2 on cd. Both triangles hold the segment from s to the
/// nearer of X1, X2, so that point is on one opposite edge and in the other triangle.
/// This holds for coplanar triangles as well.
fn meet_beyond_vertex(p: &[Point; 3], q: &[Point; 3]) -> bool {
    segment_meets_triangle(p[1], p[2], q) || segment_meets_triangle(q[1], q[2], p)
}

/// Triangles (e0, e1, a) and (e0, e1, b) sharing the edge e0 e1 overlap beyond it iff
/// they are coplanar with a and b on the same side of the edge line.
fn fold_over(e0: Point, e1: Point, a: Point, b: Point) -> bool {
    if orient3d(e0, e1, a, b) != 0.0 {
        return false;
    }
    let k = projection_axis(&[e0, e1, a]);
    let side = |x: Point| sign(orient2d(drop_axis(e0, k), drop_axis(e1, k), drop_axis(x, k)));
    side(a) == side(b)
}
