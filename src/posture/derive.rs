//! A posture derived from the model, for a problem whose `posture` gives contacts and no joint angle: both feet
//! flat on level ground (the second foot `stance` ahead of the support foot, lifted by `lift` in single
//! support), the hip joints lowered to `waist_ratio` of the leg length L above the soles (knees bent), waist
//! level, the CoM over the middle of the support, and every joint off the legs (trunk, neck, arms, toes) at its
//! rest angle, so that the head is at its natural height.
//!
//! Solved by Levenberg–Marquardt on the base (x, z, pitch) and the leg joints, each kept [`LIMIT_MARGIN`] inside
//! its limits; the start bends each knee (the leg joint nearest the middle of the hip–ankle span) forwards by
//! the angle a two-segment leg needs for the ratio, so that the solution bends the knees the human way. Rows
//! (world frame): 0–2 support ankle x, z and foot pitch, 3–5 the other ankle, 6 CoM x, 7 hip height, 8 waist
//! pitch.

use super::{place_on_ground, BASE_PITCH};
use crate::dynamics::contact::{Contact, ContactKind};
use crate::dynamics::{com, jacobian, kinematics, Data};
use crate::model::{Model, NONE};
use nalgebra::{DMatrix, DVector};

/// How far inside its limits every derived leg angle stays, rad.
pub const LIMIT_MARGIN: f64 = 0.02;
/// Task residual a derived posture must reach, m or rad.
const TOLERANCE: f64 = 1e-10;
const ROWS: usize = 9;

/// What to derive: the stance and the knee bend.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeriveTargets {
    /// Hip-joint height above the soles over the leg length (straight leg: 1).
    pub waist_ratio: f64,
    /// Ankle x of the second foot minus the support foot's, m.
    pub stance: f64,
    /// Height of the lifted foot's sole above the ground in single support, m (unused in double support).
    pub lift: f64,
}

/// The leg chain of each foot, hip first (actuated leg joints from the base down), and the leg length L (hip
/// height above the sole at the neutral configuration), m.
fn legs(model: &Model, d: &mut Data) -> Option<([Vec<usize>; 2], f64)> {
    let feet = model.feet?;
    let q = crate::dynamics::neutral(model);
    kinematics::forward_kinematics(model, d, &q);
    let chain = |foot: usize| {
        let mut c = Vec::new();
        let mut b = foot;
        while b != NONE && model.actuated[b] {
            c.push(b);
            b = model.parent[b];
        }
        c.reverse();
        c
    };
    let chains = [chain(feet[0].foot), chain(feet[1].foot)];
    let hip = *chains[0].first()?;
    let hip_z = d.body_point(model.parent[hip], model.joint_origin[hip])[1];
    let sole = model
        .contact_point_indices()
        .map(|p| d.point_position(model, p)[1])
        .fold(f64::INFINITY, f64::min);
    Some((chains, hip_z - sole))
}

/// The knee of a leg chain: the interior joint whose origin (at the neutral configuration in `d`) is nearest the
/// middle height of the chain's first and last joints; `None` for a chain of fewer than three joints.
fn knee(model: &Model, d: &Data, chain: &[usize]) -> Option<usize> {
    if chain.len() < 3 {
        return None;
    }
    let z = |b: usize| d.body_point(model.parent[b], model.joint_origin[b])[1];
    let mid = 0.5 * (z(chain[0]) + z(chain[chain.len() - 1]));
    chain[1..chain.len() - 1]
        .iter()
        .copied()
        .min_by(|&a, &b| (z(a) - mid).abs().total_cmp(&(z(b) - mid).abs()))
}

/// Bounds of a derived angle: the joint limits shrunk by [`LIMIT_MARGIN`] (to their middle if narrower).
fn bounds(model: &Model, i: usize) -> (f64, f64) {
    let (lo, hi) = (model.lower[i], model.upper[i]);
    let m = LIMIT_MARGIN.min(0.5 * (hi - lo).max(0.0));
    (lo + m, hi - m)
}

/// The derived configuration (q order, base placed so that the support foot is level with its reference point at
/// the origin), or why it cannot be derived. Needs a floating-base model with feet; `contacts` support first.
pub fn derive(model: &Model, contacts: &[Contact], t: &DeriveTargets) -> Result<Vec<f64>, String> {
    let Some(support) = contacts.first() else {
        return Err("a derived posture needs a support contact".into());
    };
    if let Some(c) = contacts.iter().find(|c| c.kind != ContactKind::Surface) {
        return Err(format!(
            "only `surface` contacts are derived (got `{}` for the {} foot); give the joint angles",
            c.kind.name(),
            c.side.name()
        ));
    }
    let mut d = Data::new(model);
    let Some((chains, leg)) = legs(model, &mut d) else {
        return Err("the model's legs have no actuated joint".into());
    };
    let mut q = crate::dynamics::neutral(model);
    let bend = 2.0 * t.waist_ratio.clamp(-1.0, 1.0).acos();
    for chain in &chains {
        if let Some(k) = knee(model, &d, chain) {
            let (lo, hi) = bounds(model, k);
            q[k] = bend.clamp(lo, hi);
            let (hlo, hhi) = bounds(model, chain[0]);
            q[chain[0]] = (-0.5 * q[k]).clamp(hlo, hhi);
            let a = chain[chain.len() - 1];
            let (alo, ahi) = bounds(model, a);
            q[a] = (-0.5 * q[k]).clamp(alo, ahi);
        }
    }
    place_on_ground(model, &mut q, Some(support));
    let free: Vec<usize> = (0..model.nv)
        .filter(|&i| !model.actuated[i] || chains.iter().any(|c| c.contains(&i)))
        .collect();
    let residual = solve(model, &mut d, &chains, support, contacts.len(), t, leg, &free, &mut q);
    if residual > TOLERANCE {
        return Err(format!(
            "no leg configuration inside the joint limits (margin {LIMIT_MARGIN} rad) puts the hips at {:.3} of \
             the leg length ({leg:.3} m) with the feet flat {:.3} m apart (task residual {residual:.2e}); change \
             posture.waist_ratio or posture.stance_length, or give the joint angles",
            t.waist_ratio, t.stance
        ));
    }
    place_on_ground(model, &mut q, Some(support));
    Ok(q)
}

/// Levenberg–Marquardt on the `free` dofs from `q`; returns the final largest task residual.
#[allow(clippy::too_many_arguments)]
fn solve(
    model: &Model,
    d: &mut Data,
    chains: &[Vec<usize>; 2],
    support: &Contact,
    n_contacts: usize,
    t: &DeriveTargets,
    leg: f64,
    free: &[usize],
    q: &mut [f64],
) -> f64 {
    let feet = model.feet.expect("feet");
    let s = support.side.index();
    let o = 1 - s;
    kinematics::forward_kinematics(model, d, q);
    let a0 = d.origin[feet[s].foot];
    let ankle_h = a0[1] - d.point_position(model, feet[s].ball)[1];
    let sole0 = a0[1] - ankle_h;
    let lift = if n_contacts == 2 { 0.0 } else { t.lift };
    let targets = [[a0[0], a0[1], 0.0], [a0[0] + t.stance, a0[1] + lift, 0.0]];
    let hip = chains[0][0];
    let hip_z = sole0 + t.waist_ratio * leg;
    let centre = |d: &Data, side: usize| {
        let f = feet[side];
        0.5 * (d.point_position(model, f.heel)[0] + d.point_position(model, f.toe_tip)[0])
    };
    let waist = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(BASE_PITCH);
    let mut j = DMatrix::zeros(ROWS, model.nv);
    let mut jp = DMatrix::zeros(3, model.nv);
    let mut jc = DMatrix::zeros(2, model.nv);
    let mut r = DVector::zeros(ROWS);
    let mut best = f64::INFINITY;
    for _ in 0..200 {
        kinematics::forward_kinematics(model, d, q);
        for (row, side) in [(0, s), (3, o)] {
            let b = feet[side].foot;
            let tg = targets[row / 3];
            r[row] = d.origin[b][0] - tg[0];
            r[row + 1] = d.origin[b][1] - tg[1];
            r[row + 2] = d.angle[b] - tg[2];
            jacobian::point_jacobian(model, d, b, [0.0, 0.0], true, row, &mut j);
        }
        let support_x = if n_contacts == 2 {
            0.5 * (centre(d, s) + centre(d, o))
        } else {
            centre(d, s)
        };
        r[6] = com::center_of_mass(model, d)[0] - support_x;
        com::com_jacobian(model, d, &mut jc);
        let (p, local) = (model.parent[hip], model.joint_origin[hip]);
        r[7] = d.body_point(p, local)[1] - hip_z;
        jacobian::point_jacobian(model, d, p, local, true, 0, &mut jp);
        r[8] = d.angle[waist];
        for c in 0..model.nv {
            j[(6, c)] = jc[(0, c)];
            j[(7, c)] = jp[(1, c)];
            j[(8, c)] = if c == BASE_PITCH { 1.0 } else { 0.0 };
        }
        // The CoM row's target moves with the feet; its Jacobian is the CoM's (the feet are held by rows 0–5).
        best = r.amax();
        if best < TOLERANCE {
            break;
        }
        let jf = DMatrix::from_fn(ROWS, free.len(), |a, b| j[(a, free[b])]);
        let mut jjt = &jf * jf.transpose();
        for k in 0..ROWS {
            jjt[(k, k)] += 1e-10 + 1e-3 * best * best;
        }
        let Some(ch) = jjt.cholesky() else { break };
        let dq = -(jf.transpose() * ch.solve(&r));
        for (k, &i) in free.iter().enumerate() {
            q[i] += dq[k];
            if model.actuated[i] {
                let (lo, hi) = bounds(model, i);
                q[i] = q[i].clamp(lo, hi);
            }
        }
    }
    best
}

/// The leg length L used by [`DeriveTargets::waist_ratio`]: the hip joint's height above the soles with every
/// joint at its rest angle, m; `None` for a model without feet or leg joints.
pub fn leg_length(model: &Model) -> Option<f64> {
    legs(model, &mut Data::new(model)).map(|(_, l)| l)
}
