//! Whether a rest mesh and a mapped mesh describe one map: the same number of vertices
//! and the same tets in the same order (a map moves vertices, it does not renumber them).

use std::fmt;

use crate::mesh::Mesh;

/// How two meshes that should share their tets differ (the first difference found).
#[derive(Clone, Debug, PartialEq)]
pub enum Mismatch {
    Vertices {
        rest: usize,
        mapped: usize,
    },
    Tets {
        rest: usize,
        mapped: usize,
    },
    /// Tet `tet` (0-based) has these vertices (0-based) in each mesh; `differing` tets
    /// differ in all.
    Tet {
        tet: usize,
        rest: [u32; 4],
        mapped: [u32; 4],
        differing: usize,
    },
}

/// The first way `mapped` is not a map of `rest`, or None.
pub fn compare(rest: &Mesh, mapped: &Mesh) -> Option<Mismatch> {
    if rest.vertices.len() != mapped.vertices.len() {
        return Some(Mismatch::Vertices { rest: rest.vertices.len(), mapped: mapped.vertices.len() });
    }
    if rest.tets.len() != mapped.tets.len() {
        return Some(Mismatch::Tets { rest: rest.tets.len(), mapped: mapped.tets.len() });
    }
    let differ = |t: usize| rest.tets[t] != mapped.tets[t];
    let first = (0..rest.tets.len()).find(|&t| differ(t))?;
    Some(Mismatch::Tet {
        tet: first,
        rest: rest.tets[first],
        mapped: mapped.tets[first],
        differing: (first..rest.tets.len()).filter(|&t| differ(t)).count(),
    })
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let one = |t: &[u32; 4]| t.map(|v| (v + 1).to_string()).join(" ");
        match self {
            Mismatch::Vertices { rest, mapped } => write!(
                f,
                "the rest mesh has {} vertices and the mapped mesh {}: a map keeps every vertex",
                rest, mapped
            ),
            Mismatch::Tets { rest, mapped } => {
                write!(f, "the rest mesh has {} tets and the mapped mesh {}: a map keeps every tet", rest, mapped)
            }
            Mismatch::Tet { tet, rest, mapped, differing } => write!(
                f,
                "tet {} has vertices {} in the rest mesh and {} in the mapped mesh ({} tets differ; vertices and tets counted from 1 in file order): a map keeps the tets and their order",
                tet + 1,
                one(rest),
                one(mapped),
                differing
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_first_difference() {
        let a = Mesh::unit_cube(1);
        let mut b = a.clone();
        assert_eq!(compare(&a, &b), None);
        b.vertices[0][0] += 1.0; // moving vertices is what a map does
        assert_eq!(compare(&a, &b), None);
        b.tets[2].swap(0, 1);
        assert_eq!(compare(&a, &b), Some(Mismatch::Tet { tet: 2, rest: a.tets[2], mapped: b.tets[2], differing: 1 }));
        b.tets.pop();
        assert_eq!(compare(&a, &b), Some(Mismatch::Tets { rest: 6, mapped: 5 }));
        b.vertices.pop();
        assert!(compare(&a, &b).unwrap().to_string().starts_with("the rest mesh has 8 vertices and the mapped mesh 7"));
    }
}
