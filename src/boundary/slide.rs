//! A sliding boundary: boundary vertices move along the input surface and end no further
//! from it than a deviation bound.
//!
//! Each boundary vertex gets an admissible set (`Constraint`), read off the input surface:
//! - `Fixed`: a corner (not exactly two feature edges meet there, or the two turn by more
//!   than the feature angle). It keeps its position bit for bit.
//! - `Line`: on a feature chain (exactly two feature edges). It stays on the chain's input
//!   polyline.
//! - `Plane`: inside a flat face (all its boundary faces in one plane). It stays on that
//!   plane, so flat faces stay flat.
//! - `Band`: inside a curved patch. It stays within the deviation bound delta of the
//!   input surface (the band {x : dist(x, surface) <= delta}).
//!
//! A feature edge is a boundary edge whose two faces meet at a dihedral angle sharper than
//! the feature angle (the angle between their normals exceeds it), whose faces carry
//! different labels (region of the tet, marker of the file's triangle), or that does not
//! have exactly two boundary faces; small or branching groups of sharp edges are clutter,
//! not features (see `features`). Patches are the components of boundary faces across
//! feature edges; a vertex in two patches without being on a feature line is a corner.
//!
//! Every set has a closed-form nearest point (`Slide::project`), which the fast method
//! uses as one more local projection beside the per-tet one.

use crate::geom::union_find::UnionFind;
use std::collections::HashMap;
use std::sync::Arc;

use rstar::{PointDistance, RTree, RTreeObject, AABB};

use crate::boundary::features::{edge_faces, feature_edges, local_plane, patches, turns};
use crate::boundary::surface::{self, closest_on_segment, dist2, dot, sub, Surface};
use crate::boundary::tangent::Tangent;
use crate::mesh::{Mesh, Point, Topology};

/// Settings of the sliding boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlideSettings {
    /// Deviation bound delta, relative to the input's bounding-box diagonal.
    pub max_deviation: f64,
    /// Boundary edges sharper than this (degrees between face normals) are features.
    pub feature_angle: f64,
    /// The fast method pulls boundary faces that turn away from the input surface back
    /// into its tangent plane (`crate::boundary::tangent`). On in runs that change the
    /// connectivity near the boundary (splits, flips), where the boundary was measured to
    /// fold over itself without it; off otherwise, where it only slowed runs down.
    pub guard_folds: bool,
}

impl Default for SlideSettings {
    fn default() -> Self {
        SlideSettings { max_deviation: 0.005, feature_angle: 75.0, guard_folds: false }
    }
}

/// The admissible set of one boundary vertex (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    Fixed,
    Line { chain: u32 },
    Plane { origin: Point, normal: Point },
    Band,
}

/// A feature segment of the R-tree, tagged with its chain.
#[derive(Clone, Debug)]
struct Segment {
    ends: [Point; 2],
    chain: u32,
}

impl RTreeObject for Segment {
    type Envelope = AABB<Point>;
    fn envelope(&self) -> AABB<Point> {
        AABB::from_corners(self.ends[0], self.ends[1])
    }
}

impl PointDistance for Segment {
    fn distance_2(&self, p: &Point) -> f64 {
        dist2(p, &closest_on_segment(p, &self.ends[0], &self.ends[1]))
    }
}

/// How many boundary vertices got each kind of constraint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Census {
    pub fixed: usize,
    pub line: usize,
    pub plane: usize,
    pub band: usize,
    pub feature_edges: usize,
    pub chains: usize,
}

/// The sliding boundary of one mesh.
pub struct Slide {
    /// Per vertex: its admissible set, None for interior vertices.
    pub constraint: Vec<Option<Constraint>>,
    /// Deviation bound delta, absolute.
    pub delta: f64,
    pub census: Census,
    surface: Arc<Surface>,
    segments: Arc<RTree<Segment>>,
    /// The boundary faces with their tangent planes on the input surface.
    pub tangent: Tangent,
    /// `SlideSettings::guard_folds`.
    pub guard_folds: bool,
}

impl Slide {
    /// Classifies the boundary vertices of `mesh` (boundary from `topo`).
    pub fn new(mesh: &Mesh, topo: &Topology, settings: &SlideSettings) -> Slide {
        let v = &mesh.vertices;
        let faces = &topo.boundary;
        let edges = edge_faces(faces);
        let cos_limit = settings.feature_angle.to_radians().cos();
        let feature = feature_edges(mesh, faces, &edges, settings.feature_angle);
        let patches = patches(faces, &edges, &feature);
        let mut slide = Slide {
            constraint: vec![None; v.len()],
            delta: settings.max_deviation * mesh.bbox_diagonal(),
            census: Census { feature_edges: feature.len(), ..Census::default() },
            surface: Arc::new(Surface::new(v, faces)),
            segments: Arc::new(RTree::new()),
            tangent: Tangent::new(v, faces, &patches),
            guard_folds: settings.guard_folds,
        };
        slide.classify(v, faces, &patches, &feature, cos_limit, mesh.bbox_diagonal());
        slide
    }

    /// Assigns each boundary vertex its constraint and builds the feature chains.
    fn classify(
        &mut self,
        v: &[Point],
        faces: &[[u32; 3]],
        patches: &[u32],
        feature: &[[u32; 2]],
        cos_limit: f64,
        diagonal: f64,
    ) {
        let mut incident: Vec<Vec<u32>> = vec![Vec::new(); v.len()];
        for e in feature {
            incident[e[0] as usize].push(e[1]);
            incident[e[1] as usize].push(e[0]);
        }
        let mut vertex_patch: Vec<Option<u32>> = vec![None; v.len()];
        let mut mixed = vec![false; v.len()];
        let mut faces_at: Vec<Vec<usize>> = vec![Vec::new(); v.len()];
        for (f, face) in faces.iter().enumerate() {
            for &x in face {
                let x = x as usize;
                faces_at[x].push(f);
                match vertex_patch[x] {
                    None => vertex_patch[x] = Some(patches[f]),
                    Some(p) if p != patches[f] => mixed[x] = true,
                    _ => {}
                }
            }
        }
        for x in 0..v.len() {
            if vertex_patch[x].is_none() {
                continue;
            }
            let c = match incident[x].len() {
                0 if !mixed[x] => match local_plane(v, faces, &faces_at[x], diagonal) {
                    Some((origin, normal)) => Constraint::Plane { origin, normal },
                    None => Constraint::Band,
                },
                2 if !turns(v, x, &incident[x], cos_limit) => Constraint::Line { chain: 0 },
                _ => Constraint::Fixed,
            };
            self.constraint[x] = Some(c);
        }
        self.chain(v, feature);
        let count = |f: fn(&Constraint) -> bool| self.constraint.iter().flatten().filter(|c| f(c)).count();
        self.census.fixed = count(|c| matches!(c, Constraint::Fixed));
        self.census.line = count(|c| matches!(c, Constraint::Line { .. }));
        self.census.plane = count(|c| matches!(c, Constraint::Plane { .. }));
        self.census.band = count(|c| matches!(c, Constraint::Band));
    }

    /// Numbers the feature chains (components of feature edges, broken at fixed
    /// vertices), tags line vertices with theirs and fills the segment tree.
    fn chain(&mut self, v: &[Point], feature: &[[u32; 2]]) {
        // union-find over feature edges that meet at a line vertex
        let mut sets = UnionFind::new(feature.len());
        let mut at: HashMap<u32, usize> = HashMap::new();
        for (i, e) in feature.iter().enumerate() {
            for &x in e {
                if !matches!(self.constraint[x as usize], Some(Constraint::Line { .. })) {
                    continue;
                }
                match at.get(&x) {
                    Some(&j) => {
                        sets.union(i, j);
                    }
                    None => {
                        at.insert(x, i);
                    }
                }
            }
        }
        let mut ids: HashMap<usize, u32> = HashMap::new();
        let chain_of: Vec<u32> = (0..feature.len())
            .map(|i| {
                let r = sets.find(i);
                let n = ids.len() as u32;
                *ids.entry(r).or_insert(n)
            })
            .collect();
        for (i, e) in feature.iter().enumerate() {
            for &x in e {
                if let Some(Constraint::Line { chain }) = &mut self.constraint[x as usize] {
                    *chain = chain_of[i];
                }
            }
        }
        self.census.chains = ids.len();
        let segments = feature
            .iter()
            .zip(&chain_of)
            .map(|(e, &chain)| Segment { ends: [v[e[0] as usize], v[e[1] as usize]], chain })
            .collect();
        self.segments = Arc::new(RTree::bulk_load(segments));
    }

    /// The same sets for the vertices `vertices` only, renumbered 0, 1, ... in that order
    /// (for a sub-mesh of those vertices), those that the sub-mesh holds (`held`, in the
    /// new numbering) Fixed: a held vertex left sliding would move in the sub-mesh's run
    /// and be put back where it was, under tets certified with it moved. The surface and
    /// feature lines are shared.
    pub(crate) fn restricted(&self, vertices: &[u32], held: &[bool]) -> Slide {
        Slide {
            constraint: vertices
                .iter()
                .zip(held)
                .map(|(&v, &h)| if h { Some(Constraint::Fixed) } else { self.constraint[v as usize] })
                .collect(),
            delta: self.delta,
            census: self.census,
            surface: Arc::clone(&self.surface),
            segments: Arc::clone(&self.segments),
            tangent: self.tangent.restricted(vertices),
            guard_folds: self.guard_folds,
        }
    }

    /// Vertices whose constraint is Fixed (they join the pinned set).
    pub fn fixed(&self) -> Vec<bool> {
        self.constraint.iter().map(|c| matches!(c, Some(Constraint::Fixed))).collect()
    }

    /// Vertices that slide (a Line, Plane or Band constraint).
    pub fn sliding(&self) -> Vec<bool> {
        self.constraint
            .iter()
            .map(|c| matches!(c, Some(Constraint::Line { .. } | Constraint::Plane { .. } | Constraint::Band)))
            .collect()
    }

    /// The point of vertex x's admissible set nearest to p, with the band narrowed to
    /// `fraction` x delta. Interior and fixed vertices return p.
    pub fn project(&self, x: usize, p: &Point, fraction: f64) -> Point {
        match self.constraint[x] {
            None | Some(Constraint::Fixed) => *p,
            Some(Constraint::Line { chain }) => self
                .segments
                .nearest_neighbor_iter(p)
                .find(|s| s.chain == chain)
                .map_or(*p, |s| closest_on_segment(p, &s.ends[0], &s.ends[1])),
            Some(Constraint::Plane { origin, normal }) => surface::axpy(p, -dot(&sub(p, &origin), &normal), &normal),
            Some(Constraint::Band) => {
                let Some(n) = self.surface.nearest(p) else { return *p };
                into_band(p, &n, fraction * self.delta)
            }
        }
    }

    /// `project` at `fraction`, and how far p lies outside the exact set (the band at
    /// full width delta).
    pub fn aim(&self, x: usize, p: &Point, fraction: f64) -> (Point, f64) {
        let q = self.project(x, p, fraction);
        (q, self.excess(x, p, &q, fraction))
    }

    /// How far p, whose projection at `fraction` is q, lies outside vertex x's exact set.
    fn excess(&self, x: usize, p: &Point, q: &Point, fraction: f64) -> f64 {
        let moved = dist2(p, q).sqrt();
        match self.constraint[x] {
            Some(Constraint::Band) if moved > 0.0 => (moved - (1.0 - fraction) * self.delta).max(0.0),
            _ => moved,
        }
    }

    /// `aim`, without the surface query for a band vertex that cannot have left the
    /// narrowed band since its `anchor`: it lay `anchor.distance` from the surface at
    /// `anchor.at`, so by the triangle inequality it lies at most that plus
    /// |p - anchor.at| from it now, and `project` would return p. The fast method's
    /// iterations ask this of every sliding vertex; most stay well inside the band.
    /// Any other vertex is answered as `aim` does, and a band vertex queried is
    /// anchored at p.
    pub(crate) fn aim_near(&self, x: usize, p: &Point, fraction: f64, anchor: &mut Anchor) -> (Point, f64) {
        if self.constraint[x] != Some(Constraint::Band) {
            return self.aim(x, p, fraction);
        }
        let band = fraction * self.delta;
        if anchor.distance + dist2(p, &anchor.at).sqrt() <= band * (1.0 - ANCHOR_MARGIN) {
            return (*p, 0.0);
        }
        let Some(n) = self.surface.nearest(p) else { return (*p, 0.0) };
        *anchor = Anchor { at: *p, distance: n.distance };
        let q = into_band(p, &n, band);
        (q, self.excess(x, p, &q, fraction))
    }

    /// The map with every sliding vertex moved onto its exact set (the band kept at
    /// `fraction` x delta): the positions that are certified and written.
    pub(crate) fn snap(&self, w: &[Point], fraction: f64) -> Vec<Point> {
        use rayon::prelude::*;
        w.par_iter().enumerate().map(|(v, p)| self.project(v, p, fraction)).collect()
    }

    /// Vertex x's set linearised at its position p, for the QPs of Algorithm 1: the
    /// displacement d must satisfy `Band`: -band - offset <= normal . d <= band - offset
    /// (normal: from the nearest surface point towards p, or the triangle's normal when
    /// p lies on the surface), or `Fix`: `normals[i] . d = -offsets[i]` for i < count
    /// (a plane's normal; two directions across a feature segment).
    pub(crate) fn linearise(&self, x: usize, p: &Point) -> Linearised {
        match self.constraint[x] {
            None | Some(Constraint::Fixed) => Linearised::None,
            Some(Constraint::Plane { origin, normal }) => Linearised::Fix {
                normals: [normal, [0.0; 3]],
                offsets: [dot(&sub(p, &origin), &normal), 0.0],
                count: 1,
            },
            Some(Constraint::Line { chain }) => {
                let Some(seg) = self.segments.nearest_neighbor_iter(p).find(|s| s.chain == chain) else {
                    return Linearised::None;
                };
                let c = closest_on_segment(p, &seg.ends[0], &seg.ends[1]);
                let t = sub(&seg.ends[1], &seg.ends[0]);
                if !(dot(&t, &t) > 0.0) {
                    return Linearised::None;
                }
                let (e1, e2) = across(&t);
                Linearised::Fix { normals: [e1, e2], offsets: [dot(&sub(p, &c), &e1), dot(&sub(p, &c), &e2)], count: 2 }
            }
            Some(Constraint::Band) => {
                let Some(n) = self.surface.nearest(p) else { return Linearised::None };
                let normal =
                    if n.distance > 1e-9 * self.delta { sub(p, &n.point).map(|c| c / n.distance) } else { n.normal };
                Linearised::Band { normal, offset: dot(&sub(p, &n.point), &normal) }
            }
        }
    }

    /// Distance from p to the input surface.
    pub fn deviation(&self, p: &Point) -> f64 {
        self.surface.nearest(p).map_or(0.0, |n| n.distance)
    }
}

/// p when its nearest surface point `n` lies within `band` of it, else the point at
/// distance `band` from n towards p.
fn into_band(p: &Point, n: &surface::Nearest, band: f64) -> Point {
    if n.distance <= band {
        *p
    } else {
        surface::axpy(&n.point, band / n.distance, &sub(p, &n.point))
    }
}

/// Where a band vertex's surface distance was last measured (`Slide::aim_near`); the
/// default anchor forces a query.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Anchor {
    at: Point,
    distance: f64,
}

impl Default for Anchor {
    fn default() -> Self {
        Anchor { at: [f64::NAN; 3], distance: f64::NAN }
    }
}

/// Relative margin below the band within which `Slide::aim_near` queries anyway: the
/// rounding of the distances it adds up must not decide what the query would.
const ANCHOR_MARGIN: f64 = 1e-9;

/// A vertex's admissible set linearised at its position (see `Slide::linearise`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Linearised {
    None,
    Band { normal: Point, offset: f64 },
    Fix { normals: [Point; 2], offsets: [f64; 2], count: usize },
}

/// Two unit vectors orthogonal to t (non-zero) and to each other.
fn across(t: &Point) -> (Point, Point) {
    let len = dot(t, t).sqrt();
    let t = t.map(|c| c / len);
    let k = (0..3).fold(0, |k, a| if t[a].abs() < t[k].abs() { a } else { k });
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let e1 = surface::cross(&t, &e);
    let l1 = dot(&e1, &e1).sqrt();
    let e1 = e1.map(|c| c / l1);
    (e1, surface::cross(&t, &e1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::test_util::Rng;

    /// The unit cube's mesh with its vertices pushed out onto a sphere (radius by the
    /// max norm): a curved boundary without features, so every boundary vertex is `Band`.
    fn ball(n: usize) -> Mesh {
        let mut mesh = Mesh::unit_cube(n);
        for p in &mut mesh.vertices {
            let d = p.map(|c| c - 0.5);
            let (max, len) = (d.iter().fold(0.0f64, |m, c| m.max(c.abs())), dot(&d, &d).sqrt());
            if len > 0.0 {
                *p = std::array::from_fn(|k| 0.5 + d[k] * max / len);
            }
        }
        mesh
    }

    /// `aim_near` against `aim`, bit for bit, along random walks of boundary vertices
    /// that step in and out of the band (steps of a third of its width), each vertex
    /// keeping its anchor from step to step: skipping a query must never change an answer.
    #[test]
    fn anchored_aims_are_the_aims() {
        let mesh = ball(4);
        let topo = mesh.topology();
        let slide = Slide::new(&mesh, &topo, &SlideSettings { max_deviation: 0.02, ..SlideSettings::default() });
        let band: Vec<usize> =
            (0..mesh.vertices.len()).filter(|&v| slide.constraint[v] == Some(Constraint::Band)).collect();
        assert!(band.len() > 50, "{} band vertices", band.len());
        let mut rng = Rng::new(7);
        let (mut skipped, mut projected) = (0, 0);
        for &v in &band {
            let mut p = mesh.vertices[v];
            let mut anchor = Anchor::default();
            for _ in 0..60 {
                p = p.map(|c| c + rng.range(-1.0, 1.0) * slide.delta / 3.0);
                let before = anchor.at;
                let got = slide.aim_near(v, &p, 0.9, &mut anchor);
                assert_eq!(got, slide.aim(v, &p, 0.9), "vertex {} at {:?}", v, p);
                skipped += usize::from(before == anchor.at);
                projected += usize::from(got.0 != p);
            }
        }
        // both branches ran: queries skipped, and points outside the band pulled back
        assert!(skipped > 100 && projected > 100, "skipped {} projected {}", skipped, projected);
    }
}
