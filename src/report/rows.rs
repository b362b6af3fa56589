//! The rows of the reports: per mesh (`QualityRow`), per tet (`TetRow`), per run
//! (`ImproveRow`, `ProjectRow`: the paper's Tables 1 and 2), per iteration
//! (`IterationRow`) and per comparison of two meshes (`CompareRow`). Column order is the field order, so pipelines can rely on it.

use serde::Serialize;
use std::path::Path;

use crate::measure::compare::Comparison;
use crate::measure::quality::{self, Summary, TetQuality};
use crate::mesh::{Mesh, Topology};

/// One CSV row of `tetbound quality`: a mesh and its quality summary.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct QualityRow {
    /// The mesh file as given on the command line.
    pub mesh: String,
    /// The generator recorded in the file (e.g. "tetgen -pq1.2 hand.off"), or empty.
    pub generator: String,
    pub vertices: usize,
    pub tets: usize,
    /// Faces owned by exactly one tet.
    pub boundary_faces: usize,
    /// Tets with det <= 0.
    pub inverted: usize,
    /// Tets with infinite K.
    pub degenerate: usize,
    /// Largest aspect-ratio distortion K (paper, Section 3).
    pub k_max: f64,
    /// Mean K over tets with finite K.
    pub k_mean: f64,
    /// 99th percentile of K.
    pub k_p99: f64,
    /// Smallest dihedral angle of the mesh, degrees.
    pub dihedral_min: f64,
    /// Largest dihedral angle of the mesh, degrees.
    pub dihedral_max: f64,
    /// Tets with K above the `--bound` (inverted ones included); empty without `--bound`.
    pub tets_over_bound: Option<usize>,
}

impl QualityRow {
    /// Builds the row for `mesh` (named `name`) from its per-tet quality.
    pub fn new(name: &str, mesh: &Mesh, topo: &Topology, q: &[TetQuality], bound: Option<f64>) -> QualityRow {
        let s: Summary = quality::summarize(q);
        QualityRow {
            mesh: name.to_string(),
            generator: mesh.generator.clone().unwrap_or_default(),
            vertices: mesh.vertices.len(),
            tets: s.tets,
            boundary_faces: topo.boundary.len(),
            inverted: s.inverted,
            degenerate: s.degenerate,
            k_max: s.k_max,
            k_mean: s.k_mean,
            k_p99: s.k_p99,
            dihedral_min: s.dihedral_min,
            dihedral_max: s.dihedral_max,
            tets_over_bound: bound.map(|b| quality::tets_over_bound(q, b)),
        }
    }
}

/// One CSV row of `--per-tet`: one tet's quality.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub(crate) struct TetRow<'a> {
    pub mesh: &'a str,
    /// 0-based tet index, in file order.
    pub tet: usize,
    pub region: i32,
    pub k: f64,
    pub volume: f64,
    pub dihedral_min: f64,
    pub dihedral_max: f64,
    pub inverted: bool,
}

/// How a report file holds its rows, by extension: `.json` a JSON array, `.jsonl` or
/// `.ndjson` one JSON object per line, anything else CSV with a header line. In JSON a
/// non-finite number (the K of a flat tet) is null; in CSV it is `inf` or `NaN`.
/// One row of `tetbound improve --report`: the paper's Table 1 (mesh, K before/after,
/// dihedral range before/after) plus what a user needs to judge the run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ImproveRow {
    pub mesh: String,
    /// "certified" or "not_reached".
    pub status: String,
    /// Why the bound was not reached; empty when certified.
    pub reason: String,
    /// The requested bound K.
    pub bound: f64,
    /// free, pin or slide.
    pub boundary: String,
    pub vertices: usize,
    pub tets: usize,
    pub k_before: f64,
    pub k_after: f64,
    pub dihedral_min_before: f64,
    pub dihedral_max_before: f64,
    pub dihedral_min_after: f64,
    pub dihedral_max_after: f64,
    pub inverted_before: usize,
    pub inverted_after: usize,
    /// QPs solved.
    pub iterations: usize,
    pub seconds: f64,
    /// Dist from the output map to the input (volume-normalised, paper Section 3).
    pub dist_to_input: f64,
    /// Largest boundary-vertex displacement over the bounding-box diagonal.
    pub boundary_displacement: f64,
    /// Relative change of the total volume.
    pub volume_change: f64,
    /// Tets with all four vertices pinned, and their worst K (the pinned floor).
    pub frozen_tets: usize,
    pub frozen_k: f64,
    /// Sliding boundary: the deviation bound over the bounding-box diagonal (empty otherwise).
    pub deviation_bound: Option<f64>,
    /// Output boundary vertices' distance to the input surface over the bounding-box
    /// diagonal: largest and mean.
    pub max_deviation: f64,
    pub mean_deviation: f64,
    /// Sampled symmetric Hausdorff distance between input and output boundaries over the
    /// bounding-box diagonal, and the sample spacing that bounds its error.
    pub hausdorff: f64,
    pub hausdorff_resolution: f64,
    /// Theorem 3: no tet inverted and the output boundary embedded.
    pub bijective: bool,
    /// Pairs of output boundary triangles that intersect.
    pub crossings: usize,
    /// Tets with all four vertices on the boundary, and their worst input K.
    pub boundary_tets: usize,
    pub boundary_tets_k: f64,
    /// The input's bounding-box diagonal, against which the relative lengths are taken.
    pub bbox_diagonal: f64,
    /// The boundary triangles' worst K (2D, 1 = equilateral) and smallest angle in
    /// degrees, of the input and of the output.
    pub surface_k_before: f64,
    pub surface_k_after: f64,
    pub surface_angle_min_before: f64,
    pub surface_angle_min_after: f64,
    /// fast or qp.
    pub method: String,
    /// Whether the output has the input's tets, in order.
    pub keeps_connectivity: bool,
    /// Flips the output keeps: 3-2 (`--flip-valence3`, `--fewest-flips`) and the 2-3 flips
    /// of `--split-boundary-tets`.
    pub flips_kept: usize,
    /// Vertices added (`--split-boundary-tets`, `--refine-surface`).
    pub vertices_added: usize,
    /// Boundary edges split (`--refine-surface`): 0 when the output's surface triangulation
    /// is the input's.
    pub surface_splits: usize,
    /// What `bound` bounds: "k" (aspect-ratio distortion) or "isometric" (every singular
    /// value in [1/bound, bound], `--isometric`).
    pub measure: String,
    /// The output's singular values against regular tets of the input volumes.
    pub sigma_min_after: f64,
    pub sigma_max_after: f64,
    /// The file the mesh was written to: the output when certified, the `--best` file
    /// when not and one was asked for, else empty.
    pub written: String,
    /// tetbound's version.
    pub version: String,
}

impl ImproveRow {
    /// The row of an improvement run on the mesh named `name`, made with `options`, whose
    /// mesh went to `written` (None: no mesh written).
    pub fn new(
        name: &str,
        run: &crate::improve::Improvement,
        options: &crate::improve::ImproveOptions,
        written: Option<&Path>,
    ) -> ImproveRow {
        let reason = run.reason();
        let lower = |x: &dyn std::fmt::Debug| format!("{:?}", x).to_lowercase();
        ImproveRow {
            mesh: name.to_string(),
            status: run.outcome.ending.status().into(),
            reason,
            bound: options.k(),
            boundary: lower(&options.boundary),
            vertices: run.mesh.vertices.len(),
            tets: run.mesh.tets.len(),
            k_before: run.before.k_max,
            k_after: run.after.k_max,
            dihedral_min_before: run.before.dihedral_min,
            dihedral_max_before: run.before.dihedral_max,
            dihedral_min_after: run.after.dihedral_min,
            dihedral_max_after: run.after.dihedral_max,
            inverted_before: run.before.inverted,
            inverted_after: run.after.inverted,
            iterations: run.outcome.history.len(),
            seconds: run.seconds,
            dist_to_input: run.outcome.dist_to_source,
            boundary_displacement: run.boundary_displacement,
            volume_change: run.volume_change,
            frozen_tets: run.floor.tets.len(),
            frozen_k: run.floor.k,
            deviation_bound: run.slide.map(|(delta, _)| delta / run.diagonal),
            max_deviation: run.fidelity.max_deviation,
            mean_deviation: run.fidelity.mean_deviation,
            hausdorff: run.fidelity.hausdorff,
            hausdorff_resolution: run.fidelity.resolution,
            bijective: run.bijectivity.bijective,
            crossings: run.bijectivity.crossings.len(),
            boundary_tets: run.boundary_tets.tets.len(),
            boundary_tets_k: run.boundary_tets.k,
            bbox_diagonal: run.diagonal,
            surface_k_before: run.surface_before.k_max,
            surface_k_after: run.surface_after.k_max,
            surface_angle_min_before: run.surface_before.angle_min,
            surface_angle_min_after: run.surface_after.angle_min,
            method: lower(&options.method()),
            keeps_connectivity: run.keeps_connectivity(),
            flips_kept: run.flips_kept(),
            vertices_added: run.vertices_added(),
            surface_splits: run.surface_splits(),
            measure: match options.projection.measure {
                crate::linalg::bounded::Measure::Distortion => "k".into(),
                crate::linalg::bounded::Measure::Isometric => "isometric".into(),
            },
            sigma_min_after: run.sigma.sigma_min,
            sigma_max_after: run.sigma.sigma_max,
            written: written.map_or(String::new(), |p| p.display().to_string()),
            version: env!("CARGO_PKG_VERSION").into(),
        }
    }
}

/// One row of `tetbound project --report`: the paper's Table-2 columns (K before and
/// after, Dist to the source, iterations, time) plus the constraints and the checks.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ProjectRow {
    /// The mapped mesh, as given (the rest mesh is `rest`).
    pub mesh: String,
    pub rest: String,
    /// certified, not_reached or self_intersecting.
    pub status: String,
    pub reason: String,
    pub bound: f64,
    pub method: String,
    pub vertices: usize,
    pub tets: usize,
    /// Vertices held at given positions (--pin-boundary, --pin).
    pub pinned: usize,
    /// Tets with all four vertices held.
    pub frozen_tets: usize,
    /// Largest K of the source map (inf when a tet is flat or inverted).
    pub k_before: f64,
    pub inverted_before: usize,
    pub k_after: f64,
    pub inverted_after: usize,
    /// The output map's singular-value range over all tets.
    pub sigma_min_after: f64,
    pub sigma_max_after: f64,
    /// Dist (volume-normalised, paper Section 3) from the output map to the source.
    pub dist_to_source: f64,
    /// Not certified: the lowest bound at which a map was certified (--best gets it).
    pub lowest_k: Option<f64>,
    /// Runs of the projection (1 unless the continuation on K ran).
    pub runs: usize,
    pub iterations: usize,
    pub seconds: f64,
    /// The output's boundary is embedded (Theorem 3).
    pub bijective: bool,
    pub written: String,
    pub version: String,
}

impl ProjectRow {
    /// The row of a projection of `rest` -> `mapped` (their names) made with `options`,
    /// whose map went to `written` (None: nothing written).
    pub fn new(
        rest: &str,
        mapped: &str,
        p: &crate::project::Projection,
        options: &crate::project::ProjectOptions,
        written: Option<&Path>,
    ) -> ProjectRow {
        ProjectRow {
            mesh: mapped.to_string(),
            rest: rest.to_string(),
            status: p.outcome.ending.status().into(),
            reason: p.outcome.ending.reason(),
            bound: options.k(),
            method: format!("{:?}", options.method).to_lowercase(),
            vertices: p.mesh.vertices.len(),
            tets: p.mesh.tets.len(),
            pinned: p.pinned,
            frozen_tets: p.frozen_tets,
            k_before: p.before.k_max,
            inverted_before: p.before.inverted,
            k_after: p.after.k_max,
            inverted_after: p.after.inverted,
            sigma_min_after: p.after.sigma_min,
            sigma_max_after: p.after.sigma_max,
            dist_to_source: p.dist_to_source,
            lowest_k: p.lowest_k,
            runs: p.steps.len(),
            iterations: p.iterations,
            seconds: p.seconds,
            bijective: p.bijectivity.bijective,
            written: written.map_or(String::new(), |p| p.display().to_string()),
            version: env!("CARGO_PKG_VERSION").into(),
        }
    }
}

impl ProjectRow {
    /// The row of a planar projection (triangle meshes; `tets` counts triangles).
    pub fn planar(
        rest: &str,
        mapped: &str,
        p: &crate::planar::PlanarProjection,
        options: &crate::project::ProjectOptions,
        written: Option<&Path>,
    ) -> ProjectRow {
        ProjectRow {
            mesh: mapped.to_string(),
            rest: rest.to_string(),
            status: p.ending.status().into(),
            reason: p.ending.reason(),
            bound: options.k(),
            method: "fast".into(),
            vertices: p.mesh.vertices.len(),
            tets: p.mesh.triangles.len(),
            pinned: p.pinned,
            frozen_tets: p.frozen_triangles,
            k_before: p.before.k_max,
            inverted_before: p.before.inverted,
            k_after: p.after.k_max,
            inverted_after: p.after.inverted,
            sigma_min_after: p.after.sigma_min,
            sigma_max_after: p.after.sigma_max,
            dist_to_source: p.dist_to_source,
            lowest_k: p.lowest_k,
            runs: p.runs,
            iterations: p.iterations,
            seconds: p.seconds,
            bijective: p.bijective,
            written: written.map_or(String::new(), |p| p.display().to_string()),
            version: env!("CARGO_PKG_VERSION").into(),
        }
    }
}

/// One row of `tetbound improve --log`: what one iteration of Algorithm 1 measured,
/// with the time split per phase and the QP's size.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct IterationRow<'a> {
    pub mesh: &'a str,
    pub iteration: usize,
    /// Dist(Psi^n, Psi^{n-1}).
    pub dist: f64,
    pub max_k: f64,
    pub tets_over_bound: usize,
    pub inverted: usize,
    pub ssvd_seconds: f64,
    pub assembly_seconds: f64,
    pub solve_seconds: f64,
    pub seconds: f64,
    pub qp_status: String,
    pub qp_iterations: u32,
    pub qp_unknowns: usize,
    pub qp_rows: usize,
    /// Sliding boundary: the farthest a sliding vertex lies outside its set.
    pub slide_excess: f64,
}

impl<'a> IterationRow<'a> {
    /// The row of iteration `it` on mesh `mesh`.
    pub fn new(mesh: &'a str, it: &crate::projection::Iteration) -> IterationRow<'a> {
        IterationRow {
            mesh,
            iteration: it.n,
            dist: it.dist,
            max_k: it.certificate.max_k,
            tets_over_bound: it.certificate.over_bound,
            inverted: it.certificate.inverted,
            ssvd_seconds: it.ssvd_seconds,
            assembly_seconds: it.assembly_seconds,
            solve_seconds: it.solve_seconds,
            seconds: it.seconds,
            qp_status: format!("{:?}", it.qp_status),
            qp_iterations: it.qp_iterations,
            qp_unknowns: it.qp_unknowns,
            qp_rows: it.qp_rows,
            slide_excess: it.slide_excess,
        }
    }
}

/// One CSV row of `tetbound compare`: what changed from an input mesh to an output.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CompareRow {
    pub input: String,
    pub output: String,
    pub vertices: usize,
    pub vertices_after: usize,
    pub tets: usize,
    pub tets_after: usize,
    pub keeps_connectivity: bool,
    pub vertices_moved: usize,
    pub vertices_added: usize,
    pub vertices_removed: usize,
    pub tets_added: usize,
    pub tets_removed: usize,
    /// Largest move of an input boundary vertex, over the input's bounding-box diagonal.
    pub boundary_displacement: f64,
    pub volume_change: f64,
    /// The output boundary vertices' distance to the input surface (largest, mean) and the
    /// sampled Hausdorff distance between the two boundaries, within its resolution.
    pub max_deviation: f64,
    pub mean_deviation: f64,
    pub hausdorff: f64,
    pub hausdorff_resolution: f64,
    pub inverted_after: usize,
    pub self_intersections: usize,
    /// No inverted tet and a boundary that does not intersect itself (Theorem 3).
    pub bijective: bool,
}

impl CompareRow {
    pub fn new(input: &str, output: &str, c: &Comparison) -> CompareRow {
        CompareRow {
            input: input.to_string(),
            output: output.to_string(),
            vertices: c.vertices,
            vertices_after: c.vertices_after,
            tets: c.tets,
            tets_after: c.tets_after,
            keeps_connectivity: c.keeps_connectivity,
            vertices_moved: c.vertices_moved,
            vertices_added: c.vertices_added,
            vertices_removed: c.vertices_removed,
            tets_added: c.tets_added,
            tets_removed: c.tets_removed,
            boundary_displacement: c.boundary_displacement,
            volume_change: c.volume_change,
            max_deviation: c.fidelity.max_deviation,
            mean_deviation: c.fidelity.mean_deviation,
            hausdorff: c.fidelity.hausdorff,
            hausdorff_resolution: c.fidelity.resolution,
            inverted_after: c.inverted_after,
            self_intersections: c.self_intersections,
            bijective: c.inverted_after == 0 && c.self_intersections == 0,
        }
    }
}
