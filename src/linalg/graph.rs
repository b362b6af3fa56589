//! The graphs nested dissection splits ([`super::ordering`], [`super::separator`]):
//! vertices 0..n with weights, each edge listed at both ends with its weight. The
//! graph of a matrix has unit weights; a coarser copy of it (`coarsen`) sums them, so
//! that a split of the copy weighs what it would on the graph it came from.

use std::cmp::Reverse;

/// A weighted graph in compressed form.
pub(super) struct Graph {
    start: Vec<usize>,
    list: Vec<u32>,
    edge: Vec<u32>,
    pub(super) weight: Vec<u32>,
}

impl Graph {
    /// The graph of `n` vertices with `edges` (either orientation, repeats and
    /// self-pairs ignored), every weight 1.
    pub(super) fn from_edges(n: usize, edges: &[(u32, u32)]) -> Graph {
        let mut start = vec![0usize; n + 1];
        for &(a, b) in edges.iter().filter(|(a, b)| a != b) {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut list = vec![0u32; start[n]];
        for &(a, b) in edges.iter().filter(|(a, b)| a != b) {
            list[fill[a as usize]] = b;
            fill[a as usize] += 1;
            list[fill[b as usize]] = a;
            fill[b as usize] += 1;
        }
        // a mesh edge comes once per tet around it: keep one copy
        let mut g = Graph {
            start: vec![0; n + 1],
            list: Vec::with_capacity(list.len() / 4),
            edge: Vec::new(),
            weight: vec![1; n],
        };
        for v in 0..n {
            let row = &mut list[start[v]..start[v + 1]];
            row.sort_unstable();
            let first = g.list.len();
            for &u in row.iter() {
                if g.list.len() == first || g.list.last() != Some(&u) {
                    g.list.push(u);
                }
            }
            g.start[v + 1] = g.list.len();
        }
        g.edge = vec![1; g.list.len()];
        g
    }

    /// The subgraph on `keep` (ascending), its vertex i being `keep[i]`, weights kept.
    pub(super) fn subgraph(&self, keep: &[usize]) -> Graph {
        let mut local = vec![u32::MAX; self.len()];
        for (i, &v) in keep.iter().enumerate() {
            local[v] = i as u32;
        }
        let mut g = Graph {
            start: Vec::with_capacity(keep.len() + 1),
            list: Vec::new(),
            edge: Vec::new(),
            weight: keep.iter().map(|&v| self.weight[v]).collect(),
        };
        g.start.push(0);
        for &v in keep {
            for (u, e) in self.of(v) {
                if local[u] != u32::MAX {
                    g.list.push(local[u]);
                    g.edge.push(e);
                }
            }
            g.start.push(g.list.len());
        }
        g
    }

    pub(super) fn len(&self) -> usize {
        self.weight.len()
    }

    pub(super) fn total_weight(&self) -> u64 {
        self.weight.iter().map(|&w| w as u64).sum()
    }

    /// The neighbours of `v` with the weights of the edges to them.
    pub(super) fn of(&self, v: usize) -> impl Iterator<Item = (usize, u32)> + '_ {
        let r = self.start[v]..self.start[v + 1];
        self.list[r.clone()].iter().map(|&u| u as usize).zip(self.edge[r].iter().copied())
    }

    /// Breadth-first search from `start`: the vertices in the order reached, with
    /// `level[v]` set for each (u32::MAX for the others; `level` is resized to fit).
    pub(super) fn search(&self, start: usize, level: &mut Vec<u32>) -> Vec<usize> {
        level.clear();
        level.resize(self.len(), u32::MAX);
        level[start] = 0;
        let mut queue = vec![start];
        let mut i = 0;
        while i < queue.len() {
            let v = queue[i];
            for (u, _) in self.of(v) {
                if level[u] == u32::MAX {
                    level[u] = level[v] + 1;
                    queue.push(u);
                }
            }
            i += 1;
        }
        queue
    }

    /// The connected components, each ascending, by their first vertex.
    pub(super) fn components(&self) -> Vec<Vec<usize>> {
        let mut label = vec![u32::MAX; self.len()];
        let mut components: Vec<Vec<usize>> = Vec::new();
        for s in 0..self.len() {
            if label[s] != u32::MAX {
                continue;
            }
            let id = components.len() as u32;
            label[s] = id;
            let mut queue = vec![s];
            let mut i = 0;
            while i < queue.len() {
                let v = queue[i];
                for (u, _) in self.of(v) {
                    if label[u] == u32::MAX {
                        label[u] = id;
                        queue.push(u);
                    }
                }
                i += 1;
            }
            queue.sort_unstable();
            components.push(queue);
        }
        components
    }

    /// A coarser graph by heavy-edge matching (no merged vertex heavier than `heaviest`),
    /// and each vertex's coarse vertex; None when matching no longer shrinks the graph
    /// by a tenth.
    pub(super) fn coarsen(&self, heaviest: u32) -> Option<(Graph, Vec<u32>)> {
        let n = self.len();
        let mut mate = vec![u32::MAX; n];
        // visit in a fixed scrambled order, v = k p mod n for p coprime to n, so that the
        // matching does not sweep one way
        let gcd = |mut a: usize, mut b: usize| {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        };
        let p = (n * 5 / 8..).find(|&p| gcd(p, n) == 1).expect("n + 1 is coprime to n");
        for v in (0..n).map(|k| k * p % n) {
            if mate[v] != u32::MAX {
                continue;
            }
            let best = self
                .of(v)
                .filter(|&(u, _)| mate[u] == u32::MAX && u != v && self.weight[u] + self.weight[v] <= heaviest)
                .max_by_key(|&(u, e)| (e, Reverse(self.weight[u]), Reverse(u)));
            let u = best.map_or(v, |(u, _)| u);
            mate[v] = u as u32;
            mate[u] = v as u32;
        }
        let mut coarse_of = vec![u32::MAX; n];
        let mut count = 0u32;
        for v in 0..n {
            if coarse_of[v] == u32::MAX {
                coarse_of[v] = count;
                coarse_of[mate[v] as usize] = count;
                count += 1;
            }
        }
        if count as usize * 10 > n * 9 {
            return None;
        }
        let mut g = Graph { start: vec![0], list: Vec::new(), edge: Vec::new(), weight: vec![0; count as usize] };
        // where coarse vertex c sits in the list being built for the current one
        let mut at = vec![usize::MAX; count as usize];
        let mut members: Vec<[usize; 2]> = vec![[usize::MAX; 2]; count as usize];
        for v in 0..n {
            let m = &mut members[coarse_of[v] as usize];
            if m[0] == usize::MAX {
                m[0] = v;
            } else {
                m[1] = v;
            }
        }
        for (c, m) in members.iter().enumerate() {
            let first = g.list.len();
            for &v in m.iter().filter(|&&v| v != usize::MAX) {
                g.weight[c] += self.weight[v];
                for (u, e) in self.of(v) {
                    let cu = coarse_of[u] as usize;
                    if cu == c {
                        continue;
                    }
                    if at[cu] == usize::MAX || at[cu] < first {
                        at[cu] = g.list.len();
                        g.list.push(cu as u32);
                        g.edge.push(e);
                    } else {
                        g.edge[at[cu]] += e;
                    }
                }
            }
            g.start.push(g.list.len());
        }
        Some((g, coarse_of))
    }
}

#[cfg(test)]
mod tests {
    use super::Graph;

    /// A ring of n vertices, each edge given twice and once reversed.
    fn ring(n: u32) -> Graph {
        let edges: Vec<(u32, u32)> = (0..n).flat_map(|i| [(i, (i + 1) % n), ((i + 1) % n, i), (i, i)]).collect();
        Graph::from_edges(n as usize, &edges)
    }

    #[test]
    fn edges_are_kept_once_each_way() {
        let g = ring(6);
        for v in 0..6 {
            let mut n: Vec<usize> = g.of(v).map(|(u, _)| u).collect();
            n.sort_unstable();
            let mut want = vec![(v + 1) % 6, (v + 5) % 6];
            want.sort_unstable();
            assert_eq!(n, want);
        }
    }

    #[test]
    fn a_subgraph_renumbers_and_drops_the_edges_that_leave_it() {
        let g = ring(8);
        let s = g.subgraph(&[0, 1, 2, 5]);
        let edges: Vec<(usize, usize)> = (0..s.len()).flat_map(|v| s.of(v).map(move |(u, _)| (v, u))).collect();
        assert_eq!(edges, vec![(0, 1), (1, 0), (1, 2), (2, 1)]);
        assert_eq!(s.components(), vec![vec![0, 1, 2], vec![3]]);
    }

    #[test]
    fn coarsening_keeps_the_weights() {
        let g = ring(40);
        let (coarse, coarse_of) = g.coarsen(4).expect("a ring coarsens");
        assert!(coarse.len() <= 36);
        assert_eq!(coarse.total_weight(), 40);
        // every fine edge between two coarse vertices is in the coarse edge weights
        let crossing: u64 = (0..g.len())
            .flat_map(|v| g.of(v).map(move |(u, e)| (v, u, e)))
            .filter(|&(v, u, _)| coarse_of[v] != coarse_of[u])
            .map(|(_, _, e)| e as u64)
            .sum();
        assert_eq!(coarse.edge.iter().map(|&e| e as u64).sum::<u64>(), crossing);
        assert!(coarse_of.iter().all(|&c| c < coarse.len() as u32));
    }
}
