//! Geometry that knows no meshes: exact predicates (orientation, segment-triangle and
//! triangle-triangle tests) on points, and disjoint sets (union-find).

pub mod predicates;
pub mod union_find;
