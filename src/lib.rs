//! tetbound: improve tetrahedral meshes to a guaranteed aspect-ratio distortion bound.
//!
//! The method is Aigerman & Lipman, "Injective and Bounded Distortion Mappings in 3D"
//! (SIGGRAPH 2013). This crate reads TetGen, Medit (CGAL Mesh_3), VTK and Gmsh meshes,
//! measures them (`quality`), and reports the paper's Table-1 columns (`report`).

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

pub use error::{Error, Result};
pub use mesh::Mesh;
