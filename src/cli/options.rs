//! From flags to the library's options: `ImproveArgs::options` (clap fields are
//! overrides only; every default lives in `ImproveOptions`).

use super::*;

impl ImproveArgs {
    /// The library's options: its defaults, overridden by the flags given.
    pub fn options(&self) -> ImproveOptions {
        use tetbound::boundary::BoundaryMode;
        use tetbound::projection::qp;
        let defaults = ImproveOptions::default();
        let mut o = ImproveOptions {
            boundary: match (self.pin_boundary, self.boundary) {
                (true, _) | (_, Boundary::Pin) => BoundaryMode::Pin,
                (_, Boundary::Free) => BoundaryMode::Free,
                (_, Boundary::Slide) => BoundaryMode::Slide,
            },
            slide: SlideSettings {
                max_deviation: self.max_deviation,
                feature_angle: self.feature_angle,
                ..Default::default()
            },
            method: self.method.map(|m| match m {
                Method::Qp => tetbound::improve::Method::Qp,
                Method::Fast => tetbound::improve::Method::Fast,
            }),
            fast: tetbound::projection::fast::FastSettings { aim: self.aim, window: self.anderson, ..defaults.fast },
            finish: self.finish,
            require_bijective: !self.allow_self_intersection,
            flip_valence3: self.flip_valence3,
            fewest_flips: self.fewest_flips,
            keep_connectivity: self.keep_connectivity,
            refine_surface: self.refine_surface,
            surface_distance: self.max_surface_distance,
            split_boundary_tets: match self.split_boundary_tets {
                None => SplitBoundaryTets::No,
                Some(SplitWhich::All) => SplitBoundaryTets::All,
                Some(SplitWhich::Over) => SplitBoundaryTets::OverBound,
            },
            projection: Settings {
                k: self.isometric.unwrap_or(self.k),
                measure: if self.isometric.is_some() { Measure::Isometric } else { Measure::Distortion },
                margin: self.margin,
                constraints: match self.constraints {
                    Constraints::Single => qp::Constraints::Single,
                    Constraints::All => qp::Constraints::All,
                },
                screen: self.screen,
                dist_tolerance: self.dist_tolerance,
                ..defaults.projection
            },
        };
        if let Some(n) = self.max_iterations {
            o.set_max_iterations(n);
        }
        o
    }
}
