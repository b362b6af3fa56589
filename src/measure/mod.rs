//! Measures that never change a mesh: per-tet quality (K, dihedral angles, orientation),
//! the quality of the boundary triangles (K in 2D, angles), the fidelity of an output
//! boundary to the input surface (deviation, Hausdorff), Theorem 3's bijectivity (no
//! inverted tet, boundary embedded), and the comparison of a mesh with an improved version.

pub mod bijectivity;
pub mod compare;
pub mod fidelity;
pub mod map;
pub mod quality;
pub mod triangles;
