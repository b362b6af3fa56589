//! Measures that never change a mesh: per-tet quality (K, dihedral angles, orientation),
//! the quality of the boundary triangles (K in 2D, angles), the fidelity of an output
//! boundary to the input surface (deviation, Hausdorff), and Theorem 3's bijectivity (no
//! inverted tet, boundary embedded).

pub mod bijectivity;
pub mod fidelity;
pub mod map;
pub mod quality;
pub mod triangles;
