//! A fill-reducing elimination order for the sparse Laplacians of tet meshes: nested
//! dissection (George 1973).
//!
//! Split a part of the graph by a small separator: order the vertices on one side, then
//! those on the other (each recursively), then the separator last, so eliminating one
//! side never fills in the other. Each part tries four balanced separators and keeps the
//! smallest: the vertices next to a median plane across each coordinate axis (on the
//! side above it), and the middle level of a breadth-first search from a pseudo-
//! peripheral vertex. The planes suit meshes in their own geometry; the levels follow
//! the graph where the positions given are twisted or folded (a deformed map).
//! It is no general replacement for minimum degree: see [`super::cholesky`] for where
//! each wins.

use crate::mesh::Point;

/// Below this many unknowns a part is ordered as it comes.
const LEAF: usize = 64;

/// The elimination order of the unknowns at `points` linked by `edges` (pairs of
/// unknown indices, either orientation; self-pairs ignored): `order[k]` is the unknown
/// eliminated k-th. Deterministic: ties between equal coordinates go by index.
pub(crate) fn nested_dissection(points: &[Point], edges: &[(u32, u32)]) -> Vec<usize> {
    let n = points.len();
    let mut d = Dissection {
        points,
        neighbours: adjacency(n, edges),
        part: vec![0; n],
        seen: vec![0; n],
        level: vec![0; n],
        stamp: 0,
        order: Vec::with_capacity(n),
    };
    d.dissect((0..n).collect());
    d.order
}

/// A part split in three, each ascending: no edge joins `before` and `after`.
struct Cut {
    before: Vec<usize>,
    separator: Vec<usize>,
    after: Vec<usize>,
}

/// The graph and per-vertex scratch, reused across parts: the part a vertex is in and
/// the mark (a search, or a side of a plane) that last touched it, both by fresh
/// stamps so nothing needs resetting, and its level in the last search.
struct Dissection<'a> {
    points: &'a [Point],
    neighbours: Adjacency,
    part: Vec<u32>,
    seen: Vec<u32>,
    level: Vec<u32>,
    stamp: u32,
    order: Vec<usize>,
}

impl Dissection<'_> {
    /// Appends the order of the vertices of `part` (ascending) to `order`.
    fn dissect(&mut self, part: Vec<usize>) {
        if part.len() <= LEAF {
            self.order.extend(part);
            return;
        }
        let id = self.fresh();
        part.iter().for_each(|&v| self.part[v] = id);
        // two sweeps find a pseudo-peripheral vertex; the second gives the levels
        let far = *self.search(part[0], id).last().expect("the start is reached");
        let reached = self.search(far, id);
        if reached.len() < part.len() {
            // disconnected: a component and the rest share no edge and need no separator
            let sweep = self.stamp;
            let (component, rest) = part.iter().partition(|&&v| self.seen[v] == sweep);
            self.dissect(component);
            self.dissect(rest);
            return;
        }
        let mut best = self.level_cut(&part, &reached, id);
        for axis in 0..3 {
            let cut = self.plane_cut(&part, axis);
            if cut.separator.len() < best.separator.len() {
                best = cut;
            }
        }
        self.dissect(best.before);
        self.dissect(best.after);
        self.order.extend(best.separator);
    }

    /// A new stamp.
    fn fresh(&mut self) -> u32 {
        self.stamp += 1;
        self.stamp
    }

    /// Breadth-first search from `start` over the vertices of part `id`: the vertices in
    /// the order reached, each with its `level` set and `seen` marked with a fresh stamp.
    fn search(&mut self, start: usize, id: u32) -> Vec<usize> {
        let stamp = self.fresh();
        let mut queue = vec![start];
        self.seen[start] = stamp;
        self.level[start] = 0;
        let mut i = 0;
        while i < queue.len() {
            let v = queue[i];
            for &u in self.neighbours.of(v) {
                let u = u as usize;
                if self.part[u] == id && self.seen[u] != stamp {
                    self.seen[u] = stamp;
                    self.level[u] = self.level[v] + 1;
                    queue.push(u);
                }
            }
            i += 1;
        }
        queue
    }

    /// The cut at the level by which the search (`reached`, covering the connected
    /// `part` `id`) has seen half the part: its vertices with a neighbour in the next
    /// level separate (the whole level when it is the last).
    fn level_cut(&self, part: &[usize], reached: &[usize], id: u32) -> Cut {
        let middle = self.level[reached[part.len() / 2]];
        let last = self.level[*reached.last().expect("non-empty")];
        let separates = |v: usize| {
            self.level[v] == middle
                && (middle == last
                    || self
                        .neighbours
                        .of(v)
                        .iter()
                        .any(|&u| self.part[u as usize] == id && self.level[u as usize] == middle + 1))
        };
        let (separator, sides): (Vec<usize>, Vec<usize>) = part.iter().partition(|&&v| separates(v));
        let (after, before) = sides.iter().partition(|&&v| self.level[v] > middle);
        Cut { before, separator, after }
    }

    /// The cut at the median of coordinate `axis`: the vertices above it with a neighbour
    /// below separate.
    fn plane_cut(&mut self, part: &[usize], axis: usize) -> Cut {
        let mut sorted = part.to_vec();
        let points = self.points;
        let mid = sorted.len() / 2;
        sorted.select_nth_unstable_by(mid, |&a, &b| points[a][axis].total_cmp(&points[b][axis]).then(a.cmp(&b)));
        let below = self.fresh();
        sorted[..mid].iter().for_each(|&v| self.seen[v] = below);
        let separates =
            |v: usize| self.seen[v] != below && self.neighbours.of(v).iter().any(|&u| self.seen[u as usize] == below);
        let (separator, sides): (Vec<usize>, Vec<usize>) = part.iter().partition(|&&v| separates(v));
        let (before, after) = sides.iter().partition(|&&v| self.seen[v] == below);
        Cut { before, separator, after }
    }
}

/// Neighbour lists in compressed form.
struct Adjacency {
    start: Vec<usize>,
    list: Vec<u32>,
}

impl Adjacency {
    fn of(&self, v: usize) -> &[u32] {
        &self.list[self.start[v]..self.start[v + 1]]
    }
}

/// Both orientations of every edge between distinct unknowns, each once.
fn adjacency(n: usize, edges: &[(u32, u32)]) -> Adjacency {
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
    let mut unique = Adjacency { start: vec![0; n + 1], list: Vec::with_capacity(list.len() / 4) };
    for v in 0..n {
        let row = &mut list[start[v]..start[v + 1]];
        row.sort_unstable();
        let first = unique.list.len();
        for &u in row.iter() {
            if unique.list.len() == first || unique.list.last() != Some(&u) {
                unique.list.push(u);
            }
        }
        unique.start[v + 1] = unique.list.len();
    }
    unique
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
}
