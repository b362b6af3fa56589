//! An optional remedy for the tets that keep a free-boundary run from reaching the
//! bound on TetGen meshes: 3-2 flips of interior edges shared by exactly three tets.
//!
//! Measured on TetGen meshes (fandisk -pq1.2Y, 49K tets; elephant -pq1.4a8e-6, 96K): 4% of all tets
//! have two opposite interior edges of valence 3, but about half of the tets that stay
//! over K = 5 do; 20-23% of all tets touch an interior valence-3 edge, but 92-97% of the
//! stubborn ones do. Around such an edge ab the three tets abcd, abde, abec fill the
//! bipyramid over the link triangle cde and are tied to each other; when ab crosses the
//! triangle cde, the flip replaces them by the two tets cdea and cdeb. No vertex moves
//! and the boundary surface is unchanged (every face around an interior edge is
//! interior), but the connectivity changes, which is why it is opt-in
//! (`tetbound improve --flip-valence3`).
//!
//! A flip is made only when both new tets are positively oriented (exact orient3d) and
//! the worse of them is no worse, in K, than the worst of the three old ones (the usual
//! rule of flip-based mesh improvement); tets of different regions and listed
//! (interface) faces are left alone. Flips run in passes, in sorted edge order, so the
//! result does not depend on hashing or threads.

use rayon::prelude::*;
use std::collections::HashSet;

use crate::geom::predicates::orient3d;
use crate::measure::quality::{aspect_ratio_distortion, regular_edges_inverse};
use crate::mesh::{Mesh, Point};

/// One 3-2 flip, kept so that it can be undone (`unflip`): the three tets around the
/// removed edge, the two that replaced them, and their region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flip {
    pub old: [[u32; 4]; 3],
    pub new: [[u32; 4]; 2],
    pub region: i32,
}

/// What `flip_valence3_edges` did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flips {
    /// Interior edges of valence 3 in the input.
    pub candidates: usize,
    /// 3-2 flips made (each removes one edge and one tet).
    pub flips: usize,
    /// Interior edges of valence 3 left.
    pub remaining: usize,
    /// Worst K over all tets before and after the flips.
    pub k_before: f64,
    pub k_after: f64,
    /// The flips in the order they were made (undoing them in reverse order gives the
    /// input's tets back).
    pub made: Vec<Flip>,
}

/// Passes over the mesh at most (flips can create new valence-3 edges).
const MAX_PASSES: usize = 10;

/// Applies improving 3-2 flips to interior edges of valence 3 until none is left or
/// MAX_PASSES passes are done. Returns the new mesh (vertices, their labels and the
/// listed faces unchanged; tets renumbered) and a summary.
pub fn flip_valence3_edges(mesh: &Mesh) -> (Mesh, Flips) {
    let mut tets = mesh.tets.clone();
    let mut regions = mesh.regions.clone();
    let mut summary = Flips::default();
    for pass in 0..=MAX_PASSES {
        let edges = valence3_edges(&tets, &mesh.faces);
        let count = edges.len();
        if pass == 0 {
            summary.candidates = count;
        }
        let made =
            if pass < MAX_PASSES { flip_pass(&mesh.vertices, edges, &mut tets, &mut regions) } else { Vec::new() };
        summary.flips += made.len();
        let none = made.is_empty();
        summary.made.extend(made);
        if none {
            summary.remaining = count;
            break;
        }
    }
    summary.k_before = worst_k(&mesh.vertices, &mesh.tets);
    summary.k_after = worst_k(&mesh.vertices, &tets);
    (Mesh { tets, regions, ..mesh.clone() }, summary)
}

/// Per tet: whether it has an interior edge shared by exactly three tets (an edge that
/// `flip_valence3_edges` would try to flip).
pub(crate) fn around_valence3_edges(mesh: &Mesh) -> Vec<bool> {
    around_valence3(&mesh.tets, &mesh.faces)
}

/// The same for bare `tets` whose listed `faces` (region interfaces) an edge's ring may
/// not cross.
pub(crate) fn around_valence3(tets: &[[u32; 4]], faces: &[[u32; 3]]) -> Vec<bool> {
    let mut around = vec![false; tets.len()];
    for (_, ts) in valence3_edges(tets, faces) {
        ts.iter().for_each(|&j| around[j] = true);
    }
    around
}

/// One pass over the valence-3 `edges` of `tets`: every valid, improving flip whose
/// three tets no earlier flip of this pass touched. Returns the flips made.
fn flip_pass(
    vertices: &[Point],
    edges: Vec<([u32; 2], [usize; 3])>,
    tets: &mut Vec<[u32; 4]>,
    regions: &mut Vec<i32>,
) -> Vec<Flip> {
    let mut touched = vec![false; tets.len()];
    let mut removed: Vec<usize> = Vec::new();
    let mut added: Vec<([u32; 4], i32)> = Vec::new();
    let mut made = Vec::new();
    for (_, around) in edges {
        if around.iter().any(|&j| touched[j]) || around.iter().any(|&j| regions[j] != regions[around[0]]) {
            continue;
        }
        let Some(new) = flip(vertices, around.map(|j| tets[j])) else { continue };
        around.iter().for_each(|&j| touched[j] = true);
        removed.extend(around);
        added.extend(new.map(|t| (t, regions[around[0]])));
        made.push(Flip { old: around.map(|j| tets[j]), new, region: regions[around[0]] });
    }
    rebuild(tets, regions, &removed, &added);
    made
}

/// The tets without those in `removed`, followed by `added` (with their regions).
fn rebuild(tets: &mut Vec<[u32; 4]>, regions: &mut Vec<i32>, removed: &[usize], added: &[([u32; 4], i32)]) {
    let gone: HashSet<usize> = removed.iter().copied().collect();
    let kept: Vec<usize> = (0..tets.len()).filter(|j| !gone.contains(j)).collect();
    let mut t: Vec<[u32; 4]> = kept.iter().map(|&j| tets[j]).collect();
    let mut r: Vec<i32> = kept.iter().map(|&j| regions[j]).collect();
    t.extend(added.iter().map(|a| a.0));
    r.extend(added.iter().map(|a| a.1));
    *tets = t;
    *regions = r;
}

/// Interior edges shared by exactly three tets, none of whose faces around the edge is
/// a listed (interface) face, in sorted order, with the three tets. (Sorted lists
/// rather than hash maps: a 1M-tet mesh has 6M edge slots, and sorting them in
/// parallel is fast and does not depend on the thread count.)
fn valence3_edges(tets: &[[u32; 4]], faces: &[[u32; 3]]) -> Vec<([u32; 2], [usize; 3])> {
    let mut edges: Vec<([u32; 2], u32)> = tets
        .par_iter()
        .enumerate()
        .flat_map_iter(|(j, t)| EDGES.iter().map(move |&(a, b)| (sorted2(t[a], t[b]), j as u32)))
        .collect();
    edges.par_sort_unstable();
    let mut all_faces: Vec<[u32; 3]> =
        tets.par_iter().flat_map_iter(|t| (0..4).map(move |skip| face_of(t, skip))).collect();
    all_faces.par_sort_unstable();
    let mut listed: Vec<[u32; 3]> = faces.iter().map(|f| sorted3(*f)).collect();
    listed.sort_unstable();
    let count = |f: &[u32; 3]| all_faces.partition_point(|g| g <= f) - all_faces.partition_point(|g| g < f);
    let groups: Vec<&[([u32; 2], u32)]> = edges.chunk_by(|x, y| x.0 == y.0).filter(|g| g.len() == 3).collect();
    groups
        .par_iter()
        .filter_map(|g| {
            let (e, ts) = (g[0].0, [g[0].1 as usize, g[1].1 as usize, g[2].1 as usize]);
            let link = link_vertices(tets, e, &ts)?;
            // every face e + link vertex must be shared by two tets (interior) and unlisted
            let interior = link.iter().all(|&c| {
                let f = sorted3([e[0], e[1], c]);
                count(&f) == 2 && listed.binary_search(&f).is_err()
            });
            // the new face cde must not exist already (it cannot in a valid mesh)
            let fresh = count(&sorted3(link)) == 0;
            (interior && fresh).then_some((e, ts))
        })
        .collect()
}

/// The six edges of a tet, as pairs of corners.
const EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// The face of tet t opposite corner `skip`, as a sorted triple.
fn face_of(t: &[u32; 4], skip: usize) -> [u32; 3] {
    let mut f = [0; 3];
    let mut k = 0;
    for (c, &v) in t.iter().enumerate() {
        if c != skip {
            f[k] = v;
            k += 1;
        }
    }
    sorted3(f)
}

/// The three vertices of the link of edge e (the vertices other than e's in its three
/// tets), or None when the tets do not close up around e.
fn link_vertices(tets: &[[u32; 4]], e: [u32; 2], around: &[usize]) -> Option<[u32; 3]> {
    let mut link: Vec<u32> = around.iter().flat_map(|&j| tets[j]).filter(|v| !e.contains(v)).collect();
    link.sort_unstable();
    link.dedup();
    (link.len() == 3).then(|| [link[0], link[1], link[2]])
}

/// The 3-2 flip of the three tets around an edge ab: the two tets (c, d, e, a) and
/// (c, e, d, b), ordered to be positive, when both are strictly positive (exact) and
/// their worst K is no worse than the old tets' worst; else None.
fn flip(vertices: &[Point], old: [[u32; 4]; 3]) -> Option<[[u32; 4]; 2]> {
    let mut shared: Vec<u32> = old[0].iter().copied().filter(|v| old[1].contains(v) && old[2].contains(v)).collect();
    shared.sort_unstable();
    let [a, b] = <[u32; 2]>::try_from(shared).ok()?;
    let mut link: Vec<u32> = old.iter().flatten().copied().filter(|&v| v != a && v != b).collect();
    link.sort_unstable();
    link.dedup();
    let [c, d, e] = <[u32; 3]>::try_from(link).ok()?;
    let p = |v: u32| vertices[v as usize];
    let (d, e) = if orient3d(p(c), p(d), p(e), p(a)) > 0.0 { (d, e) } else { (e, d) };
    let new = [[c, d, e, a], [c, e, d, b]];
    let positive = new.iter().all(|t| orient3d(p(t[0]), p(t[1]), p(t[2]), p(t[3])) > 0.0);
    (positive && worst_k(vertices, &new) <= worst_k(vertices, &old)).then_some(new)
}

/// The largest K over the given tets.
fn worst_k(vertices: &[Point], tets: &[[u32; 4]]) -> f64 {
    let r = regular_edges_inverse();
    tets.par_iter().map(|t| aspect_ratio_distortion(&t.map(|v| vertices[v as usize]), &r)).reduce(|| 0.0, f64::max)
}

fn sorted2(a: u32, b: u32) -> [u32; 2] {
    [a.min(b), a.max(b)]
}

fn sorted3(mut f: [u32; 3]) -> [u32; 3] {
    f.sort_unstable();
    f
}
