//! Legacy VTK files (`.vtk`), ASCII, `DATASET UNSTRUCTURED_GRID`.
//!
//! Read: `POINTS` (any numeric type name), `CELLS` in the classic layout (`CELLS n size`
//! then one `npts i0 i1 ...` row per cell) and in the VTK 5.1 layout (`CELLS nOffsets
//! nConn` then `OFFSETS` and `CONNECTIVITY` arrays), `CELL_TYPES`, and the attribute
//! sections `CELL_DATA` / `POINT_DATA`. Cells of type 10 (tetrahedron) become tets and
//! cells of type 5 (triangle) listed faces. Any other volume cell (hexahedron, wedge,
//! pyramid, voxel, quadratic or higher-order cells...) is an error that counts each type
//! found, since reading the tets alone would drop part of the mesh; 0-D, 1-D and other
//! 2-D cells (vertices, lines, quads, polygons...) are skipped with their data and a
//! warning that counts them; a cell type VTK does not define is an error. A cell of a
//! fixed-size type listing another number of points, and a tet or triangle listing a
//! point twice, are errors naming the line of the cell. Among the attribute arrays (`SCALARS` or arrays of a `FIELD`), an integer cell
//! array named `label` gives tet regions and triangle markers, an integer point array
//! named `vertex_ref` gives vertex references; all other arrays are skipped (`VECTORS`,
//! `NORMALS`, `TENSORS`, `TEXTURE_COORDINATES`, `COLOR_SCALARS`, `LOOKUP_TABLE`,
//! `GLOBAL_IDS`, `PEDIGREE_IDS` included). `METADATA` blocks (VTK 9 writes them after
//! arrays) are ignored. Keywords are case-insensitive, array names are not. Point indices
//! are 0-based. The title line (line 2) becomes `Mesh::generator` when not blank.
//! Binary files are refused with a clear error.
//!
//! Truncation and surplus: a declared count the data does not fill is an error naming
//! the line, and so is a value beyond a section's count (it stands where the next
//! section keyword belongs). VTK's writers end every file with a newline and the last
//! line of a legacy file always carries data, so a file without a final newline is an
//! error ("looks truncated"): a cut number (cell type 10 cut to 1) still parses. Legacy
//! VTK has no end marker: a file cut exactly between two sections reads as a shorter valid
//! file, except that a `CELL_DATA` / `POINT_DATA` header followed by no array is warned
//! about (writers never write one empty).
//!
//! Written files are version 3.0 (readable by every VTK and ParaView): points in
//! shortest round-trip decimal, the tets (then the listed triangles, when asked for), and
//! cell arrays `label` (region or marker, as SCALARS) and, with quality, a FIELD of `K`,
//! `dihedral_min`, `dihedral_max`, `inverted` (a triangle carries the values of the worst
//! tet it bounds; a FIELD because VTK's reader keeps only the first SCALARS array of a
//! section), plus the point array `vertex_ref`. The ASCII VTK
//! reader cannot parse `inf` or `nan`, so a non-finite value (the K of a degenerate
//! tet) is written as ±1.7976931348623157e308 (DBL_MAX; NaN as +DBL_MAX).
//!
//! Files: `read` (the legacy reader), `write` (the legacy writer); `crate::io::vtu` writes
//! the XML format with the same cell data.

mod read;
mod write;

pub use read::read;
pub use write::write;
pub(super) use write::{check_cell_data, worst_bounded_tet, Real};

/// VTK cell type of a triangle.
pub(super) const VTK_TRIANGLE: i64 = 5;
/// VTK cell type of a (linear) tetrahedron.
pub(super) const VTK_TETRA: i64 = 10;

#[cfg(test)]
mod tests;
