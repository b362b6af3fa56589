//! Reference frames: for each tet t_j, the reference tet whose map onto the current
//! tet has differential B_j = P_j R_j^-1 (paper Section 5.3), and its weight |t_j| in Dist.
//!
//! Two settings share the engine:
//! - mesh improvement (Section 5.3): R_j is a regular tet of the same volume as the
//!   input tet, so B_j = I up to rotation exactly when t_j is regular and K(B_j) is the
//!   tet's aspect-ratio distortion. A degenerate or inverted input tet has no volume of
//!   its own: it gets the mean volume of its face neighbours with positive volume (or the
//!   mesh mean when none has), so that it still weighs in Dist like its surroundings.
//! - projection of a given map (Sections 5.1 and 5.5, Table 2): R_j is the rest mesh's
//!   own tet, and the current vertex positions are the source map Phi.

use nalgebra::Matrix3;
use rayon::prelude::*;

use crate::measure::quality::{edge_matrix, regular_edges, signed_volume};
use crate::mesh::{Mesh, Point};

/// Per-tet reference frames: R_j^-1 and the weights |t_j| (reference volumes).
#[derive(Clone, Debug)]
pub struct Reference {
    /// R_j^-1 for each tet.
    pub r_inv: Vec<Matrix3<f64>>,
    /// |t_j|: the reference tet's volume.
    pub weight: Vec<f64>,
}

impl Reference {
    /// Regular reference tets of the input tets' volumes (mesh improvement).
    pub fn regular(mesh: &Mesh) -> Reference {
        let volume: Vec<f64> =
            (0..mesh.tets.len()).into_par_iter().map(|t| signed_volume(&mesh.tet_points(t))).collect();
        let weight = fill_degenerate_volumes(mesh, &volume);
        let r_inv = weight.par_iter().map(|&v| regular_inverse(v)).collect();
        Reference { r_inv, weight }
    }

    /// `regular`'s frames for some tets alone (`tets` over the input positions
    /// `vertices`): the same R_j^-1 and weights, bit for bit, when every one of them has a
    /// positive volume of its own; None when one has not, since `regular` gives such a tet
    /// the volume of its neighbours.
    pub fn regular_part(vertices: &[Point], tets: &[[u32; 4]]) -> Option<Reference> {
        let weight: Vec<f64> = tets.iter().map(|t| signed_volume(&t.map(|v| vertices[v as usize]))).collect();
        if !weight.iter().all(|&v| v > 0.0) {
            return None;
        }
        let r_inv = weight.iter().map(|&v| regular_inverse(v)).collect();
        Some(Reference { r_inv, weight })
    }

    /// The rest mesh's own tets (projection of the map rest -> current positions).
    /// Returns None when a rest tet is degenerate or inverted: it cannot be a reference.
    pub fn rest(rest: &[Point], tets: &[[u32; 4]]) -> Option<Reference> {
        let frames: Option<Vec<(Matrix3<f64>, f64)>> = tets
            .par_iter()
            .map(|t| {
                let p = t.map(|v| rest[v as usize]);
                let vol = signed_volume(&p);
                let inv = edge_matrix(&p).try_inverse()?;
                (vol > 0.0).then_some((inv, vol))
            })
            .collect();
        let (r_inv, weight) = frames?.into_iter().unzip();
        Some(Reference { r_inv, weight })
    }
}

/// R^-1 for the regular tet of `volume` (the identity for a volume that has none).
fn regular_inverse(volume: f64) -> Matrix3<f64> {
    let unit = regular_edges();
    let scale = (volume / (unit.determinant() / 6.0)).cbrt();
    (unit * scale).try_inverse().unwrap_or_else(Matrix3::identity)
}

/// Volumes with every non-positive entry replaced by the mean of its positive face
/// neighbours (or of all positive volumes when it has none).
fn fill_degenerate_volumes(mesh: &Mesh, volume: &[f64]) -> Vec<f64> {
    let bad: Vec<usize> = (0..volume.len()).filter(|&t| !(volume[t] > 0.0)).collect();
    if bad.is_empty() {
        return volume.to_vec();
    }
    let positive: Vec<f64> = volume.iter().copied().filter(|v| *v > 0.0).collect();
    let global = if positive.is_empty() { 1.0 } else { positive.iter().sum::<f64>() / positive.len() as f64 };
    let neighbours = crate::mesh::face_neighbours(&mesh.tets);
    let mut out = volume.to_vec();
    for t in bad {
        let good: Vec<f64> = neighbours[t].iter().flatten().map(|&n| volume[n as usize]).filter(|v| *v > 0.0).collect();
        out[t] = if good.is_empty() { global } else { good.iter().sum::<f64>() / good.len() as f64 };
    }
    out
}
