//! Shape fidelity: how far an output boundary lies from the input's, relative to the
//! input's bounding-box diagonal, for every boundary mode.
//!
//! - vertex deviation: the distance from each output boundary vertex to the input
//!   boundary surface (exact point-triangle distance, R-tree accelerated); max and mean;
//! - the symmetric Hausdorff distance between the two boundary surfaces, sampled: each
//!   triangle of either surface contributes the points of a barycentric grid (its
//!   corners, points along its edges and inside) fine enough that samples lie at most
//!   `SPACING` x the bounding-box diagonal apart (at most `MAX_INTERVALS` intervals per
//!   edge), and each sample's distance to the other surface is exact. The sampled value is
//!   a lower bound of the true Hausdorff distance, short of it by at most `resolution`
//!   (the largest sample spacing), because the distance to a surface is 1-Lipschitz.

use rayon::prelude::*;

use crate::boundary::surface::{axpy, dist2, sub, Surface};
use crate::mesh::Point;

/// Target spacing of the Hausdorff samples, relative to the bounding-box diagonal.
pub const SPACING: f64 = 1e-3;

/// At most this many grid intervals per triangle edge.
pub const MAX_INTERVALS: usize = 32;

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
pub fn fidelity(input: &[Point], output: &[Point], triangles: &[[u32; 3]], diagonal: f64) -> Fidelity {
    if triangles.is_empty() || !(diagonal > 0.0) {
        return Fidelity::default();
    }
    let before = Surface::new(input, triangles);
    let after = Surface::new(output, triangles);
    let deviations = vertex_deviations(output, triangles, &before);
    let mean = deviations.iter().sum::<f64>() / deviations.len() as f64;
    let max = deviations.iter().copied().fold(0.0, f64::max);
    let h = SPACING * diagonal;
    let back_corners = vertex_deviations(input, triangles, &after).into_iter().fold(0.0, f64::max);
    let (forward, r_out) = one_sided(output, input, triangles, &before, h, max);
    let (backward, r_in) = one_sided(input, output, triangles, &after, h, back_corners);
    let resolution = r_out.max(r_in);
    Fidelity {
        max_deviation: max / diagonal,
        mean_deviation: mean / diagonal,
        hausdorff: forward.max(backward) / diagonal,
        resolution: resolution / diagonal,
    }
}

/// Distance of every vertex of `triangles` (at `points`) to `surface`, in vertex order.
pub fn vertex_deviations(points: &[Point], triangles: &[[u32; 3]], surface: &Surface) -> Vec<f64> {
    let on = crate::mesh::Mesh::boundary_vertices(triangles, points.len());
    let vertices: Vec<usize> = (0..points.len()).filter(|&v| on[v]).collect();
    vertices.par_iter().map(|&v| surface.nearest(&points[v]).map_or(0.0, |n| n.distance)).collect()
}

/// Largest distance from the samples of `triangles` (at `points`) to `surface` (the same
/// triangles at `other`), and the largest sample spacing, for a target spacing `h`.
/// `corners` is the largest distance of a triangle corner to `surface`, a sample value
/// already known. A triangle whose corners all moved at most that far between `points` and
/// `other` cannot raise the maximum (each of its samples lies within that distance of the
/// same barycentric point of its twin on `surface`), so its samples are not queried: the
/// result is the same as querying them all.
fn one_sided(
    points: &[Point],
    other: &[Point],
    triangles: &[[u32; 3]],
    surface: &Surface,
    h: f64,
    corners: f64,
) -> (f64, f64) {
    triangles
        .par_iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| points[v as usize]);
            let longest = dist2(&a, &b).max(dist2(&b, &c)).max(dist2(&c, &a)).sqrt();
            let m = ((longest / h).ceil() as usize).clamp(1, MAX_INTERVALS);
            let moved = t.iter().map(|&v| dist2(&points[v as usize], &other[v as usize])).fold(0.0, f64::max).sqrt();
            let far = if moved <= corners {
                corners
            } else {
                samples(&a, &b, &c, m)
                    .iter()
                    .map(|p| surface.nearest(p).map_or(0.0, |n| n.distance))
                    .fold(corners, f64::max)
            };
            (far, longest / m as f64)
        })
        .reduce(|| (corners, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)))
}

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

#[cfg(test)]
mod tests {
    use super::*;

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

    /// The sampled one-sided distances by linear scan over every triangle, with no R-tree and
    /// no skipping: what `fidelity` must equal.
    fn brute_hausdorff(a: &[Point], b: &[Point], t: &[[u32; 3]], h: f64) -> f64 {
        let one = |from: &[Point], to: &[Point]| {
            let mut worst: f64 = 0.0;
            for tri in t {
                let [p, q, r] = tri.map(|v| from[v as usize]);
                let longest = dist2(&p, &q).max(dist2(&q, &r)).max(dist2(&r, &p)).sqrt();
                let m = ((longest / h).ceil() as usize).clamp(1, MAX_INTERVALS);
                for x in samples(&p, &q, &r, m) {
                    let d = t
                        .iter()
                        .map(|u| {
                            let [e, f, g] = u.map(|v| to[v as usize]);
                            dist2(&x, &crate::boundary::surface::closest_on_triangle(&x, &e, &f, &g)).sqrt()
                        })
                        .fold(f64::INFINITY, f64::min);
                    worst = worst.max(d);
                }
            }
            worst
        };
        one(b, a).max(one(a, b))
    }

    #[test]
    fn skipping_triangles_that_barely_moved_changes_nothing() {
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
        let brute = brute_hausdorff(&a, &b, &t, SPACING * diagonal) / diagonal;
        assert!((f.hausdorff - brute).abs() <= 1e-15, "{} vs brute force {}", f.hausdorff, brute);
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
        let brute = brute_hausdorff(&bumpy, &moved, &t, SPACING * diagonal) / diagonal;
        assert!((f.hausdorff - brute).abs() <= 1e-15, "{} vs brute force {}", f.hausdorff, brute);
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
}
