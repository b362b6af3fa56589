//! The input surface's sharp features and patches, for the sliding boundary: boundary
//! edges with their faces, the sharp ones (feature angle, label changes, non-manifold
//! edges), the groups of them that form feature lines rather than clutter, the patches
//! between feature lines, and the flat faces around a vertex.

use std::collections::HashMap;

use crate::boundary::surface::{dot, normal, sub};
use crate::geom::union_find::UnionFind;
use crate::mesh::{Mesh, Point};

/// Per boundary face: (region of its tet, marker of the file's matching triangle or 0).
fn face_labels(mesh: &Mesh, faces: &[[u32; 3]]) -> Vec<(i32, i32)> {
    let key = |f: &[u32; 3]| {
        let mut k = *f;
        k.sort_unstable();
        k
    };
    let mut marker: HashMap<[u32; 3], i32> = HashMap::new();
    for (f, &m) in mesh.faces.iter().zip(&mesh.face_markers) {
        let e = marker.entry(key(f)).or_insert(m);
        *e = (*e).min(m);
    }
    let mut region: HashMap<[u32; 3], i32> = HashMap::with_capacity(faces.len());
    for f in faces {
        region.insert(key(f), 0);
    }
    for (t, tet) in mesh.tets.iter().enumerate() {
        for face in crate::mesh::OPPOSITE_FACE {
            if let Some(r) = region.get_mut(&key(&face.map(|i| tet[i]))) {
                *r = mesh.regions[t];
            }
        }
    }
    faces.iter().map(|f| (region[&key(f)], marker.get(&key(f)).copied().unwrap_or(0))).collect()
}

/// Boundary edges (sorted vertex pairs, in sorted order) with the faces that contain them.
pub(crate) fn edge_faces(faces: &[[u32; 3]]) -> Vec<([u32; 2], Vec<usize>)> {
    let mut map: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
    for (f, t) in faces.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            map.entry([a.min(b), a.max(b)]).or_default().push(f);
        }
    }
    let mut edges: Vec<([u32; 2], Vec<usize>)> = map.into_iter().collect();
    edges.sort_unstable();
    edges
}

/// Boundary edges (of `edges`, with their faces) that are sharper than the feature angle,
/// separate faces with different labels, or do not have exactly two faces.
pub(super) fn sharp_edges(
    mesh: &Mesh,
    faces: &[[u32; 3]],
    edges: &[([u32; 2], Vec<usize>)],
    cos_limit: f64,
) -> Vec<[u32; 2]> {
    let v = &mesh.vertices;
    let labels = face_labels(mesh, faces);
    let normals: Vec<Point> =
        faces.iter().map(|f| normal(&v[f[0] as usize], &v[f[1] as usize], &v[f[2] as usize]).0).collect();
    let sharp = |fs: &[usize]| {
        fs.len() != 2 || labels[fs[0]] != labels[fs[1]] || dot(&normals[fs[0]], &normals[fs[1]]) < cos_limit
    };
    edges.iter().filter(|(_, fs)| sharp(fs)).map(|(e, _)| *e).collect()
}

/// The boundary edges (sorted pairs) that are feature lines for `feature_angle` degrees:
/// the sharp edges of `edges` (with their faces, `edge_faces`) that `features` keeps.
pub(crate) fn feature_edges(
    mesh: &Mesh,
    faces: &[[u32; 3]],
    edges: &[([u32; 2], Vec<usize>)],
    feature_angle: f64,
) -> Vec<[u32; 2]> {
    features(&sharp_edges(mesh, faces, edges, feature_angle.to_radians().cos()))
}

/// Patch number per face: components of faces joined across edges that are neither
/// `feature` edges nor non-manifold.
pub(super) fn patches(faces: &[[u32; 3]], edges: &[([u32; 2], Vec<usize>)], feature: &[[u32; 2]]) -> Vec<u32> {
    let feature: std::collections::HashSet<[u32; 2]> = feature.iter().copied().collect();
    let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); faces.len()];
    for (e, fs) in edges {
        if fs.len() == 2 && !feature.contains(e) {
            adjacent[fs[0]].push(fs[1]);
            adjacent[fs[1]].push(fs[0]);
        }
    }
    let mut patch = vec![u32::MAX; faces.len()];
    let mut next = 0;
    for seed in 0..faces.len() {
        if patch[seed] != u32::MAX {
            continue;
        }
        let mut stack = vec![seed];
        patch[seed] = next;
        while let Some(f) = stack.pop() {
            for &g in &adjacent[f] {
                if patch[g] == u32::MAX {
                    patch[g] = next;
                    stack.push(g);
                }
            }
        }
        next += 1;
    }
    patch
}

/// Connected groups of sharp edges with fewer edges than this are not features: on a
/// coarse triangulation of a smooth surface (CGAL Mesh_3, TetGen -Y) single sharp edges
/// and short runs of them appear everywhere, and each would pin two corners.
const MIN_FEATURE_EDGES: usize = 10;

/// The sharp edges that form features: connected groups of at least MIN_FEATURE_EDGES
/// in which vertices along a line (two sharp edges) outnumber branch and end points.
/// A CAD part's feature network is long lines meeting at few corners; the sharp edges
/// of a coarsely meshed organic surface form small branching clusters, which would pin
/// their vertices and help nobody.
pub(super) fn features(sharp: &[[u32; 2]]) -> Vec<[u32; 2]> {
    let mut index: HashMap<u32, usize> = HashMap::new();
    for e in sharp {
        for &x in e {
            let n = index.len();
            index.entry(x).or_insert(n);
        }
    }
    let mut sets = UnionFind::new(index.len());
    let mut degree = vec![0usize; index.len()];
    for e in sharp {
        let (i, j) = (index[&e[0]], index[&e[1]]);
        degree[i] += 1;
        degree[j] += 1;
        sets.union(i, j);
    }
    // per group: edges, line vertices, other vertices
    let mut count = vec![(0usize, 0usize, 0usize); index.len()];
    for e in sharp {
        count[sets.find(index[&e[0]])].0 += 1;
    }
    for (i, &d) in degree.iter().enumerate() {
        let r = sets.find(i);
        if d == 2 {
            count[r].1 += 1;
        } else {
            count[r].2 += 1;
        }
    }
    sharp
        .iter()
        .filter(|e| {
            let (edges, line, other) = count[sets.find(index[&e[0]])];
            edges >= MIN_FEATURE_EDGES && line >= other
        })
        .copied()
        .collect()
}

/// The plane of a vertex's boundary faces `around` (a point and the unit normal of the
/// largest), when every corner of them lies within 1e-10 x `diagonal` of it: the vertex
/// sits inside a flat face (of a flat patch, or of a flat part of a smooth one).
pub(super) fn local_plane(v: &[Point], faces: &[[u32; 3]], around: &[usize], diagonal: f64) -> Option<(Point, Point)> {
    let corners = |f: usize| faces[f].map(|x| v[x as usize]);
    let largest = around.iter().copied().max_by(|&a, &b| {
        let area = |f: usize| {
            let [p, q, r] = corners(f);
            normal(&p, &q, &r).1
        };
        area(a).total_cmp(&area(b))
    })?;
    let [p, q, r] = corners(largest);
    let (n, area) = normal(&p, &q, &r);
    if !(area > 0.0) {
        return None;
    }
    let flat = around.iter().all(|&f| corners(f).iter().all(|c| dot(&sub(c, &p), &n).abs() <= 1e-10 * diagonal));
    flat.then_some((p, n))
}

/// True when the two feature edges at vertex x turn by more than the feature angle.
pub(super) fn turns(v: &[Point], x: usize, ends: &[u32], cos_limit: f64) -> bool {
    let a = sub(&v[x], &v[ends[0] as usize]);
    let b = sub(&v[ends[1] as usize], &v[x]);
    let (la, lb) = (dot(&a, &a).sqrt(), dot(&b, &b).sqrt());
    !(la > 0.0 && lb > 0.0) || dot(&a, &b) / (la * lb) < cos_limit
}
