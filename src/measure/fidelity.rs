//! Shape fidelity: how far an output boundary lies from the input's, relative to the
//! input's bounding-box diagonal, for every boundary mode.
//!
//! - vertex deviation: the distance from each output boundary vertex to the input
//!   boundary surface (exact point-triangle distance, R-tree accelerated); max and mean;
//! - the symmetric Hausdorff distance between the two boundary surfaces, sampled: each
//!   triangle of either surface is split into four again and again (`subdividing`)
//!   until a piece provably cannot raise the largest distance found, or its edges are at
//!   most `SPACING` x the bounding-box diagonal (at most `MAX_INTERVALS` pieces per
//!   edge), and each sample's distance to the other surface is exact. The sampled value is
//!   a lower bound of the true Hausdorff distance, short of it by at most `resolution`
//!   (the longest edge of a piece that was not skipped), because the distance to a
//!   surface is 1-Lipschitz. The same method serves two surfaces with their own
//!   triangles (`fidelity_between`) and one triangulation at two positions (`fidelity`).

use rayon::prelude::*;

use crate::boundary::surface::{axpy, closest_on_triangle, dist2, sub, Surface};
use crate::mesh::Point;

/// Target spacing of the Hausdorff samples, relative to the bounding-box diagonal.
pub(crate) const SPACING: f64 = 1e-3;

/// At most this many grid intervals per triangle edge.
pub(crate) const MAX_INTERVALS: usize = 32;

/// Fidelity of an output boundary to the input's; lengths over the bounding-box diagonal.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Fidelity {
    /// Largest distance of an output boundary vertex to the input surface.
    pub max_deviation: f64,
    /// Mean of those distances.
    pub mean_deviation: f64,
    /// Sampled symmetric Hausdorff distance between input and output boundaries.
    pub hausdorff: f64,
    /// Largest spacing between Hausdorff samples: the true value lies within this of it.
    pub resolution: f64,
}

/// Fidelity of the boundary `triangles` at positions `output` to the same triangles at
/// positions `input`; `diagonal` normalises the lengths.
///
/// A triangle whose corners all moved at most as far as the largest corner distance
/// already found cannot raise the maximum (each of its points lies within that distance
/// of the same barycentric point of its twin on the other surface), so it is skipped
/// without a query; the others are subdivided. (A fixed grid on the triangles not skipped
/// took 3-13 times as long where every triangle moves, as on sliding runs, with a coarser
/// resolution: benchmarks/results/tuning.md.)
pub fn fidelity(input: &[Point], output: &[Point], triangles: &[[u32; 3]], diagonal: f64) -> Fidelity {
    measured((input, triangles), (output, triangles), diagonal, |before, after, h, max, back| {
        (one_way(output, input, triangles, before, h, max), one_way(input, output, triangles, after, h, back))
    })
}

/// One direction of `fidelity`: the largest distance from the `triangles` at `points` to
/// `surface` (the same triangles at `other`), and the resolution, for a target spacing `h`;
/// `corners` is the largest distance of a corner to `surface`, a sample value already
/// known. Triangles whose corners moved at most that far between `other` and `points` are
/// skipped, the others subdivided.
fn one_way(
    points: &[Point],
    other: &[Point],
    triangles: &[[u32; 3]],
    surface: &Surface,
    h: f64,
    corners: f64,
) -> (f64, f64) {
    let moved = |t: &&[u32; 3]| t.iter().map(|&v| dist2(&points[v as usize], &other[v as usize])).fold(0.0, f64::max);
    let moving: Vec<[u32; 3]> = triangles.iter().filter(|t| moved(t) > corners * corners).copied().collect();
    subdividing((points, &moving), (other, triangles), surface, h, corners)
}

/// Fidelity of one boundary surface to another that need not share its triangles or
/// vertices (a remeshed output, another tool's): the output's vertices against the input
/// surface, and the Hausdorff distance sampled by subdividing each triangle as needed.
pub(crate) fn fidelity_between(
    (input, input_triangles): (&[Point], &[[u32; 3]]),
    (output, output_triangles): (&[Point], &[[u32; 3]]),
    diagonal: f64,
) -> Fidelity {
    let (from_output, from_input) = ((output, output_triangles), (input, input_triangles));
    measured(from_input, from_output, diagonal, |before, after, h, max, back| {
        (subdividing(from_output, from_input, before, h, max), subdividing(from_input, from_output, after, h, back))
    })
}

/// The vertex deviations of `output` against `input`, and the Hausdorff distance from
/// `one_sided_pair`: given both surfaces, the sample spacing and the largest corner
/// distance each way, it returns each way's (distance, resolution).
fn measured(
    (input, input_triangles): (&[Point], &[[u32; 3]]),
    (output, output_triangles): (&[Point], &[[u32; 3]]),
    diagonal: f64,
    one_sided_pair: impl FnOnce(&Surface, &Surface, f64, f64, f64) -> ((f64, f64), (f64, f64)),
) -> Fidelity {
    if input_triangles.is_empty() || output_triangles.is_empty() || !(diagonal > 0.0) {
        return Fidelity::default();
    }
    let before = Surface::new(input, input_triangles);
    let after = Surface::new(output, output_triangles);
    let deviations = vertex_deviations(output, output_triangles, &before);
    let mean = deviations.iter().sum::<f64>() / deviations.len() as f64;
    let max = deviations.iter().copied().fold(0.0, f64::max);
    let h = SPACING * diagonal;
    let back_corners = vertex_deviations(input, input_triangles, &after).into_iter().fold(0.0, f64::max);
    let ((forward, r_out), (backward, r_in)) = one_sided_pair(&before, &after, h, max, back_corners);
    Fidelity {
        max_deviation: max / diagonal,
        mean_deviation: mean / diagonal,
        hausdorff: forward.max(backward) / diagonal,
        resolution: r_out.max(r_in) / diagonal,
    }
}

/// Distance of every vertex of `triangles` (at `points`) to `surface`, in vertex order.
pub(crate) fn vertex_deviations(points: &[Point], triangles: &[[u32; 3]], surface: &Surface) -> Vec<f64> {
    let on = crate::mesh::Mesh::boundary_vertices(triangles, points.len());
    let vertices: Vec<usize> = (0..points.len()).filter(|&v| on[v]).collect();
    vertices.par_iter().map(|&v| surface.nearest(&points[v]).map_or(0.0, |n| n.distance)).collect()
}

/// Largest distance from the points of the triangles `from` to `surface` (the triangles
/// `to`), and the resolution, for a target spacing `h`; `corners` is the largest distance
/// of a corner of `from` to `surface`. For two surfaces with their own triangles.
///
/// Each triangle T is split into four at its edge midpoints, again and again, until a
/// piece provably cannot raise the maximum or its edges are at most `h` (at most
/// `MAX_INTERVALS` pieces along an edge). The proof: the distance to one triangle J is
/// convex, so over a piece it is largest at a corner, and the distance to the surface is
/// at most that; with J the triangle nearest to one of the piece's corners, a piece whose
/// corners all lie within the largest distance found so far of J cannot raise it. A
/// refined copy of a surface is so skipped whole, and pieces of a coarser one are split
/// only along the other's edges. The samples are the pieces' corners; the result is a
/// lower bound of the one-sided Hausdorff distance, short of it by at most the resolution
/// (the longest edge of a piece that was not skipped).
fn subdividing(
    (points, triangles): (&[Point], &[[u32; 3]]),
    (at, to): (&[Point], &[[u32; 3]]),
    surface: &Surface,
    h: f64,
    corners: f64,
) -> (f64, f64) {
    let pieces = Pieces { surface, at, to, h };
    triangles
        .par_iter()
        .map(|t| {
            let p = t.map(|v| points[v as usize]);
            pieces.farthest(p, p.map(|q| pieces.nearest(&q)), 0, corners)
        })
        .reduce(|| (corners, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)))
}

/// The recursion of `subdividing`: the surface (the triangles `to` at `at`) and the
/// target spacing.
struct Pieces<'a> {
    surface: &'a Surface,
    at: &'a [Point],
    to: &'a [[u32; 3]],
    h: f64,
}

impl Pieces<'_> {
    /// Distance of `p` to the surface, and the index of the nearest triangle.
    fn nearest(&self, p: &Point) -> (f64, Option<usize>) {
        self.surface.nearest(p).map_or((0.0, None), |n| (n.distance, Some(n.triangle)))
    }

    /// Distance of `q` to triangle `j` of the surface.
    fn to_triangle(&self, j: usize, q: &Point) -> f64 {
        let [e, f, g] = self.to[j].map(|v| self.at[v as usize]);
        dist2(q, &closest_on_triangle(q, &e, &f, &g)).sqrt()
    }

    /// The farthest sample over the piece with corners `p` (their distances and nearest
    /// triangles `d`), at least `worst`, and the longest edge of a piece that was sampled.
    fn farthest(&self, p: [Point; 3], d: [(f64, Option<usize>); 3], level: u32, worst: f64) -> (f64, f64) {
        let worst = d.iter().map(|x| x.0).fold(worst, f64::max);
        let bound = d
            .iter()
            .filter_map(|x| x.1)
            .map(|j| p.iter().map(|q| self.to_triangle(j, q)).fold(0.0, f64::max))
            .fold(f64::INFINITY, f64::min);
        // a piece that cannot exceed the largest distance found by more than the target
        // spacing needs no samples: the resolution covers it
        if bound <= worst + self.h {
            return (worst, (bound - worst).max(0.0));
        }
        let longest = dist2(&p[0], &p[1]).max(dist2(&p[1], &p[2])).max(dist2(&p[2], &p[0])).sqrt();
        if longest <= self.h || 1 << level >= MAX_INTERVALS {
            return (worst, longest);
        }
        let mid = |a: &Point, b: &Point| axpy(a, 0.5, &sub(b, a));
        let m = [mid(&p[1], &p[2]), mid(&p[2], &p[0]), mid(&p[0], &p[1])];
        let dm = m.map(|q| self.nearest(&q));
        let mut out = (worst, 0.0_f64);
        for (q, e) in [
            ([p[0], m[2], m[1]], [d[0], dm[2], dm[1]]),
            ([m[2], p[1], m[0]], [dm[2], d[1], dm[0]]),
            ([m[1], m[0], p[2]], [dm[1], dm[0], d[2]]),
            (m, dm),
        ] {
            let r = self.farthest(q, e, level + 1, out.0);
            out = (out.0.max(r.0), out.1.max(r.1));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The barycentric grid of triangle (a, b, c) with m intervals per edge.
    fn samples(a: &Point, b: &Point, c: &Point, m: usize) -> Vec<Point> {
        let (ab, ac) = (sub(b, a), sub(c, a));
        let mut out = Vec::with_capacity((m + 1) * (m + 2) / 2);
        for i in 0..=m {
            for j in 0..=(m - i) {
                out.push(axpy(&axpy(a, i as f64 / m as f64, &ab), j as f64 / m as f64, &ac));
            }
        }
        out
    }

    /// A closed surface: the boundary of a regular-ish octahedron scaled by `s`.
    fn octahedron(s: f64) -> (Vec<Point>, Vec<[u32; 3]>) {
        let v = vec![[s, 0.0, 0.0], [-s, 0.0, 0.0], [0.0, s, 0.0], [0.0, -s, 0.0], [0.0, 0.0, s], [0.0, 0.0, -s]];
        let t = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
        (v, t)
    }

    #[test]
    fn unchanged_surface_has_zero_distances() {
        let (v, t) = octahedron(1.0);
        let f = fidelity(&v, &v, &t, 2.0);
        assert_eq!((f.max_deviation, f.mean_deviation, f.hausdorff), (0.0, 0.0, 0.0));
    }

    /// The sampled symmetric distance by linear scan over every triangle's full grid, with
    /// no R-tree and no skipping, and its resolution (the grid's largest spacing).
    fn brute_hausdorff(a: &[Point], b: &[Point], t: &[[u32; 3]], h: f64) -> (f64, f64) {
        let (x, y) = (brute_one_sided((b, t), (a, t), h), brute_one_sided((a, t), (b, t), h));
        (x.0.max(y.0), x.1.max(y.1))
    }

    /// `fidelity` and the brute force are lower bounds of the same distance, each within
    /// its resolution of it: they differ by at most the larger resolution, and `fidelity`'s
    /// is no coarser than the grid's or the target spacing.
    fn agrees_with_brute_force(f: &Fidelity, brute: (f64, f64), diagonal: f64) {
        let (b, rb) = (brute.0 / diagonal, brute.1 / diagonal);
        assert!((f.hausdorff - b).abs() <= f.resolution.max(rb) + 1e-15, "{:?} vs brute force {} ({})", f, b, rb);
        assert!(f.resolution <= rb.max(SPACING) + 1e-15, "{:?} vs the grid's resolution {}", f, rb);
    }

    #[test]
    fn the_sampled_hausdorff_distance_agrees_with_brute_force() {
        // a 12 x 12 grid of the unit square, two triangles per cell; one vertex lifted far,
        // a few nudged, most unmoved
        let n = 12;
        let mut a = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                a.push([i as f64 / n as f64, j as f64 / n as f64, 0.0]);
            }
        }
        let id = |i: usize, j: usize| (i * (n + 1) + j) as u32;
        let mut t = Vec::new();
        for i in 0..n {
            for j in 0..n {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let diagonal = 2f64.sqrt();
        let mut b = a.clone();
        b[id(6, 6) as usize][2] = 0.3;
        b[id(2, 9) as usize][0] += 2e-3;
        b[id(10, 3) as usize][2] -= 5e-3;
        let f = fidelity(&a, &b, &t, diagonal);
        agrees_with_brute_force(&f, brute_hausdorff(&a, &b, &t, SPACING * diagonal), diagonal);
        assert!(f.hausdorff > 0.2 / diagonal, "{:?}", f);
        // a bumpy surface, every vertex moved a little at random and a few more: the
        // farthest sample need not be a corner
        let mut rng = crate::linalg::test_util::Rng::new(7);
        let bumpy: Vec<Point> =
            a.iter().map(|p| [p[0], p[1], 0.05 * (9.0 * p[0]).sin() * (7.0 * p[1]).cos()]).collect();
        let moved: Vec<Point> = bumpy
            .iter()
            .enumerate()
            .map(|(v, p)| {
                let s = if v % 17 == 0 { 2e-2 } else { 1e-3 };
                [p[0] + s * rng.range(-1.0, 1.0), p[1] + s * rng.range(-1.0, 1.0), p[2] + s * rng.range(-1.0, 1.0)]
            })
            .collect();
        let f = fidelity(&bumpy, &moved, &t, diagonal);
        agrees_with_brute_force(&f, brute_hausdorff(&bumpy, &moved, &t, SPACING * diagonal), diagonal);
    }

    /// A tent (two slopes meeting at a ridge, x along the ridge) whose ridge vertex at x = 0
    /// slides down a slope, staying on the surface: every corner of the moved surface lies
    /// on the tent (distance 0), but the triangles from that vertex over the ridge cut below
    /// it. `one_way` must find that interior distance (brute force, within the resolution),
    /// not skip those triangles as unmoved.
    #[test]
    fn a_triangle_whose_corners_stay_on_the_surface_can_still_leave_it() {
        let tent: Vec<Point> =
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.5, 0.5], [1.0, 0.5, 0.5]];
        let t = vec![[0, 1, 5], [0, 5, 4], [4, 5, 3], [4, 3, 2]];
        let mut slid = tent.clone();
        slid[4] = [0.0, 0.25, 0.25];
        let surface = Surface::new(&tent, &t);
        let corners = vertex_deviations(&slid, &t, &surface).into_iter().fold(0.0, f64::max);
        assert!(corners < 1e-15, "a corner left the tent: {}", corners);
        let h = 0.01;
        let ours = one_way(&slid, &tent, &t, &surface, h, corners);
        let brute = brute_one_sided((&slid, &t), (&tent, &t), h);
        assert!(brute.0 > 0.1, "{:?}", brute);
        assert!((ours.0 - brute.0).abs() <= ours.1.max(brute.1) + 1e-15, "{:?} vs brute force {:?}", ours, brute);
    }

    #[test]
    fn scaled_octahedron_matches_closed_form() {
        // The octahedron |x|+|y|+|z| = 1 scaled by 1.1: its vertices lie 0.1 beyond the
        // original's vertices, and the farthest point of either surface from the other is
        // such a vertex, so every distance is closed form.
        let (v, t) = octahedron(1.0);
        let (w, _) = octahedron(1.1);
        let f = fidelity(&v, &w, &t, 1.0);
        assert!((f.max_deviation - 0.1).abs() < 1e-15, "{:?}", f);
        assert!((f.mean_deviation - 0.1).abs() < 1e-15, "{:?}", f);
        assert!((f.hausdorff - 0.1).abs() < 1e-15, "{:?}", f);
    }

    /// An n x n grid of the unit square at height z, two triangles per cell, the cell
    /// diagonals along `flip`'s direction.
    fn grid(n: usize, z: impl Fn(f64, f64) -> f64, flip: bool) -> (Vec<Point>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
                v.push([x, y, z(x, y)]);
            }
        }
        let id = |i: usize, j: usize| (i * (n + 1) + j) as u32;
        let mut t = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if flip {
                    t.extend([[a, b, d], [b, c, d]]);
                } else {
                    t.extend([[a, b, c], [a, c, d]]);
                }
            }
        }
        (v, t)
    }

    /// The one-sided grid samples of `from` against the surface `to`, by linear scan:
    /// the largest distance and the largest sample spacing.
    fn brute_one_sided((a, ta): (&[Point], &[[u32; 3]]), (b, tb): (&[Point], &[[u32; 3]]), h: f64) -> (f64, f64) {
        let (mut worst, mut spacing) = (0.0_f64, 0.0_f64);
        for tri in ta {
            let [p, q, r] = tri.map(|v| a[v as usize]);
            let longest = dist2(&p, &q).max(dist2(&q, &r)).max(dist2(&r, &p)).sqrt();
            let m = ((longest / h).ceil() as usize).clamp(1, MAX_INTERVALS);
            spacing = spacing.max(longest / m as f64);
            for x in samples(&p, &q, &r, m) {
                let d = tb
                    .iter()
                    .map(|u| {
                        let [e, f, g] = u.map(|v| b[v as usize]);
                        dist2(&x, &closest_on_triangle(&x, &e, &f, &g)).sqrt()
                    })
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
        }
        (worst, spacing)
    }

    #[test]
    fn surfaces_with_their_own_triangles() {
        // the flat square as two triangles against a finer grid lifted by 0.05: every
        // distance is 0.05 (closed form)
        let (a, ta) = grid(1, |_, _| 0.0, false);
        let (b, tb) = grid(7, |_, _| 0.05, true);
        let f = fidelity_between((&a, &ta), (&b, &tb), 1.0);
        for d in [f.max_deviation, f.mean_deviation, f.hausdorff] {
            assert!((d - 0.05).abs() < 1e-15, "{:?}", f);
        }
        // both sampled values are lower bounds within their resolution of the same true
        // distance, so they differ by at most the larger resolution
        // distance, and the resolution no coarser than the grid's or the target spacing
        let agree = |(x, rx): (f64, f64), (y, ry): (f64, f64), h: f64| {
            assert!((x - y).abs() <= rx.max(ry) + 1e-15, "{} (resolution {}) vs brute force {} ({})", x, rx, y, ry);
            assert!(rx <= ry.max(h) + 1e-15, "resolution {} vs the grid's {} at spacing {}", rx, ry, h);
        };
        // the flat square above a spike: the farthest point of the square lies inside a
        // triangle, over the spike, where no corner is (skipping too much would give 0)
        let spike = |x: f64, y: f64| if (x - 0.5).abs() < 1e-9 && (y - 0.5).abs() < 1e-9 { -0.3 } else { 0.0 };
        let (c, tc) = grid(12, spike, false);
        let h = 0.01;
        let ours = subdividing((&a, &ta), (&c, &tc), &Surface::new(&c, &tc), h, 0.0);
        let brute = brute_one_sided((&a, &ta), (&c, &tc), h);
        assert!(brute.0 > 0.05, "{:?}", brute);
        agree(ours, brute, h);
        // two bumpy surfaces sampled differently, both ways
        let bump = |x: f64, y: f64| 0.04 * (8.0 * x).sin() * (5.0 * y).cos();
        let (a, ta) = grid(9, bump, false);
        let (b, tb) = grid(13, |x, y| bump(x, y) + 0.01 * x, true);
        let diagonal = 2f64.sqrt();
        let (sa, sb) = (Surface::new(&a, &ta), Surface::new(&b, &tb));
        let h = 0.01;
        agree(subdividing((&a, &ta), (&b, &tb), &sb, h, 0.0), brute_one_sided((&a, &ta), (&b, &tb), h), h);
        agree(subdividing((&b, &tb), (&a, &ta), &sa, h, 0.0), brute_one_sided((&b, &tb), (&a, &ta), h), h);
        let f = fidelity_between((&a, &ta), (&b, &tb), diagonal);
        assert!(f.hausdorff > 0.0 && f.max_deviation <= f.hausdorff, "{:?}", f);
        // on shared triangles it agrees with `fidelity`
        let moved: Vec<Point> = a.iter().map(|p| [p[0], p[1], p[2] + 0.02 * p[0] * p[1]]).collect();
        let (x, y) = (fidelity_between((&a, &ta), (&moved, &ta), diagonal), fidelity(&a, &moved, &ta, diagonal));
        agree((x.hausdorff, x.resolution), (y.hausdorff, y.resolution), SPACING * diagonal);
        assert_eq!((x.max_deviation, x.mean_deviation), (y.max_deviation, y.mean_deviation));
    }
}
