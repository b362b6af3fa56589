//! The tetrahedral mesh: vertices, tets, region labels and boundary-face markers,
//! plus the topology checks every reader runs before a mesh reaches the numerics.
//!
//! Orientation convention: a tet `[a, b, c, d]` is positively oriented when
//! `det[b - a, c - a, d - a] > 0` (right-handed, as in VTK, Gmsh and Medit). Readers
//! convert each format's own convention to this one (see `crate::io`).

use rayon::prelude::*;
use std::path::Path;

use crate::error::{Error, Result};

/// A point in 3-space.
pub type Point = [f64; 3];

/// A tetrahedral mesh as read from a file.
///
/// `regions`, `vertex_refs` and `face_markers` are 0 where the file gives no label.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex coordinates.
    pub vertices: Vec<Point>,
    /// One integer label per vertex (Medit reference, TetGen boundary marker).
    pub vertex_refs: Vec<i32>,
    /// Tets as four vertex indices, positively oriented (see module docs).
    pub tets: Vec<[u32; 4]>,
    /// Region (subdomain) label per tet.
    pub regions: Vec<i32>,
    /// Triangles listed in the file (boundary and interface faces), as vertex indices.
    pub faces: Vec<[u32; 3]>,
    /// Marker per listed triangle.
    pub face_markers: Vec<i32>,
    /// The program that wrote the file, when the file says so (e.g. "tetgen -pq1.2").
    pub generator: Option<String>,
}

/// What `Mesh::topology` found: problems that do not stop tetbound but that a user
/// should hear about.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Topology {
    /// Boundary faces (owned by exactly one tet), oriented outward for positive tets.
    pub boundary: Vec<[u32; 3]>,
    /// Faces shared by more than two tets.
    pub non_manifold_faces: usize,
    /// Vertices that no tet references.
    pub unreferenced_vertices: usize,
}

/// The face opposite local vertex i, ordered so its normal points out of a positive tet.
pub(crate) const OPPOSITE_FACE: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

impl Mesh {
    /// The four corner points of tet `t`.
    pub fn tet_points(&self, t: usize) -> [Point; 4] {
        self.tets[t].map(|v| self.vertices[v as usize])
    }

    /// Checks what a numerics routine relies on and returns an error naming `file`
    /// on the first violation: array lengths agree, every coordinate is finite,
    /// every index is in range, no tet repeats a vertex.
    pub fn validate(&self, file: &Path) -> Result<()> {
        self.check_lengths(file)?;
        if let Some(i) = self.vertices.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(Error::mesh(file, format!("vertex {} has a non-finite coordinate", i + 1)));
        }
        let n = self.vertices.len();
        for (t, tet) in self.tets.iter().enumerate() {
            check_cell(file, "tet", t, tet, n)?;
        }
        for (f, face) in self.faces.iter().enumerate() {
            check_cell(file, "triangle", f, face, n)?;
        }
        Ok(())
    }

    fn check_lengths(&self, file: &Path) -> Result<()> {
        if self.vertex_refs.len() != self.vertices.len()
            || self.regions.len() != self.tets.len()
            || self.face_markers.len() != self.faces.len()
        {
            return Err(Error::mesh(file, "label arrays do not match element counts"));
        }
        if self.tets.is_empty() {
            return Err(Error::mesh(file, "the file holds no tetrahedra"));
        }
        Ok(())
    }

    /// Boundary faces, non-manifold faces and unreferenced vertices, from connectivity
    /// alone. Assumes `validate` passed.
    pub fn topology(&self) -> Topology {
        let keys = sorted_face_keys(&self.tets);
        let mut topo = Topology::default();
        let mut i = 0;
        while i < keys.len() {
            let mut j = i + 1;
            while j < keys.len() && keys[j].0 == keys[i].0 {
                j += 1;
            }
            match j - i {
                1 => {
                    let (t, local) = ((keys[i].1 / 4) as usize, (keys[i].1 % 4) as usize);
                    topo.boundary.push(OPPOSITE_FACE[local].map(|k| self.tets[t][k]));
                }
                2 => {}
                _ => topo.non_manifold_faces += 1,
            }
            i = j;
        }
        let mut used = vec![false; self.vertices.len()];
        for tet in &self.tets {
            for &v in tet {
                used[v as usize] = true;
            }
        }
        topo.unreferenced_vertices = used.iter().filter(|u| !**u).count();
        topo
    }

    /// Marks each vertex that lies on a boundary face.
    pub fn boundary_vertices(boundary: &[[u32; 3]], n_vertices: usize) -> Vec<bool> {
        let mut on = vec![false; n_vertices];
        for f in boundary {
            for &v in f {
                on[v as usize] = true;
            }
        }
        on
    }

    /// Reverses the orientation of every tet (swaps its last two vertices).
    pub fn flip_all(&mut self) {
        self.tets.par_iter_mut().for_each(|t| t.swap(2, 3));
    }

    /// The axis-aligned bounding box (min, max) of the vertices.
    pub fn bounding_box(&self) -> (Point, Point) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// Length of the bounding-box diagonal: the scale that displacements are reported against.
    pub fn bbox_diagonal(&self) -> f64 {
        let (lo, hi) = self.bounding_box();
        let d = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
        if d.is_finite() && d > 1e-150 {
            return d;
        }
        // beyond the range of squares (a mesh far from unit size): the same, scaled
        let s = (0..3).map(|k| (hi[k] / 2.0 - lo[k] / 2.0).abs()).fold(0.0, f64::max);
        if !(s > 0.0) {
            return 0.0;
        }
        2.0 * s * (0..3).map(|k| ((hi[k] / 2.0 - lo[k] / 2.0) / s).powi(2)).sum::<f64>().sqrt()
    }
}

/// Meshes whose bounding-box diagonal lies in [2^-FRAME_RANGE, 2^FRAME_RANGE] are
/// measured and improved where they stand; others are scaled into [1, 4) first. Inside
/// the range, products of up to six coordinates (squared volumes, cofactor norms) stay
/// far from underflow and overflow; beyond 10^+-80 the results were seen to drift.
pub(crate) const FRAME_RANGE: i32 = 64;

impl Mesh {
    /// The exponent e for which scaling every coordinate by 2^e is needed and brings the
    /// bounding-box diagonal into [1, 4): 0 when the diagonal lies within
    /// 2^+-`FRAME_RANGE` (or the mesh is a point). e is even, so that squares and square
    /// roots scale exactly too, and it keeps the largest coordinate below 2^1000.
    /// Multiplying by a power of two is exact (short of subnormal results), so a mesh in
    /// micrometres or light years is measured as the same mesh in metres.
    pub(crate) fn frame_exponent(&self) -> i32 {
        let (lo, hi) = self.bounding_box();
        let extent = (0..3).map(|k| (hi[k] / 2.0 - lo[k] / 2.0).abs()).fold(0.0, f64::max);
        let largest = (0..3).map(|k| lo[k].abs().max(hi[k].abs())).fold(0.0, f64::max);
        if !(extent > 0.0) || !extent.is_finite() {
            return 0;
        }
        // extent is half the largest side: the diagonal lies in [2 extent, 2 sqrt3 extent]
        let e_diag = exponent_of(extent) + 1;
        if (-FRAME_RANGE..=FRAME_RANGE).contains(&e_diag) {
            return 0;
        }
        let mut e = -e_diag;
        e += e.rem_euclid(2);
        while e > 0 && exponent_of(largest) + e > 1000 {
            e -= 2;
        }
        e
    }

    /// Multiplies every coordinate by 2^e (exact, short of subnormal results).
    pub(crate) fn scale_by_pow2(&mut self, e: i32) {
        for p in &mut self.vertices {
            *p = p.map(|c| scale_pow2(c, e));
        }
    }
}

/// The binary exponent of a positive finite x: x lies in [2^e, 2^(e+1)).
fn exponent_of(x: f64) -> i32 {
    if x == 0.0 {
        return i32::MIN / 2;
    }
    x.log2().floor() as i32
}

/// x * 2^e, in steps that keep every factor representable.
pub(crate) fn scale_pow2(x: f64, e: i32) -> f64 {
    let mut x = x;
    let mut e = e;
    while e != 0 {
        let step = e.clamp(-1000, 1000);
        x *= 2f64.powi(step);
        e -= step;
    }
    x
}

impl Mesh {
    /// The unit cube as an n x n x n grid of cells, each split into the six Kuhn tets
    /// around its main diagonal: (n+1)^3 vertices, 6 n^3 positive tets. The paper's
    /// Table 2 uses such meshes (n = 4 gives its 125 vertices and 384 tets).
    pub fn unit_cube(n: usize) -> Mesh {
        let id = |i: usize, j: usize, k: usize| (i + (n + 1) * (j + (n + 1) * k)) as u32;
        let h = 1.0 / n.max(1) as f64;
        let mut mesh = Mesh::default();
        for k in 0..=n {
            for j in 0..=n {
                for i in 0..=n {
                    mesh.vertices.push([i as f64 * h, j as f64 * h, k as f64 * h]);
                }
            }
        }
        const PERMS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    for perm in PERMS {
                        let mut c = [i, j, k];
                        let mut tet = [id(i, j, k); 4];
                        for (step, &axis) in perm.iter().enumerate() {
                            c[axis] += 1;
                            tet[step + 1] = id(c[0], c[1], c[2]);
                        }
                        // odd permutations give negative Kuhn tets
                        if matches!(perm, [0, 2, 1] | [1, 0, 2] | [2, 1, 0]) {
                            tet.swap(2, 3);
                        }
                        mesh.tets.push(tet);
                    }
                }
            }
        }
        mesh.vertex_refs = vec![0; mesh.vertices.len()];
        mesh.regions = vec![0; mesh.tets.len()];
        mesh
    }
}

/// Checks one cell's indices: in range and pairwise distinct.
fn check_cell(file: &Path, kind: &str, index: usize, cell: &[u32], n: usize) -> Result<()> {
    for &v in cell {
        if v as usize >= n {
            return Err(Error::mesh(
                file,
                format!("{} {} refers to vertex {} but there are only {} vertices", kind, index + 1, v as u64 + 1, n),
            ));
        }
    }
    for a in 0..cell.len() {
        for b in a + 1..cell.len() {
            if cell[a] == cell[b] {
                return Err(Error::mesh(file, format!("{} {} repeats vertex {}", kind, index + 1, cell[a] as u64 + 1)));
            }
        }
    }
    Ok(())
}

/// The tets at each of `n` vertices, in compressed rows: `at[start[v]..start[v + 1]]`
/// are the tets that touch vertex v, in tet order.
pub(crate) fn tets_at_vertices(tets: &[[u32; 4]], n: usize) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; n + 1];
    tets.iter().flatten().for_each(|&v| start[v as usize + 1] += 1);
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut at = vec![0u32; start[n]];
    for (j, t) in tets.iter().enumerate() {
        for &v in t {
            at[fill[v as usize]] = j as u32;
            fill[v as usize] += 1;
        }
    }
    (start, at)
}

/// For each tet, the tet across each of its four faces (None on the boundary or at a
/// non-manifold face).
pub(crate) fn face_neighbours(tets: &[[u32; 4]]) -> Vec<[Option<u32>; 4]> {
    let keys = sorted_face_keys(tets);
    let mut out = vec![[None; 4]; tets.len()];
    let mut i = 0;
    while i < keys.len() {
        let mut j = i + 1;
        while j < keys.len() && keys[j].0 == keys[i].0 {
            j += 1;
        }
        if j - i == 2 {
            let (a, b) = (keys[i].1, keys[i + 1].1);
            out[(a / 4) as usize][(a % 4) as usize] = Some(b / 4);
            out[(b / 4) as usize][(b % 4) as usize] = Some(a / 4);
        }
        i = j;
    }
    out
}

/// Every tet face as (sorted vertex triple, 4 * tet + local face), sorted, so equal
/// faces are adjacent. Sorting the full key makes the order independent of threads.
fn sorted_face_keys(tets: &[[u32; 4]]) -> Vec<([u32; 3], u32)> {
    let mut keys: Vec<([u32; 3], u32)> = tets
        .par_iter()
        .enumerate()
        .flat_map_iter(|(t, tet)| {
            (0..4).map(move |i| {
                let mut k = OPPOSITE_FACE[i].map(|j| tet[j]);
                k.sort_unstable();
                (k, (t * 4 + i) as u32)
            })
        })
        .collect();
    keys.par_sort_unstable();
    keys
}
