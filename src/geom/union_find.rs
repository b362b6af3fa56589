//! Disjoint sets over 0..n (union-find with path halving). A union hangs the larger root
//! under the smaller, so every set's representative is its smallest element once the
//! unions are done, whatever their order: callers number groups deterministically.

/// Disjoint sets of 0..n.
pub(crate) struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    /// n singletons.
    pub fn new(n: usize) -> UnionFind {
        UnionFind { parent: (0..n).collect() }
    }

    /// The representative of x's set.
    pub fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    /// Merges the sets of a and b; returns the representative of the merged set.
    pub(crate) fn union(&mut self, a: usize, b: usize) -> usize {
        let (ra, rb) = (self.find(a), self.find(b));
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        self.parent[hi] = lo;
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::UnionFind;

    /// Against a brute-force labelling: components of random edges by repeated relaxation.
    #[test]
    fn sets_match_a_brute_force_labelling() {
        let mut seed = 7u64;
        let mut next = |n: usize| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) as usize % n
        };
        for n in [1, 2, 10, 200] {
            let edges: Vec<(usize, usize)> = (0..n).map(|_| (next(n), next(n))).collect();
            let mut uf = UnionFind::new(n);
            for &(a, b) in &edges {
                uf.union(a, b);
            }
            let mut label: Vec<usize> = (0..n).collect();
            loop {
                let mut changed = false;
                for &(a, b) in &edges {
                    let m = label[a].min(label[b]);
                    if label[a] != m || label[b] != m {
                        label[a] = m;
                        label[b] = m;
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            for (x, &l) in label.iter().enumerate() {
                assert_eq!(uf.find(x), l, "n {} x {}", n, x);
            }
        }
    }
}
