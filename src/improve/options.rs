//! The options of `improve`: every default and every check in one place.
//!
//! `ImproveOptions::default()` is what `tetbound improve` does without flags; the CLI
//! only overrides fields. Defaults left `None` (the method, and the fast method's aim,
//! which depends on the boundary mode) are resolved by `method()` and `fast()`.
//! `validate()` refuses what cannot be done as asked, before any mesh is read.

use crate::boundary::slide::SlideSettings;
use crate::boundary::BoundaryMode;
use crate::error::{Error, Result};
use crate::linalg::bounded::Measure;
use crate::projection::{self, fast::FastSettings};
use crate::remesh::split::SplitBoundaryTets;

/// Which projection runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Algorithm 1: one convex QP per iteration (closest result, quadratic convergence).
    Qp,
    /// Prefactored alternating projection with Anderson acceleration (fast on large meshes).
    Fast,
}

/// The largest bound K accepted: K = ||A|| ||cof A|| / |det A| is computed with a relative
/// error of a few ulps times K, so far beyond this a bound no longer separates tets.
pub const MAX_BOUND: f64 = 1e8;

/// The fast method's aim with a free or pinned boundary: closer to the input than
/// `fast::DEFAULT_AIM`, which a sliding boundary keeps (its final snap needs the room).
pub const AIM_FREE_OR_PINNED: f64 = 0.99;

/// What to improve towards, and how.
#[derive(Clone, Debug)]
pub struct ImproveOptions {
    /// The projection's settings; `projection.k` is the bound K.
    pub projection: projection::Settings,
    pub boundary: BoundaryMode,
    /// The sliding boundary's deviation bound and feature angle (boundary = Slide).
    pub slide: SlideSettings,
    /// None: the fast method, whose last tets over the bound are finished by Algorithm 1 on
    /// their neighbourhood. It certified every mesh Algorithm 1 certified in
    /// benchmarks/results/default_method.md, 6 to 55 times sooner with a free boundary, its
    /// Dist to the input a little larger; `Method::Qp` stays for the closest result.
    pub method: Option<Method>,
    /// Settings of the fast method; its `aim`, when None, depends on the boundary mode.
    pub fast: FastSettings,
    /// After the fast method, one Algorithm-1 QP that pulls the certified map back
    /// towards the input (kept only if it is certified too and closer).
    pub finish: bool,
    /// Count a certified map whose output boundary intersects itself as a failure
    /// (`Ending::SelfIntersecting`): it is locally injective, not injective (Theorem 3),
    /// and no one can use a mesh that overlaps itself. The bijectivity is always measured.
    pub require_bijective: bool,
    /// Before improving, 3-2 flips of interior edges shared by three tets (changes the
    /// connectivity; vertices and boundary surface unchanged).
    pub flip_valence3: bool,
    /// `flip_valence3`, then undo every flip the bound allows once certified.
    pub fewest_flips: bool,
    /// Before improving, split the longest interior edge of the tets whose four vertices
    /// are on the boundary (all, or those over the bound; adds vertices; boundary surface
    /// unchanged).
    pub split_boundary_tets: SplitBoundaryTets,
    /// Sliding boundary: how far the output surface may lie from the input's (the sampled
    /// Hausdorff distance, both ways), a fraction of the bounding-box diagonal; None:
    /// `max_surface_distance()`'s default.
    pub surface_distance: Option<f64>,
    /// Sliding boundary: before improving, split a boundary edge of each boundary triangle
    /// over the bound whose three vertices are fixed corners (`remesh::surface_split`;
    /// adds boundary vertices on the input surface, changes its triangulation).
    pub refine_surface: bool,
    /// With a pinned or sliding boundary, never change the connectivity. Off (the
    /// default), a run on the input's connectivity that is not certified is tried once
    /// more with `split_boundary_tets = OverBound` and `flip_valence3` (the boundary
    /// surface triangulation kept), whose result is kept when it is certified.
    pub keep_connectivity: bool,
}

/// The most fast iterations a first try gets when a second try, with connectivity help,
/// follows its failure: well past where the first tries that certify end, well short of
/// where those that fail crept on to, at most of a failing run's time
/// (benchmarks/results/tuning.md).
pub const FIRST_TRY_ITERATIONS: usize = 300;

/// The least default of `max_surface_distance` (1% of the bounding-box diagonal): on the
/// corpus' certified CGAL rows a 0.5% band ends with the surfaces up to 0.64% apart, a
/// 0.2% band (the CGAL hand) 0.56%; TetGen -pq1.2Y triceratops came within 0.5% at every
/// vertex with a horn tip 3.2% from the output surface, its tip vertex having slid 4.5%
/// along it, and eight (15%-long triangles) 1.4%.
pub const MIN_SURFACE_DISTANCE: f64 = 0.01;

/// A try with a sliding or pinned boundary ends at iteration 100 unless its tets over the
/// bound or inverted have fallen to a third of their count at iteration 1
/// (`FastSettings::pace`): the second try, and the first when that second try follows it.
/// In the corpus the certified second tries were at a fifth or less by then (homer
/// -pq1.2Y 0.19, the others certified sooner); the hopeless ones, which crept on to
/// 175-525 iterations, were at 0.41-0.95. No first try that certified ran past iteration
/// 99, and those that failed crept on to the `FIRST_TRY_ITERATIONS` cap (TetGen -p
/// meshes, whose tets all have four boundary vertices; benchmarks/results/tuning.md).
pub const TRY_PACE: (usize, f64) = (100, 1.0 / 3.0);

/// The failed local finishes after which a second try gives up: one at each width of
/// neighbourhood (`FastSettings::resisted_finishes`).
pub const SECOND_TRY_RESISTED_FINISHES: usize = 3;

impl Default for ImproveOptions {
    fn default() -> Self {
        ImproveOptions {
            projection: projection::Settings::default(),
            boundary: BoundaryMode::Free,
            slide: SlideSettings::default(),
            method: None,
            fast: FastSettings::default(),
            finish: false,
            require_bijective: true,
            flip_valence3: false,
            fewest_flips: false,
            split_boundary_tets: SplitBoundaryTets::No,
            refine_surface: false,
            surface_distance: None,
            keep_connectivity: false,
        }
    }
}

impl ImproveOptions {
    /// The bound K.
    pub fn k(&self) -> f64 {
        self.projection.k
    }

    /// The method that runs: the one asked for, else the fast one.
    pub fn method(&self) -> Method {
        self.method.unwrap_or(Method::Fast)
    }

    /// The fast method's settings with the aim resolved for the boundary mode.
    pub fn fast(&self) -> FastSettings {
        let aim = self.fast.aim.unwrap_or(if self.boundary == BoundaryMode::Slide {
            projection::fast::DEFAULT_AIM
        } else {
            AIM_FREE_OR_PINNED
        });
        FastSettings { aim: Some(aim), ..self.fast.clone() }
    }

    /// The sliding boundary's settings with the fold guard resolved: on when the run
    /// changes the connectivity (splits or flips, as the second try does).
    pub fn slide_settings(&self) -> SlideSettings {
        let reconnects = self.flip_valence3 || self.fewest_flips || self.split_boundary_tets != SplitBoundaryTets::No;
        SlideSettings { guard_folds: self.slide.guard_folds || reconnects, ..self.slide }
    }

    /// Whether a run that is not certified is tried again with connectivity help: the
    /// boundary is held (pin or slide), no connectivity change was asked for, and
    /// `keep_connectivity` is off.
    pub(crate) fn reconnects_when_needed(&self) -> bool {
        self.boundary != BoundaryMode::Free
            && !self.keep_connectivity
            && !(self.flip_valence3 || self.fewest_flips)
            && self.split_boundary_tets == SplitBoundaryTets::No
    }

    /// The options of the first try: when a second try follows, it ends at the first
    /// local finish that fails (`FastSettings::resisted_finishes`), after at most
    /// `FIRST_TRY_ITERATIONS` fast iterations, and at `TRY_PACE` when it falls too slowly.
    pub(crate) fn first_try(&self) -> ImproveOptions {
        let mut first = self.clone();
        if self.reconnects_when_needed() {
            first.fast.resisted_finishes = Some(1);
            first.fast.max_iterations = first.fast.max_iterations.min(FIRST_TRY_ITERATIONS);
            first.fast.pace = Some(TRY_PACE);
        }
        first
    }

    /// The options of that second try: it ends at its `SECOND_TRY_RESISTED_FINISHES`-th
    /// local finish that fails, and at `TRY_PACE` when it falls too slowly.
    pub(crate) fn with_connectivity_help(&self) -> ImproveOptions {
        let mut second =
            ImproveOptions { split_boundary_tets: SplitBoundaryTets::OverBound, flip_valence3: true, ..self.clone() };
        second.fast.resisted_finishes = Some(SECOND_TRY_RESISTED_FINISHES);
        second.fast.pace = Some(TRY_PACE);
        second
    }

    /// How far a sliding run's output surface may lie from the input's: the value asked
    /// for, else twice the deviation bound and at least `MIN_SURFACE_DISTANCE`. The bound
    /// holds every boundary vertex; the triangles between them are chords, and a vertex
    /// that slides far along a coarse surface can leave more behind (a tip, a bulge).
    pub fn max_surface_distance(&self) -> f64 {
        self.surface_distance.unwrap_or((2.0 * self.slide.max_deviation).max(MIN_SURFACE_DISTANCE))
    }

    /// Gives both methods the same iteration limit.
    pub fn set_max_iterations(&mut self, n: usize) {
        self.projection.max_iterations = n;
        self.fast.max_iterations = n;
    }

    /// Refuses values that cannot be honoured, naming the flag a user would change.
    /// Comparisons are written `!(x >= lo)` so that NaN is refused too.
    pub fn validate(&self) -> Result<()> {
        let p = &self.projection;
        let bad = |msg: String| Err(Error::Options(msg));
        if !(p.k > 1.0 && p.k <= MAX_BOUND) {
            return bad(format!(
                "-K {} must be a number in (1, {:e}] (K of a regular tet is 1; beyond {:e} rounding, not the bound, decides which tets pass)",
                p.k, MAX_BOUND, MAX_BOUND
            ));
        }
        if let Some(aim) = self.fast.aim {
            if !(0.5..=1.0).contains(&aim) {
                return bad(format!("--aim {} must lie in [0.5, 1]", aim));
            }
        }
        if !(p.margin >= 0.0 && p.margin < 0.5) {
            return bad(format!("--margin {} must lie in [0, 0.5)", p.margin));
        }
        if !(self.slide.max_deviation > 0.0 && self.slide.max_deviation.is_finite()) {
            return bad(format!(
                "--max-deviation {} must be a positive fraction of the bounding-box diagonal",
                self.slide.max_deviation
            ));
        }
        if let Some(d) = self.surface_distance {
            if !(d >= self.slide.max_deviation && d.is_finite()) {
                return bad(format!(
                    "--max-surface-distance {} must be a fraction of the bounding-box diagonal at least --max-deviation ({})",
                    d, self.slide.max_deviation
                ));
            }
        }
        if !(self.slide.feature_angle >= 0.0 && self.slide.feature_angle <= 180.0) {
            return bad(format!("--feature-angle {} must lie in [0, 180] degrees", self.slide.feature_angle));
        }
        if !(p.screen >= 0.0 && p.screen <= 1.0) {
            return bad(format!("--screen {} must lie in [0, 1] (a fraction of the bound)", p.screen));
        }
        if !(p.dist_tolerance > 0.0 && p.dist_tolerance.is_finite()) {
            return bad(format!("--dist-tolerance {} must be a positive number", p.dist_tolerance));
        }
        if self.projection.measure == Measure::Isometric && self.fewest_flips {
            return bad("--fewest-flips undoes flips by K alone: it cannot be combined with --isometric".into());
        }
        if self.fewest_flips && self.boundary == BoundaryMode::Slide {
            return bad("--fewest-flips works with a free or pinned boundary, not --boundary slide".into());
        }
        if self.keep_connectivity
            && (self.flip_valence3 || self.fewest_flips || self.split_boundary_tets != SplitBoundaryTets::No)
        {
            return bad(
                "--keep-connectivity cannot be combined with --flip-valence3, --fewest-flips or --split-boundary-tets"
                    .into(),
            );
        }
        if self.refine_surface && self.boundary != BoundaryMode::Slide {
            return bad("--refine-surface splits edges of a sliding boundary: it needs --boundary slide".into());
        }
        if self.refine_surface && self.keep_connectivity {
            return bad("--keep-connectivity cannot be combined with --refine-surface".into());
        }
        if self.fewest_flips && self.split_boundary_tets != SplitBoundaryTets::No {
            return bad("--fewest-flips cannot be combined with --split-boundary-tets".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A first try that a second follows stops at its first failed finish and after
    /// FIRST_TRY_ITERATIONS; one that nothing follows (a free boundary, or connectivity
    /// kept) keeps the limit and the patience asked for; the second try is not capped.
    #[test]
    fn only_a_first_try_that_a_second_follows_is_cut_short() {
        let slide = ImproveOptions { boundary: BoundaryMode::Slide, ..ImproveOptions::default() };
        let first = slide.first_try();
        assert_eq!(first.fast.resisted_finishes, Some(1));
        assert_eq!(first.fast.max_iterations, FIRST_TRY_ITERATIONS);
        assert!(FIRST_TRY_ITERATIONS < slide.fast.max_iterations);
        let second = slide.with_connectivity_help();
        assert_eq!(second.fast.max_iterations, slide.fast.max_iterations);
        assert_eq!(second.fast.resisted_finishes, Some(SECOND_TRY_RESISTED_FINISHES));
        assert_eq!(second.fast.pace, Some(TRY_PACE));
        assert_eq!(first.fast.pace, Some(TRY_PACE));
        assert!(!second.reconnects_when_needed());
        let mut fewer = slide.clone();
        fewer.set_max_iterations(120);
        assert_eq!(fewer.first_try().fast.max_iterations, 120);
        for alone in [
            ImproveOptions { boundary: BoundaryMode::Free, ..ImproveOptions::default() },
            ImproveOptions { keep_connectivity: true, ..slide.clone() },
        ] {
            let first = alone.first_try();
            assert_eq!(first.fast.resisted_finishes, None);
            assert_eq!(first.fast.max_iterations, alone.fast.max_iterations);
            assert_eq!(first.fast.pace, None);
        }
    }
}
