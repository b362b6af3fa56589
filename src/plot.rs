//! Pictures of a mesh's quality (`--plot FILE.svg` on quality and improve): histograms of
//! K (log scale) and of all dihedral angles, before and after, as one SVG file written by
//! hand (no plotting crate: two panels of bars, axes and labels are a few lines of text).
//!
//! Each bar carries its count (`data-count`) so that a reader, or a test, can check the
//! picture against the numbers. Tets with infinite K (flat or inverted) have their own bar
//! at the right of the K panel.

use std::fmt::Write;

use crate::measure::quality::{dihedral_angles, mesh_quality};
use crate::mesh::Mesh;

/// One mesh's data for the histograms.
pub struct Series {
    /// "before" or "after".
    pub label: String,
    /// K per tet (infinity for flat or inverted tets).
    pub k: Vec<f64>,
    /// The six dihedral angles of every tet, degrees.
    pub dihedral: Vec<f64>,
}

impl Series {
    /// The per-tet K and dihedral angles of `mesh`.
    pub fn of(label: &str, mesh: &Mesh) -> Series {
        let q = mesh_quality(mesh);
        let dihedral = (0..mesh.tets.len()).flat_map(|t| dihedral_angles(&mesh.tet_points(t))).collect();
        Series { label: label.into(), k: q.iter().map(|t| t.k).collect(), dihedral }
    }
}

/// Bars of each histogram.
const K_BINS: usize = 40;
const DIHEDRAL_BINS: usize = 36;

/// Fill colours of the series, in order (before, after).
const COLOURS: [&str; 2] = ["#9e9e9e", "#1f6fd1"];

/// The SVG of the two histograms of `series` (one or two), titled `title`, with the
/// bound K drawn as a red line when given.
pub fn histograms_svg(title: &str, series: &[Series], bound: Option<f64>) -> String {
    let (w, h) = (960.0, 400.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(s, r#"<text x="{}" y="17" text-anchor="end" font-size="14">{}</text>"#, w - 40.0, escape(title));
    // K: log10 bins from K = 1 to just past the largest finite K (and the bound)
    let finite_max = series.iter().flat_map(|x| x.k.iter().copied()).filter(|k| k.is_finite()).fold(1.0, f64::max);
    let mut top = (finite_max.max(bound.unwrap_or(1.0)) * 1.05).log10().max(0.1);
    // put the bound on a bin edge, so that every bar is wholly on one side of it
    if let Some(b) = bound.filter(|b| *b > 1.0) {
        // floor: the new top is at least the old one, so the largest K still fits
        let below = ((b.log10() / top * K_BINS as f64).floor() as usize).clamp(1, K_BINS - 1);
        top = b.log10() * K_BINS as f64 / below as f64;
    }
    let k_counts: Vec<(Vec<usize>, usize)> = series
        .iter()
        .map(|x| {
            let mut c = vec![0; K_BINS];
            let mut inf = 0;
            for &k in &x.k {
                if k.is_finite() {
                    // bins are (lo, hi]: K equal to the bound falls left of it
                    let x = k.max(1.0).log10() / top * K_BINS as f64;
                    c[(x.ceil() as usize).saturating_sub(1).min(K_BINS - 1)] += 1;
                } else {
                    inf += 1;
                }
            }
            (c, inf)
        })
        .collect();
    let panel = Panel { x: 60.0, y: 40.0, w: 380.0, h: 300.0 };
    let k_max_count = k_counts.iter().flat_map(|(c, inf)| c.iter().copied().chain([*inf])).max().unwrap_or(1).max(1);
    panel.frame(&mut s, "k", "K (log scale)", k_max_count);
    let slot = panel.w / (K_BINS + 2) as f64;
    for (i, (c, inf)) in k_counts.iter().enumerate() {
        let bars = c.iter().copied().chain([*inf]);
        for (b, n) in bars.enumerate() {
            let x = panel.x + slot * (if b == K_BINS { K_BINS + 1 } else { b }) as f64;
            panel.bar(&mut s, x, slot, n, k_max_count, i, series.len());
        }
    }
    for tick in log_ticks(top) {
        let x = panel.x + slot * K_BINS as f64 * tick.log10() / top;
        let _ =
            writeln!(s, r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle">{tick}</text>"#, panel.y + panel.h + 15.0);
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">inf</text>"#,
        panel.x + slot * (K_BINS as f64 + 1.5),
        panel.y + panel.h + 15.0
    );
    if let Some(b) = bound {
        let x = panel.x + slot * K_BINS as f64 * b.log10() / top;
        let _ = writeln!(
            s,
            r#"<line class="bound" x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="red" stroke-width="1.5"/><text x="{x:.1}" y="{:.1}" fill="red" text-anchor="middle">K = {b}</text>"#,
            panel.y,
            panel.y + panel.h,
            panel.y - 4.0
        );
    }
    // dihedral angles: 5-degree bins over [0, 180]
    let d_counts: Vec<Vec<usize>> = series
        .iter()
        .map(|x| {
            let mut c = vec![0; DIHEDRAL_BINS];
            for &a in &x.dihedral {
                let b = (a / 180.0 * DIHEDRAL_BINS as f64) as usize;
                c[b.min(DIHEDRAL_BINS - 1)] += 1;
            }
            c
        })
        .collect();
    let panel = Panel { x: 540.0, y: 40.0, w: 380.0, h: 300.0 };
    let d_max_count = d_counts.iter().flatten().copied().max().unwrap_or(1).max(1);
    panel.frame(&mut s, "dihedral", "dihedral angle (degrees)", d_max_count);
    let slot = panel.w / DIHEDRAL_BINS as f64;
    for (i, c) in d_counts.iter().enumerate() {
        for (b, &n) in c.iter().enumerate() {
            panel.bar(&mut s, panel.x + slot * b as f64, slot, n, d_max_count, i, series.len());
        }
    }
    for deg in (0..=180).step_by(30) {
        let x = panel.x + panel.w * deg as f64 / 180.0;
        let _ =
            writeln!(s, r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle">{deg}</text>"#, panel.y + panel.h + 15.0);
    }
    // legend, at the top left, one entry after the other
    for (i, x) in series.iter().enumerate() {
        let at = 60.0 + 230.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<rect x="{at}" y="8" width="12" height="10" fill="{}" fill-opacity="0.7"/><text x="{}" y="17">{} ({} tets)</text>"#,
            COLOURS[i % 2],
            at + 18.0,
            escape(&x.label),
            x.k.len()
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A panel's box in the picture.
struct Panel {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
}

impl Panel {
    /// Axes, the axis title and the count scale; opens nothing (bars are siblings, with
    /// the panel's id as their class prefix).
    fn frame(&self, s: &mut String, id: &str, xlabel: &str, max_count: usize) {
        let _ = writeln!(
            s,
            r#"<g id="{id}"><rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black"/><text x="{}" y="{}" text-anchor="middle">{xlabel}</text><text x="{}" y="{}" text-anchor="end">{max_count}</text><text x="{}" y="{}" text-anchor="end">0</text><text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})">tets</text></g>"#,
            self.x,
            self.y,
            self.w,
            self.h,
            self.x + self.w / 2.0,
            self.y + self.h + 32.0,
            self.x - 4.0,
            self.y + 10.0,
            self.x - 4.0,
            self.y + self.h,
            self.x - 30.0,
            self.y + self.h / 2.0,
            self.x - 30.0,
            self.y + self.h / 2.0
        );
    }

    /// Bar `n` of series `i` of `of` in the slot at `x` of width `slot`.
    #[allow(clippy::too_many_arguments)]
    fn bar(&self, s: &mut String, x: f64, slot: f64, n: usize, max_count: usize, i: usize, of: usize) {
        if n == 0 {
            return;
        }
        let width = slot / of as f64;
        let height = self.h * n as f64 / max_count as f64;
        let _ = writeln!(
            s,
            r#"<rect class="bar s{i}" data-count="{n}" x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="{}" fill-opacity="0.7"/>"#,
            x + width * i as f64,
            self.y + self.h - height,
            width.max(0.5),
            height,
            COLOURS[i % 2]
        );
    }
}

/// 1, 2, 5, 10, 20, 50, ... up to 10^top.
fn log_ticks(top: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut decade: f64 = 1.0;
    while decade.log10() <= top {
        for m in [1.0, 2.0, 5.0] {
            let t = m * decade;
            if t.log10() <= top {
                out.push(t);
            }
        }
        decade *= 10.0;
    }
    out
}

/// Text for SVG content (`&`, `<` and `>` escaped).
pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tet_is_in_one_k_bar_and_six_dihedral_bars() {
        let cube = Mesh::unit_cube(3);
        let svg = histograms_svg("cube", &[Series::of("before", &cube)], Some(5.0));
        let counts = |class: &str| -> usize {
            svg.lines()
                .filter(|l| l.contains(class))
                .map(|l| l.split("data-count=\"").nth(1).unwrap().split('"').next().unwrap().parse::<usize>().unwrap())
                .sum()
        };
        // the K bars come before the dihedral panel
        let (k_part, d_part) = svg.split_at(svg.find("<g id=\"dihedral\">").unwrap());
        let sum = |part: &str| -> usize {
            part.lines()
                .filter(|l| l.contains("class=\"bar"))
                .map(|l| l.split("data-count=\"").nth(1).unwrap().split('"').next().unwrap().parse::<usize>().unwrap())
                .sum()
        };
        assert_eq!(sum(k_part), cube.tets.len());
        assert_eq!(sum(d_part), 6 * cube.tets.len());
        assert_eq!(counts("class=\"bar s0\""), 7 * cube.tets.len());
        assert!(svg.contains("class=\"bound\""));
    }
}
