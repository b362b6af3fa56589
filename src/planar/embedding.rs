//! Whether a planar map is injective (Theorem 3 in 2D): no triangle inverted, and its
//! boundary edges, as segments in the plane, cross or touch nowhere but at shared
//! vertices. Exact: orient2d on the doubles.

use crate::geom::predicates::orient2d_exact;

/// Pairs of boundary edges (indices into `edges`) that intersect, sorted.
pub fn crossings(w: &[[f64; 2]], edges: &[[u32; 2]]) -> Vec<(usize, usize)> {
    // sweep by the smaller x of each segment
    let lo = |e: &[u32; 2]| w[e[0] as usize][0].min(w[e[1] as usize][0]);
    let hi = |e: &[u32; 2]| w[e[0] as usize][0].max(w[e[1] as usize][0]);
    let mut order: Vec<usize> = (0..edges.len()).collect();
    order.sort_by(|&a, &b| lo(&edges[a]).total_cmp(&lo(&edges[b])).then(a.cmp(&b)));
    let mut out = Vec::new();
    for (i, &a) in order.iter().enumerate() {
        let end = hi(&edges[a]);
        for &b in &order[i + 1..] {
            if lo(&edges[b]) > end {
                break;
            }
            let (ea, eb) = (edges[a], edges[b]);
            if ea.iter().any(|v| eb.contains(v)) {
                continue; // adjacent along the boundary
            }
            if intersect(w[ea[0] as usize], w[ea[1] as usize], w[eb[0] as usize], w[eb[1] as usize]) {
                out.push((a.min(b), a.max(b)));
            }
        }
    }
    out.sort_unstable();
    out
}

/// Whether the closed segments pq and rs share a point (exactly).
fn intersect(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> bool {
    let (o1, o2) = (orient2d_exact(p, q, r), orient2d_exact(p, q, s));
    let (o3, o4) = (orient2d_exact(r, s, p), orient2d_exact(r, s, q));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let within = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        c[0] >= a[0].min(b[0]) && c[0] <= a[0].max(b[0]) && c[1] >= a[1].min(b[1]) && c[1] <= a[1].max(b[1])
    };
    (o1 == 0.0 && within(p, q, r))
        || (o2 == 0.0 && within(p, q, s))
        || (o3 == 0.0 && within(r, s, p))
        || (o4 == 0.0 && within(r, s, q))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_is_embedded_and_a_bow_tie_is_not() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let loop4 = [[0, 1], [1, 2], [2, 3], [3, 0]];
        assert!(crossings(&square, &loop4).is_empty());
        let bow = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(crossings(&bow, &loop4), vec![(0, 2)]);
        // touching: a vertex on a non-adjacent edge
        let touch = [[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, 0.0]];
        assert_eq!(crossings(&touch, &loop4), vec![(0, 2)]);
    }
}
