//! Small vertex separators for nested dissection ([`super::ordering`]).
//!
//! A separator's size matters twice over: its vertices are eliminated last, as a dense
//! block of the factor (|S|^2 / 2 entries), and every vertex below links to it. The
//! part to split is a graph of its own ([`super::graph`]) (vertices and edges weighted, so that a
//! coarser copy of it is one too), and a split is a `Side` per vertex. Three steps:
//!
//! * `cover`: the edges a cut crosses form a bipartite graph between the vertices on
//!   either side of it, and any vertex cover of those edges separates. The smallest one
//!   is as large as a maximum matching (König's theorem) and is read off the matching by
//!   alternating paths from the unmatched vertices.
//! * `refine`: Fiduccia-Mattheyses passes on the three-way split (the node refinement
//!   of Ashcraft & Liu, and of METIS): a separator vertex moves to one side and its
//!   neighbours on the other side join the separator, best gain first; moves that make
//!   the separator heavier are allowed for a while, to climb out of a local minimum, and
//!   the pass then rolls back to the lightest separator it saw, each side kept within
//!   `BALANCE` of the part's weight.
//! * `multilevel`: the graph is coarsened by heavy-edge matching (each vertex merged
//!   with the neighbour it shares the heaviest edge with) down to `COARSEST` vertices,
//!   split there by growing a region from several seeds, and the split is carried back
//!   up, refined at every level. Refinement on the finest graph alone only moves a
//!   separator locally; at the coarse levels one move shifts whole regions (Karypis &
//!   Kumar, 1998). This finds the smaller separators where a mesh is graded (TetGen's
//!   fine surface and coarse inside), which a median plane cuts where it is finest.
//!
//! Everything runs in a fixed order with ties broken by vertex index, so the order, and
//! the bits of the factor, do not depend on the thread count.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::graph::Graph;

/// Where a vertex of a split part is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Side {
    Before,
    After,
    Separator,
}

impl Side {
    fn other(self) -> Side {
        match self {
            Side::Before => Side::After,
            Side::After => Side::Before,
            Side::Separator => Side::Separator,
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Neither side may hold more than this fraction of the part's weight after `refine`.
const BALANCE: f64 = 0.55;

/// A pass of `refine` gives up after this many moves without a lighter separator.
const PATIENCE: usize = 100;

/// `refine` makes at most this many passes (it stops earlier when one gains nothing).
const PASSES: usize = 4;

/// `multilevel` coarsens down to about this many vertices.
const COARSEST: usize = 120;

/// Regions grown from this many seeds on the coarsest graph; the lightest split is kept.
const SEEDS: usize = 6;

/// The weight of each side of `side`, indexed by `Side::index`.
pub(super) fn weights(graph: &Graph, side: &[Side]) -> [u64; 3] {
    let mut w = [0u64; 3];
    for (v, s) in side.iter().enumerate() {
        w[s.index()] += graph.weight[v] as u64;
    }
    w
}

/// The split with `Before` where `is_before` holds and the separator the other vertices
/// next to one of them (as a plane or a level cuts a part).
pub(super) fn split_by(graph: &Graph, is_before: impl Fn(usize) -> bool) -> Vec<Side> {
    (0..graph.len())
        .map(|v| match is_before(v) {
            true => Side::Before,
            false if graph.of(v).any(|(u, _)| is_before(u)) => Side::Separator,
            false => Side::After,
        })
        .collect()
}

/// Whether `side` separates `graph`: no edge joins `Before` and `After`.
#[cfg(test)]
fn separates(graph: &Graph, side: &[Side]) -> bool {
    (0..graph.len()).all(|v| side[v] == Side::Separator || graph.of(v).all(|(u, _)| side[u] != side[v].other()))
}

/// A split of `graph` from coarser copies of it (module docs).
pub(super) fn multilevel(graph: &Graph) -> Vec<Side> {
    if graph.len() <= COARSEST {
        return initial(graph);
    }
    // no coarse vertex heavier than a 60th of the graph, so the coarsest can be balanced
    let heaviest = (2 * graph.total_weight() / COARSEST as u64).max(2) as u32;
    let Some((coarse, coarse_of)) = graph.coarsen(heaviest) else { return initial(graph) };
    let split = multilevel(&coarse);
    let mut side: Vec<Side> = coarse_of.iter().map(|&c| split[c as usize]).collect();
    refine(graph, &mut side);
    side
}

/// The lightest of the splits grown from `SEEDS` seeds, each refined: a breadth-first
/// region from the seed (the next vertex by index when a component is used up) until it
/// holds half the weight, its outer layer (the vertices next to it) the separator.
fn initial(graph: &Graph) -> Vec<Side> {
    let n = graph.len();
    let total = graph.total_weight();
    let mut best: Option<(u64, Vec<Side>)> = None;
    for k in 0..SEEDS.min(n) {
        let mut region = vec![false; n];
        let mut grown = 0u64;
        let mut queue = vec![k * n / SEEDS];
        let mut queued = vec![false; n];
        queued[queue[0]] = true;
        let (mut i, mut next) = (0, 0);
        while grown * 2 < total {
            if i == queue.len() {
                while queued[next] {
                    next += 1;
                }
                queued[next] = true;
                queue.push(next);
            }
            let v = queue[i];
            i += 1;
            region[v] = true;
            grown += graph.weight[v] as u64;
            for (u, _) in graph.of(v) {
                if !queued[u] {
                    queued[u] = true;
                    queue.push(u);
                }
            }
        }
        let mut side = split_by(graph, |v| region[v]);
        refine(graph, &mut side);
        let w = weights(graph, &side)[Side::Separator.index()];
        if best.as_ref().is_none_or(|(b, _)| w < *b) {
            best = Some((w, side));
        }
    }
    best.map_or_else(|| vec![Side::Separator; n], |(_, side)| side)
}

/// Replaces the separator by the smallest subset of it and of the `Before` vertices next
/// to it that still separates (a minimum vertex cover of the edges between them); the
/// separator vertices left out join `After`. Counts vertices, not weights: for the
/// finest graph.
pub(super) fn cover(graph: &Graph, side: &mut [Side]) {
    let n = graph.len();
    let right: Vec<usize> = (0..n).filter(|&v| side[v] == Side::Separator).collect();
    let mut local = vec![u32::MAX; n];
    for (i, &v) in right.iter().enumerate() {
        local[v] = i as u32;
    }
    let left: Vec<usize> =
        (0..n).filter(|&v| side[v] == Side::Before && graph.of(v).any(|(u, _)| side[u] == Side::Separator)).collect();
    let edges: Vec<Vec<u32>> = left
        .iter()
        .map(|&v| graph.of(v).filter(|&(u, _)| side[u] == Side::Separator).map(|(u, _)| local[u]).collect())
        .collect();
    let (of_left, of_right) = maximum_matching(&edges, right.len());
    // König: Z = the vertices reached from unmatched left vertices by alternating paths
    // (any edge left to right, matched edges back); the cover is (left \ Z) + (right in Z)
    let mut left_reached: Vec<bool> = of_left.iter().map(|m| m.is_none()).collect();
    let mut right_reached = vec![false; right.len()];
    let mut queue: Vec<usize> = (0..left.len()).filter(|&l| left_reached[l]).collect();
    let mut i = 0;
    while i < queue.len() {
        let l = queue[i];
        i += 1;
        for &r in &edges[l] {
            let r = r as usize;
            if !right_reached[r] && of_left[l] != Some(r) {
                right_reached[r] = true;
                if let Some(m) = of_right[r] {
                    if !left_reached[m] {
                        left_reached[m] = true;
                        queue.push(m);
                    }
                }
            }
        }
    }
    for (l, &v) in left.iter().enumerate() {
        if !left_reached[l] {
            side[v] = Side::Separator;
        }
    }
    for (r, &v) in right.iter().enumerate() {
        if !right_reached[r] {
            side[v] = Side::After;
        }
    }
}

/// A maximum matching of the bipartite graph with `edges[l]` the right vertices of left
/// vertex l: greedy first, then an augmenting path from each unmatched left vertex
/// (depth-first, each right vertex visited once per search). Returns each side's mate.
fn maximum_matching(edges: &[Vec<u32>], right: usize) -> (Vec<Option<usize>>, Vec<Option<usize>>) {
    let mut of_left: Vec<Option<usize>> = vec![None; edges.len()];
    let mut of_right: Vec<Option<usize>> = vec![None; right];
    for (l, list) in edges.iter().enumerate() {
        if let Some(&r) = list.iter().find(|&&r| of_right[r as usize].is_none()) {
            of_right[r as usize] = Some(l);
            of_left[l] = Some(r as usize);
        }
    }
    let mut visited = vec![usize::MAX; right];
    for start in 0..edges.len() {
        if of_left[start].is_some() {
            continue;
        }
        // the path: left vertices on the stack, each with the next edge to try, and
        // the right vertex through which the next one was reached
        let mut stack: Vec<(usize, usize)> = vec![(start, 0)];
        let mut through: Vec<usize> = Vec::new();
        let mut found = false;
        while let Some((l, next)) = stack.last_mut() {
            let Some(&r) = edges[*l].get(*next) else {
                stack.pop();
                through.pop();
                continue;
            };
            *next += 1;
            let r = r as usize;
            if visited[r] == start {
                continue;
            }
            visited[r] = start;
            through.push(r);
            match of_right[r] {
                None => {
                    found = true;
                    break;
                }
                Some(m) => stack.push((m, 0)),
            }
        }
        if found {
            for (&(l, _), &r) in stack.iter().zip(&through) {
                of_left[l] = Some(r);
                of_right[r] = Some(l);
            }
        }
    }
    (of_left, of_right)
}

/// Fiduccia-Mattheyses passes that make the separator of `side` lighter (module docs).
pub(super) fn refine(graph: &Graph, side: &mut [Side]) {
    let mut state = Split::new(graph, side);
    let most = (state.weight.iter().sum::<u64>() as f64 * BALANCE) as u64;
    let mut moved = vec![false; graph.len()];
    let mut touched = Vec::new();
    for _ in 0..PASSES {
        moved.iter_mut().for_each(|m| *m = false);
        let at_start = state.weight[Side::Separator.index()];
        let mut heaps: [BinaryHeap<(i64, Reverse<usize>)>; 2] = [BinaryHeap::new(), BinaryHeap::new()];
        for v in (0..graph.len()).filter(|&v| state.side[v] == Side::Separator) {
            for x in [Side::Before, Side::After] {
                heaps[x.index()].push((state.gain(v, x), Reverse(v)));
            }
        }
        // (vertex, side it left), in the order of the moves, to roll back
        let mut log: Vec<(usize, Side)> = Vec::new();
        let mut best = (state.separator(), state.imbalance(), 0);
        let mut since_best = 0;
        loop {
            let mut pick: Option<(i64, usize, Side)> = None;
            for x in [Side::Before, Side::After] {
                let heap = &mut heaps[x.index()];
                // drop stale entries: moved, no longer separating, or an old gain
                while let Some(&(g, Reverse(v))) = heap.peek() {
                    if state.side[v] == Side::Separator && !moved[v] && g == state.gain(v, x) {
                        break;
                    }
                    heap.pop();
                }
                let Some(&(g, Reverse(v))) = heap.peek() else { continue };
                let w = state.weight[x.index()];
                if w + graph.weight[v] as u64 > most {
                    continue;
                }
                if pick.is_none_or(|(pg, _, px)| g > pg || (g == pg && w < state.weight[px.index()])) {
                    pick = Some((g, v, x));
                }
            }
            let Some((_, v, x)) = pick else { break };
            heaps[x.index()].pop();
            moved[v] = true;
            log.push((v, Side::Separator));
            state.set(v, x);
            // v's neighbours on the other side join the separator
            touched.clear();
            for (u, _) in graph.of(v) {
                if state.side[u] == x.other() {
                    log.push((u, x.other()));
                    state.set(u, Side::Separator);
                    touched.push(u);
                    touched.extend(graph.of(u).map(|(w, _)| w));
                }
            }
            // the gains that changed: the separator vertices next to v or to those pulled
            touched.extend(graph.of(v).map(|(w, _)| w));
            touched.sort_unstable();
            touched.dedup();
            for &w in touched.iter().filter(|&&w| state.side[w] == Side::Separator && !moved[w]) {
                for y in [Side::Before, Side::After] {
                    heaps[y.index()].push((state.gain(w, y), Reverse(w)));
                }
            }
            let now = (state.separator(), state.imbalance());
            if now < (best.0, best.1) {
                best = (now.0, now.1, log.len());
                since_best = 0;
            } else {
                since_best += 1;
                if since_best > PATIENCE {
                    break;
                }
            }
        }
        while log.len() > best.2 {
            let (u, old) = log.pop().expect("longer than best");
            state.set(u, old);
        }
        if state.separator() >= at_start {
            break;
        }
    }
}

/// A split being refined: each vertex's side, the weight of each side, and per vertex
/// the weight of its neighbours in `Before` and in `After`, kept up to date as vertices
/// move.
struct Split<'a> {
    graph: &'a Graph,
    side: &'a mut [Side],
    weight: [u64; 3],
    /// `next_to[x][v]`: the weight of v's neighbours on side x (x = Before, After).
    next_to: [Vec<u64>; 2],
}

impl<'a> Split<'a> {
    fn new(graph: &'a Graph, side: &'a mut [Side]) -> Split<'a> {
        let weight = weights(graph, side);
        let mut next_to = [vec![0u64; graph.len()], vec![0u64; graph.len()]];
        for (u, s) in side.iter().enumerate().filter(|(_, &s)| s != Side::Separator) {
            for (v, _) in graph.of(u) {
                next_to[s.index()][v] += graph.weight[u] as u64;
            }
        }
        Split { graph, side, weight, next_to }
    }

    /// How much lighter the separator gets when its vertex v moves to side x: w(v) less
    /// the weight of v's neighbours on the other side, which join it.
    fn gain(&self, v: usize, x: Side) -> i64 {
        self.graph.weight[v] as i64 - self.next_to[x.other().index()][v] as i64
    }

    fn separator(&self) -> u64 {
        self.weight[Side::Separator.index()]
    }

    fn imbalance(&self) -> u64 {
        self.weight[0].abs_diff(self.weight[1])
    }

    /// Puts v on side `to`.
    fn set(&mut self, v: usize, to: Side) {
        let (from, w) = (self.side[v], self.graph.weight[v] as u64);
        self.side[v] = to;
        self.weight[from.index()] -= w;
        self.weight[to.index()] += w;
        for (u, _) in self.graph.of(v) {
            if from != Side::Separator {
                self.next_to[from.index()][u] -= w;
            }
            if to != Side::Separator {
                self.next_to[to.index()][u] += w;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{cover, maximum_matching, multilevel, refine, separates, split_by, weights, Graph, Side};

    /// An nx x ny grid with both diagonals of every cell, as a `Graph`: the vertex at
    /// (i, j) is i + nx j. Each row is a path across, so no separator of the columns'
    /// ends has fewer than ny vertices.
    fn grid(nx: usize, ny: usize) -> Graph {
        let id = |i: usize, j: usize| (i + nx * j) as u32;
        let mut edges = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                if i + 1 < nx {
                    edges.push((id(i, j), id(i + 1, j)));
                }
                if j + 1 < ny {
                    edges.push((id(i, j), id(i, j + 1)));
                }
                if i + 1 < nx && j + 1 < ny {
                    edges.push((id(i, j), id(i + 1, j + 1)));
                    edges.push((id(i + 1, j), id(i, j + 1)));
                }
            }
        }
        Graph::from_edges(nx * ny, &edges)
    }

    /// The size of a maximum matching by brute force over all subsets of edges.
    fn brute_matching(edges: &[(usize, usize)]) -> usize {
        (0u32..1 << edges.len())
            .filter(|mask| {
                let chosen: Vec<&(usize, usize)> =
                    edges.iter().enumerate().filter(|(k, _)| mask >> k & 1 == 1).map(|(_, e)| e).collect();
                chosen.iter().enumerate().all(|(a, x)| chosen[a + 1..].iter().all(|y| x.0 != y.0 && x.1 != y.1))
            })
            .map(|mask| mask.count_ones() as usize)
            .max()
            .unwrap_or(0)
    }

    #[test]
    fn matchings_are_maximum_on_small_random_bipartite_graphs() {
        let mut rng = crate::linalg::test_util::Rng::new(7);
        for _ in 0..200 {
            let (left, right) = (1 + (rng.uniform() * 5.0) as usize, 1 + (rng.uniform() * 5.0) as usize);
            let mut edges: Vec<(usize, usize)> = Vec::new();
            for l in 0..left {
                for r in 0..right {
                    if rng.uniform() < 0.4 {
                        edges.push((l, r));
                    }
                }
            }
            let lists: Vec<Vec<u32>> =
                (0..left).map(|l| edges.iter().filter(|e| e.0 == l).map(|e| e.1 as u32).collect()).collect();
            let (of_left, of_right) = maximum_matching(&lists, right);
            let size = of_left.iter().filter(|m| m.is_some()).count();
            assert_eq!(size, brute_matching(&edges), "edges {:?}", edges);
            for (l, m) in of_left.iter().enumerate() {
                if let Some(r) = m {
                    assert_eq!(of_right[*r], Some(l));
                    assert!(edges.contains(&(l, *r)));
                }
            }
        }
    }

    #[test]
    fn the_cover_of_a_two_column_separator_is_one_column() {
        // a 20 x 20 grid split between columns 8 and 11, columns 9 and 10 the separator
        let (nx, ny) = (20, 20);
        let graph = grid(nx, ny);
        let mut side: Vec<Side> = (0..nx * ny)
            .map(|v| match v % nx {
                0..=8 => Side::Before,
                9 | 10 => Side::Separator,
                _ => Side::After,
            })
            .collect();
        assert!(separates(&graph, &side));
        cover(&graph, &mut side);
        assert!(separates(&graph, &side));
        assert_eq!(weights(&graph, &side)[Side::Separator.index()], ny as u64);
    }

    #[test]
    fn refinement_flattens_a_bump_in_a_separator() {
        // a 30 x 30 grid cut at column 15, except rows 10 to 14 where before reaches
        // column 18: the bump costs vertices that the straight column does not
        let (nx, ny) = (30, 30);
        let graph = grid(nx, ny);
        let reach = |j: usize| if (10..15).contains(&j) { 18 } else { 15 };
        let mut side = split_by(&graph, |v| v % nx < reach(v / nx));
        cover(&graph, &mut side);
        assert!(separates(&graph, &side));
        let bumped = weights(&graph, &side)[Side::Separator.index()];
        assert!(bumped > ny as u64);
        refine(&graph, &mut side);
        assert!(separates(&graph, &side));
        let w = weights(&graph, &side);
        assert_eq!(w[Side::Separator.index()], ny as u64, "from {}", bumped);
        assert!(w[0].max(w[1]) <= (0.55 * (nx * ny) as f64) as u64);
    }

    #[test]
    fn multilevel_splits_a_long_grid_across_its_short_way() {
        // a 120 x 12 grid: the best balanced separator is a column (12 vertices); any
        // row-wise split costs 120
        let (nx, ny) = (120, 12);
        let graph = grid(nx, ny);
        let side = multilevel(&graph);
        assert!(separates(&graph, &side));
        let w = weights(&graph, &side);
        assert!(w[Side::Separator.index()] <= 2 * ny as u64, "separator {}", w[Side::Separator.index()]);
        assert!(w[0].max(w[1]) <= (0.55 * (nx * ny) as f64) as u64, "sides {:?}", w);
        assert!(w[0].min(w[1]) >= (0.4 * (nx * ny) as f64) as u64, "sides {:?}", w);
    }
}
