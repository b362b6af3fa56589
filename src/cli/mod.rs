//! Command-line arguments (clap). Everything here is parsing and help text; the work is
//! done by library calls in `main.rs`.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

use tetbound::boundary::slide::SlideSettings;
use tetbound::improve::ImproveOptions;
use tetbound::linalg::bounded::Measure;
use tetbound::projection::Settings;
use tetbound::remesh::split::SplitBoundaryTets;

const EXIT_CODES: &str = "\
Exit codes:
  0  success
  2  bad input or usage (malformed file, unknown format, bad flag)
  3  improve: the requested bound was not reached, or the output's boundary intersects
     itself (see --allow-self-intersection); no output is written";

const QUALITY_HELP: &str = "\
Examples:
  tetbound quality mesh.1.node                 # TetGen output (mesh.1 and mesh.1.ele work too)
  tetbound quality out.mesh --bound 5 --table  # CGAL Mesh_3 output, as an aligned table
  tetbound quality a.msh b.vtk --out quality.csv --per-tet tets.csv
  tetbound quality out.mesh --plot hist.png --render out.svg   # pictures (one mesh)

Exit codes:
  0  success
  2  bad input or usage (malformed file, unknown format, bad flag)";

const IMPROVE_HELP: &str = "\
Examples:
  tetbound improve out.mesh -o out-k5.vtk                 # K <= 5, the boundary may move
  tetbound improve mesh.1.node -o better.1 --to tetgen --boundary slide --max-deviation 0.005
  tetbound improve mesh.1 -o better.vtk --pin-boundary -K 10 --report table1.csv
  tetbound improve mesh.1 -o better.vtk --flip-valence3   # TetGen meshes that stall near K 5
  tetbound improve mesh.1 -o better.vtk --fewest-flips    # the same, then undo every flip it can (slower)
  tetbound improve out.mesh -o out-k5.mesh --plot k.png --render red-tets.png  # before/after
  tetbound improve plane.obj -o plane-k2.obj -K 2 --pin-boundary   # a planar triangle mesh

Exit codes:
  0  certified: every tet K <= the bound, none inverted, boundary not self-intersecting
  2  bad input or usage (malformed file, unknown format, bad flag); nothing is read or
     written when an output path is unusable
  3  the requested bound was not reached, or the output's boundary intersects itself
     (see --allow-self-intersection); no output is written (--best writes the best iterate)";

const PROJECT_HELP: &str = "\
Examples:
  tetbound project rest.mesh deformed.mesh -o valid.mesh          # K <= 5, every vertex free
  tetbound project rest.1 moved.1 -o untangled.vtk --pin-boundary # keep the moved boundary
  tetbound project rest.mesh twisted.mesh -o out.mesh --pin ends.csv -K 10 --report p.csv
  tetbound project patch.obj flat.obj -o flat-k5.obj     # 2D: a surface patch and its planar map
  tetbound project rest.mesh moved.mesh -o out.vtk --isometric 3   # every sigma in [1/3, 3]

REST and MAPPED must list the same vertices and the same tets in the same order (MAPPED is
REST with its vertices moved: a deformation, a morph onto a new surface, a moving-mesh
step). Tets of MAPPED may be flat or inverted; those of REST may not. Triangle meshes
(.obj, .off, a Medit file with triangles and no tets) are maps into the plane (Section
5.4): REST may be a 3D surface patch, MAPPED has z = 0. pipelines/tools/maps.py writes
example pairs (the paper's Table 2, twists, tangles, flattenings).

Exit codes:
  0  certified: every tet K <= the bound relative to its rest tet, none inverted, the pins
     kept bit for bit, the boundary not self-intersecting
  2  bad input or usage (malformed file, meshes that are not one map, bad pin file)
  3  the bound was not reached with these constraints (the error says the lowest bound
     that was, and --best writes that map); no output is written";

const CONVERT_HELP: &str = "\
Examples:
  tetbound convert mesh.1.node mesh.vtk         # TetGen to VTK (tets only, with K per tet)
  tetbound convert out.mesh out.msh             # CGAL Mesh_3 (Medit) to Gmsh 4.1
  tetbound convert out.mesh out.vtu             # to VTK XML, what ParaView opens first
  tetbound convert in.vtk copy.1 --to tetgen    # writes copy.1.node, copy.1.ele, copy.1.face

Exit codes:
  0  success
  2  bad input or usage (malformed file, unknown format, bad flag)";

const COMPARE_HELP: &str = "\
Examples:
  tetbound compare out.mesh out-k5.vtk            # what tetbound improve changed
  tetbound compare mesh.1 mesh.2 --table          # TetGen -r... output against its input
  tetbound compare in.msh opt.msh --out change.csv

Vertices are matched by their position in the files (vertex i of OUTPUT is vertex i of
INPUT), as tetbound, TetGen -r (input points first) and gmsh (node tags kept) leave them.

Exit codes:
  0  success
  2  bad input or usage (malformed file, unknown format, bad flag)";

/// Improve tetrahedral meshes to a guaranteed aspect-ratio distortion bound.
///
/// tetbound reads meshes made by TetGen, CGAL Mesh_3 (Medit .mesh), Gmsh or VTK, and
/// measures every tet's aspect-ratio distortion K: the condition number
/// sigma_max/sigma_min of the affine map from a regular tet onto it (1 for a regular
/// tet). K <= 5 implies every dihedral angle lies in [16.1, 148.4] degrees.
#[derive(Parser, Debug)]
#[command(name = "tetbound", version, after_help = EXIT_CODES)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Number of threads for all parallel work (default: all cores). Results do not
    /// depend on it.
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Print one CSV row of quality measures per mesh (the "before" half of the
    /// paper's Table 1).
    ///
    /// Columns: mesh, generator, vertices, tets, boundary_faces, inverted, degenerate,
    /// k_max, k_mean, k_p99, dihedral_min, dihedral_max, tets_over_bound (empty
    /// without --bound). Angles in degrees.
    #[command(after_help = QUALITY_HELP)]
    Quality(QualityArgs),
    /// Move the vertices of a mesh until every tet has K <= the bound and none is
    /// inverted (Aigerman & Lipman 2013, Section 5.3); connectivity, regions and
    /// markers are kept (unless --split-boundary-tets).
    ///
    /// Progress lines go to stderr: iteration, Dist to the previous map, max K, tets over
    /// the bound, inverted tets, seconds (every QP of qp; the first five iterations of
    /// fast, then every 25th and at least one every 2 s). The output is written
    /// only when the result is certified (every tet K <= bound, none inverted, checked
    /// on the final vertex positions); otherwise tetbound says what it reached and
    /// exits with code 3 (see --best).
    #[command(after_help = IMPROVE_HELP)]
    Improve(ImproveArgs),
    /// Project a map onto the injective maps of bounded distortion (Aigerman & Lipman
    /// 2013, Sections 4 and 5.1): move MAPPED's vertices as little as possible (in Dist)
    /// until every tet's distortion K relative to its tet in REST is at most the bound and
    /// none is inverted, holding pinned vertices exactly.
    ///
    /// When the bound is not reached from MAPPED (a tangled source under hard constraints
    /// can stall), a continuation on K looks for the lowest bound that is: from the run's
    /// best flip-free map (certified at its own max K) or, without one, from the first
    /// bound reached as K doubles, it tightens by bisection. The error names that bound and
    /// --best writes its map. The output is written only when certified at the bound asked
    /// for.
    #[command(after_help = PROJECT_HELP)]
    Project(ProjectArgs),
    /// Print one CSV row saying what changed from INPUT to OUTPUT (an improved version
    /// made by tetbound or any other tool): did it keep the shape and stay usable?
    ///
    /// Columns: input, output, vertices, vertices_after, tets, tets_after,
    /// keeps_connectivity (same vertices and the same set of tets), vertices_moved,
    /// vertices_added, vertices_removed, tets_added, tets_removed, boundary_displacement
    /// (largest move of an input boundary vertex), volume_change (relative),
    /// max_deviation and mean_deviation (OUTPUT's boundary vertices to INPUT's boundary
    /// surface, exact point-triangle distances), hausdorff (sampled, symmetric, between the
    /// two boundaries; the true value is within hausdorff_resolution above it),
    /// inverted_after, self_intersections (pairs of OUTPUT boundary triangles that cross),
    /// bijective. Lengths are fractions of INPUT's bounding-box diagonal.
    #[command(after_help = COMPARE_HELP)]
    Compare(CompareArgs),
    /// Read a mesh in one format and write it in another (VTK output carries per-tet
    /// K, dihedral angles and an inverted flag for ParaView).
    #[command(after_help = CONVERT_HELP)]
    Convert(ConvertArgs),
}

#[derive(Args, Debug)]
pub struct QualityArgs {
    /// Mesh files: .node/.ele (or the TetGen prefix, e.g. mesh.1), .mesh, .vtk, .msh.
    #[arg(required = true, value_name = "MESH")]
    pub meshes: Vec<PathBuf>,
    /// Read every input in this format instead of guessing from the extension
    /// (`--from` is the same flag, as on improve and convert).
    #[arg(long, value_enum, visible_alias = "from")]
    pub format: Option<Format>,
    /// Also count the tets with K above this bound (column tets_over_bound).
    #[arg(long, value_name = "K")]
    pub bound: Option<f64>,
    /// Write the rows here instead of stdout (atomically: all or nothing); a .json name
    /// gets a JSON array, .jsonl one JSON object per line, anything else CSV.
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print a JSON array of rows instead of CSV (same fields; non-finite numbers as null).
    #[arg(long, conflicts_with = "table")]
    pub json: bool,
    /// Also write one CSV row per tet: mesh, tet, region, k, volume, dihedral_min,
    /// dihedral_max, inverted.
    #[arg(long, value_name = "FILE")]
    pub per_tet: Option<PathBuf>,
    /// Print an aligned table for people instead of CSV.
    #[arg(long)]
    pub table: bool,
    /// Draw histograms of K (log scale) and of the dihedral angles into this SVG or PNG
    /// file (one mesh; in SVG each bar carries its count as data-count).
    #[arg(long, value_name = "FILE.svg|png")]
    pub plot: Option<PathBuf>,
    /// Draw the mesh into this SVG or PNG file as the paper's Figure 7 does: the boundary surface
    /// half transparent, the tets over --bound (default 5) or inverted in red (one mesh).
    #[arg(long, value_name = "FILE.svg|png")]
    pub render: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The mesh before: .node/.ele (or the TetGen prefix), .mesh, .vtk, .vtu, .msh.
    pub input: PathBuf,
    /// The mesh after, in any of those formats.
    pub output: PathBuf,
    /// Read both meshes in this format instead of guessing from the extensions.
    #[arg(long, value_enum, visible_alias = "from")]
    pub format: Option<Format>,
    /// Write the row here instead of stdout (atomically); a .json name gets a JSON array,
    /// .jsonl one JSON object per line, anything else CSV.
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print a JSON array instead of CSV (non-finite numbers as null).
    #[arg(long, conflicts_with = "table")]
    pub json: bool,
    /// Print an aligned table for people instead of CSV.
    #[arg(long)]
    pub table: bool,
}

#[derive(Args, Debug)]
pub struct ConvertArgs {
    /// Input mesh.
    pub input: PathBuf,
    /// Output mesh; its format follows the extension. Must differ from the input.
    pub output: PathBuf,
    /// Input format, when the extension does not tell.
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// Output format, when the extension does not tell.
    #[arg(long, value_enum)]
    pub to: Option<Format>,
    /// VTK output (.vtk or .vtu): also write the triangles the input lists (TetGen .face,
    /// Medit Triangles, VTK or Gmsh triangles) after the tets, each carrying the quality of
    /// the worst tet it bounds. Without it a VTK file holds the tets alone, so colouring by
    /// K shows the tets' range; the other formats always keep their triangles.
    #[arg(long)]
    pub faces: bool,
}

#[derive(Args, Debug)]
pub struct ImproveArgs {
    /// Input mesh: .node/.ele (or the TetGen prefix), .mesh, .vtk, .msh.
    pub input: PathBuf,
    /// Output mesh; its format follows the extension (or --to). Written only when certified.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// The bound on every tet's aspect-ratio distortion K (K <= 5 puts every dihedral
    /// angle in [16.1, 148.4] degrees).
    #[arg(short = 'K', long = "bound", value_name = "K", default_value_t = Settings::default().k)]
    pub k: f64,
    /// Bound the isometric distortion instead of K: every singular value of every tet's
    /// map from a regular tet of its input volume in [1/S, S] (Section 4.4), so that
    /// sizes too, not only shapes, stay within a factor. Not with --fewest-flips.
    #[arg(long, value_name = "S", conflicts_with = "k")]
    pub isometric: Option<f64>,
    /// How boundary vertices may move: free (the paper's setting; the surface may move
    /// and the report says how far), pin (boundary vertices stay bit for bit), or slide
    /// (they move along the input surface and end within --max-deviation of it; corners
    /// stay put, vertices on sharp feature lines stay on them, flat faces stay flat).
    #[arg(long, value_enum, default_value_t = Boundary::Free)]
    pub boundary: Boundary,
    /// Short for --boundary pin.
    #[arg(long, conflicts_with = "boundary")]
    pub pin_boundary: bool,
    /// slide: how far a boundary vertex may end from the input surface, as a fraction of
    /// the bounding-box diagonal (0.005 = 0.5%).
    #[arg(long, default_value_t = SlideSettings::default().max_deviation, value_name = "FRACTION")]
    pub max_deviation: f64,
    /// slide: how far the output surface may lie from the input's (the sampled Hausdorff
    /// distance, both ways), as a fraction of the bounding-box diagonal; at least
    /// --max-deviation. Default: twice --max-deviation, at least 0.01. Every vertex can end
    /// within --max-deviation while the triangles between them do not (a vertex that slid
    /// far along a coarse surface leaves a tip or a bulge behind): such a run fails as
    /// "surface moved".
    #[arg(long, value_name = "FRACTION")]
    pub max_surface_distance: Option<f64>,
    /// slide: boundary edges whose faces' normals differ by more than this many degrees
    /// are sharp features (as are edges between faces of different regions or markers);
    /// connected groups of fewer than 10 sharp edges are ignored. The default finds the
    /// edges of CAD parts such as fandisk and few on smooth surfaces meshed by TetGen or
    /// CGAL; 180 turns features off (only region and marker changes remain).
    #[arg(long, default_value_t = SlideSettings::default().feature_angle, value_name = "DEGREES")]
    pub feature_angle: f64,
    /// Before improving, split the longest interior edge of every tet whose four vertices
    /// are all on the boundary (each tet around the edge splits in two; the boundary
    /// surface triangulation is unchanged). Such tets set the floor under --boundary pin and
    /// barely move under slide. A tet all of whose edges are on the surface is 2-3 flipped
    /// instead, with a neighbour whose fourth vertex is interior (counted in flips_kept).
    /// `=over` splits only those whose K is over the bound (fewer vertices added). CHANGES
    /// THE CONNECTIVITY: the output has more vertices and tets than the input.
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "all", require_equals = true, value_name = "WHICH")]
    pub split_boundary_tets: Option<SplitWhich>,
    /// Before improving, apply 3-2 flips to interior edges shared by exactly three tets:
    /// the three tets around such an edge become two, when both new tets are positive
    /// and no worse in K than the old ones. Tets around valence-3 edges are most of what
    /// stays over the bound on TetGen meshes. No vertex moves and the boundary surface is
    /// unchanged. CHANGES THE CONNECTIVITY: the output has fewer tets than the input.
    #[arg(long)]
    pub flip_valence3: bool,
    /// --flip-valence3, then undo as many of the flips as the bound allows: once the
    /// flipped mesh is certified, flips are undone round by round, each staying undone
    /// only when the map is certified again with its three tets back (Algorithm 1 on its
    /// neighbourhood, else the fast method on a wider region; a flip neither can undo is
    /// kept). The output is certified and differs from the input's connectivity only
    /// around the kept flips; when none is kept it has the input's tets in the input's
    /// order. Slower than --flip-valence3 (each round of undos runs the projection
    /// again). Free or pinned boundary.
    #[arg(long, conflicts_with = "split_boundary_tets")]
    pub fewest_flips: bool,
    /// slide: before improving, split one edge of each boundary triangle over the bound
    /// whose three vertices are fixed corners (such a triangle cannot change and refuses
    /// the run), the longest edge off the feature lines, at its midpoint: the new vertex lies
    /// on the input surface and slides. A triangle whose corner between two feature lines
    /// is too narrow for the bound is left alone (no split can widen it). CHANGES THE
    /// SURFACE TRIANGULATION (not the surface): the report's surface_splits column counts
    /// the edges split, vertices_added includes them.
    #[arg(long)]
    pub refine_surface: bool,
    /// With a pinned or sliding boundary, never change the connectivity. By default a run
    /// that does not reach the bound on the input's connectivity is tried once more with
    /// --split-boundary-tets=over --flip-valence3 (the boundary surface triangulation is
    /// kept), and that result is written when it is certified (the report's
    /// keeps_connectivity, flips_kept and vertices_added columns say so). Such a first try
    /// ends at its first failed local finish, or after 300 iterations; the second try ends
    /// at its third failed finish. Either ends at iteration 100 if its tets over the bound
    /// or inverted have not fallen to a third of their count at its first.
    #[arg(long, conflicts_with_all = ["split_boundary_tets", "flip_valence3", "fewest_flips", "refine_surface"])]
    pub keep_connectivity: bool,
    /// Accept an output whose boundary intersects itself. By default such a run fails
    /// (exit code 3, no output, status self_intersecting; --best still gets the map): every
    /// tet is within the bound, but the mesh overlaps itself in space (locally injective,
    /// not injective: Theorem 3). Only a free boundary moves that far.
    #[arg(long)]
    pub allow_self_intersection: bool,
    /// The default now (a self-intersecting output fails); kept so that scripts that
    /// pass it keep working.
    #[arg(long, hide = true, conflicts_with = "allow_self_intersection")]
    pub require_bijective: bool,
    /// Append the Table-1 row of this run to this file: CSV (created with a header), or a
    /// JSON array for a .json name, one JSON object per line for .jsonl. Relative lengths
    /// (displacement, deviations, Hausdorff) are fractions of the bounding-box diagonal.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Write one CSV row per iteration here: Dist, max K, tets over K, inverted, seconds
    /// spent in the SSVD, QP assembly and solver, QP status and size.
    #[arg(long, value_name = "CSV")]
    pub log: Option<PathBuf>,
    /// When the bound is not reached, write the best flip-free iterate here anyway
    /// (it is NOT certified; the exit code stays 3).
    #[arg(long, value_name = "FILE")]
    pub best: Option<PathBuf>,
    /// fast (default): prefactored alternating projection with Anderson acceleration (one
    /// sparse factorisation, then cheap iterations), the last tets over the bound finished
    /// by Algorithm 1 on their neighbourhood; qp: Algorithm 1 throughout, one convex QP per
    /// iteration, the closest result (Dist to the input about 0.85 x fast's) at 6 to 55
    /// times the time on 3K-25K-tet meshes (benchmarks/results/default_method.md). A QP
    /// step that leaves more tets inverted, or a max K over the bound and higher than
    /// before, is halved or quartered where that is better (not with --boundary slide).
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// fast method: finish with one Algorithm-1 QP that pulls the certified result back
    /// towards the input (closer result, at the cost of one full QP).
    #[arg(long)]
    pub finish: bool,
    /// fast method: the local step aims at this fraction of K. Default: 0.99 (free or pinned
    /// boundary), 0.95 (sliding boundary: snapping onto the sliding sets at the end needs the
    /// room). Closer to 1 ends closer to the input (0.99: Dist within 1.22 x Algorithm 1's on
    /// the meshes measured, 0.95: 1.42 x) at a few more iterations; lower helps maps with
    /// many tets far outside the bound.
    #[arg(long, value_name = "FRACTION")]
    pub aim: Option<f64>,
    /// fast method: Anderson acceleration window (0 = plain alternating projection).
    #[arg(long, default_value_t = ImproveOptions::default().fast.window, value_name = "M")]
    pub anderson: usize,
    /// Give up after this many iterations (default: 30 QPs, or 3000 fast iterations).
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Per tet: only x1 <= K x3 (the paper's Section 4.5 choice) or all six x_k <= K x_l.
    #[arg(long, value_enum, default_value_t = Constraints::Single)]
    pub constraints: Constraints,
    /// qp method: tets with K below this fraction of the bound get no constraint row
    /// unless the solution would violate it (then the QP is solved again with it);
    /// 0 gives every tet its row, as in the paper.
    #[arg(long, default_value_t = Settings::default().screen, value_name = "FRACTION")]
    pub screen: f64,
    /// qp method: once certified, stop when Dist(Psi^{n+1}, Psi^n) falls below this (every
    /// certified iterate is a valid result; smaller values polish it with more QPs).
    #[arg(long, default_value_t = Settings::default().dist_tolerance, value_name = "DIST")]
    pub dist_tolerance: f64,
    /// Each QP aims at K (1 - margin) so the certificate holds strictly.
    #[arg(long, default_value_t = Settings::default().margin, value_name = "FRACTION")]
    pub margin: f64,
    /// Input format, when the extension does not tell.
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// Output format, when the extension does not tell.
    #[arg(long, value_enum)]
    pub to: Option<Format>,
    /// VTK output (.vtk or .vtu): also write the triangles the input lists (TetGen .face,
    /// Medit Triangles, VTK or Gmsh triangles) after the tets, each carrying the quality of
    /// the worst tet it bounds. Without it a VTK file holds the tets alone, so colouring by
    /// K shows the tets' range; the other formats always keep their triangles.
    #[arg(long)]
    pub faces: bool,
    /// Draw histograms of K (log scale, the bound in red) and of the dihedral angles,
    /// before and after, into this SVG or PNG file (after = the last map when not
    /// certified).
    #[arg(long, value_name = "FILE.svg|png")]
    pub plot: Option<PathBuf>,
    /// Draw the mesh before and after into this SVG or PNG file as the paper's Figure 7 does: the
    /// boundary surface half transparent, the tets over the bound or inverted in red, seen
    /// along the bounding box's shortest axis (after = the last map when not certified).
    #[arg(long, value_name = "FILE.svg|png")]
    pub render: Option<PathBuf>,
    /// No progress lines on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct ProjectArgs {
    /// The rest mesh: each of its tets is the reference shape of the same tet of MAPPED.
    pub rest: PathBuf,
    /// The mapped mesh: REST's tets with the vertices moved (the source map).
    pub mapped: PathBuf,
    /// Output mesh (MAPPED with the projected positions); format from the extension or
    /// --to. Written only when certified. A .vtk output carries each tet's K relative to
    /// its rest tet.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// The bound on every tet's distortion K = sigma_max / sigma_min of the affine map
    /// from its rest tet.
    #[arg(short = 'K', long = "bound", value_name = "K", default_value_t = Settings::default().k)]
    pub k: f64,
    /// Bound the isometric distortion instead of K: every singular value of every tet's
    /// map from its rest tet in [1/S, S] (Section 4.4; S = 3 implies K <= 9). Lengths,
    /// areas and volumes then change by bounded factors, not only angles. Both methods
    /// (Algorithm 1 holds each tet's frame diagonal in the cube [1/S, S]^3).
    #[arg(long, value_name = "S", conflicts_with = "k")]
    pub isometric: Option<f64>,
    /// Keep every boundary vertex of MAPPED where MAPPED has it, bit for bit.
    #[arg(long)]
    pub pin_boundary: bool,
    /// Hard positional constraints: a CSV file with one line `vertex,x,y,z` per pinned
    /// vertex (vertex counted from 1 in MAPPED's file order; header optional; for a planar
    /// map `vertex,x,y`). Each such
    /// vertex ends exactly at its target. Combines with --pin-boundary (the file wins
    /// where both hold a vertex).
    #[arg(long, value_name = "CSV")]
    pub pin: Option<PathBuf>,
    /// fast (default): prefactored alternating projection with Anderson acceleration, the
    /// last tets finished by Algorithm 1 on their neighbourhood; qp: Algorithm 1
    /// throughout (the closest map, one convex QP per iteration; a step that leaves more
    /// tets inverted, or a max K over the bound and higher than before, is halved or
    /// quartered where that is better).
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// Do not look for the lowest reachable bound when the bound is not reached.
    #[arg(long)]
    pub no_continuation: bool,
    /// fast method: the local step aims at this fraction of K (default 0.95).
    #[arg(long, value_name = "FRACTION")]
    pub aim: Option<f64>,
    /// Give up a run after this many iterations (default: 30 QPs, or 3000 fast iterations).
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Append this run's row to this file (CSV, .json or .jsonl), as improve --report does.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// When the bound is not reached, write the best map anyway (the one certified at the
    /// lowest bound found, else the best flip-free iterate; NOT certified at K; exit code
    /// stays 3).
    #[arg(long, value_name = "FILE")]
    pub best: Option<PathBuf>,
    /// Accept an output whose boundary intersects itself (by default a failure).
    #[arg(long)]
    pub allow_self_intersection: bool,
    /// Input format of both meshes, when the extensions do not tell.
    #[arg(long, value_enum)]
    pub from: Option<Format>,
    /// Output format, when the extension does not tell.
    #[arg(long, value_enum)]
    pub to: Option<Format>,
    /// VTK output: also write the triangles MAPPED lists.
    #[arg(long)]
    pub faces: bool,
    /// No progress lines on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

impl ProjectArgs {
    /// The library's options, without the pins (read from --pin once MAPPED is read).
    pub fn options(&self) -> tetbound::project::ProjectOptions {
        let defaults = tetbound::project::ProjectOptions::default();
        let mut o = tetbound::project::ProjectOptions {
            projection: Settings {
                k: self.isometric.unwrap_or(self.k),
                measure: if self.isometric.is_some() { Measure::Isometric } else { Measure::Distortion },
                ..defaults.projection.clone()
            },
            method: self.method.map_or(defaults.method, |m| match m {
                Method::Qp => tetbound::improve::Method::Qp,
                Method::Fast => tetbound::improve::Method::Fast,
            }),
            fast: tetbound::projection::fast::FastSettings { aim: self.aim, ..defaults.fast.clone() },
            pin_boundary: self.pin_boundary,
            continuation: !self.no_continuation,
            require_bijective: !self.allow_self_intersection,
            ..defaults
        };
        if let Some(n) = self.max_iterations {
            o.set_max_iterations(n);
        }
        o
    }
}

mod options;
mod values;

pub use values::*;
