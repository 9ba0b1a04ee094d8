//! The plan's timeline and per-sample task layout (everything but the CoM): phase, step, ZMP reference, load
//! weights, support foot, ground level and the feet's ankle targets.

use super::footsteps::{FootGeometry, Footstep};
use super::plan_parts::{Phase, StepPlan};
use super::swing::{smoothstep, Swing};
use super::GaitSpec;
use crate::dynamics::contact::Side;
use crate::terrain::TerrainGeometry;

/// The tasks of one plan sample other than the CoM.
pub(super) struct Layout {
    /// Time, s.
    pub t: f64,
    pub phase: Phase,
    /// Step (0 before the first, steps + 1 after the last).
    pub step: usize,
    /// ZMP reference x, m.
    pub zmp: f64,
    /// Planned load weights [right, left].
    pub weights: [f64; 2],
    pub support: Side,
    /// Ground level g(t), m.
    pub ground: f64,
    /// Ankle x, z, pitch targets [right, left].
    pub feet: [[f64; 3]; 2],
    /// The swing foot while it is in the air.
    pub swing: Option<Side>,
}

/// The gait's timeline: initial stand, per step a single then a double support, final stand.
struct Timeline<'a> {
    spec: &'a GaitSpec,
}

impl Timeline<'_> {
    /// (phase, step, fraction of the phase).
    fn at(&self, t: f64) -> (Phase, usize, f64) {
        let s = self.spec;
        let (ti, per, tss, tds) = (s.initial_stand, s.step_period, s.single_support(), s.double_support());
        if t < ti {
            return (Phase::Stand, 0, if ti > 0.0 { t / ti } else { 1.0 });
        }
        let k = ((t - ti) / per).floor() as usize + 1;
        if k > s.steps {
            let tf = t - ti - s.steps as f64 * per;
            return (
                Phase::Stand,
                s.steps + 1,
                if s.final_stand > 0.0 {
                    (tf / s.final_stand).min(1.0)
                } else {
                    1.0
                },
            );
        }
        let tau = t - ti - (k - 1) as f64 * per;
        if tau < tss {
            (Phase::Single, k, tau / tss)
        } else {
            (Phase::Double, k, ((tau - tss) / tds).min(1.0))
        }
    }
}

/// Ground level during step k at single-support phase `s` ∈ [0, 1] (clamped). Going down, the level moves over
/// the whole single support and is reached at touchdown (the waist lowers before the swing foot reaches down);
/// going up, it moves over the first half (a higher waist lets the swing leg lift with less knee flexion).
fn ground_level(levels: &[f64], k: usize, s: f64) -> f64 {
    let (a, b) = (levels[k - 1], levels[k]);
    let u = if b <= a { smoothstep(s) } else { smoothstep(2.0 * s) };
    a + (b - a) * u
}

/// Load weight `v` on `side`, the rest on the other foot.
fn set(w: &mut [f64; 2], side: Side, v: f64) {
    w[side.index()] = v;
    w[side.other().index()] = 1.0 - v;
}

/// The steps (swing from the side's latest position to the new footstep) and the ground levels L_0 … L_n.
pub(super) fn step_plans(
    spec: &GaitSpec,
    geo: &TerrainGeometry,
    foot: &FootGeometry,
    fs: &[Footstep],
) -> (Vec<StepPlan>, Vec<f64>) {
    let n = spec.steps;
    let (ti, per, tss) = (spec.initial_stand, spec.step_period, spec.single_support());
    let mut last = [0.0; 2];
    let mut last_z = [0.0; 2];
    for f in &fs[..2] {
        last[f.side.index()] = f.x;
        last_z[f.side.index()] = f.z;
    }
    let mut steps = Vec::with_capacity(n);
    let mut levels = vec![fs[0].z.min(fs[1].z)];
    for k in 1..=n {
        let f = fs[k + 1];
        let (s, o) = (f.side.index(), f.side.other().index());
        let swing = Swing::new(
            geo,
            foot,
            last[s],
            last_z[s] + foot.ankle_height,
            f.x,
            f.z + foot.ankle_height,
            spec.swing_clearance,
        );
        let t0 = ti + (k - 1) as f64 * per;
        steps.push(StepPlan {
            index: k,
            side: f.side,
            stance_x: last[o],
            swing,
            t_liftoff: t0,
            t_touchdown: t0 + tss,
            t_end: t0 + per,
        });
        levels.push(last_z[o].min(f.z));
        last[s] = f.x;
        last_z[s] = f.z;
    }
    (steps, levels)
}

/// The task layout of `count` samples every `dt` s.
pub(super) fn layout(
    spec: &GaitSpec,
    fs: &[Footstep],
    steps: &[StepPlan],
    levels: &[f64],
    foot: &FootGeometry,
    count: usize,
    dt: f64,
) -> Vec<Layout> {
    let n = spec.steps;
    let tl = Timeline { spec };
    let centre = |x: f64| x + foot.centre();
    let stance0 = fs[0].side;
    let mut layout = Vec::with_capacity(count);
    for i in 0..count {
        let t = i as f64 * dt;
        let (phase, k, s) = tl.at(t);
        let mut feet = [[0.0; 3]; 2];
        let mut weights = [0.5; 2];
        let (zmp, support, ground);
        let mut swing = None;
        if k == 0 {
            for f in &fs[..2] {
                feet[f.side.index()] = [f.x, f.z + foot.ankle_height, 0.0];
            }
            let mid = 0.5 * (centre(fs[0].x) + centre(fs[1].x));
            let u = ((s - 0.5) * 2.0).clamp(0.0, 1.0);
            zmp = mid + (centre(fs[0].x) - mid) * u;
            set(&mut weights, stance0, 0.5 + 0.5 * u);
            support = stance0;
            ground = levels[0];
        } else if k > n {
            let stp = &steps[n - 1];
            let (sw, st) = (stp.side, stp.side.other());
            feet[sw.index()] = [stp.swing.x1, stp.swing.z1, 0.0];
            let zst = fs[..=n + 1]
                .iter()
                .rev()
                .find(|f| f.side == st)
                .map(|f| f.z)
                .unwrap_or(0.0);
            feet[st.index()] = [stp.stance_x, zst + foot.ankle_height, 0.0];
            zmp = 0.5 * (centre(stp.stance_x) + centre(stp.swing.x1));
            support = st;
            ground = levels[n];
        } else {
            let stp = &steps[k - 1];
            let (sw, st) = (stp.side, stp.side.other());
            let zst = fs[..=k].iter().rev().find(|f| f.side == st).map(|f| f.z).unwrap_or(0.0);
            feet[st.index()] = [stp.stance_x, zst + foot.ankle_height, 0.0];
            let (c_st, c_new) = (centre(stp.stance_x), centre(stp.swing.x1));
            let target = if k < n { c_new } else { 0.5 * (c_st + c_new) };
            let w_end = if k < n { 0.0 } else { 0.5 };
            if phase == Phase::Single {
                let p = stp.swing.at(s);
                feet[sw.index()] = [p[0], p[1], 0.0];
                swing = Some(sw);
                zmp = c_st;
                set(&mut weights, st, 1.0);
                support = st;
                ground = ground_level(levels, k, s);
            } else {
                feet[sw.index()] = [stp.swing.x1, stp.swing.z1, 0.0];
                zmp = c_st + (target - c_st) * s;
                let w = 1.0 + (w_end - 1.0) * s;
                set(&mut weights, st, w);
                support = if k < n && w < 0.5 { sw } else { st };
                ground = levels[k];
            }
        }
        layout.push(Layout {
            t,
            phase,
            step: k,
            zmp,
            weights,
            support,
            ground,
            feet,
            swing,
        });
    }
    layout
}
