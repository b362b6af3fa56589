//! Linear algebra for the projection of Aigerman & Lipman,
//! "Injective and Bounded Distortion Mappings in 3D" (SIGGRAPH 2013).
//!
//! * [`ssvd`]: the signed singular value decomposition A = U diag(sigma) V^T of a 3x3
//!   matrix, with U, V proper rotations and sigma_3 < 0 exactly when det A < 0
//!   (paper Section 3). sigma_3 keeps small relative error on near-singular matrices.
//! * [`bounded`]: Theorem 1 (Section 4.1, Appendix A): the closest K-bounded-distortion
//!   matrix Pr(A) = U diag(x) V^T, x the nearest point of the polyhedral cone T_K
//!   (eq. 8) to sigma(A) (eq. 7), in closed form; and the distortion sigma_1 / sigma_3.
//! * [`cholesky`], [`ordering`], [`separator`], [`graph`]: the sparse Cholesky factor
//!   of the fast method's Laplacian, in a nested-dissection order.

pub mod bounded;
pub mod cholesky;
pub mod graph;
pub mod ordering;
pub mod separator;
pub mod ssvd;
pub mod ssvd2;

/// Helpers shared by the unit tests of this module: a deterministic RNG (no new crates)
/// and random rotations / matrices built from it.
#[cfg(test)]
pub(crate) mod test_util {
    use nalgebra::{Matrix3, Quaternion, UnitQuaternion};

    /// SplitMix64: tiny, deterministic, good enough for test inputs.
    pub struct Rng(u64);

    impl Rng {
        /// A generator seeded with `seed`.
        pub fn new(seed: u64) -> Self {
            Rng(seed)
        }

        /// Next raw 64-bit value (SplitMix64 step).
        pub fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        /// Uniform in [0, 1).
        pub fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        }

        /// Uniform in [lo, hi).
        pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.uniform()
        }

        /// A matrix with entries uniform in [-1, 1).
        pub fn matrix(&mut self) -> Matrix3<f64> {
            Matrix3::from_fn(|_, _| self.range(-1.0, 1.0))
        }

        /// A uniformly distributed proper rotation (unit quaternion by rejection sampling).
        pub fn rotation(&mut self) -> Matrix3<f64> {
            loop {
                let q = [0; 4].map(|_| self.range(-1.0, 1.0));
                let n2: f64 = q.iter().map(|x| x * x).sum();
                if n2 > 1e-4 && n2 <= 1.0 {
                    let q = Quaternion::new(q[0], q[1], q[2], q[3]);
                    return *UnitQuaternion::from_quaternion(q).to_rotation_matrix().matrix();
                }
            }
        }
    }

    /// Largest absolute entry of M^T M - I: how far M is from orthogonal.
    pub(crate) fn orthogonality_error(m: &Matrix3<f64>) -> f64 {
        (m.transpose() * m - Matrix3::identity()).amax()
    }
}
