//! Tests of `unflip`.

use super::{spread, State};
use crate::linalg::test_util::Rng;
use crate::mesh::Mesh;
use crate::remesh::flip::Flip;

/// The tets of an n x n x n grid of cubes, six per cube (Kuhn), on (n+1)^3 vertices.
fn grid(n: u32) -> Vec<[u32; 4]> {
    let id = |x: u32, y: u32, z: u32| x + (n + 1) * (y + (n + 1) * z);
    let mut tets = vec![];
    for (x, y, z) in (0..n).flat_map(|x| (0..n).flat_map(move |y| (0..n).map(move |z| (x, y, z)))) {
        let c = |i: u32| id(x + (i & 1), y + ((i >> 1) & 1), z + ((i >> 2) & 1));
        for p in [[1, 2, 4], [1, 4, 2], [2, 1, 4], [2, 4, 1], [4, 1, 2], [4, 2, 1]] {
            let (a, b) = (p[0], p[0] | p[1]);
            tets.push([c(0), c(a), c(b), c(7)]);
        }
    }
    tets
}

#[test]
fn spread_flips_have_apart_neighbourhoods_and_every_other_flip_meets_one() {
    let tets = grid(8);
    let vertices = 9 * 9 * 9;
    let mut rng = Rng::new(5);
    // flips over random triples of tets: spread only looks at their vertices
    let made: Vec<Flip> = (0..300)
        .map(|_| {
            let mut pick = || tets[(rng.next_u64() % tets.len() as u64) as usize];
            let t0 = pick();
            Flip { old: [t0, t0, t0], new: [t0, t0], region: 0 }
        })
        .collect();
    let costly: Vec<usize> = (0..made.len()).collect();
    for rings in [1, 2, 3] {
        let picked = spread(&made, &costly, &tets, vertices, rings);
        // brute force: the vertices a flip's local projection may move are its own and
        // `rings` times those sharing a tet with them
        let moving = |i: usize| -> Vec<bool> {
            let mut m = vec![false; vertices];
            made[i].old.iter().flatten().for_each(|&v| m[v as usize] = true);
            for _ in 0..rings {
                let grow: Vec<&[u32; 4]> = tets.iter().filter(|t| t.iter().any(|&v| m[v as usize])).collect();
                grow.iter().for_each(|t| t.iter().for_each(|&v| m[v as usize] = true));
            }
            m
        };
        let touches_both = |a: &[bool], b: &[bool]| {
            tets.iter().any(|t| t.iter().any(|&v| a[v as usize]) && t.iter().any(|&v| b[v as usize]))
        };
        assert!(picked.len() > 1 && picked.len() < made.len(), "{} picked with {} rings", picked.len(), rings);
        for (x, &i) in picked.iter().enumerate() {
            for &j in &picked[x + 1..] {
                assert!(!touches_both(&moving(i), &moving(j)), "flips {} and {} share a tet ({} rings)", i, j, rings);
            }
        }
        // greedy in order: a flip left out meets an earlier picked one
        for i in (0..made.len()).filter(|i| !picked.contains(i)) {
            assert!(
                picked.iter().filter(|&&j| j < i).any(|&j| touches_both(&moving(i), &moving(j))),
                "flip {} left out for nothing ({} rings)",
                i,
                rings
            );
        }
    }
}

#[test]
fn the_check_at_changed_vertices_agrees_with_the_whole_certificate() {
    // a Kuhn grid of the unit cube (every tet within K = 5) with three vertices moved at a
    // time, some far enough to take a tet over the bound or invert it: the certificate of
    // the tets at the moved vertices alone must say what the whole mesh's does
    let input = Mesh::unit_cube(4);
    let mut rng = Rng::new(11);
    let mut seen = [0; 2];
    for _ in 0..300 {
        let mut state =
            State { tets: input.tets.clone(), regions: input.regions.clone(), vertices: input.vertices.clone() };
        let mut marked = vec![false; input.vertices.len()];
        for _ in 0..3 {
            let v = (rng.next_u64() % input.vertices.len() as u64) as usize;
            marked[v] = true;
            // the grid's spacing is 0.25
            state.vertices[v].iter_mut().for_each(|c| *c += 0.3 * (rng.uniform() - 0.5));
        }
        let whole = state.certified(&input, 5.0);
        assert_eq!(state.certified_near(&input, &marked, 5.0), whole);
        seen[whole as usize] += 1;
    }
    assert!(seen[0] > 20 && seen[1] > 20, "certified / not: {:?}", seen);
}
