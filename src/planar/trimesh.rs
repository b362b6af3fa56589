//! A triangle mesh: a surface patch in 3D (the rest of a flattening) or a planar map.

use std::path::Path;

use crate::error::{Error, Result};
use crate::mesh::Point;

/// Vertices (z = 0 when `planar`) and counter-clockwise-or-not triangles, 0-based.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub vertices: Vec<Point>,
    pub triangles: Vec<[u32; 3]>,
    /// Every vertex has z = 0 (or the file was 2D).
    pub planar: bool,
}

impl TriMesh {
    /// Refuses a mesh with no triangle, a triangle that repeats a vertex, or a
    /// coordinate that is not finite.
    pub fn validate(&self, file: &Path) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::mesh(file, "no triangles"));
        }
        if let Some(t) = self.triangles.iter().position(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            return Err(Error::mesh(file, format!("triangle {} repeats a vertex", t + 1)));
        }
        if let Some(v) = self.vertices.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
            return Err(Error::mesh(file, format!("vertex {} has a coordinate that is not finite", v + 1)));
        }
        Ok(())
    }

    /// The boundary edges: edges of exactly one triangle, as (a, b) in triangle order.
    pub(crate) fn boundary_edges(&self) -> Vec<[u32; 2]> {
        let mut edges: Vec<([u32; 2], [u32; 2])> = self
            .triangles
            .iter()
            .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
            .map(|e| ([e[0].min(e[1]), e[0].max(e[1])], e))
            .collect();
        edges.sort_unstable();
        let mut out = Vec::new();
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j].0 == edges[i].0 {
                j += 1;
            }
            if j - i == 1 {
                out.push(edges[i].1);
            }
            i = j;
        }
        out
    }

    /// Whether each vertex is on a boundary edge.
    pub fn boundary_vertices(&self) -> Vec<bool> {
        let mut on = vec![false; self.vertices.len()];
        for e in self.boundary_edges() {
            on[e[0] as usize] = true;
            on[e[1] as usize] = true;
        }
        on
    }
}
