//! Undoing 3-2 flips (`tetbound improve --fewest-flips`): a homotopy in connectivity
//! from the flipped mesh back to the input's.
//!
//! On TetGen meshes a free-boundary run can stall above the bound while the same
//! vertices with the valence-3 edges flipped away reach it (`flip`). Starting from that
//! certified flipped map, the flips are undone round by round:
//! - an undo whose three restored tets are already within the bound at the current
//!   positions costs nothing;
//! - the others, lowest restored K first, are first tried locally: a set of them far
//!   enough apart that each has its own neighbourhood (its five vertices and one ring),
//!   undone at once, and Algorithm 1 run on each neighbourhood with the rest of the mesh
//!   held; each flip whose neighbourhood is certified stays undone, and one that is not
//!   is tried again with two rings, then not locally again until a round of the fast
//!   method is kept;
//! - once the local projection undoes none of them, a batch of them is accepted only
//!   when the fast method, started from the current certified map on the batch's region
//!   (REGION_RINGS rings around it, the rest held), certifies the whole mesh with those
//!   tets back. When a batch is refused, its flips next to the tets left
//!   over the bound are set aside and the rest is tried again (or, when that does not
//!   split it, the batch is halved). The flips set aside are tried again whenever
//!   nothing else is left and some flip was undone since their last try; a flip refused
//!   on its own twice is kept, the second time refused on a region twice as wide.
//!
//! Every accepted state is certified, so the result is too, and it differs from the
//! input's connectivity only around the kept flips (none when every flip came undone).
//!
//! Measured on TetGen meshes that a free boundary cannot bring to K = 5 keeping their
//! connectivity: fandisk -pq1.2Y (49K tets) keeps 1 of its 2559 flips, femur -pq1.2Y
//! (52K) 3 of 3342, elephant -pq1.4a8e-6 (96K) 2 of 5741 and -pq1.2a2.2e-7 (1M) 20 of
//! 57939; the TetGen -pq1.2Y hand and elephant get all their flips undone
//! (benchmarks/results/flip.md).

use std::collections::HashSet;
use std::time::Instant;

use crate::geom::predicates::orient3d;
use crate::measure::quality::{aspect_ratio_distortion, regular_edges_inverse, signed_volume};
use crate::mesh::{Mesh, Point};
use crate::projection::{self, fast::FastSettings, reference::Reference, Ending, Iteration, Problem, Settings};
use crate::remesh::flip::Flip;

/// Most flips tried in one round with the fast method.
pub(crate) const BATCH: usize = 200;

/// How many times a flip may be refused on its own before it is kept: bounds the
/// retries, which otherwise followed every accepted round (TetGen -p femur: 668 rounds,
/// 198 flips left, retried one at a time).
pub(crate) const MAX_ALONE: u32 = 2;

/// Fast-method iterations allowed per round. Accepted rounds mostly end by iteration 49
/// or 99 (the fast method's cluster finishes), while a batch that cannot be undone uses
/// them all; fewer iterations per round kept the same flips in less time
/// (benchmarks/results/tuning.md).
pub(crate) const ROUND_ITERATIONS: usize = 100;

/// Rings of neighbours around a batch's restored tets that the fast method may move (twice
/// as many for a flip already refused on its own). The fast method over the whole mesh
/// costs the mesh's size per round; 8 rings with the doubling kept as few flips as the
/// whole mesh did, fewer rings kept more (benchmarks/results/tuning.md).
pub(crate) const REGION_RINGS: usize = 8;

/// Rings of neighbours around the restored tets over the bound that the local projection
/// of an undo may move, widened try by try: an undo the projection does not certify with
/// one ring is tried again, in the same round, with the next. A third try with 4 rings
/// cost more and kept as many flips (benchmarks/results/tuning.md).
pub(crate) const LOCAL_RINGS: [usize; 2] = [1, 2];

/// One round of undoing: what was tried and whether it stayed certified.
#[derive(Clone, Debug)]
pub struct Round {
    /// 1-based round number.
    pub n: usize,
    /// Undos whose restored tets were already within the bound (no projection needed).
    pub free: usize,
    /// Undos whose restored tets were over the bound but Algorithm 1 on their
    /// neighbourhood alone certified (the rest of the mesh held).
    pub local: usize,
    /// Undos tried with the fast method on their region (in rounds where the local
    /// projection undid none).
    pub tried: usize,
    /// Whether the tried undos were kept (the projection certified the mesh).
    pub accepted: bool,
    /// Flips not undone yet after this round.
    pub left: usize,
    /// Fast-method iterations of this round.
    pub iterations: usize,
    pub seconds: f64,
}

/// The result of `undo_flips`: a certified map on the input's connectivity except around
/// the kept flips.
pub struct Unflipped {
    pub tets: Vec<[u32; 4]>,
    pub regions: Vec<i32>,
    pub vertices: Vec<Point>,
    /// Flips undone, and the flips kept (each leaves two tets where the input had three).
    pub undone: usize,
    pub kept: Vec<Flip>,
    /// Every fast-method iteration run, accepted or not.
    pub history: Vec<Iteration>,
    pub rounds: Vec<Round>,
}

/// Undoes the `made` flips that turned `input` into `flipped` (whose vertices are a
/// certified map at `settings.k`), keeping the map certified, as far as it can (see the
/// module doc). Tets that are the input's come first, in the input's order.
pub fn undo_flips(
    input: &Mesh,
    flipped: &Mesh,
    made: &[Flip],
    pinned: &[bool],
    settings: &Settings,
    fast: &FastSettings,
    mut progress: impl FnMut(&Round),
) -> Unflipped {
    let fast = FastSettings { max_iterations: fast.max_iterations.min(ROUND_ITERATIONS), ..*fast };
    let degenerate = input.tets.iter().any(|t| !(signed_volume(&t.map(|v| input.vertices[v as usize])) > 0.0));
    let job = Job { input, made, pinned, settings, fast, degenerate };
    let mut state =
        State { tets: flipped.tets.clone(), regions: flipped.regions.clone(), vertices: flipped.vertices.clone() };
    let mut queue = Queue::new(made.len());
    let (mut history, mut rounds) = (Vec::new(), Vec::new());
    loop {
        let start = Instant::now();
        let ready = ready_flips(made, &queue, &state.tets);
        let (free, costly) = split_by_restored_k(made, &ready, &state.vertices, settings.k);
        if free.is_empty() && costly.is_empty() {
            if queue.retry_aside() {
                continue;
            }
            break;
        }
        state.apply(made, &free);
        queue.undo(&free);
        let mut local = Vec::new();
        for (level, &rings) in LOCAL_RINGS.iter().enumerate() {
            let untried: Vec<usize> =
                costly.iter().copied().filter(|&i| queue.local_level[i] == level && !queue.undone[i]).collect();
            let apart = spread(made, &untried, &state.tets, state.vertices.len(), rings);
            local.extend(job.try_locally(&mut state, &mut queue, &apart, rings));
        }
        // the fast method only once the local projection is stuck: it needs a hundred
        // iterations on a region of thousands of tets to refuse a flip
        let rest: Vec<usize> = if local.is_empty() {
            costly.into_iter().filter(|&i| !queue.undone[i]).take(queue.batch).collect()
        } else {
            Vec::new()
        };
        let (accepted, iterations) =
            if rest.is_empty() { (true, 0) } else { job.try_batch(&mut state, &mut queue, &rest, &mut history) };
        let round = Round {
            n: rounds.len() + 1,
            free: free.len(),
            local: local.len(),
            tried: rest.len(),
            accepted,
            left: queue.left(),
            iterations,
            seconds: start.elapsed().as_secs_f64(),
        };
        progress(&round);
        rounds.push(round);
    }
    let (tets, regions) = input_order(input, state.tets, state.regions);
    let kept: Vec<Flip> = made.iter().zip(&queue.undone).filter(|(_, &u)| !u).map(|(f, _)| *f).collect();
    Unflipped { tets, regions, vertices: state.vertices, undone: made.len() - kept.len(), kept, history, rounds }
}

/// What every round needs: the input, the flips, and how to project.
struct Job<'a> {
    input: &'a Mesh,
    made: &'a [Flip],
    pinned: &'a [bool],
    settings: &'a Settings,
    fast: FastSettings,
    /// Some input tet has no positive volume of its own. Its reference frame is then made
    /// from its neighbours' volumes or the mesh's mean (`Reference::regular`), which a
    /// change anywhere may move, so every new state is certified as a whole.
    degenerate: bool,
}

impl Job<'_> {
    /// Whether `state`, made from a certified state by changes at the `marked` vertices
    /// alone, is certified: by the certificate of the tets at those vertices
    /// (`State::certified_near`), or of the whole mesh when the input has a tet of no
    /// volume of its own.
    fn certified(&self, state: &State, marked: &[bool]) -> bool {
        match self.degenerate {
            true => state.certified(self.input, self.settings.k),
            false => state.certified_near(self.input, marked, self.settings.k),
        }
    }

    /// Undoes those of the flips `costly` whose restored tets Algorithm 1 certifies on
    /// their neighbourhood alone (`fast::finish_clusters` with `rings`, everything else
    /// held), each cluster kept or not on its own; the others stay flipped, their vertices
    /// unmoved, and are next tried with more rings. The new state is certified as a whole
    /// before it is kept. Returns the flips undone.
    fn try_locally(&self, state: &mut State, queue: &mut Queue, costly: &[usize], rings: usize) -> Vec<usize> {
        if costly.is_empty() {
            return Vec::new();
        }
        let mut next = state.clone();
        next.apply(self.made, costly);
        let reference = reference(self.input, &next.tets, &next.regions);
        let problem = Problem { tets: &next.tets, reference: &reference, pinned: self.pinned, slide: None };
        // the state is certified, so only restored tets can be over the bound
        let restored = restored_tets(self.made, costly);
        let r = regular_edges_inverse();
        let stubborn: Vec<bool> = next
            .tets
            .iter()
            .map(|t| restored.contains(&sorted4(*t)) && !(tet_k(t, &next.vertices, &r) <= self.settings.k))
            .collect();
        let finished = projection::fast::finish_clusters(
            &problem,
            &next.vertices,
            &state.vertices,
            &stubborn,
            rings,
            self.settings,
        );
        let (undone, failed): (Vec<usize>, Vec<usize>) =
            costly.iter().partition(|&&i| certified_around(&self.made[i], &finished));
        failed.iter().for_each(|&i| queue.local_level[i] += 1);
        if undone.is_empty() {
            return undone;
        }
        let mut vertices = state.vertices.clone();
        for &(v, p) in finished.moved.iter().flatten().flatten() {
            vertices[v as usize] = p;
        }
        // only the tets at the undone flips' vertices and at moved vertices changed
        let mut marked = vec![false; vertices.len()];
        undone.iter().flat_map(|&i| self.made[i].old.iter().flatten()).for_each(|&v| marked[v as usize] = true);
        for (v, _) in finished.moved.iter().flatten().flatten() {
            marked[*v as usize] = true;
        }
        let mut kept = state.clone();
        kept.apply(self.made, &undone);
        kept.vertices = vertices;
        if !self.certified(&kept, &marked) {
            costly.iter().for_each(|&i| queue.local_level[i] += 1);
            return Vec::new();
        }
        *state = kept;
        queue.undo(&undone);
        undone
    }

    /// Undoes the flips `costly` on a copy of `state` and runs the fast method on their
    /// region (`REGION_RINGS` rings around their restored tets, the rest held); keeps the
    /// result if it is certified (`Job::certified`). Returns whether it was, and the
    /// iterations run (added to `history`).
    fn try_batch(
        &self,
        state: &mut State,
        queue: &mut Queue,
        costly: &[usize],
        history: &mut Vec<Iteration>,
    ) -> (bool, usize) {
        let mut next = state.clone();
        next.apply(self.made, costly);
        let reference = reference(self.input, &next.tets, &next.regions);
        let problem = Problem { tets: &next.tets, reference: &reference, pinned: self.pinned, slide: None };
        let rings = REGION_RINGS << costly.iter().map(|&i| queue.refused_alone[i]).max().unwrap_or(0);
        let (part, moving) = region(&problem, &restored_tets(self.made, costly), rings);
        let o = projection::fast::project_fast(
            &part.problem(),
            &part.positions(&next.vertices),
            self.settings,
            &self.fast,
            |_| {},
        );
        let iterations = o.history.len();
        history.extend(o.history);
        // the tets that changed: those at moving vertices and the restored ones
        let mut marked = moving;
        costly.iter().flat_map(|&i| self.made[i].old.iter().flatten()).for_each(|&v| marked[v as usize] = true);
        if o.ending == Ending::Certified {
            for (v, p) in part.moved(&o.vertices) {
                next.vertices[v as usize] = p;
            }
            if self.certified(&next, &marked) {
                *state = next;
                queue.accepted(costly);
                return (true, iterations);
            }
        }
        let mut best = next.vertices.clone();
        for (v, p) in part.moved(&o.best) {
            best[v as usize] = p;
        }
        // only those can be over the bound: the others are the certified state's, unmoved
        let changed: Vec<[u32; 4]> =
            next.tets.iter().filter(|t| t.iter().any(|&v| marked[v as usize])).copied().collect();
        queue.refused(costly, suspects(self.made, costly, &changed, &best, self.settings.k));
        (false, iterations)
    }
}

/// The three tets each of the flips `which` restores, vertices sorted.
fn restored_tets(made: &[Flip], which: &[usize]) -> HashSet<[u32; 4]> {
    which.iter().flat_map(|&i| made[i].old.map(sorted4)).collect()
}

/// The part of `problem` that the tets `restored` (vertices sorted) and `rings` rings of
/// neighbours around them make: the tets touching those vertices, which move (unless
/// pinned), the others held; and, per vertex, whether it moves.
fn region(problem: &Problem, restored: &HashSet<[u32; 4]>, rings: usize) -> (projection::Part, Vec<bool>) {
    let seeds: Vec<bool> = problem.tets.iter().map(|t| restored.contains(&sorted4(*t))).collect();
    let moving = projection::fast::moving_vertices(problem, &seeds, rings);
    let near: Vec<usize> =
        (0..problem.tets.len()).filter(|&j| problem.tets[j].iter().any(|&v| moving[v as usize])).collect();
    (projection::Part::new(problem, &near, |v| moving[v as usize]), moving)
}

/// Which flips are undone or set aside, and how many to try in the next round.
struct Queue {
    undone: Vec<bool>,
    aside: Vec<bool>,
    /// How often each flip was refused on its own: at MAX_ALONE it is kept for good.
    refused_alone: Vec<u32>,
    batch: usize,
    /// Whether a flip was undone since the flips set aside were last given another try.
    moved: bool,
    /// How many of the LOCAL_RINGS widths the local projection has failed to certify each
    /// flip with since the last round of the fast method was kept (which moves a whole
    /// region): at LOCAL_RINGS.len() it is tried only by that method.
    local_level: Vec<usize>,
}

impl Queue {
    fn new(flips: usize) -> Queue {
        Queue {
            undone: vec![false; flips],
            aside: vec![false; flips],
            refused_alone: vec![0; flips],
            batch: BATCH,
            moved: false,
            local_level: vec![0; flips],
        }
    }

    fn undo(&mut self, which: &[usize]) {
        which.iter().for_each(|&i| self.undone[i] = true);
        self.moved |= !which.is_empty();
    }

    /// A certified batch of the fast method: undone, the next batch may be twice as
    /// large, and the local projection may try again everywhere.
    fn accepted(&mut self, which: &[usize]) {
        self.undo(which);
        self.batch = (2 * self.batch).min(BATCH);
        self.local_level.iter_mut().for_each(|l| *l = 0);
    }

    /// A refused batch: its `suspects` are set aside when that splits it, else it is
    /// halved; a single refused flip is set aside.
    fn refused(&mut self, tried: &[usize], suspects: Vec<usize>) {
        if !suspects.is_empty() && suspects.len() < tried.len() {
            suspects.iter().for_each(|&i| self.aside[i] = true);
        } else if tried.len() > 1 {
            self.batch = tried.len() / 2;
        } else {
            self.aside[tried[0]] = true;
            self.refused_alone[tried[0]] += 1;
        }
    }

    /// When nothing else is ready: gives the flips set aside (and refused on their own
    /// fewer than MAX_ALONE times) another try, in full batches again unless each was
    /// refused on its own, if some flip was undone since their last. False when there is
    /// nothing left to try.
    fn retry_aside(&mut self) -> bool {
        let retry: Vec<usize> =
            (0..self.aside.len()).filter(|&i| self.aside[i] && self.refused_alone[i] < MAX_ALONE).collect();
        if !self.moved || retry.is_empty() {
            return false;
        }
        // flips each refused on its own already go one at a time: in batches they were
        // refused together too (TetGen's 1M elephant: 143 s of halving 20 such flips)
        let alone = retry.iter().all(|&i| self.refused_alone[i] > 0);
        (self.moved, self.batch) = (false, if alone { 1 } else { BATCH });
        retry.iter().for_each(|&i| self.aside[i] = false);
        true
    }

    fn left(&self) -> usize {
        self.undone.iter().filter(|&&u| !u).count()
    }
}

/// The flips of a refused batch (`tried`) whose restored tets touch a tet of `tets` (those
/// the round changed) that its best iterate left over the bound or inverted: setting them
/// aside lets the rest of the batch be tried again at once instead of halving it.
fn suspects(made: &[Flip], tried: &[usize], tets: &[[u32; 4]], vertices: &[Point], k: f64) -> Vec<usize> {
    let r = regular_edges_inverse();
    let bad: HashSet<u32> = tets.iter().filter(|t| !(tet_k(t, vertices, &r) <= k)).flatten().copied().collect();
    tried.iter().copied().filter(|&i| made[i].old.iter().flatten().any(|v| bad.contains(v))).collect()
}

/// The flips of `costly`, in order, whose neighbourhoods are apart from those of the flips
/// picked before: no tet touches both the vertices that one flip's local projection may
/// move (its five vertices and `rings` rings) and another's, so each gets a cluster of its
/// own, small, and one that cannot be certified holds back no other.
fn spread(made: &[Flip], costly: &[usize], tets: &[[u32; 4]], vertices: usize, rings: usize) -> Vec<usize> {
    if costly.is_empty() {
        return Vec::new();
    }
    // the tets at each vertex, in compressed rows: one pass, no vector per vertex
    // (benchmarks/results/tuning.md)
    let (start, at) = crate::mesh::tets_at_vertices(tets, vertices);
    // rings grown layer by layer from each flip's five vertices: `seen[v] == n` marks the
    // vertices reached for the n-th flip, so a layer visits only the last one's tets
    let mut seen = vec![usize::MAX; vertices];
    let mut near = vec![false; vertices];
    let mut picked = Vec::new();
    for (n, &i) in costly.iter().enumerate() {
        let mut moving: Vec<u32> = made[i].old.iter().flatten().copied().collect();
        moving.sort_unstable();
        moving.dedup();
        moving.iter().for_each(|&v| seen[v as usize] = n);
        let mut layer = moving.clone();
        // `rings` layers make the vertices that may move; one more, the tets touching them
        for ring in 0..=rings {
            if ring == rings && moving.iter().any(|&v| near[v as usize]) {
                break;
            }
            let mut next = Vec::new();
            for &v in &layer {
                for &j in &at[start[v as usize]..start[v as usize + 1]] {
                    for &w in &tets[j as usize] {
                        if seen[w as usize] != n {
                            seen[w as usize] = n;
                            next.push(w);
                        }
                    }
                }
            }
            if ring < rings {
                moving.extend_from_slice(&next);
            } else {
                moving.iter().chain(&next).for_each(|&v| near[v as usize] = true);
                picked.push(i);
            }
            layer = next;
        }
    }
    picked
}

/// Whether the clusters that the restored tets of `flip` move in were all certified (and
/// some vertex of them moves).
fn certified_around(flip: &Flip, finished: &projection::fast::Finished) -> bool {
    let mut labels = flip.old.iter().flatten().filter_map(|&v| finished.label[v as usize]).peekable();
    labels.peek().is_some() && labels.all(|c| finished.moved[c].is_some())
}

/// A connectivity and a map on it.
#[derive(Clone)]
struct State {
    tets: Vec<[u32; 4]>,
    regions: Vec<i32>,
    vertices: Vec<Point>,
}

impl State {
    /// Undoes the flips `which`: their two new tets are replaced by their three old ones.
    fn apply(&mut self, made: &[Flip], which: &[usize]) {
        let gone: HashSet<[u32; 4]> = which.iter().flat_map(|&i| made[i].new.map(sorted4)).collect();
        let keep: Vec<usize> = (0..self.tets.len()).filter(|&j| !gone.contains(&sorted4(self.tets[j]))).collect();
        let mut tets: Vec<[u32; 4]> = keep.iter().map(|&j| self.tets[j]).collect();
        let mut regions: Vec<i32> = keep.iter().map(|&j| self.regions[j]).collect();
        for &i in which {
            tets.extend(made[i].old);
            regions.extend([made[i].region; 3]);
        }
        self.tets = tets;
        self.regions = regions;
    }

    /// Whether every tet is positive and within `k` (the independent certificate).
    fn certified(&self, input: &Mesh, k: f64) -> bool {
        projection::certificate::certify(&self.vertices, &self.tets, &reference(input, &self.tets, &self.regions), k)
            .holds()
    }

    /// `certified` for a state made from a certified one by changes at the `marked`
    /// vertices alone (tets replaced there, vertices moved), on an input whose tets all
    /// have positive volumes: the independent certificate of the tets that touch them,
    /// with the frames `reference` gives them. The other tets kept their vertices, their
    /// positions and their frames (each made from its own input volume).
    fn certified_near(&self, input: &Mesh, marked: &[bool], k: f64) -> bool {
        let near: Vec<[u32; 4]> = self.tets.iter().filter(|t| t.iter().any(|&v| marked[v as usize])).copied().collect();
        match Reference::regular_part(&input.vertices, &near) {
            Some(r) => projection::certificate::certify(&self.vertices, &near, &r, k).holds(),
            None => self.certified(input, k),
        }
    }
}

/// Regular reference tets for `tets` over the input's vertex positions.
pub fn reference(input: &Mesh, tets: &[[u32; 4]], regions: &[i32]) -> Reference {
    Reference::regular(&Mesh { tets: tets.to_vec(), regions: regions.to_vec(), ..input.clone() })
}

/// The flips neither undone nor set aside whose two new tets are both present, in the
/// order they were made, no two needing the same tet.
fn ready_flips(made: &[Flip], queue: &Queue, tets: &[[u32; 4]]) -> Vec<usize> {
    let candidates: Vec<usize> = (0..made.len()).filter(|&i| !queue.undone[i] && !queue.aside[i]).collect();
    // which of the candidates' tets the mesh has (a set of those, not of all its tets)
    let wanted: HashSet<[u32; 4]> = candidates.iter().flat_map(|&i| made[i].new.map(sorted4)).collect();
    let present: HashSet<[u32; 4]> = tets.iter().map(|&t| sorted4(t)).filter(|t| wanted.contains(t)).collect();
    let mut used: HashSet<[u32; 4]> = HashSet::new();
    candidates
        .into_iter()
        .filter(|&i| {
            let new = made[i].new.map(sorted4);
            let ok = new.iter().all(|t| present.contains(t) && !used.contains(t));
            if ok {
                used.extend(new);
            }
            ok
        })
        .collect()
}

/// Splits the ready flips into those whose restored tets are positive and within `k` at
/// `vertices` and the others, lowest restored K first.
fn split_by_restored_k(made: &[Flip], ready: &[usize], vertices: &[Point], k: f64) -> (Vec<usize>, Vec<usize>) {
    let r = regular_edges_inverse();
    let restored_k = |f: &Flip| f.old.iter().map(|t| tet_k(t, vertices, &r)).fold(0.0, f64::max);
    let mut scored: Vec<(f64, usize)> = ready.iter().map(|&i| (restored_k(&made[i]), i)).collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let free = scored.iter().filter(|s| s.0 <= k).map(|s| s.1).collect();
    let costly = scored.iter().filter(|s| !(s.0 <= k)).map(|s| s.1).collect();
    (free, costly)
}

/// K of tet `t` at `vertices`, infinite unless it is positively oriented (exact).
fn tet_k(t: &[u32; 4], vertices: &[Point], r: &nalgebra::Matrix3<f64>) -> f64 {
    let p = t.map(|v| vertices[v as usize]);
    if orient3d(p[0], p[1], p[2], p[3]) > 0.0 {
        aspect_ratio_distortion(&p, r)
    } else {
        f64::INFINITY
    }
}

/// The tets that are the input's first, in the input's order, then the others.
fn input_order(input: &Mesh, tets: Vec<[u32; 4]>, regions: Vec<i32>) -> (Vec<[u32; 4]>, Vec<i32>) {
    let index: std::collections::HashMap<[u32; 4], usize> =
        input.tets.iter().enumerate().map(|(j, &t)| (sorted4(t), j)).collect();
    let mut order: Vec<(usize, usize)> =
        tets.iter().enumerate().map(|(j, &t)| (index.get(&sorted4(t)).copied().unwrap_or(usize::MAX), j)).collect();
    order.sort_unstable();
    (order.iter().map(|&(_, j)| tets[j]).collect(), order.iter().map(|&(_, j)| regions[j]).collect())
}

fn sorted4(mut t: [u32; 4]) -> [u32; 4] {
    t.sort_unstable();
    t
}

#[cfg(test)]
#[path = "unflip_tests.rs"]
mod tests;
