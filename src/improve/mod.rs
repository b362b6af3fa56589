//! Mesh improvement, the paper's Section 5.3, as a pipeline: `improve` takes a mesh and
//! `ImproveOptions` and returns an `Improvement` (the output mesh, its typed outcome and
//! the measurements of its Table-1 row), telling an `Observer` what happens on the way.
//!
//! - `options`: every default and check;
//! - `pipeline`: the stages in order (rescale, reconnect, plan, run, restore);
//! - `run`: one projection on a fixed connectivity, with its checks and measurements;
//! - `restore`: `--fewest-flips`' undo of the flips;
//! - `hint`: what would help a run that failed, from what its leftover tets are;
//! - `observer`: the events a caller hears.

mod hint;
mod observer;
mod options;
mod phases;
mod pipeline;
mod restore;
mod run;

pub use hint::{hints, Hint, NEAR_ONE};
pub use observer::{Event, Observer};
pub use options::{ImproveOptions, Method, AIM_FREE_OR_PINNED, MAX_BOUND};
pub use phases::Phases;
pub use pipeline::improve;
pub use restore::Restoration;
pub use run::{plan, run, Improvement, Plan};
