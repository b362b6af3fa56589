//! The options of `project`: every default and every check in one place.

use crate::error::{Error, Result};
use crate::improve::{Method, MAX_BOUND};
use crate::io::pins::Pin;
use crate::projection::{self, fast::FastSettings};

/// What to project the map onto, and with which positional constraints.
#[derive(Clone, Debug)]
pub struct ProjectOptions {
    /// The projection's settings; `projection.k` is the bound on every tet's distortion
    /// relative to its rest tet: K = sigma_1 / sigma_3, or with `projection.measure`
    /// Isometric, S with every sigma in [1/S, S] (Section 4.4).
    pub projection: projection::Settings,
    /// Fast by default (as for `improve`); `Method::Qp` for Algorithm 1 throughout.
    pub method: Method,
    pub fast: FastSettings,
    /// Keep every boundary vertex of the mapped mesh where the mapped mesh has it, bit
    /// for bit (a hard positional constraint per vertex, Section 5.1).
    pub pin_boundary: bool,
    /// Hard positional constraints: these vertices end at these targets, bit for bit
    /// (Section 5.1). They override `pin_boundary`'s positions where both apply.
    pub pins: Vec<Pin>,
    /// When the bound is not reached from the source map, look for the lowest bound that
    /// is (continuation on K): double K until a run is certified, then tighten from that
    /// map towards the bound asked for. A source with inverted tets and hard constraints
    /// often needs it: a map certified at a looser bound is a flip-free start.
    pub continuation: bool,
    /// Bisection steps of the tightening (each a run from the last certified map).
    pub tightening_steps: usize,
    /// Count a certified map whose boundary intersects itself as a failure (Theorem 3).
    pub require_bijective: bool,
}

impl Default for ProjectOptions {
    fn default() -> Self {
        ProjectOptions {
            projection: projection::Settings::default(),
            method: Method::Fast,
            fast: FastSettings::default(),
            pin_boundary: false,
            pins: Vec::new(),
            continuation: true,
            tightening_steps: 6,
            require_bijective: true,
        }
    }
}

impl ProjectOptions {
    /// The bound K.
    pub fn k(&self) -> f64 {
        self.projection.k
    }

    /// Gives both methods the same iteration limit.
    pub fn set_max_iterations(&mut self, n: usize) {
        self.projection.max_iterations = n;
        self.fast.max_iterations = n;
    }

    /// Refuses values that cannot be honoured, naming the flag a user would change.
    pub fn validate(&self) -> Result<()> {
        let k = self.projection.k;
        if !(k > 1.0 && k <= MAX_BOUND) {
            return Err(Error::Options(format!("-K {} must be a number in (1, {:e}]", k, MAX_BOUND)));
        }
        if let Some(aim) = self.fast.aim {
            if !(0.5..=1.0).contains(&aim) {
                return Err(Error::Options(format!("--aim {} must lie in [0.5, 1]", aim)));
            }
        }
        if !(self.projection.margin >= 0.0 && self.projection.margin < 0.5) {
            return Err(Error::Options(format!("--margin {} must lie in [0, 0.5)", self.projection.margin)));
        }
        Ok(())
    }
}
