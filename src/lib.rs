//! tetbound: improve tetrahedral meshes to a guaranteed aspect-ratio distortion bound.
//!
//! The method is Aigerman & Lipman, "Injective and Bounded Distortion Mappings in 3D"
//! (SIGGRAPH 2013). This crate reads TetGen, Medit (CGAL Mesh_3), VTK and Gmsh meshes,
//! measures them (`quality`), and reports the paper's Table-1 columns (`report`).
//!
//! Where to start: `improve::improve` is the call behind `tetbound improve`: from a mesh
//! (`io::read`) to a certified map and the numbers of its Table-1 row. The engine on its
//! own is `projection::project` (Algorithm 1, or the fast method of `projection::fast`),
//! for any map with reference frames (`projection::reference`: regular tets for mesh
//! improvement, a rest mesh for the paper's deformation setting). `linalg` holds the
//! signed SVD, Theorem 1 and the sparse Cholesky factor.
//!
//! Comparisons written `!(k <= bound)` are deliberate: a NaN (from a degenerate tet)
//! must count as failing the test, which `k > bound` would not do.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod fidelity;
pub mod flip;
pub mod improve;
pub mod io;
pub mod linalg;
pub mod mesh;
pub mod boundary;
pub mod bijectivity;
pub mod predicates;
pub mod projection;
pub mod quality;
pub mod report;
pub mod slide;
pub mod split;
pub mod surface;
pub mod unflip;

pub use error::{Error, Result};
pub use mesh::Mesh;
