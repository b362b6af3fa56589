//! tetbound: improve tetrahedral meshes to a guaranteed aspect-ratio distortion bound.
//!
//! The method is Aigerman & Lipman, "Injective and Bounded Distortion Mappings in 3D"
//! (SIGGRAPH 2013). This crate reads TetGen, Medit (CGAL Mesh_3), VTK and Gmsh meshes,
//! measures them, and moves their vertices until every tet's distortion K is within a
//! bound, certified by an independent check.
//!
//! ```
//! use tetbound::{improve, read, BoundaryMode, Ending, ImproveOptions};
//!
//! let mesh = read("tests/data/cgal/hand-odt.mesh".as_ref(), None)?.mesh;
//! let options = ImproveOptions { boundary: BoundaryMode::Slide, ..Default::default() };
//! let run = improve(&mesh, &options, &mut ())?;
//! assert_eq!(run.outcome.ending, Ending::Certified);
//! assert!(run.after.k_max <= 5.0 && run.fidelity.max_deviation <= 0.005);
//! tetbound::io::write_with_quality(&std::env::temp_dir().join("hand-k5.vtk"), &run.mesh, None, false)?;
//! # Ok::<(), tetbound::Error>(())
//! ```
//!
//! The layers, each a folder: `geom` (exact predicates), `mesh` (vertices, tets, labels,
//! topology), `io` (one format per file, atomic writes, file:line errors), `measure`
//! (quality, fidelity, bijectivity), `linalg` (signed SVD, Theorem 1, Cholesky),
//! `projection` (Algorithm 1, the fast method, the certificate), `boundary` (free, pinned,
//! sliding on the input surface), `remesh` (flips, splits, their undo) and `improve` (the
//! pipeline, its options and its typed outcome). `report` renders the paper's Table-1 rows.
//!
//! Comparisons written `!(k <= bound)` are deliberate: a NaN (from a degenerate tet)
//! must count as failing the test, which `k > bound` would not do.

pub mod boundary;
pub mod error;
pub mod geom;
pub mod improve;
pub mod io;
pub mod linalg;
pub mod measure;
pub mod mesh;
pub mod planar;
pub mod plot;
pub mod project;
pub mod projection;
pub mod remesh;
pub mod render;
pub mod report;

pub use boundary::BoundaryMode;
pub use error::{Error, Result};
pub use improve::{improve, Event, ImproveOptions, Improvement, Method, Observer};
pub use io::{read, write, Format};
pub use measure::compare::{compare, Comparison};
pub use measure::quality::{mesh_quality, summarize, Summary, TetQuality};
pub use mesh::Mesh;
pub use projection::{Ending, Frozen, Outcome, StopReason};
