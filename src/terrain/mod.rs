//! Terrain: flat ground, or a ladder of steps going up and then down (the paper's Fig. 11).
//!
//! Heights are z of the walking surface (m) as a function of x (m). A ladder starts at `start` with `steps_up`
//! risers of height `rise`, each tread `tread` long, then `steps_down` risers down; beyond, the last level
//! continues. Edges are vertical (risers).

mod geometry;

use crate::error::{Error, Result};
pub use geometry::TerrainGeometry;
use serde::{Deserialize, Serialize};

/// The terrain's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum TerrainKind {
    /// Level ground at z = 0 everywhere.
    #[default]
    Flat,
    /// Steps up then down (the paper's Fig. 11), see the module docs.
    Ladder,
}

/// The `terrain` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct TerrainSpec {
    /// `flat` (default) or `ladder`.
    #[serde(rename = "type")]
    pub kind: TerrainKind,
    /// Height of each riser δh, m (≥ 0; the paper uses 0.02 and 0.04). Default 0.04.
    pub rise: f64,
    /// Length of each tread, m (> 0). Default 0.30.
    pub tread: f64,
    /// x of the first riser, m. Default 0.35.
    pub start: f64,
    /// Risers going up, each in [0, 1000]. Default 3.
    pub steps_up: usize,
    /// Risers going down after them, each in [0, 1000]. Default 3.
    pub steps_down: usize,
}

impl Default for TerrainSpec {
    fn default() -> Self {
        TerrainSpec {
            kind: TerrainKind::Flat,
            rise: 0.04,
            tread: 0.30,
            start: 0.35,
            steps_up: 3,
            steps_down: 3,
        }
    }
}

impl TerrainSpec {
    /// Checks the values: rise in [0, 0.5] m, tread > 0 m, start finite (errors name `terrain.<field>` in
    /// `file`, exit 2). The step counts are bounded where the problem file is read.
    pub fn validate(&self, file: &str) -> Result<()> {
        if !(self.rise.is_finite() && self.rise >= 0.0 && self.rise <= 0.5) {
            return Err(Error::invalid(
                file,
                "terrain.rise",
                format!("must be in [0, 0.5] m (got {})", crate::error::num(self.rise)),
            ));
        }
        if !(self.tread.is_finite() && self.tread > 0.0) {
            return Err(Error::invalid(
                file,
                "terrain.tread",
                format!("must be > 0 m (got {})", crate::error::num(self.tread)),
            ));
        }
        if !self.start.is_finite() {
            return Err(Error::invalid(
                file,
                "terrain.start",
                format!("must be finite (got {})", crate::error::num(self.start)),
            ));
        }
        Ok(())
    }

    /// Level index (number of rises above the ground) of the segment containing x.
    fn level(&self, x: f64) -> f64 {
        if self.kind == TerrainKind::Flat || x < self.start {
            return 0.0;
        }
        let up = self.steps_up as i64;
        let total = up + self.steps_down as i64;
        // Segment 1, 2, …, clamped in f64 first: a far `start` (|x − start| / tread beyond i64) must not
        // overflow the integer (found by tests/fuzz_loaders.rs with start = −3.5e273).
        let j = (((x - self.start) / self.tread).floor() + 1.0).min(total as f64) as i64;
        let lv = if j <= up { j } else { up - (j - up) };
        lv.max(0) as f64
    }

    /// Surface height at x, m.
    pub fn height(&self, x: f64) -> f64 {
        self.level(x) * self.rise
    }

    /// x positions of the step edges (risers), m.
    pub fn edges(&self) -> Vec<f64> {
        if self.kind == TerrainKind::Flat {
            return Vec::new();
        }
        (0..self.steps_up + self.steps_down)
            .map(|k| self.start + k as f64 * self.tread)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: `level` added 1 to a saturated `as i64` cast and overflowed for a ladder starting 3.5e273 m
    /// behind x; past the last step the surface is the top of the ladder (no steps down) or the ground.
    #[test]
    fn far_ladder_start_does_not_overflow() {
        let mut t = TerrainSpec {
            kind: TerrainKind::Ladder,
            rise: 0.02,
            tread: 0.3,
            start: -3.513457946148971e273,
            steps_up: 3,
            steps_down: 0,
        };
        assert_eq!(t.height(0.0), 3.0 * 0.02);
        t.steps_down = 3;
        assert_eq!(t.height(0.0), 0.0);
        t.start = 0.5;
        assert_eq!(t.height(0.0), 0.0);
        assert_eq!(t.height(0.5 + 0.3 * 1.5), 2.0 * 0.02);
    }
}
