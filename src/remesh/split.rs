//! An optional remedy for the tets that no boundary motion can fix: tets whose four
//! vertices all lie on the boundary. Each such tet with an interior edge (an edge that is
//! not an edge of the boundary surface) has its longest interior edge split at the
//! midpoint; every tet around that edge is split in two. The new vertex is interior, so
//! the tet's two halves each have a vertex the projection can move, while the boundary
//! surface triangulation stays exactly as it was (the split edges run through the
//! interior). This changes the connectivity, which is why it is opt-in
//! (`tetbound improve --split-boundary-tets`). A tet all of whose edges are boundary
//! edges (e.g. a tet filling a convex corner) has none to split; it gets a 2-3 flip
//! instead, through a face it shares with a tet whose fourth vertex is interior: the
//! two tets become three around the new edge, each holding that interior vertex.
//!
//! The paper (Section 5.2) also subdivides so that no tet has all its vertices on the
//! boundary; a split at the tet's centroid does not help (its four children are flatter
//! than the parent).

use std::collections::HashSet;

use crate::mesh::{Mesh, Topology};

/// What `split_boundary_tets` did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Split {
    /// All-boundary tets before, and how many of them had an interior edge.
    pub boundary_tets: usize,
    pub splittable: usize,
    /// Interior edges split (one new vertex each).
    pub edges: usize,
    /// 2-3 flips of picked tets without an interior edge (no vertex added).
    pub flipped: usize,
    /// All-boundary tets after.
    pub remaining: usize,
}

/// Which tets with all four vertices on the boundary get an interior vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SplitBoundaryTets {
    /// None: the connectivity is kept.
    #[default]
    No,
    /// Every such tet.
    All,
    /// Those whose input K is over the bound (or inverted): the ones no interior vertex
    /// can fix today, while the others already meet the bound.
    OverBound,
}

/// Splits the longest interior edge of every tet whose four vertices are on the boundary
/// (boundary from `topo`). Returns the refined mesh (new vertices appended, tets
/// replaced in place by their first half and the second halves appended) and a summary.
pub fn split_boundary_tets(mesh: &Mesh, topo: &Topology) -> (Mesh, Split) {
    split_boundary_tets_where(mesh, topo, |_| true)
}

/// `split_boundary_tets` restricted to the all-boundary tets with K over `k` or inverted.
pub(crate) fn split_boundary_tets_over(mesh: &Mesh, topo: &Topology, k: f64) -> (Mesh, Split) {
    let r_inv = crate::measure::quality::regular_edges_inverse();
    split_boundary_tets_where(mesh, topo, |t| {
        let p = t.map(|v| mesh.vertices[v as usize]);
        let q = crate::measure::quality::tet_quality(&p, &r_inv);
        q.inverted() || !(q.k <= k)
    })
}

/// Splits the all-boundary tets that `pick` selects (the summary counts them all).
fn split_boundary_tets_where(mesh: &Mesh, topo: &Topology, pick: impl Fn(&[u32; 4]) -> bool) -> (Mesh, Split) {
    let on = Mesh::boundary_vertices(&topo.boundary, mesh.vertices.len());
    let surface_edges = surface_edges(&topo.boundary);
    // vertices added by the splits (indices past `on`) are interior
    let all_on = |t: &[u32; 4]| t.iter().all(|&v| on.get(v as usize).copied().unwrap_or(false));
    let mut edges: Vec<[u32; 2]> = Vec::new();
    let mut seen = HashSet::new();
    let mut summary = Split::default();
    for t in &mesh.tets {
        if !all_on(t) {
            continue;
        }
        summary.boundary_tets += 1;
        if !pick(t) {
            continue;
        }
        if let Some(e) = longest_interior_edge(mesh, t, &surface_edges) {
            summary.splittable += 1;
            if seen.insert(e) {
                edges.push(e);
            }
        }
    }
    let mut out = mesh.clone();
    for e in &edges {
        split_edge(&mut out, *e);
    }
    summary.edges = edges.len();
    let unsplittable: Vec<usize> = (0..out.tets.len())
        .filter(|&t| all_on(&out.tets[t]) && pick(&out.tets[t]))
        .filter(|&t| longest_interior_edge(&out, &out.tets[t], &surface_edges).is_none())
        .collect();
    summary.flipped = flip_to_interior(&mut out, &unsplittable, &on, &topo.boundary);
    summary.remaining = out.tets.iter().filter(|t| all_on(t)).count();
    (out, summary)
}

/// Replaces each of the tets `picked` (all of whose vertices are on the boundary, `on`),
/// with a neighbour across an interior face (not a `boundary` nor a listed face, the same
/// region) whose fourth vertex e is interior, by the three tets around the new edge from
/// its own fourth vertex to e: the 2-3 flip, made when the three are positive (exact
/// orient3d) and the edge is new; of the faces that allow one, the flip whose worst new
/// tet has the lowest K. A tet takes part in at most one flip. Returns the flips made.
fn flip_to_interior(mesh: &mut Mesh, picked: &[usize], on: &[bool], boundary: &[[u32; 3]]) -> usize {
    if picked.is_empty() {
        return 0; // and no face map of a large mesh to build
    }
    let sorted = |mut f: [u32; 3]| {
        f.sort_unstable();
        f
    };
    let mut by_face: std::collections::HashMap<[u32; 3], Vec<usize>> = std::collections::HashMap::new();
    for (t, tet) in mesh.tets.iter().enumerate() {
        for f in crate::mesh::OPPOSITE_FACE {
            by_face.entry(sorted(f.map(|i| tet[i]))).or_default().push(t);
        }
    }
    let mut incident = vec![Vec::new(); mesh.vertices.len()];
    for (t, tet) in mesh.tets.iter().enumerate() {
        tet.iter().for_each(|&v| incident[v as usize].push(t));
    }
    let held: HashSet<[u32; 3]> = boundary.iter().chain(&mesh.faces).map(|&f| sorted(f)).collect();
    let interior = |v: u32| !on.get(v as usize).copied().unwrap_or(false);
    let r_inv = crate::measure::quality::regular_edges_inverse();
    let p = |v: u32| mesh.vertices[v as usize];
    let mut touched = vec![false; mesh.tets.len()];
    let mut made: Vec<(usize, usize, [[u32; 4]; 3])> = Vec::new();
    let mut new_edges: HashSet<[u32; 2]> = HashSet::new();
    for &t in picked {
        if touched[t] {
            continue;
        }
        let tet = mesh.tets[t];
        let mut best: Option<Flip23> = None;
        for (d_corner, f) in crate::mesh::OPPOSITE_FACE.iter().enumerate() {
            let face = sorted(f.map(|i| tet[i]));
            let Some(&n) = by_face[&face].iter().find(|&&n| n != t) else { continue };
            // (a tet naming a vertex twice, which the readers refuse, has no fourth vertex)
            let Some(&e) = mesh.tets[n].iter().find(|v| !face.contains(v)) else { continue };
            let d = tet[d_corner];
            if touched[n] || held.contains(&face) || mesh.regions[n] != mesh.regions[t] || !interior(e) {
                continue;
            }
            if incident[d as usize].iter().any(|&j| mesh.tets[j].contains(&e))
                || new_edges.contains(&[d.min(e), d.max(e)])
            {
                continue; // the edge de exists already
            }
            // each corner of the shared face in turn replaced by e keeps the tet's orientation
            let new = [0, 1, 2].map(|k| {
                let mut n = tet;
                n[f[k]] = e;
                n
            });
            let positive = new.iter().all(|n| {
                let q = n.map(p);
                crate::geom::predicates::orient3d(q[0], q[1], q[2], q[3]) > 0.0
            });
            if !positive {
                continue;
            }
            let worst = new
                .iter()
                .map(|n| crate::measure::quality::aspect_ratio_distortion(&n.map(p), &r_inv))
                .fold(0.0, f64::max);
            if best.as_ref().is_none_or(|b| worst < b.worst) {
                best = Some(Flip23 { worst, neighbour: n, new, edge: [d.min(e), d.max(e)] });
            }
        }
        if let Some(Flip23 { neighbour: n, new, edge, .. }) = best {
            new_edges.insert(edge);
            touched[t] = true;
            touched[n] = true;
            made.push((t, n, new));
        }
    }
    for &(t, n, new) in &made {
        let region = mesh.regions[t];
        mesh.tets[t] = new[0];
        mesh.tets[n] = new[1];
        mesh.tets.push(new[2]);
        mesh.regions.push(region);
    }
    made.len()
}

/// A candidate 2-3 flip of `flip_to_interior`: the neighbour across the shared face, the
/// three new tets, their worst K and the new edge (sorted).
struct Flip23 {
    worst: f64,
    neighbour: usize,
    new: [[u32; 4]; 3],
    edge: [u32; 2],
}

/// The edges of the boundary surface, as sorted vertex pairs.
fn surface_edges(boundary: &[[u32; 3]]) -> HashSet<[u32; 2]> {
    boundary.iter().flat_map(|f| (0..3).map(move |i| [f[i].min(f[(i + 1) % 3]), f[i].max(f[(i + 1) % 3])])).collect()
}

/// The longest edge of tet t that is not an edge of the boundary surface.
fn longest_interior_edge(mesh: &Mesh, t: &[u32; 4], surface: &HashSet<[u32; 2]>) -> Option<[u32; 2]> {
    let mut best: Option<([u32; 2], f64)> = None;
    for i in 0..4 {
        for j in i + 1..4 {
            let e = [t[i].min(t[j]), t[i].max(t[j])];
            if surface.contains(&e) {
                continue;
            }
            let len = crate::boundary::surface::dist2(&mesh.vertices[e[0] as usize], &mesh.vertices[e[1] as usize]);
            if best.is_none_or(|(_, l)| len > l) {
                best = Some((e, len));
            }
        }
    }
    best.map(|(e, _)| e)
}

/// Splits edge e = (a, b) at its midpoint m: every tet containing both a and b becomes
/// two, one with a replaced by m and one with b replaced by m (both keep the parent's
/// orientation, since m lies on the segment ab, and its region); so does every listed
/// face on the edge (keeping its marker). m's vertex reference is 0.
pub(super) fn split_edge(mesh: &mut Mesh, e: [u32; 2]) {
    let [a, b] = e;
    let (pa, pb) = (mesh.vertices[a as usize], mesh.vertices[b as usize]);
    let m = mesh.vertices.len() as u32;
    mesh.vertices.push(std::array::from_fn(|k| 0.5 * (pa[k] + pb[k])));
    mesh.vertex_refs.push(0);
    for f in 0..mesh.faces.len() {
        let face = mesh.faces[f];
        if face.contains(&a) && face.contains(&b) {
            mesh.faces[f] = face.map(|v| if v == b { m } else { v });
            mesh.faces.push(face.map(|v| if v == a { m } else { v }));
            let marker = mesh.face_markers[f];
            mesh.face_markers.push(marker);
        }
    }
    let n = mesh.tets.len();
    for t in 0..n {
        let tet = mesh.tets[t];
        if !(tet.contains(&a) && tet.contains(&b)) {
            continue;
        }
        mesh.tets[t] = tet.map(|v| if v == b { m } else { v });
        mesh.tets.push(tet.map(|v| if v == a { m } else { v }));
        let region = mesh.regions[t];
        mesh.regions.push(region);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::quality::signed_volume;

    #[test]
    fn splitting_keeps_volume_orientation_and_surface() {
        let mesh = Mesh::unit_cube(2);
        let topo = mesh.topology();
        let (out, s) = split_boundary_tets(&mesh, &topo);
        // the 2x2x2 Kuhn cube has all-boundary tets with interior edges
        assert!(s.boundary_tets > 0 && s.edges > 0, "{:?}", s);
        assert!((volume(&mesh) - 1.0).abs() < 1e-12);
        same_volume_positive_and_surface(&mesh, &topo, &out);
        assert!(s.remaining < s.boundary_tets, "{:?}", s);
    }

    fn volume(m: &Mesh) -> f64 {
        (0..m.tets.len()).map(|t| signed_volume(&m.tet_points(t))).sum::<f64>()
    }

    /// `out` fills the volume of `mesh` (with topology `topo`) with positive tets and has
    /// the same boundary triangles.
    fn same_volume_positive_and_surface(mesh: &Mesh, topo: &Topology, out: &Mesh) {
        assert!((volume(out) - volume(mesh)).abs() < 1e-12);
        assert!((0..out.tets.len()).all(|t| signed_volume(&out.tet_points(t)) > 0.0));
        let key = |f: &[u32; 3]| {
            let mut k = *f;
            k.sort_unstable();
            k
        };
        let before: HashSet<[u32; 3]> = topo.boundary.iter().map(key).collect();
        let after: HashSet<[u32; 3]> = out.topology().boundary.iter().map(key).collect();
        assert_eq!(before, after);
    }

    /// A flat cap on an octahedron coned from its centre: the cap tet has all four vertices
    /// on the boundary and every edge on the surface, so there is no edge to split; its
    /// one interior face is shared with a cone tet whose fourth vertex is the (interior)
    /// centre. It is 2-3 flipped: three positive tets around the new edge from the cap's
    /// apex to the centre, the volume and the boundary triangles the same, and no tet with
    /// all four vertices on the boundary left over the bound.
    #[test]
    fn a_cap_without_an_interior_edge_is_flipped_towards_the_interior() {
        let mut mesh = Mesh::default();
        let axes =
            [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
        mesh.vertices.extend(axes);
        mesh.vertices.push([0.0; 3]);
        // the apex just outside the face (+x, +y, +z): K of the cap is far over 5
        let c = 1.0 / 3.0 + 0.02;
        mesh.vertices.push([c, c, c]);
        let positive = |p: &[crate::mesh::Point], t: [u32; 4]| {
            if signed_volume(&t.map(|v| p[v as usize])) > 0.0 {
                t
            } else {
                [t[0], t[2], t[1], t[3]]
            }
        };
        for x in [0u32, 1] {
            for y in [2u32, 3] {
                for z in [4u32, 5] {
                    let t = positive(&mesh.vertices, [x, y, z, 6]);
                    mesh.tets.push(t);
                }
            }
        }
        let cap = positive(&mesh.vertices, [0, 2, 4, 7]);
        mesh.tets.push(cap);
        mesh.vertex_refs = vec![0; mesh.vertices.len()];
        mesh.regions = vec![0; mesh.tets.len()];
        let r_inv = crate::measure::quality::regular_edges_inverse();
        let k = |m: &Mesh, t: usize| crate::measure::quality::aspect_ratio_distortion(&m.tet_points(t), &r_inv);
        assert!(k(&mesh, 8) > 20.0, "the cap is not bad: {}", k(&mesh, 8));
        let topo = mesh.topology();
        let (out, s) = split_boundary_tets_over(&mesh, &topo, 5.0);
        assert_eq!((s.edges, s.flipped), (0, 1), "{:?}", s);
        assert_eq!(out.vertices, mesh.vertices);
        assert_eq!(out.tets.len(), 10);
        same_volume_positive_and_surface(&mesh, &topo, &out);
        assert!(!out.tets.contains(&cap));
        assert_eq!(out.tets.iter().filter(|t| t.contains(&6) && t.contains(&7)).count(), 3);
        assert_eq!(s.remaining, 0, "{:?}", s);
    }

    /// Listed faces on a split edge are split with it: on a cube of two regions (either side
    /// of the plane y = z) whose interface triangles are listed (as CGAL Mesh_3 lists them), every listed face of the
    /// output is a face of one of its tets, some listed faces were split, and the markers
    /// are kept.
    #[test]
    fn listed_faces_on_a_split_edge_are_split_too() {
        let mut mesh = Mesh::unit_cube(2);
        // the Kuhn tets lie on either side of the planes y = z, which hold the cubes' long
        // diagonals, the edges that get split
        for t in 0..mesh.tets.len() {
            let p = mesh.tet_points(t);
            let (y, z) = (p.iter().map(|p| p[1]).sum::<f64>(), p.iter().map(|p| p[2]).sum::<f64>());
            mesh.regions[t] = if y > z { 1 } else { 2 };
        }
        let key = |f: &[u32; 3]| {
            let mut k = *f;
            k.sort_unstable();
            k
        };
        let faces_of = |m: &Mesh| -> Vec<([u32; 3], i32)> {
            let mut all = std::collections::HashMap::new();
            for (t, tet) in m.tets.iter().enumerate() {
                for f in crate::mesh::OPPOSITE_FACE {
                    all.entry(key(&f.map(|i| tet[i]))).or_insert_with(Vec::new).push(m.regions[t]);
                }
            }
            all.into_iter().filter(|(_, r)| r.len() == 2 && r[0] != r[1]).map(|(f, _)| (f, 7)).collect()
        };
        for (f, marker) in faces_of(&mesh) {
            mesh.faces.push(f);
            mesh.face_markers.push(marker);
        }
        let listed = mesh.faces.len();
        assert!(listed > 0);
        let (out, _) = split_boundary_tets(&mesh, &mesh.topology());
        let tet_faces: HashSet<[u32; 3]> =
            out.tets.iter().flat_map(|t| crate::mesh::OPPOSITE_FACE.map(|f| key(&f.map(|i| t[i])))).collect();
        assert!(out.faces.iter().all(|f| tet_faces.contains(&key(f))), "a listed face is not a face of a tet");
        assert!(out.faces.len() > listed, "no listed face lay on a split edge: the test tests nothing");
        assert_eq!(out.faces.len(), out.face_markers.len());
        assert!(out.face_markers.iter().all(|&m| m == 7));
        // and they are still the interface: the same set as recomputed from the regions
        let interface: HashSet<[u32; 3]> = faces_of(&out).into_iter().map(|(f, _)| f).collect();
        let listed: HashSet<[u32; 3]> = out.faces.iter().map(key).collect();
        assert_eq!(listed, interface);
    }
}
