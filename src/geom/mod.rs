//! Geometry that knows no meshes: exact predicates (orientation, segment-triangle and
//! triangle-triangle tests) on points.

pub mod predicates;
