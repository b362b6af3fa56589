//! The flags' value types (clap `ValueEnum`s) and their library counterparts.

use clap::ValueEnum;

/// Which all-boundary tets `--split-boundary-tets` splits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SplitWhich {
    /// Every tet with all four vertices on the boundary.
    All,
    /// Only those whose K is over the bound (or inverted).
    Over,
}

/// A mesh file format (tetbound::io::Format).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// TetGen .node/.ele (+ .face).
    Tetgen,
    /// Medit .mesh (ASCII), as written by CGAL Mesh_3.
    Medit,
    /// Legacy VTK unstructured grid (ASCII).
    Vtk,
    /// Gmsh .msh, 4.1 ASCII (2.2 ASCII is read too).
    Gmsh,
    /// VTK XML unstructured grid .vtu (ASCII), what current ParaView opens first; written, not read.
    Vtu,
}

impl From<Format> for tetbound::io::Format {
    fn from(f: Format) -> Self {
        match f {
            Format::Tetgen => tetbound::io::Format::Tetgen,
            Format::Medit => tetbound::io::Format::Medit,
            Format::Vtk => tetbound::io::Format::Vtk,
            Format::Gmsh => tetbound::io::Format::Gmsh,
            Format::Vtu => tetbound::io::Format::Vtu,
        }
    }
}

/// How boundary vertices may move (tetbound::boundary::BoundaryMode).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Boundary {
    /// Every vertex moves (the paper's setting).
    Free,
    /// Boundary vertices keep their input coordinates bit for bit.
    Pin,
    /// Boundary vertices move along the input surface, within --max-deviation of it.
    Slide,
}

/// Which projection runs (tetbound::improve::Method).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Algorithm 1: one convex QP per iteration (closest result, quadratic convergence).
    Qp,
    /// Prefactored alternating projection with Anderson acceleration (fast on large meshes).
    Fast,
}

/// Which inequalities each tet contributes to a QP (tetbound::projection::qp::Constraints).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Constraints {
    /// x1 <= K x3 only (the paper's Section 4.5).
    Single,
    /// All six x_k <= K x_l.
    All,
}

/// Input and output formats as the library takes them.
pub fn format(f: Option<Format>) -> Option<tetbound::io::Format> {
    f.map(Into::into)
}
