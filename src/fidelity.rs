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

use crate::mesh::Point;
use crate::surface::{axpy, dist2, sub, Surface};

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
    let (forward, r_out) = one_sided(output, triangles, &before, h);
    let (backward, r_in) = one_sided(input, triangles, &after, h);
    let resolution = r_out.max(r_in);
    Fidelity { max_deviation: max / diagonal, mean_deviation: mean / diagonal, hausdorff: forward.max(backward) / diagonal, resolution: resolution / diagonal }
}

/// Distance of every vertex of `triangles` (at `points`) to `surface`, in vertex order.
pub fn vertex_deviations(points: &[Point], triangles: &[[u32; 3]], surface: &Surface) -> Vec<f64> {
    let on = crate::mesh::Mesh::boundary_vertices(triangles, points.len());
    let vertices: Vec<usize> = (0..points.len()).filter(|&v| on[v]).collect();
    vertices.par_iter().map(|&v| surface.nearest(&points[v]).map_or(0.0, |n| n.distance)).collect()
}

/// Largest distance from the samples of `triangles` (at `points`) to `surface`, and the
/// largest sample spacing, for a target spacing `h`.
fn one_sided(points: &[Point], triangles: &[[u32; 3]], surface: &Surface, h: f64) -> (f64, f64) {
    triangles
        .par_iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| points[v as usize]);
            let longest = dist2(&a, &b).max(dist2(&b, &c)).max(dist2(&c, &a)).sqrt();
            let m = ((longest / h).ceil() as usize).clamp(1, MAX_INTERVALS);
            let far = samples(&a, &b, &c, m).iter().map(|p| surface.nearest(p).map_or(0.0, |n| n.distance)).fold(0.0, f64::max);
            (far, longest / m as f64)
        })
        .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)))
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
