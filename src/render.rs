//! A picture of the mesh itself, in the style of the paper's Figure 7 (`--render FILE.svg`
//! on quality and improve): the boundary surface, shaded and half transparent, with every
//! tet over the bound (or inverted) drawn in red through it; before and after side by
//! side, seen from the same side at the same scale. Written by hand as SVG, as the
//! histograms are: an orthographic view and the painter's algorithm need no crate.
//!
//! The view looks along the bounding box's shortest axis, so the picture shows the
//! mesh's largest silhouette. Each red polygon carries its tet (`data-tet`, counted from
//! 0) so that a reader, or a test, can check the picture against the numbers.

use std::fmt::Write;

use crate::boundary::surface::normal;
use crate::measure::quality::mesh_quality;
use crate::mesh::{Mesh, Point, OPPOSITE_FACE};
use crate::plot::escape;

/// Width and height of one panel, pixels.
const PANEL: f64 = 460.0;

/// The SVG of `panels` (label and mesh, one or two) side by side, titled `title`, the
/// tets with K over `bound` (or inverted) in red.
pub fn render_svg(title: &str, panels: &[(&str, &Mesh)], bound: f64) -> String {
    let (lo, hi) = bounds(panels.iter().map(|p| p.1));
    let axis = (0..3).fold(0, |a, i| if hi[i] - lo[i] < hi[a] - lo[a] { i } else { a });
    // screen x, y and depth: (u, v, axis) right-handed, the viewer on the +axis side
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let extent = (hi[u] - lo[u]).max(hi[v] - lo[v]).max(f64::MIN_POSITIVE);
    let scale = (PANEL - 40.0) / extent;
    let (w, h) = (PANEL * panels.len() as f64, PANEL + 30.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    for (i, (label, mesh)) in panels.iter().enumerate() {
        let x0 = PANEL * i as f64 + 20.0;
        let to_screen = |p: &Point| (x0 + (p[u] - lo[u]) * scale, 40.0 + (hi[v] - p[v]) * scale);
        let q = mesh_quality(mesh);
        let bad: Vec<usize> = (0..mesh.tets.len()).filter(|&t| !(q[t].k <= bound) || q[t].inverted()).collect();
        // (depth, polygon): the surface's triangles and the bad tets' four faces
        let mut polygons: Vec<(f64, String)> = Vec::new();
        for f in &mesh.topology().boundary {
            let p = f.map(|x| mesh.vertices[x as usize]);
            let n = normal(&p[0], &p[1], &p[2]).0;
            let shade = (90.0 + 150.0 * n[axis].abs()).round() as u8;
            let fill = format!("rgb({shade},{shade},{shade})");
            let attrs = format!(r#"fill="{fill}" fill-opacity="0.45" stroke="{fill}" stroke-width="0.2""#);
            polygons.push((depth(&p, axis), polygon(&p, &to_screen, "surface", &attrs)));
        }
        for &t in &bad {
            for face in OPPOSITE_FACE {
                let p = face.map(|c| mesh.vertices[mesh.tets[t][c] as usize]);
                let attrs = format!(
                    r##"data-tet="{t}" fill="#d62728" fill-opacity="0.85" stroke="#7f0000" stroke-width="0.3""##
                );
                polygons.push((depth(&p, axis), polygon(&p, &to_screen, "bad", &attrs)));
            }
        }
        // far first
        polygons.sort_by(|a, b| a.0.total_cmp(&b.0));
        let _ = writeln!(s, r#"<g id="panel{i}">"#);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="20" font-size="13">{}: {} of {} tets over K {} or inverted</text>"#,
            x0,
            escape(label),
            bad.len(),
            mesh.tets.len(),
            bound
        );
        for (_, p) in &polygons {
            s.push_str(p);
            s.push('\n');
        }
        s.push_str("</g>\n");
    }
    let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#, w - 10.0, h - 8.0, escape(title));
    s.push_str("</svg>\n");
    s
}

/// The bounding box of every vertex of `meshes`.
fn bounds<'a>(meshes: impl Iterator<Item = &'a Mesh>) -> (Point, Point) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in meshes.flat_map(|m| m.vertices.iter()) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !lo[0].is_finite() {
        return ([0.0; 3], [1.0; 3]);
    }
    (lo, hi)
}

/// The mean coordinate along the view axis (the viewer looks from +infinity).
fn depth(p: &[Point; 3], axis: usize) -> f64 {
    (p[0][axis] + p[1][axis] + p[2][axis]) / 3.0
}

/// One SVG polygon of class `class`.
fn polygon(p: &[Point; 3], to_screen: &impl Fn(&Point) -> (f64, f64), class: &str, attrs: &str) -> String {
    let pts: Vec<String> = p
        .iter()
        .map(|q| {
            let (x, y) = to_screen(q);
            format!("{x:.2},{y:.2}")
        })
        .collect();
    format!(r#"<polygon class="{class}" points="{}" {attrs}/>"#, pts.join(" "))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One good and one flat tet: the flat one is drawn red (four faces), the good one not,
    /// and the surface has one polygon per boundary face (eight).
    #[test]
    fn the_bad_tets_are_drawn_in_red_and_the_surface_once() {
        let mesh = Mesh {
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, 0.9, 0.0],
                [0.5, 0.3, 0.8],
                [5.0, 0.0, 0.0],
                [6.0, 0.0, 0.0],
                [5.5, 0.9, 0.0],
                [5.5, 0.3, 0.01],
            ],
            tets: vec![[0, 1, 2, 3], [4, 5, 6, 7]],
            regions: vec![0, 0],
            ..Default::default()
        };
        let svg = render_svg("t", &[("before", &mesh)], 5.0);
        assert_eq!(svg.matches(r#"class="bad""#).count(), 4);
        assert_eq!(svg.matches(r#"data-tet="1""#).count(), 4);
        assert_eq!(svg.matches(r#"class="surface""#).count(), 8);
        assert!(svg.contains("before: 1 of 2 tets over K 5 or inverted"));
    }
}
