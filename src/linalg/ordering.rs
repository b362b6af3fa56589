//! A fill-reducing elimination order for the sparse Laplacians of tet meshes: nested
//! dissection (George 1973).
//!
//! Split a part of the graph by a small separator: order the vertices on one side, then
//! those on the other (each recursively), then the separator last, so eliminating one
//! side never fills in the other. A part of more than `MULTILEVEL` vertices is split by
//! the multilevel method of [`super::separator`] (coarsen, split the coarsest, refine on
//! the way back). A smaller one tries four balanced separators and keeps the smallest: the
//! vertices next to a median plane across each coordinate axis (on the side above it),
//! and the middle level of a breadth-first search from a pseudo-peripheral vertex, made
//! smaller by a minimum vertex cover (also in [`super::separator`]). Each part is a
//! graph of its own, and the two sides of a large part are ordered in parallel; the
//! order does not depend on the thread count.
//! It is no general replacement for minimum degree: see [`super::cholesky`] for where
//! each wins.

use super::graph::Graph;
use super::separator::{cover, multilevel, split_by, Side};
use crate::mesh::Point;

/// Below this many unknowns a part is ordered as it comes.
const LEAF: usize = 16;

/// Parts of more than this many unknowns are split by the multilevel method, the others
/// by the plane and level cuts.
const MULTILEVEL: usize = 500;

/// Parts of more than this many unknowns order their two sides in parallel.
const PARALLEL: usize = 5000;

/// The elimination order of the unknowns at `points` linked by `edges` (pairs of
/// unknown indices, either orientation; self-pairs ignored): `order[k]` is the unknown
/// eliminated k-th. Deterministic: ties between equal coordinates go by index.
pub(crate) fn nested_dissection(points: &[Point], edges: &[(u32, u32)]) -> Vec<usize> {
    let n = points.len();
    dissect(Graph::from_edges(n, edges), (0..n).collect(), points)
}

/// The elimination order of the vertices of `graph`, given by their unknowns `ids`.
fn dissect(graph: Graph, ids: Vec<usize>, points: &[Point]) -> Vec<usize> {
    if graph.len() <= LEAF {
        return ids;
    }
    let mut level = Vec::new();
    let first = graph.search(0, &mut level);
    if first.len() < graph.len() {
        // disconnected: the components share no edge and need no separator
        let components = graph.components();
        let parts: Vec<(Graph, Vec<usize>)> = components.iter().map(|c| part(&graph, &ids, c)).collect();
        drop(graph);
        return parts.into_iter().flat_map(|(g, i)| dissect(g, i, points)).collect();
    }
    let side = if graph.len() > MULTILEVEL {
        multilevel(&graph)
    } else {
        let far = *first.last().expect("the start is reached");
        geometric_cut(&graph, &ids, points, far)
    };
    let of = |s: Side| (0..graph.len()).filter(|&v| side[v] == s).collect::<Vec<usize>>();
    let separator: Vec<usize> = of(Side::Separator).into_iter().map(|v| ids[v]).collect();
    if separator.is_empty() {
        // a connected part splits only with a separator; should a split leave it whole,
        // order it as it comes rather than split it again
        return ids;
    }
    let (before, after) = (part(&graph, &ids, &of(Side::Before)), part(&graph, &ids, &of(Side::After)));
    let parallel = graph.len() > PARALLEL;
    drop(graph);
    let recurse = |(g, i): (Graph, Vec<usize>)| dissect(g, i, points);
    let (mut order, rest) =
        if parallel { rayon::join(|| recurse(before), || recurse(after)) } else { (recurse(before), recurse(after)) };
    order.extend(rest);
    order.extend(separator);
    order
}

/// The subgraph on `keep` (ascending) with its unknowns.
fn part(graph: &Graph, ids: &[usize], keep: &[usize]) -> (Graph, Vec<usize>) {
    (graph.subgraph(keep), keep.iter().map(|&v| ids[v]).collect())
}

/// The smallest of the level cut from `far` (a pseudo-peripheral vertex: the last one
/// a search reached) and the three plane cuts of the connected `graph`, whose vertex v
/// sits at `points[ids[v]]`, made smaller by a minimum cover.
fn geometric_cut(graph: &Graph, ids: &[usize], points: &[Point], far: usize) -> Vec<Side> {
    let n = graph.len();
    let mut candidates = vec![level_cut(graph, far)];
    for axis in [0, 1, 2] {
        let mut sorted: Vec<usize> = (0..n).collect();
        let mid = n / 2;
        let key = |v: usize| points[ids[v]][axis];
        sorted.select_nth_unstable_by(mid, |&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        let mut below = vec![false; n];
        sorted[..mid].iter().for_each(|&v| below[v] = true);
        candidates.push(split_by(graph, |v| below[v]));
    }
    let separator = |side: &[Side]| side.iter().filter(|&&s| s == Side::Separator).count();
    let mut best = candidates.into_iter().min_by_key(|side| separator(side)).expect("four candidates");
    cover(graph, &mut best);
    best
}

/// The cut at the level by which a search from `far` has seen half the connected
/// `graph`: the levels below it before, the vertices of that level and the ones above
/// it after, so its vertices next to the level below separate.
fn level_cut(graph: &Graph, far: usize) -> Vec<Side> {
    let mut level = Vec::new();
    let reached = graph.search(far, &mut level);
    let middle = level[reached[graph.len() / 2]].max(1);
    split_by(graph, |v| level[v] < middle)
}

#[cfg(test)]
mod tests {
    use super::nested_dissection;
    use crate::mesh::Mesh;

    fn edges(mesh: &Mesh) -> Vec<(u32, u32)> {
        mesh.tets.iter().flat_map(|t| (0..4).flat_map(move |a| (a + 1..4).map(move |b| (t[a], t[b])))).collect()
    }

    /// Fill of the Cholesky factor under an elimination order, by eliminating the graph
    /// (each eliminated vertex links its later neighbours into a clique): an independent
    /// symbolic count, quadratic but fine at this size.
    fn fill(n: usize, edges: &[(u32, u32)], order: &[usize]) -> usize {
        let mut position = vec![0; n];
        for (k, &v) in order.iter().enumerate() {
            position[v] = k;
        }
        let mut later: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); n];
        for &(a, b) in edges.iter().filter(|(a, b)| a != b) {
            let (a, b) = (position[a as usize], position[b as usize]);
            later[a.min(b)].insert(a.max(b));
        }
        let mut total = 0;
        for k in 0..n {
            let row: Vec<usize> = later[k].iter().copied().collect();
            total += row.len();
            if let Some((&first, rest)) = row.split_first() {
                for &r in rest {
                    later[first].insert(r);
                }
            }
        }
        total
    }

    #[test]
    fn it_is_a_permutation_and_beats_the_natural_order_on_a_cube() {
        let mesh = Mesh::unit_cube(10);
        let e = edges(&mesh);
        let order = nested_dissection(&mesh.vertices, &e);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..mesh.vertices.len()).collect::<Vec<_>>());
        let natural: Vec<usize> = (0..mesh.vertices.len()).collect();
        let (nd, plain) = (fill(mesh.vertices.len(), &e, &order), fill(mesh.vertices.len(), &e, &natural));
        assert!((nd as f64) < 0.75 * plain as f64, "nested dissection fill {} vs natural order {}", nd, plain);
    }

    #[test]
    fn separators_come_after_both_halves() {
        // a path: the first split's separator is a middle vertex, and it must be
        // eliminated after every other vertex of the path
        let points: Vec<[f64; 3]> = (0..200).map(|i| [0.0, i as f64, 0.0]).collect();
        let e: Vec<(u32, u32)> = (0..199).map(|i| (i, i + 1)).collect();
        let order = nested_dissection(&points, &e);
        let last = *order.last().unwrap();
        assert!(last == 99 || last == 100, "the path's middle comes last, not {}", last);
        let n = points.len();
        let natural: Vec<usize> = (0..n).collect();
        // a path has no fill in its natural order; dissection adds a little, never much
        assert!(fill(n, &e, &order) < 2 * fill(n, &e, &natural));
    }

    #[test]
    fn odd_graphs_get_a_permutation() {
        // a complete graph, a star (which does not coarsen) and a long path, all at one
        // point: no split may lose, repeat or loop on a vertex
        let complete: Vec<(u32, u32)> = (0..40).flat_map(|a| (a + 1..40).map(move |b| (a, b))).collect();
        let star: Vec<(u32, u32)> = (1..700).map(|b| (0, b)).collect();
        let path: Vec<(u32, u32)> = (0..2999).map(|a| (a, a + 1)).collect();
        for (n, e) in [(40, complete), (700, star), (3000, path)] {
            let order = nested_dissection(&vec![[0.0; 3]; n], &e);
            let mut seen = order.clone();
            seen.sort_unstable();
            assert_eq!(seen, (0..n).collect::<Vec<_>>());
        }
    }

    #[test]
    fn the_order_does_not_depend_on_the_thread_count() {
        // 29,791 unknowns: the top parts are split by the multilevel method and their
        // sides ordered in parallel
        let mesh = Mesh::unit_cube(30);
        let e = edges(&mesh);
        let with = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
            pool.install(|| nested_dissection(&mesh.vertices, &e))
        };
        assert_eq!(with(1), with(2));
        assert_eq!(with(1), with(3));
    }
}
