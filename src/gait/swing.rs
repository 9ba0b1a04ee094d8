//! Swing-foot trajectories: lift, move, land, clearing every step edge.
//!
//! The ankle moves from `(x0, z0)` to `(x1, z1)` over the single-support phase s ∈ [0, 1], the sole kept level.
//! Horizontal: x = x0 + (x1 − x0)·σ((s − 0.15)/0.65), σ the quintic smoothstep (zero velocity and acceleration at
//! both ends). Vertical: the larger of
//!
//! * a bump: up to the apex over s ∈ [0, 0.45], held, down over s ∈ [0.6, 1] (smoothstep segments), the apex
//!   `clearance` above the highest terrain under the swept sole;
//! * an obstacle envelope: wherever the sole would straddle a riser, or lie over a tread other than the start
//!   and landing treads, it must be `edge_clearance` above the highest terrain under it (sole widened by
//!   `edge_clearance` on both sides). The envelope is dilated backwards and forwards in phase with a bounded
//!   slope, so the foot rises before it reaches an edge (a rear foot whose toe is 3 cm from the next riser
//!   lifts nearly vertically at first) and descends only after it has passed one.
//!
//! The envelope is smoothed (max filter, then two box averages, staying above the requirement) and combined with
//! the bump by a smooth maximum, so the reference has no kinks (the feed-forward inverse dynamics differentiates
//! it twice). It is tabulated on 1000 phases at construction; [`Swing::at`] interpolates.

use super::footsteps::FootGeometry;
use crate::terrain::TerrainGeometry;

/// Quintic smoothstep on [0, 1] (clamped outside): 10t³ − 15t⁴ + 6t⁵.
pub fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// Clearance of the sole over an edge it straddles, m.
pub const EDGE_CLEARANCE: f64 = 0.015;
/// Largest slope of the obstacle envelope, m of height per unit of swing phase.
const ENVELOPE_SLOPE: f64 = 0.3;
const TABLE: usize = 1000;
/// Smoothing radius of the obstacle envelope, table samples (5 % of the swing).
const SMOOTH_RADIUS: usize = 50;
/// Smoothing of the max between the bump and the envelope, m.
const SMOOTH_MAX: f64 = 0.005;

/// Swing phase at which the ankle starts moving forward and by which it has arrived (smoothstep between): it
/// lifts before it moves (0.15: a rear foot 3 cm from the next riser has 0.15 of the swing, 96 ms, before its
/// toe moves; 0.05 left it 32 ms, and the lift over a 4 cm rise asked more than the stance hip's 200 N·m) and
/// is over its foothold before it comes down.
const X_START: f64 = 0.15;
const X_END: f64 = 0.8;
/// Swing phase by which the ankle reaches its apex height.
const RISE_END: f64 = 0.45;
/// Swing phase from which the ankle descends from its apex to the touchdown height.
const FALL_START: f64 = 0.6;
/// Spacing of the sole points checked against the terrain for the edge clearance, m.
const SOLE_SAMPLE: f64 = 0.005;

/// One swing of one foot.
#[derive(Clone, Debug, PartialEq)]
pub struct Swing {
    /// Lift-off ankle x, m.
    pub x0: f64,
    /// Lift-off ankle z, m.
    pub z0: f64,
    /// Touchdown ankle x, m.
    pub x1: f64,
    /// Touchdown ankle z, m.
    pub z1: f64,
    /// Apex ankle height of the bump, m.
    pub apex: f64,
    /// Obstacle envelope (ankle height) on TABLE + 1 phases; −∞ where there is no obstacle.
    envelope: Vec<f64>,
}

impl Swing {
    /// Ankle positions `(x0, z0)` → `(x1, z1)`; the bump apex clears the terrain under the swept sole by
    /// `clearance`, every straddled edge is cleared by [`EDGE_CLEARANCE`].
    pub fn new(
        terrain: &TerrainGeometry,
        foot: &FootGeometry,
        x0: f64,
        z0: f64,
        x1: f64,
        z1: f64,
        clearance: f64,
    ) -> Self {
        let lo = x0.min(x1) + foot.heel;
        let hi = x0.max(x1) + foot.toe;
        let apex = (terrain.max_height(lo, hi) + foot.ankle_height + clearance)
            .max(z0)
            .max(z1);
        let mut sw = Swing {
            x0,
            z0,
            x1,
            z1,
            apex,
            envelope: Vec::new(),
        };
        let edges: Vec<f64> = terrain.edge_positions().collect();
        // Segment (between consecutive edges) containing x, as an index.
        let segment = |x: f64| edges.iter().filter(|&&e| e <= x).count();
        let (seg0, seg1) = (segment(x0 + foot.centre()), segment(x1 + foot.centre()));
        let c = EDGE_CLEARANCE;
        let mut req = vec![f64::NEG_INFINITY; TABLE + 1];
        for (k, r) in req.iter_mut().enumerate() {
            let s = k as f64 / TABLE as f64;
            let x = sw.horizontal(s);
            let (a, b) = (x + foot.heel - c, x + foot.toe + c);
            let (sa, sb) = (segment(a), segment(b));
            if sa == sb && (sa == seg0 || sa == seg1) {
                continue; // over the start or landing tread only
            }
            *r = terrain.max_height(a, b) + c + foot.ankle_height;
        }
        // Dilation with a bounded slope (two passes), then a max filter of radius 2r and two box averages of
        // radius r: the result is smooth and still above the requirement everywhere.
        let step = ENVELOPE_SLOPE / TABLE as f64;
        for k in 1..=TABLE {
            req[k] = req[k].max(req[k - 1] - step);
        }
        for k in (0..TABLE).rev() {
            req[k] = req[k].max(req[k + 1] - step);
        }
        let r = SMOOTH_RADIUS;
        let maxf: Vec<f64> = (0..=TABLE)
            .map(|k| {
                let (a, b) = (k.saturating_sub(2 * r), (k + 2 * r).min(TABLE));
                req[a..=b].iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            })
            .collect();
        req = maxf;
        for _ in 0..2 {
            let avg: Vec<f64> = (0..=TABLE)
                .map(|k| {
                    let (a, b) = (k as i64 - r as i64, k as i64 + r as i64);
                    let mut acc = 0.0;
                    for j in a..=b {
                        acc += req[j.clamp(0, TABLE as i64) as usize];
                    }
                    acc / (2 * r + 1) as f64
                })
                .collect();
            req = avg;
        }
        sw.envelope = req;
        sw
    }

    /// Ankle x at phase s.
    fn horizontal(&self, s: f64) -> f64 {
        self.x0 + (self.x1 - self.x0) * smoothstep((s - X_START) / (X_END - X_START))
    }

    /// Ankle position at phase s ∈ [0, 1].
    pub fn at(&self, s: f64) -> [f64; 2] {
        let s = s.clamp(0.0, 1.0);
        let x = self.horizontal(s);
        let bump = if s < 0.5 {
            self.z0 + (self.apex - self.z0) * smoothstep(s / RISE_END)
        } else {
            self.apex + (self.z1 - self.apex) * smoothstep((s - FALL_START) / (1.0 - FALL_START))
        };
        let f = s * TABLE as f64;
        let k = (f.floor() as usize).min(TABLE - 1);
        let u = f - k as f64;
        let (e0, e1) = (self.envelope[k], self.envelope[k + 1]);
        if !(e0.is_finite() && e1.is_finite()) {
            return [x, bump];
        }
        let env = e0 + (e1 - e0) * u;
        // Smooth maximum: ≥ max(bump, env), at most SMOOTH_MAX / 2 above it; the excess over the bump is faded
        // in over the first 25 % of the swing and out over the last 10 %, so that the foot leaves and lands on
        // the bump (a rear foot lifting over the next riser: the 10 % it had asked 260 N·m of the stance hip,
        // over its 200 N·m limit, for the ladder optimum).
        let d = bump - env;
        let smax = 0.5 * (bump + env + (d * d + SMOOTH_MAX * SMOOTH_MAX).sqrt());
        let w = smoothstep(s / 0.25) * smoothstep((1.0 - s) / 0.1);
        [x, bump + w * (smax - bump)]
    }

    /// Smallest clearance between the level sole and the terrain while the sole straddles a riser edge, m
    /// (∞ if it never does). Sampled at `n` phases; the sole is sampled every 5 mm.
    pub fn edge_clearance(&self, terrain: &TerrainGeometry, foot: &FootGeometry, n: usize) -> f64 {
        let mut best = f64::INFINITY;
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let [x, z] = self.at(s);
            let (a, b) = (x + foot.heel, x + foot.toe);
            if !terrain.edge_positions().any(|e| e > a && e < b) {
                continue;
            }
            let sole = z - foot.ankle_height;
            let m = ((b - a) / SOLE_SAMPLE).ceil() as usize;
            for i in 0..=m {
                best = best.min(sole - terrain.height(a + (b - a) * i as f64 / m as f64));
            }
        }
        best
    }
}
