//! Connectivity changes, each opt-in: 3-2 flips of valence-3 interior edges, splits of
//! tets whose four vertices are on the boundary, splits of boundary edges of triangles
//! that a sliding boundary cannot change, and `--fewest-flips`' undo of flips.
//! They decide nothing; `improve` chooses when they run.

pub mod flip;
pub mod split;
pub mod surface_split;
pub mod unflip;
