//! Maps of triangle meshes into the plane (paper Section 5.4; Lipman 2012 is the 2D
//! anchor): `tetbound project` when REST and MAPPED are triangle meshes. REST may be a
//! surface patch in 3D (each triangle is its own reference, in its own plane) or planar;
//! MAPPED is the same triangles with planar positions (a flattening, a 2D deformation).
//! The result is a planar map with every triangle's distortion within the bound and none
//! flipped; with an embedded boundary it is injective (Theorem 3 in 2D).
//!
//! - `trimesh`: the mesh type; `frames`: the reference frames and differentials;
//! - `fast`: the projection (Theorem 1 in 2D, prefactored global step, Anderson);
//! - `embedding`: boundary crossings (exact);
//! - this file: the pipeline, as `project` does it in 3D.

mod embedding;
mod fast;
mod frames;
mod trimesh;

pub use fast::{project_planar_fast, PlanarOutcome, PlanarSettings};
pub use frames::Frames;
pub use trimesh::TriMesh;

use std::time::Instant;

use crate::error::{Error, Result};
use crate::geom::union_find::UnionFind;
use crate::improve::Method;
use crate::linalg::bounded::Measure;
use crate::measure::map::SigmaRange;
use crate::project::ProjectOptions;
use crate::projection::certificate::{certify_planar, Certificate};
use crate::projection::{Ending, Frozen, StopReason};

/// A projected planar map and what its report row says.
pub struct PlanarProjection {
    /// MAPPED with the projected positions (z = 0).
    pub mesh: TriMesh,
    pub ending: Ending,
    /// The best map when not certified (flip-free if any iterate was), and its certificate.
    pub best: Vec<[f64; 3]>,
    pub best_certificate: Certificate,
    pub before: SigmaRange,
    pub after: SigmaRange,
    /// -1 when MAPPED mirrors the rest triangles (a flattening seen from the other side):
    /// inversions are counted against that orientation.
    pub orientation: f64,
    pub pinned: usize,
    pub frozen_triangles: usize,
    /// Not certified: the lowest bound at which `best` is certified.
    pub lowest_k: Option<f64>,
    pub iterations: usize,
    /// Runs of the projection (1 unless the continuation on the bound ran).
    pub runs: usize,
    /// Area-weighted Dist between the output map and the source.
    pub dist_to_source: f64,
    /// No triangle flipped and the boundary embedded.
    pub bijective: bool,
    /// Pairs of boundary edges that intersect in the output.
    pub crossings: usize,
    /// The interior vertex of the rest patch whose angle sum is farthest from 360
    /// degrees (by ratio), and that sum: a planar map must make it 360, which a bounded
    /// distortion allows only within a factor (a spike of 90 degrees needs every angle
    /// around it about 4 times wider).
    pub worst_angle_sum: Option<(usize, f64)>,
    pub seconds: f64,
}

impl PlanarProjection {
    pub fn certified(&self) -> bool {
        self.ending == Ending::Certified
    }
}

/// Projects the planar map `rest -> mapped` onto the bounded maps (K, or isometric with
/// `options.projection.measure`), holding what `options` pins. `progress` hears each
/// iteration's certificate.
pub fn project(
    rest: &TriMesh,
    mapped: &TriMesh,
    options: &ProjectOptions,
    progress: impl FnMut(usize, &Certificate),
) -> Result<PlanarProjection> {
    compare(rest, mapped)?;
    solve(Some(rest), mapped, options, progress)
}

/// Improves a planar triangle mesh (Section 5.3 in 2D): every triangle's aspect-ratio
/// distortion K (relative to an equilateral triangle of its area) brought within the
/// bound, none flipped; `options.pin_boundary` keeps the boundary bit for bit.
pub fn improve(
    mesh: &TriMesh,
    options: &ProjectOptions,
    progress: impl FnMut(usize, &Certificate),
) -> Result<PlanarProjection> {
    solve(None, mesh, options, progress)
}

/// The pipeline: reference frames from `rest` (None: equilateral, mesh improvement),
/// constraints, floor, projection with its continuation on the bound, checks.
fn solve(
    rest: Option<&TriMesh>,
    mapped: &TriMesh,
    options: &ProjectOptions,
    mut progress: impl FnMut(usize, &Certificate),
) -> Result<PlanarProjection> {
    let start = Instant::now();
    options.validate()?;
    if options.method == Method::Qp {
        return Err(Error::Options("triangle maps are projected by the fast method: drop --method qp".into()));
    }
    if let Some(v) = mapped.vertices.iter().position(|p| p[2] != 0.0) {
        return Err(Error::Usage(format!(
            "the mapped mesh is not planar: vertex {} has z = {} (a map into the plane has z = 0, or 2D coordinates)",
            v + 1,
            mapped.vertices[v][2]
        )));
    }
    let n = mapped.vertices.len();
    let mut fixed = if options.pin_boundary { mapped.boundary_vertices() } else { vec![false; n] };
    let mut source: Vec<[f64; 2]> = mapped.vertices.iter().map(|p| [p[0], p[1]]).collect();
    for p in &options.pins {
        if p.vertex as usize >= n {
            return Err(Error::Usage(format!(
                "pinned vertex {} does not exist (the mesh has {} vertices)",
                p.vertex + 1,
                n
            )));
        }
        if p.target[2] != 0.0 {
            return Err(Error::Usage(format!(
                "pinned vertex {} has target z = {}: a planar map's targets have z = 0",
                p.vertex + 1,
                p.target[2]
            )));
        }
        fixed[p.vertex as usize] = true;
        source[p.vertex as usize] = [p.target[0], p.target[1]];
    }
    let pinned = fixed.iter().filter(|&&f| f).count();
    let flat =
        |j: usize| Error::Usage(format!("triangle {} of the rest mesh is flat: a reference must have area", j + 1));
    let frames_of = |orientation: f64| match rest {
        Some(r) => Frames::new(r, orientation).map_err(flat),
        None => Ok(Frames::regular(mapped, orientation)),
    };
    let mut frames = frames_of(1.0)?;
    let reversed = (0..mapped.triangles.len())
        .filter(|&j| frames.differential(&source, &mapped.triangles[j], j).determinant() < 0.0)
        .count();
    if 2 * reversed > mapped.triangles.len() {
        frames = frames_of(-1.0)?;
    }
    let rest = rest.unwrap_or(mapped);
    let (bound, measure) = (options.k(), options.projection.measure);
    let before = sigma_range(&source, &rest.triangles, &frames, measure);
    let frozen: Vec<usize> =
        (0..rest.triangles.len()).filter(|&j| rest.triangles[j].iter().all(|&v| fixed[v as usize])).collect();
    let floor = frozen_floor(&frozen, &source, &rest.triangles, &frames, bound, measure);
    // the gauge: a component with no held vertex keeps its first vertex where MAPPED has
    // it (the map is translation invariant; no translation afterwards, whose rounding
    // would change the certified values)
    anchor_free_components(rest, &mut fixed);
    let settings = PlanarSettings {
        bound,
        measure,
        aim: options.fast.aim.unwrap_or(crate::projection::fast::DEFAULT_AIM),
        window: options.fast.window,
        max_iterations: options.fast.max_iterations,
    };
    let run = |bound: f64, from: &[[f64; 2]], progress: &mut dyn FnMut(usize, &Certificate)| {
        let s = PlanarSettings { bound, ..settings.clone() };
        project_planar_fast(&rest.triangles, &frames, &fixed, from, &s, progress).map_err(Error::Usage)
    };
    let mut iterations = 0;
    let runs = std::cell::Cell::new(0usize);
    let run = |bound: f64, from: &[[f64; 2]], progress: &mut dyn FnMut(usize, &Certificate)| {
        runs.set(runs.get() + 1);
        run(bound, from, progress)
    };
    let refused_early = floor.is_some();
    let mut out = match floor {
        Some(why) => refused(&source, &rest.triangles, &frames, &settings, why),
        None => run(bound, &source, &mut progress)?,
    };
    iterations += out.iterations;
    // continuation on the bound, as in 3D: loosen until a run is certified, then tighten
    // from that map; the lowest bound certified is reported
    let mut lowest: Option<(f64, Vec<[f64; 2]>)> = None;
    if !refused_early && out.ending != Ending::Certified && options.continuation {
        let mut k_hi = bound;
        let mut from = out.best.clone();
        for _ in 0..LOOSENINGS {
            k_hi *= 2.0;
            let o = run(k_hi, &from, &mut |_, _| {})?;
            iterations += o.iterations;
            if o.ending == Ending::Certified {
                lowest = Some((k_hi, o.vertices));
                break;
            }
            from = o.best;
        }
        if let Some((mut hi, mut map)) = lowest.take() {
            let mut lo = bound;
            let direct = run(bound, &map, &mut |_, _| {})?;
            iterations += direct.iterations;
            if direct.ending == Ending::Certified {
                out = direct;
            } else {
                for _ in 0..options.tightening_steps {
                    let mid = (lo * hi).sqrt();
                    let o = run(mid, &map, &mut |_, _| {})?;
                    iterations += o.iterations;
                    if o.ending == Ending::Certified {
                        hi = mid;
                        map = o.vertices;
                    } else {
                        lo = mid;
                    }
                }
                lowest = Some((hi, map));
            }
        }
    }
    if let Some((_, map)) = &lowest {
        out.best = map.clone();
        out.best_certificate = certify_planar(map, &rest.triangles, &frames, bound, measure);
    }
    let (vertices, best) = (out.vertices, out.best);
    let mut ending = out.ending;
    let after = sigma_range(&vertices, &rest.triangles, &frames, measure);
    let crossings = embedding::crossings(&vertices, &mapped.boundary_edges()).len();
    let bijective = after.inverted == 0 && crossings == 0;
    if options.require_bijective && ending == Ending::Certified && crossings > 0 {
        ending = Ending::SelfIntersecting { crossings, sliding: false };
    }
    let best_k = out.best_certificate.max_k;
    let lowest_k = (ending != Ending::Certified
        && best_k.is_finite()
        && certify_planar(&best, &rest.triangles, &frames, best_k, measure).holds())
    .then_some(best_k);
    let to3 = |w: &[[f64; 2]]| w.iter().map(|p| [p[0], p[1], 0.0]).collect::<Vec<_>>();
    Ok(PlanarProjection {
        dist_to_source: dist(&source, &vertices, &rest.triangles, &frames),
        mesh: TriMesh { vertices: to3(&vertices), triangles: mapped.triangles.clone(), planar: true },
        ending,
        best: to3(&best),
        best_certificate: out.best_certificate,
        before,
        after,
        orientation: frames.orientation,
        pinned,
        frozen_triangles: frozen.len(),
        lowest_k,
        iterations,
        runs: runs.get(),
        bijective,
        crossings,
        worst_angle_sum: worst_angle_sum(rest),
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The interior vertex whose rest angle sum is farthest from 360 degrees by ratio.
fn worst_angle_sum(rest: &TriMesh) -> Option<(usize, f64)> {
    let mut sum = vec![0.0; rest.vertices.len()];
    for t in &rest.triangles {
        for i in 0..3 {
            let [a, b, c] = [t[i], t[(i + 1) % 3], t[(i + 2) % 3]].map(|v| rest.vertices[v as usize]);
            let u = nalgebra::Vector3::new(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
            let w = nalgebra::Vector3::new(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
            sum[t[i] as usize] += u.cross(&w).norm().atan2(u.dot(&w)).to_degrees();
        }
    }
    let on = rest.boundary_vertices();
    let used: Vec<bool> = {
        let mut u = vec![false; rest.vertices.len()];
        rest.triangles.iter().flatten().for_each(|&v| u[v as usize] = true);
        u
    };
    let off = |s: f64| (s / 360.0).ln().abs();
    (0..sum.len())
        .filter(|&v| used[v] && !on[v])
        .max_by(|&a, &b| off(sum[a]).total_cmp(&off(sum[b])).then(b.cmp(&a)))
        .map(|v| (v, sum[v]))
}

/// How many times the bound is doubled looking for one that is reached.
const LOOSENINGS: usize = 8;

/// The two meshes must list the same number of vertices and the same triangles.
fn compare(rest: &TriMesh, mapped: &TriMesh) -> Result<()> {
    if rest.vertices.len() != mapped.vertices.len() {
        return Err(Error::Usage(format!(
            "the rest mesh has {} vertices and the mapped mesh {}: a map keeps every vertex",
            rest.vertices.len(),
            mapped.vertices.len()
        )));
    }
    if rest.triangles.len() != mapped.triangles.len() {
        return Err(Error::Usage(format!(
            "the rest mesh has {} triangles and the mapped mesh {}: a map keeps every triangle",
            rest.triangles.len(),
            mapped.triangles.len()
        )));
    }
    if let Some(j) = (0..rest.triangles.len()).find(|&j| rest.triangles[j] != mapped.triangles[j]) {
        let one = |t: [u32; 3]| t.map(|v| (v + 1).to_string()).join(" ");
        return Err(Error::Usage(format!(
            "triangle {} has vertices {} in the rest mesh and {} in the mapped mesh (counted from 1 in file order): a map keeps the triangles and their order",
            j + 1,
            one(rest.triangles[j]),
            one(mapped.triangles[j])
        )));
    }
    Ok(())
}

/// Per-triangle sigma_1, sigma_2 in closed form (from ||B||_F and det B).
fn sigmas(w: &[[f64; 2]], t: &[u32; 3], j: usize, frames: &Frames) -> (f64, f64, bool) {
    let b = frames.differential(w, t, j);
    let (f2, det) = (b.norm_squared(), b.determinant());
    let s1 = 0.5 * ((f2 + 2.0 * det.abs()).max(0.0).sqrt() + (f2 - 2.0 * det.abs()).max(0.0).sqrt());
    (s1, if s1 > 0.0 { det.abs() / s1 } else { 0.0 }, !(det > 0.0))
}

fn sigma_range(w: &[[f64; 2]], triangles: &[[u32; 3]], frames: &Frames, measure: Measure) -> SigmaRange {
    let per: Vec<(f64, f64, bool)> = (0..triangles.len()).map(|j| sigmas(w, &triangles[j], j, frames)).collect();
    let value = |p: &(f64, f64, bool)| match (p.2 || !(p.1 > 0.0), measure) {
        (true, _) => f64::INFINITY,
        (false, Measure::Distortion) => p.0 / p.1,
        (false, Measure::Isometric) => p.0.max(1.0 / p.1),
    };
    SigmaRange {
        sigma_min: per.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
        sigma_max: per.iter().map(|p| p.0).fold(0.0, f64::max),
        k_max: per.iter().map(value).fold(1.0, f64::max),
        inverted: per.iter().filter(|p| p.2).count(),
    }
}

/// Why no run can succeed when triangles with three held vertices are flipped or over
/// the bound.
fn frozen_floor(
    frozen: &[usize],
    w: &[[f64; 2]],
    triangles: &[[u32; 3]],
    frames: &Frames,
    bound: f64,
    measure: Measure,
) -> Option<StopReason> {
    if frozen.is_empty() {
        return None;
    }
    let tris: Vec<[u32; 3]> = frozen.iter().map(|&j| triangles[j]).collect();
    let sub = Frames {
        r_inv: frozen.iter().map(|&j| frames.r_inv[j]).collect(),
        weight: frozen.iter().map(|&j| frames.weight[j]).collect(),
        grads: frozen.iter().map(|&j| frames.grads[j]).collect(),
        orientation: frames.orientation,
    };
    let s = sigma_range(w, &tris, &sub, measure);
    if s.inverted > 0 {
        Some(StopReason::FrozenInverted { tets: s.inverted, frozen: Frozen::Pinned })
    } else if s.k_max > bound {
        Some(StopReason::BelowFloor { k: bound, floor: s.k_max, tets: frozen.len(), frozen: Frozen::Pinned })
    } else {
        None
    }
}

/// Holds the first vertex of every connected component with no held vertex (and every
/// vertex of no triangle).
fn anchor_free_components(mesh: &TriMesh, fixed: &mut [bool]) {
    let n = mesh.vertices.len();
    let mut uf = UnionFind::new(n);
    let mut used = vec![false; n];
    for t in &mesh.triangles {
        uf.union(t[0] as usize, t[1] as usize);
        uf.union(t[1] as usize, t[2] as usize);
        t.iter().for_each(|&v| used[v as usize] = true);
    }
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for v in (0..n).filter(|&v| used[v]) {
        members.entry(uf.find(v)).or_default().push(v);
    }
    for (_, comp) in members {
        if comp.iter().all(|&v| !fixed[v]) {
            fixed[comp[0]] = true;
        }
    }
    // an unused vertex has nothing to move it: hold it too
    for v in (0..n).filter(|&v| !used[v]) {
        fixed[v] = true;
    }
}

/// Dist in 2D: sqrt(sum_j |t_j| ||B_j(a) - B_j(b)||^2 / sum_j |t_j|).
fn dist(a: &[[f64; 2]], b: &[[f64; 2]], triangles: &[[u32; 3]], frames: &Frames) -> f64 {
    let total: f64 = frames.weight.iter().sum();
    let s: f64 = (0..triangles.len())
        .map(|j| {
            frames.weight[j]
                * (frames.differential(a, &triangles[j], j) - frames.differential(b, &triangles[j], j)).norm_squared()
        })
        .sum();
    (s / total).sqrt()
}

fn refused(
    source: &[[f64; 2]],
    triangles: &[[u32; 3]],
    frames: &Frames,
    s: &PlanarSettings,
    why: StopReason,
) -> PlanarOutcome {
    PlanarOutcome {
        ending: Ending::NotReached(why),
        vertices: source.to_vec(),
        best: source.to_vec(),
        best_certificate: certify_planar(source, triangles, frames, s.bound, s.measure),
        iterations: 0,
    }
}
