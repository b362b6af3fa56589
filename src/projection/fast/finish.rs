//! The local finish: Algorithm 1 on the neighbourhood of the few tets the fast method
//! leaves over the bound, one run per connected cluster (the rest of the mesh held), and
//! the snap of a sliding boundary onto its exact sets before the certificate.

use crate::linalg::cholesky::Precision;
use nalgebra::{Matrix3, Matrix4x3};
use rayon::prelude::*;
use std::ops::RangeInclusive;

use super::global::*;
use crate::linalg::bounded::Measure;
use crate::mesh::Point;
use crate::projection::certificate::certify_with;
use crate::projection::solver::QpSettings;
use crate::projection::{Ending, Problem, Settings};

/// The map with every sliding vertex moved onto its exact admissible set (the band kept
/// just inside the deviation bound): the positions that are certified and written.
pub(super) fn snap(problem: &Problem, w: &[Point]) -> Vec<Point> {
    problem.slide.map_or_else(|| w.to_vec(), |s| s.snap(w, SNAP_BAND))
}

/// The band that `snap` keeps vertices in, as a fraction of the deviation bound.
pub(super) const SNAP_BAND: f64 = 0.999;

/// "Few tets": at most this many remain over the bound.
pub(super) fn finish_limit(tets: usize) -> usize {
    (tets / 500).max(50)
}

/// Algorithm 1 on the neighbourhood of the `stubborn` tets (`moving_vertices`: their
/// vertices and `rings.start()` rings of neighbours; everything else held fixed), from the
/// map `w`, one run per cluster of that neighbourhood. The QPs are small, and they converge
/// where alternating projection creeps. A cluster that is not certified and whose region
/// still holds an inverted tet (the fast map folded there, and unfolding needs room) is
/// tried again at once with one more ring, up to `rings.end()`, from the map with the
/// certified clusters' new positions in place: a certified cluster leaves every tet that
/// touches its moving vertices within the bound, so the retry only has to mend its own
/// region, and one folded region no longer sends the whole map back to the alternating
/// projection for another `FINISH_EVERY` iterations. A region that resists without a fold
/// is not retried: on the pipelines' corpus no such retry certified, and they tripled the
/// time of some sliding runs (benchmarks/results/tuning.md). The new map is Certified when
/// every cluster is certified and then the whole map is (the certificate covers every
/// tet); otherwise the regions given up are Resisted.
pub(super) fn finish_locally(
    problem: &Problem,
    w: &[Point],
    source: &[Point],
    stubborn: &[bool],
    rings: RangeInclusive<usize>,
    settings: &Settings,
) -> Settled {
    let mut out = w.to_vec();
    let mut stubborn = stubborn.to_vec();
    let (mut rings, widest) = rings.into_inner();
    let mut given_up: Vec<Vec<usize>> = Vec::new();
    loop {
        let finished = finish_clusters(problem, &out, source, &stubborn, rings, settings);
        let resisted = finished.resisted(problem.tets, &stubborn);
        for (v, p) in finished.moved.into_iter().flatten().flatten() {
            out[v as usize] = p;
        }
        let (folded, unfolded): (Vec<Vec<usize>>, Vec<Vec<usize>>) =
            resisted.regions.into_iter().partition(|r| r.iter().any(|&t| inverted(problem, &out, t)));
        given_up.extend(unfolded);
        if folded.is_empty() {
            break;
        }
        if rings >= widest {
            given_up.extend(folded);
            break;
        }
        stubborn.fill(false);
        for &t in folded.iter().flatten() {
            stubborn[t] = true;
        }
        rings += 1;
    }
    if !given_up.is_empty() {
        return Settled::Resisted(Resisted { regions: given_up });
    }
    let snapped = snap(problem, &out);
    if certify_with(&snapped, problem.tets, problem.reference, settings.k, settings.measure).holds() {
        Settled::Certified(snapped)
    } else {
        Settled::Unsettled
    }
}

/// Whether tet t of `problem` is inverted (or flat) in the map w, against its reference.
fn inverted(problem: &Problem, w: &[Point], t: usize) -> bool {
    let g = crate::projection::qp::gradient_operator(&problem.reference.r_inv[t]);
    let b = crate::projection::differentials(w, &problem.tets[t..t + 1], &[g]);
    !(b[0].determinant() > 0.0)
}

/// How an attempt to end the run went (`settle`).
pub(super) enum Settled {
    /// This map's certificate holds.
    Certified(Vec<Point>),
    /// Not certified, and no region stood out: too many tets over the bound for a local
    /// finish, or every cluster was certified on its own but the whole map was not.
    Unsettled,
    /// The local finish could not certify these regions.
    Resisted(Resisted),
}

/// The regions a local finish could not certify: per cluster of moving vertices whose
/// Algorithm-1 run, with the rest of the mesh held, ended without a certified map, the tets
/// over the bound (stubborn) that have a moving vertex in it.
pub(super) struct Resisted {
    pub regions: Vec<Vec<usize>>,
}

impl Resisted {
    /// Whether the run is stuck: every region holds a tet around an interior edge shared
    /// by three tets (`around_valence3`), the configuration that a 3-2 flip removes and
    /// vertex motion alone often cannot fix. One finish decides. In the traced runs
    /// (TetGen -pq1.2 and -pq1.2Y meshes of 15 surfaces, free and sliding boundaries, and
    /// the paper's Table-2 map; benchmarks/results/tuning.md) no region around such an
    /// edge that resisted one finish was certified by a later one: runs that went on
    /// resisted the same places at every finish until the stall rule ended them. Regions
    /// without such a tet are not called stuck, as the fast method's map can still move
    /// them: on Table 2's map at 304K tets, which has no such edges, regions resisted four
    /// local finishes in a row before the fifth certified the map.
    pub fn stuck(&self, around_valence3: &[bool]) -> bool {
        self.regions.iter().all(|tets| tets.iter().any(|&t| around_valence3[t]))
    }

    /// The tets over the bound in all the regions.
    pub fn tets(&self) -> usize {
        self.regions.iter().map(Vec::len).sum()
    }
}

/// The local finish cluster by cluster: what `finish_clusters` returns.
pub struct Finished {
    /// Per vertex, the cluster it moves in (None: held fixed).
    pub label: Vec<Option<usize>>,
    /// Per cluster, the new positions of its moving vertices, when its run was certified.
    pub moved: Vec<Option<Vec<(u32, Point)>>>,
}

impl Finished {
    /// The clusters that were not certified, as regions, with the `stubborn` tets of
    /// `tets` that lie in them.
    pub(super) fn resisted(&self, tets: &[[u32; 4]], stubborn: &[bool]) -> Resisted {
        let failed = |v: u32| self.label[v as usize].filter(|&c| self.moved[c].is_none());
        let mut regions = vec![Vec::new(); self.moved.len()];
        for (j, t) in tets.iter().enumerate().filter(|&(j, _)| stubborn[j]) {
            if let Some(c) = t.iter().find_map(|&v| failed(v)) {
                regions[c].push(j);
            }
        }
        let failed_clusters = self.moved.iter().map(Option::is_none);
        Resisted { regions: regions.into_iter().zip(failed_clusters).filter_map(|(r, f)| f.then_some(r)).collect() }
    }
}

/// Algorithm 1 on the neighbourhood of the `stubborn` tets (their vertices and `rings`
/// rings of neighbours, unless pinned), one run per cluster, each cluster certified or
/// not on its own. No tet has moving vertices of two clusters, so each runs on its own
/// (in parallel, and a cluster that converges early stops early), and a certified
/// cluster's new positions, put into `w`, leave every tet that touches them within the
/// bound whatever happens elsewhere: callers may keep some clusters and not others
/// (`unflip` does, each cluster holding whole flips). Positions are not snapped onto a
/// sliding boundary's sets (`finish_locally` does that).
pub fn finish_clusters(
    problem: &Problem,
    w: &[Point],
    source: &[Point],
    stubborn: &[bool],
    rings: usize,
    settings: &Settings,
) -> Finished {
    let (label, count) = clusters(problem.tets, &moving_vertices(problem, stubborn, rings));
    // the QPs are small: every tet gets its row (no screening, so no re-solve rounds); and
    // any certified map will do, as the fast map it starts from minimises no Dist either,
    // so neither a tight Dist nor a tight interior-point gap is needed
    let qp = QpSettings { gap_tolerance: settings.qp.tolerance, ..settings.qp.clone() };
    // no step control: on Table 2's map it took some sizes' finishes longer and others
    // shorter (benchmarks/results/tuning.md)
    let settings =
        &Settings { screen: 0.0, dist_tolerance: f64::INFINITY, qp, step_control: false, ..settings.clone() };
    let groups = tets_by_cluster(problem.tets, &label, count);
    // the largest clusters first, one per task, so that the last one left running is small
    let mut by_size: Vec<usize> = (0..count).collect();
    by_size.sort_by_key(|&c| std::cmp::Reverse(groups[c].len()));
    let parts: Vec<Option<Vec<(u32, Point)>>> = by_size
        .par_iter()
        .with_max_len(1)
        .map(|&c| finish_cluster(problem, w, source, &label, c, &groups[c], settings))
        .collect();
    let mut moved = vec![None; count];
    for (c, part) in by_size.into_iter().zip(parts) {
        moved[c] = part;
    }
    Finished { label, moved }
}

/// The vertices the local finish may move: those of the `stubborn` tets and `rings`
/// rings of neighbours, unless pinned. The rings grow layer by layer through the tets at
/// each vertex (pinned vertices pass them on), so wide rings cost their own size, not a
/// pass over the mesh each.
pub(crate) fn moving_vertices(problem: &Problem, stubborn: &[bool], rings: usize) -> Vec<bool> {
    let (tets, n) = (problem.tets, problem.pinned.len());
    let mut reached = vec![false; n];
    let mut layer: Vec<u32> = Vec::new();
    let mut reach = |v: u32, layer: &mut Vec<u32>| {
        if !reached[v as usize] {
            reached[v as usize] = true;
            layer.push(v);
        }
    };
    for (t, &s) in tets.iter().zip(stubborn) {
        if s {
            t.iter().for_each(|&v| reach(v, &mut layer));
        }
    }
    if rings > 0 {
        let (start, at) = crate::mesh::tets_at_vertices(tets, n);
        for _ in 0..rings {
            let mut next = Vec::new();
            for &v in &layer {
                for &j in &at[start[v as usize]..start[v as usize + 1]] {
                    tets[j as usize].iter().for_each(|&w| reach(w, &mut next));
                }
            }
            layer = next;
        }
    }
    reached.iter().zip(problem.pinned).map(|(&f, &p)| f && !p).collect()
}

/// Per vertex, its cluster among the `moving` vertices (None when not moving), and the
/// cluster count. Two moving vertices are in one cluster when a chain of tets, each with
/// moving vertices of the chain, links them, so no tet has moving vertices of two
/// clusters. Clusters are numbered in the order of their smallest vertex.
pub(super) fn clusters(tets: &[[u32; 4]], moving: &[bool]) -> (Vec<Option<usize>>, usize) {
    let mut sets = crate::geom::union_find::UnionFind::new(moving.len());
    for t in tets {
        let mut first = None;
        for v in t.iter().map(|&v| v as usize).filter(|&v| moving[v]) {
            let r = sets.find(v);
            match first {
                None => first = Some(r),
                Some(f) if f != r => first = Some(sets.union(f, r)),
                Some(_) => {}
            }
        }
    }
    let mut number = vec![None; moving.len()];
    let mut label = vec![None; moving.len()];
    let mut count = 0;
    for v in (0..moving.len()).filter(|&v| moving[v]) {
        let r = sets.find(v);
        let c = *number[r].get_or_insert_with(|| {
            count += 1;
            count - 1
        });
        label[v] = Some(c);
    }
    (label, count)
}

/// The tets of each cluster (those with a moving vertex of it), in tet order.
pub(super) fn tets_by_cluster(tets: &[[u32; 4]], label: &[Option<usize>], count: usize) -> Vec<Vec<usize>> {
    let mut groups = vec![Vec::new(); count];
    for (j, t) in tets.iter().enumerate() {
        if let Some(c) = t.iter().find_map(|&v| label[v as usize]) {
            groups[c].push(j);
        }
    }
    groups
}

/// Algorithm 1 on cluster `c`: its tets `near` as a small mesh of their own vertices, those
/// labelled c moving and the others held, from `w`. Where that fails with tets still
/// inverted (the fast map folded there), a second run starts afresh from the map closest
/// to the `source` map's differentials with the same vertices held. A run that fails
/// without a fold gets no second one: in the traced runs the fresh start certified 4 of
/// about 60 failed clusters, 3 of them after a fold, and it took half of the failing
/// finishes' time (benchmarks/results/tuning.md). The new positions of the moving vertices when
/// certified.
pub(super) fn finish_cluster(
    problem: &Problem,
    w: &[Point],
    source: &[Point],
    label: &[Option<usize>],
    c: usize,
    near: &[usize],
    settings: &Settings,
) -> Option<Vec<(u32, Point)>> {
    let part = crate::projection::Part::new(problem, near, |v| label[v as usize] == Some(c));
    let sub = part.problem();
    let start = part.positions(w);
    let mut out = crate::projection::project(&sub, &start, settings, |_| {});
    let folded = out.history.last().is_some_and(|h| h.certificate.inverted > 0);
    if out.ending != Ending::Certified && folded {
        let fresh = closest_to(&sub, &start, &part.positions(source))?;
        out = crate::projection::project(&sub, &fresh, settings, |_| {});
    }
    (out.ending == Ending::Certified).then(|| part.moved(&out.vertices))
}

/// The map that agrees with `w` on `problem`'s fixed vertices and whose differentials are
/// closest to those of the map `target` (volume-weighted): one global step, exact, as
/// this is a linear least-squares problem. None if the Laplacian cannot be factored.
pub(super) fn closest_to(problem: &Problem, w: &[Point], target: &[Point]) -> Option<Vec<Point>> {
    let grads: Vec<Matrix4x3<f64>> =
        problem.reference.r_inv.iter().map(crate::projection::qp::gradient_operator).collect();
    let global = Global::new(
        problem,
        grads,
        crate::projection::unknowns(problem),
        w,
        Measure::Distortion,
        false,
        Precision::Double,
    )
    .ok()?;
    let b = crate::projection::differentials(w, problem.tets, &global.grads);
    let b_target = crate::projection::differentials(target, problem.tets, &global.grads);
    let correction: Vec<(Option<Matrix3<f64>>, f64, f64)> =
        b.iter().zip(&b_target).map(|(b, t)| (Some(t - b), 0.0, 0.0)).collect();
    Some(global.step(w, global.rhs(&correction)))
}

/// Tries to end the run from map `w`: snaps a sliding boundary onto its exact sets, and
/// when a few tets are then over the bound, runs Algorithm 1 on their neighbourhood
/// (`finish_locally`, `rings` wide).
pub(super) fn settle(
    problem: &Problem,
    global: &Global,
    w: &[Point],
    source: &[Point],
    aim: &[f64],
    rings: RangeInclusive<usize>,
    settings: &Settings,
) -> Settled {
    let snapped = snap(problem, w);
    let c = certify_with(&snapped, problem.tets, problem.reference, settings.k, settings.measure);
    if c.holds() {
        return Settled::Certified(snapped);
    }
    if c.over_bound > finish_limit(problem.tets.len()) {
        return Settled::Unsettled;
    }
    let local = global.local(&snapped, settings.k, aim);
    finish_locally(problem, &snapped, source, &local.stubborn, rings, settings)
}

/// Rings of neighbours around the stubborn tets that the first local finish may move. One
/// ring certified every run that two did, on the meshes traced (benchmarks/results/tuning.md),
/// and sooner: Algorithm 1's cost grows faster than its cluster, and with two rings the
/// neighbourhoods of nearby stubborn tets merge (on TetGen -pq1.2 helmet, into one cluster of
/// a third of the mesh, where Algorithm 1 needed 16 QPs).
pub(super) const FINISH_RINGS: usize = 1;

/// The widest neighbourhood, in rings, of a local finish: a folded cluster that resists
/// is tried again with a ring more up to this many (`finish_locally`), and each finish
/// that leaves regions over the bound (and does not stop the run as stuck) starts the next
/// one a ring wider. A large deformation can need more room than one ring: on Table 2's
/// map at N = 37 the one-ring finishes failed again and again until the run stalled, and
/// widening certified it; there, rings 4 to 6 did not certify the region that 3 left
/// (benchmarks/results/tuning.md).
pub(super) const MAX_FINISH_RINGS: usize = 3;

#[cfg(test)]
mod tests {
    use super::clusters;
    use crate::linalg::test_util::Rng;
    use crate::mesh::Mesh;

    /// Connected components of the moving vertices by breadth-first search over "shares a
    /// tet" (an independent count), as sets of vertices.
    fn components_by_search(tets: &[[u32; 4]], moving: &[bool]) -> Vec<Vec<usize>> {
        let n = moving.len();
        let mut seen = vec![false; n];
        let mut out = vec![];
        for s in (0..n).filter(|&v| moving[v]) {
            if seen[s] {
                continue;
            }
            let mut part = vec![s];
            seen[s] = true;
            let mut i = 0;
            while i < part.len() {
                let v = part[i] as u32;
                for t in tets.iter().filter(|t| t.contains(&v)) {
                    for &x in t {
                        let x = x as usize;
                        if moving[x] && !seen[x] {
                            seen[x] = true;
                            part.push(x);
                        }
                    }
                }
                i += 1;
            }
            part.sort_unstable();
            out.push(part);
        }
        out
    }

    /// The closed-form estimate against K from the signed SVD (Jacobi, independent) on
    /// random positive matrices, K from 1.05 to 1e6 with sigma_2 anywhere between. It is
    /// trusted only below K_aim (1 - 1e-6), and K_aim <= K: near such bounds it must
    /// be far more accurate than that margin; far above them it need only stay far above.
    #[test]
    fn distortion_estimate_matches_the_ssvd() {
        let mut rng = Rng::new(11);
        let (mut near, mut far): (f64, f64) = (0.0, 0.0);
        for _ in 0..20000 {
            let k = 10f64.powf(rng.range(0.02, 6.0));
            let s2 = 10f64.powf(rng.range(0.0, k.log10()));
            let sigma = nalgebra::Vector3::new(k, s2, 1.0) * 10f64.powf(rng.range(-3.0, 3.0));
            let b = rng.rotation() * nalgebra::Matrix3::from_diagonal(&sigma) * rng.rotation().transpose();
            let det = b.determinant();
            assert!(det > 0.0);
            let s = crate::linalg::ssvd::ssvd(&b).sigma;
            let exact = s[0] / s[2];
            let cof2 = crate::measure::quality::cofactor(&b).norm_squared();
            let error = (crate::projection::fast::global::distortion_estimate(&b, det, cof2) / exact - 1.0).abs();
            if exact < 100.0 {
                near = near.max(error);
            } else {
                far = far.max(error);
            }
        }
        assert!(near < 1e-9, "K < 100: worst relative error {:e}", near);
        assert!(far < 1e-3, "K >= 100: worst relative error {:e}", far);
    }

    #[test]
    fn clusters_are_the_components_of_the_moving_vertices() {
        let mesh = Mesh::unit_cube(4);
        let mut rng = Rng::new(7);
        for fraction in [0.05, 0.15, 0.3, 0.6] {
            let moving: Vec<bool> = (0..mesh.vertices.len()).map(|_| rng.uniform() < fraction).collect();
            let (label, count) = clusters(&mesh.tets, &moving);
            let expected = components_by_search(&mesh.tets, &moving);
            assert_eq!(count, expected.len(), "fraction {}", fraction);
            assert!(count > 1 || fraction > 0.2, "the case should have several clusters");
            for (c, part) in expected.iter().enumerate() {
                // numbered in the order of their smallest vertex: the search visits in that order too
                assert!(part.iter().all(|&v| label[v] == Some(c)), "fraction {} cluster {}", fraction, c);
            }
            assert!((0..moving.len()).all(|v| moving[v] == label[v].is_some()));
        }
    }

    /// When the held vertices already lie on the target map, the target itself is the
    /// exact minimiser (zero residual), whatever the free vertices start from: the
    /// fresh start must reproduce it, here the Table-2 map on a cube whose interior was
    /// scrambled into a fold.
    #[test]
    fn closest_to_recovers_a_target_that_fits_the_held_vertices() {
        let mesh = Mesh::unit_cube(5);
        let reference = crate::projection::reference::Reference::rest(&mesh.vertices, &mesh.tets).unwrap();
        let f = |p: &[f64; 3]| {
            let a = 5.0 * std::f64::consts::PI * p[0];
            [p[0], p[1] + p[0] * p[0] * a.sin(), p[2] + p[0] * p[0] * a.cos()]
        };
        let target: Vec<[f64; 3]> = mesh.vertices.iter().map(f).collect();
        let held: Vec<bool> = mesh.vertices.iter().map(|p| p.iter().any(|&c| c == 0.0 || c == 1.0)).collect();
        let mut rng = Rng::new(3);
        let w: Vec<[f64; 3]> = target
            .iter()
            .zip(&held)
            .map(|(p, &h)| if h { *p } else { [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)] })
            .collect();
        let problem =
            crate::projection::Problem { tets: &mesh.tets, reference: &reference, pinned: &held, slide: None };
        let out = super::closest_to(&problem, &w, &target).unwrap();
        let worst = out
            .iter()
            .zip(&target)
            .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(worst < 1e-10, "the fresh start is {:e} away from the target", worst);
        assert!(held.iter().zip(&out).zip(&w).all(|((&h, a), b)| !h || a == b), "held vertices moved");
    }

    #[test]
    fn stuck_needs_an_edge_of_three_tets_in_every_region() {
        // tets 0 and 1 lie around an edge shared by three tets, tet 2 does not
        let around = [true, true, false];
        let resisted = |regions: &[&[usize]]| super::Resisted { regions: regions.iter().map(|r| r.to_vec()).collect() };
        assert!(resisted(&[&[0], &[1, 2]]).stuck(&around));
        // one region holds no valence-3 tet (as on Table 2's map)
        assert!(!resisted(&[&[0], &[2]]).stuck(&around));
        // a region with no tet over the bound of its own (all four vertices of it held)
        assert!(!resisted(&[&[0], &[]]).stuck(&around));
    }
}
