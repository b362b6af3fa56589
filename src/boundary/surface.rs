//! The input boundary surface as a geometric object: nearest points on it (an R-tree
//! over its triangles with the exact point-triangle distance), and its sharp features
//! (feature edges, the chains they form, corners) and flat patches.
//!
//! A sliding boundary (`crate::boundary::slide`) keeps each boundary vertex on the part of this
//! surface it started on; the fidelity report (`crate::measure::fidelity`) measures how far an
//! output boundary lies from it.

use rstar::{PointDistance, RTree, RTreeObject, AABB};

use crate::mesh::Point;

/// a - b
pub fn sub(a: &Point, b: &Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a . b
pub fn dot(a: &Point, b: &Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a x b
pub fn cross(a: &Point, b: &Point) -> Point {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// a + s b
pub(crate) fn axpy(a: &Point, s: f64, b: &Point) -> Point {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// |a - b|^2
pub(crate) fn dist2(a: &Point, b: &Point) -> f64 {
    let d = sub(a, b);
    dot(&d, &d)
}

/// The point of segment [a, b] closest to p.
pub(crate) fn closest_on_segment(p: &Point, a: &Point, b: &Point) -> Point {
    let ab = sub(b, a);
    let len2 = dot(&ab, &ab);
    if !(len2 > 0.0) {
        return *a;
    }
    let t = (dot(&sub(p, a), &ab) / len2).clamp(0.0, 1.0);
    axpy(a, t, &ab)
}

/// The point of triangle (a, b, c) closest to p: the orthogonal projection onto the
/// plane when it falls inside the triangle, else the closest point of its three edges.
/// Degenerate triangles fall back to their edges.
pub(crate) fn closest_on_triangle(p: &Point, a: &Point, b: &Point, c: &Point) -> Point {
    let (ab, ac) = (sub(b, a), sub(c, a));
    let n = cross(&ab, &ac);
    let n2 = dot(&n, &n);
    if n2 > 0.0 {
        let ap = sub(p, a);
        // barycentric coordinates of the projection of p: (1 - s - t, s, t)
        let s = dot(&cross(&ap, &ac), &n) / n2;
        let t = dot(&cross(&ab, &ap), &n) / n2;
        if s >= 0.0 && t >= 0.0 && s + t <= 1.0 {
            return axpy(&axpy(a, s, &ab), t, &ac);
        }
    }
    let [ab, bc, ca] = [closest_on_segment(p, a, b), closest_on_segment(p, b, c), closest_on_segment(p, c, a)];
    [bc, ca].into_iter().fold(ab, |best, x| if dist2(p, &x) < dist2(p, &best) { x } else { best })
}

/// One surface triangle in the R-tree.
#[derive(Clone, Debug)]
struct Tri {
    corners: [Point; 3],
    index: usize,
}

impl RTreeObject for Tri {
    type Envelope = AABB<Point>;
    fn envelope(&self) -> AABB<Point> {
        let [a, b, c] = self.corners;
        let lo = std::array::from_fn(|k| a[k].min(b[k]).min(c[k]));
        let hi = std::array::from_fn(|k| a[k].max(b[k]).max(c[k]));
        AABB::from_corners(lo, hi)
    }
}

impl PointDistance for Tri {
    fn distance_2(&self, p: &Point) -> f64 {
        let [a, b, c] = &self.corners;
        dist2(p, &closest_on_triangle(p, a, b, c))
    }
}

/// The nearest point of a surface to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Nearest {
    pub point: Point,
    pub distance: f64,
    /// Index of the triangle it lies on.
    pub triangle: usize,
    /// That triangle's unit normal.
    pub normal: Point,
}

/// A triangle surface with nearest-point queries.
pub(crate) struct Surface {
    tree: RTree<Tri>,
}

impl Surface {
    /// The surface of `triangles` (indices into `vertices`).
    pub fn new(vertices: &[Point], triangles: &[[u32; 3]]) -> Surface {
        let tris = triangles
            .iter()
            .enumerate()
            .map(|(index, t)| Tri { corners: t.map(|v| vertices[v as usize]), index })
            .collect();
        Surface { tree: RTree::bulk_load(tris) }
    }

    /// The point of the surface nearest to p (None for an empty surface).
    pub fn nearest(&self, p: &Point) -> Option<Nearest> {
        let t = self.tree.nearest_neighbor(p)?;
        let [a, b, c] = &t.corners;
        let q = closest_on_triangle(p, a, b, c);
        Some(Nearest { point: q, distance: dist2(p, &q).sqrt(), triangle: t.index, normal: normal(a, b, c).0 })
    }
}

/// Unit normal of triangle (a, b, c) (zero for a degenerate one) and twice its area.
pub fn normal(a: &Point, b: &Point, c: &Point) -> (Point, f64) {
    let n = cross(&sub(b, a), &sub(c, a));
    let len = dot(&n, &n).sqrt();
    if len > 0.0 {
        (n.map(|x| x / len), len)
    } else {
        ([0.0; 3], 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the minimum over a fine barycentric grid.
    fn sampled(p: &Point, a: &Point, b: &Point, c: &Point) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=(n - i) {
                let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
                let q = axpy(&axpy(a, s, &sub(b, a)), t, &sub(c, a));
                best = best.min(dist2(p, &q));
            }
        }
        best.sqrt()
    }

    #[test]
    fn closest_point_matches_brute_force() {
        let mut seed = 12345u64;
        let mut r = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..200 {
            let pts: Vec<Point> = (0..4).map(|_| [r(), r(), r()]).collect();
            let (p, a, b, c) = (&pts[0], &pts[1], &pts[2], &pts[3]);
            let exact = dist2(p, &closest_on_triangle(p, a, b, c)).sqrt();
            let brute = sampled(p, a, b, c);
            // the grid is a superset-free sample, so brute >= exact, and close to it
            assert!(exact <= brute + 1e-12, "exact {} brute {}", exact, brute);
            assert!(brute - exact < 2e-2, "exact {} brute {}", exact, brute);
        }
    }

    #[test]
    fn nearest_on_a_surface_is_the_nearest_triangle() {
        // two triangles of the unit square z = 0, and one far away
        let v = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [5.0, 5.0, 5.0],
            [6.0, 5.0, 5.0],
            [5.0, 6.0, 5.0],
        ];
        let s = Surface::new(&v, &[[0, 1, 2], [0, 2, 3], [4, 5, 6]]);
        let n = s.nearest(&[0.25, 0.75, 0.3]).unwrap();
        assert_eq!(n.triangle, 1);
        assert!((n.distance - 0.3).abs() < 1e-15);
        let n = s.nearest(&[2.0, 0.5, 0.0]).unwrap();
        assert!((n.distance - 1.0).abs() < 1e-15 && (n.point[0] - 1.0).abs() < 1e-15);
    }
}
