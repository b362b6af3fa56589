//! Where a run's time went, stage by stage (issue 23's phase split): the binary prints
//! it after a run, and benchmarks read it.

/// Named durations, in the order the stages ran. A stage that runs twice (the second
/// try) appears twice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Phases(pub Vec<(&'static str, f64)>);

impl Phases {
    /// Runs `f`, recording its wall time under `name`.
    pub fn time<T>(&mut self, name: &'static str, f: impl FnOnce() -> T) -> T {
        let start = std::time::Instant::now();
        let out = f();
        self.add(name, start.elapsed().as_secs_f64());
        out
    }

    /// Records `seconds` under `name`.
    pub fn add(&mut self, name: &'static str, seconds: f64) {
        self.0.push((name, seconds));
    }

    /// Appends another run's stages.
    pub fn extend(&mut self, other: &Phases) {
        self.0.extend_from_slice(&other.0);
    }

    /// The sum of the stages.
    pub fn total(&self) -> f64 {
        self.0.iter().map(|p| p.1).sum()
    }
}

impl std::fmt::Display for Phases {
    /// `name 1.23 s, name 0.04 s, ...`
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, (name, s)) in self.0.iter().enumerate() {
            write!(f, "{}{} {:.2} s", if i > 0 { ", " } else { "" }, name, s)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_keep_their_order_and_sum() {
        let mut p = Phases::default();
        let x = p.time("read", || 41 + 1);
        p.add("projection", 2.5);
        p.add("projection", 0.5);
        assert_eq!(x, 42);
        assert_eq!(p.0.iter().map(|s| s.0).collect::<Vec<_>>(), ["read", "projection", "projection"]);
        assert!((p.total() - 3.0 - p.0[0].1).abs() < 1e-12);
        assert!(p.to_string().starts_with("read 0.00 s, projection 2.50 s, projection 0.50 s"));
    }
}
