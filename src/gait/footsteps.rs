//! Footstep planning over the terrain.
//!
//! A footstep is an ankle x position; the sole spans `[x + heel, x + toe]` (the heel and toe-tip offsets of the
//! model's foot at zero joint angles). A foothold is feasible when that span, widened by `edge_margin` on both
//! sides, contains no riser edge, so the whole sole rests on one tread. Each step's nominal target is the
//! stance foot + `step_length`; an infeasible target is moved to the nearest feasible x (1 mm search) with a
//! step length inside `step_range`.

use super::GaitSpec;
use crate::dynamics::contact::Side;
use crate::error::{Error, Result};
use crate::terrain::TerrainGeometry;

/// Sole extent relative to the ankle (foot frame origin) along x at zero pitch, m, and the ankle height above the
/// sole, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootGeometry {
    /// x of the heel relative to the ankle (negative).
    pub heel: f64,
    /// x of the toe tip relative to the ankle.
    pub toe: f64,
    /// Height of the ankle above the sole.
    pub ankle_height: f64,
}

impl FootGeometry {
    /// x of the sole's centre relative to the ankle.
    pub fn centre(&self) -> f64 {
        0.5 * (self.heel + self.toe)
    }
}

/// Resolution of the search for a foothold off an edge, outwards from the nominal step, m.
const SEARCH_STEP: f64 = 0.001;

/// One footstep: which foot and where (ankle x, sole height).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footstep {
    /// The foot.
    pub side: Side,
    /// Ankle x, m.
    pub x: f64,
    /// Terrain height under the sole, m.
    pub z: f64,
}

/// True if the whole sole of a foot with its ankle at `x` lies on one tread with `margin` to every edge.
pub fn feasible(terrain: &TerrainGeometry, foot: &FootGeometry, x: f64, margin: f64) -> bool {
    let (a, b) = (x + foot.heel - margin, x + foot.toe + margin);
    !terrain.edge_positions().any(|e| e >= a && e <= b)
}

/// The footstep sequence: element 0 and 1 are the initial positions of the two feet (stance first: the foot
/// that does not swing first), then one footstep per step.
pub fn plan(spec: &GaitSpec, terrain: &TerrainGeometry, foot: &FootGeometry, file: &str) -> Result<Vec<Footstep>> {
    let m = spec.edge_margin;
    if !feasible(terrain, foot, spec.start_x, m) {
        return Err(Error::invalid(
            file,
            "gait.start_x",
            format!(
                "the feet at x = {} m straddle a terrain edge (sole from {:.3} to {:.3} m, margin {m} m); move the start",
                spec.start_x,
                spec.start_x + foot.heel,
                spec.start_x + foot.toe
            ),
        ));
    }
    let swing0 = spec.first_swing;
    let z0 = terrain.height(spec.start_x);
    let mut steps = vec![
        Footstep {
            side: swing0.other(),
            x: spec.start_x,
            z: z0,
        },
        Footstep {
            side: swing0,
            x: spec.start_x,
            z: z0,
        },
    ];
    let mut side = swing0;
    let mut stance_x = spec.start_x;
    let [lo, hi] = spec.step_range;
    for k in 0..spec.steps {
        let nominal = stance_x + spec.step_length;
        let mut chosen = None;
        if feasible(terrain, foot, nominal, m) {
            chosen = Some(nominal);
        } else {
            let n = ((hi - lo) / SEARCH_STEP).ceil() as i64 + 1;
            for i in 1..=n {
                for sgn in [-1.0, 1.0] {
                    let x = nominal + sgn * i as f64 * SEARCH_STEP;
                    let len = x - stance_x;
                    if chosen.is_none() && len >= lo - 1e-12 && len <= hi + 1e-12 && feasible(terrain, foot, x, m) {
                        chosen = Some(x);
                    }
                }
                if chosen.is_some() {
                    break;
                }
            }
        }
        let Some(x) = chosen else {
            return Err(Error::invalid(
                file,
                "gait.step_range",
                format!(
                    "no foothold for step {} within step lengths [{lo}, {hi}] m of x = {stance_x:.3} m: every \
                     candidate straddles a terrain edge (edge margin {m} m)",
                    k + 1
                ),
            ));
        };
        steps.push(Footstep {
            side,
            x,
            z: terrain.height(x + foot.centre()),
        });
        stance_x = x;
        side = side.other();
    }
    Ok(steps)
}
