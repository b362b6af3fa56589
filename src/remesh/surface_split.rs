//! Opt-in surface refinement for a sliding boundary (`tetbound improve --refine-surface`,
//! issue 20 item 4): the boundary triangles whose three vertices are fixed corners cannot
//! change under sliding, so a triangle of them over the bound refuses the run before it
//! starts (`boundary::frozen_faces`). Splitting one of its edges at the midpoint puts a
//! new vertex on the input surface (the midpoint lies on the input triangles) that slides
//! like any other: in the surface when the edge is not a feature line, along the line
//! when it is. Every tet around the edge splits in two (`split::split_edge`), so the
//! input surface is kept as a point set while its triangulation changes.
//!
//! The edge split is the one off the feature lines, longest first: the cap triangles
//! TetGen -Y keeps have a long edge opposite an angle near 180 degrees, and a new vertex
//! that may leave that edge can open both halves. A triangle whose two edges at one corner
//! are both feature lines meeting at an angle whose best triangle (the isosceles one) is
//! over the bound is left alone: every triangle in that wedge has an angle at most that
//! wide at the corner, whatever is split.

use crate::boundary::features::{edge_faces, feature_edges};
use crate::boundary::slide::{Slide, SlideSettings};
use crate::measure::triangles::{triangle_angles, triangle_k};
use crate::mesh::{Mesh, Topology};

use super::split::split_edge;

/// What `split_frozen_triangles` did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct SurfaceSplit {
    /// Boundary triangles over the bound whose three vertices are fixed corners.
    pub frozen: usize,
    /// Boundary edges split (one new boundary vertex each).
    pub edges: usize,
    /// Of the frozen triangles, those left alone: a corner between two feature lines too
    /// narrow for the bound, or no edge off the feature lines.
    pub wedged: usize,
}

/// Splits a boundary edge of every boundary triangle over `k` whose three vertices are
/// fixed corners of the sliding boundary that `settings` defines (see the module docs).
/// Returns the refined mesh (new vertices appended, halves of split tets appended) and
/// what was done.
pub fn split_frozen_triangles(mesh: &Mesh, topo: &Topology, settings: &SlideSettings, k: f64) -> (Mesh, SurfaceSplit) {
    let fixed = Slide::new(mesh, topo, settings).fixed();
    let edges = edge_faces(&topo.boundary);
    let feature: std::collections::HashSet<[u32; 2]> =
        feature_edges(mesh, &topo.boundary, &edges, settings.feature_angle).into_iter().collect();
    let p = |v: u32| mesh.vertices[v as usize];
    let mut summary = SurfaceSplit::default();
    let mut chosen: Vec<[u32; 2]> = Vec::new();
    for f in &topo.boundary {
        if !f.iter().all(|&v| fixed[v as usize]) || triangle_k(&p(f[0]), &p(f[1]), &p(f[2])) <= k {
            continue;
        }
        summary.frozen += 1;
        match edge_to_split(mesh, f, &feature, k) {
            Some(e) if !chosen.contains(&e) => chosen.push(e),
            Some(_) => {}
            None => summary.wedged += 1,
        }
    }
    let mut out = mesh.clone();
    for &e in &chosen {
        split_edge(&mut out, e);
    }
    summary.edges = chosen.len();
    (out, summary)
}

/// The edge of boundary triangle `f` to split: its longest edge that is not in `feature`;
/// None when it has none, or when two of its edges are feature lines meeting at an angle
/// whose isosceles triangle has K over `k`.
fn edge_to_split(mesh: &Mesh, f: &[u32; 3], feature: &std::collections::HashSet<[u32; 2]>, k: f64) -> Option<[u32; 2]> {
    let p = |v: u32| mesh.vertices[v as usize];
    let sorted = |a: u32, b: u32| [a.min(b), a.max(b)];
    let angles = triangle_angles(&p(f[0]), &p(f[1]), &p(f[2]));
    // the edge opposite corner i joins the other two
    let opposite = |i: usize| sorted(f[(i + 1) % 3], f[(i + 2) % 3]);
    for (i, &angle) in angles.iter().enumerate() {
        let at_corner = [opposite((i + 1) % 3), opposite((i + 2) % 3)];
        if at_corner.iter().all(|e| feature.contains(e)) && isosceles_k(angle) > k {
            return None;
        }
    }
    (0..3).map(opposite).filter(|e| !feature.contains(e)).max_by(|a, b| {
        let len = |e: &[u32; 2]| crate::boundary::surface::dist2(&p(e[0]), &p(e[1]));
        len(a).total_cmp(&len(b))
    })
}

/// K of the isosceles triangle with apex `angle` degrees: the least K of a triangle with
/// an angle that small (for angles up to 60 degrees; 1 beyond).
fn isosceles_k(angle: f64) -> f64 {
    if angle >= 60.0 {
        return 1.0;
    }
    let t = angle.to_radians();
    triangle_k(&[0.0; 3], &[1.0, 0.0, 0.0], &[t.cos(), t.sin(), 0.0])
}
