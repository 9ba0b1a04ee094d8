//! A posture derived from the model, for a problem whose `posture` gives contacts and no joint angle: both feet
//! flat on level ground (the second foot `stance` ahead of the support foot, lifted by `lift` in single
//! support), the hip joints lowered to `waist_ratio` of the leg length L above the soles (knees bent), waist
//! level, the CoM over the middle of the support, and every joint off the legs (trunk, neck, arms, toes) at its
//! rest angle, so that the head is at its natural height.
//!
//! Solved by a prioritised Levenberg–Marquardt on the base (x, z, pitch) and the leg joints, each kept
//! [`LIMIT_MARGIN`] inside its limits: feet and CoM are hard tasks, hip height and waist pitch soft ones (met
//! when the limits allow). Each start bends the knees (the leg joint nearest the middle of the hip–ankle span) by
//! the angle a two-segment leg needs for the ratio, with both signs tried per leg.

use super::{place_on_ground, BASE_PITCH};
use crate::dynamics::contact::{Contact, ContactKind};
use crate::dynamics::{com, jacobian, kinematics, Data};
use crate::model::{Model, NONE};
use nalgebra::{DMatrix, DVector};

/// How far inside its limits every derived leg angle stays, rad.
pub const LIMIT_MARGIN: f64 = 0.02;
/// Largest waist (base) pitch a derived posture may lean, rad: the soft target is level, and a leg whose limits
/// allow flat feet only with a steeper trunk would not walk (an unbounded pitch also finds upside-down robots).
pub const MAX_WAIST_PITCH: f64 = 0.5;
/// Task residual a derived posture must reach, m or rad.
const TOLERANCE: f64 = 1e-7;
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

/// Bounds of a derived coordinate: a joint's limits shrunk by [`LIMIT_MARGIN`] (to their middle if narrower),
/// ±[`MAX_WAIST_PITCH`] for the base pitch, none for the base position.
fn bounds(model: &Model, i: usize) -> (f64, f64) {
    if !model.actuated[i] {
        return if i == BASE_PITCH {
            (-MAX_WAIST_PITCH, MAX_WAIST_PITCH)
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        };
    }
    let (lo, hi) = (model.lower[i], model.upper[i]);
    let m = LIMIT_MARGIN.min(0.5 * (hi - lo).max(0.0));
    (lo + m, hi - m)
}

/// A derived posture: the configuration and what it reached of the soft targets.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// The configuration, q order (base placed so that the support foot is level, its reference point at the
    /// origin).
    pub q: Vec<f64>,
    /// Hip-joint height above the soles over the leg length reached (the target when the limits allow it).
    pub waist_ratio: f64,
    /// Waist (base) pitch reached, rad (0 when the limits allow it).
    pub waist_pitch: f64,
    /// Ankle x of the second foot minus the support foot's, m: the target's stance, or its mirror when the
    /// limits let the second foot only trail.
    pub stance: f64,
}

/// The derived configuration, or why it cannot be derived. Needs a floating-base model with feet; `contacts`
/// support first. Feet and CoM are hard tasks; hip height and waist pitch soft ones (met when the limits allow,
/// else as close as the limits let them, in the null space of the hard ones). Knee bends of both signs are
/// tried on each leg (an imported robot's knee may bend either way), then starts spread over the limits; the
/// start that meets the hard tasks and comes closest to the soft ones wins. When no leg configuration puts the
/// second foot `stance` ahead, it is tried `stance` behind (limits that let one foot only lead, as
/// simple_humanoid's); [`Derived::stance`] says which.
pub fn derive(model: &Model, contacts: &[Contact], t: &DeriveTargets) -> Result<Derived, String> {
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
    let mut found = search(model, &mut d, &chains, leg, contacts, t);
    let mut stance = t.stance;
    if found.0 > TOLERANCE && contacts.len() == 2 && t.stance != 0.0 {
        let mirrored = search(model, &mut d, &chains, leg, contacts, &DeriveTargets { stance: -t.stance, ..*t });
        if mirrored.0 <= TOLERANCE {
            (found, stance) = (mirrored, -t.stance);
        }
    }
    let (hard, mut q) = found;
    if hard > TOLERANCE {
        return Err(format!(
            "no leg configuration inside the joint limits (margin {LIMIT_MARGIN} rad) puts both feet flat \
             {:.3} m apart with the CoM over the support (task residual {hard:.2e}{}); change \
             posture.stance_length or posture.waist_ratio, or give the joint angles",
            t.stance.abs(),
            at_limits(model, &chains, &q)
        ));
    }
    place_on_ground(model, &mut q, Some(support));
    kinematics::forward_kinematics(model, &mut d, &q);
    Ok(Derived {
        waist_ratio: hip_ratio(model, &d, &chains, leg),
        waist_pitch: d.angle[model.parent[chains[0][0]]],
        stance,
        q,
    })
}

/// Every start of one derivation (structured, then scattered until one meets the hard tasks): the largest hard
/// residual of the best and its configuration.
fn search(
    model: &Model,
    d: &mut Data,
    chains: &[Vec<usize>; 2],
    leg: f64,
    contacts: &[Contact],
    t: &DeriveTargets,
) -> (f64, Vec<f64>) {
    let support = &contacts[0];
    let bend = 2.0 * t.waist_ratio.clamp(-1.0, 1.0).acos();
    let mut best: Option<(f64, f64, Vec<f64>)> = None;
    // Knee bends of both signs per leg, and straight legs (for limits that allow no usual bend).
    let starts = [[1.0, 1.0], [-1.0, -1.0], [1.0, -1.0], [-1.0, 1.0], [0.0, 0.0]];
    let structured: Vec<Vec<f64>> = starts.iter().map(|&signs| start(model, d, chains, bend, signs)).collect();
    let scattered = (1..=SCATTERED).map(|k| scattered_start(model, chains, k));
    for (n, mut q) in structured.into_iter().chain(scattered).enumerate() {
        if n >= starts.len() && best.as_ref().is_some_and(|b| b.0 <= TOLERANCE) {
            break;
        }
        place_on_ground(model, &mut q, Some(support));
        let task = Task::new(model, chains, support, contacts.len(), t, leg, &q);
        let (hard, soft) = task.run(d, &mut q);
        if hard.is_finite()
            && best
                .as_ref()
                .is_none_or(|b| (hard > TOLERANCE, soft) < (b.0 > TOLERANCE, b.1))
        {
            best = Some((hard, soft, q));
        }
    }
    let (hard, _, q) = best.unwrap_or((f64::INFINITY, 0.0, crate::dynamics::neutral(model)));
    (hard, q)
}

/// The leg joints of `q` at their derivation bounds, as "; at their limits: NAME lower|upper V rad, …" (the
/// joint's own limit; empty when none is).
fn at_limits(model: &Model, chains: &[Vec<usize>; 2], q: &[f64]) -> String {
    let names: Vec<String> = chains
        .iter()
        .flatten()
        .filter_map(|&i| {
            let (lo, hi) = bounds(model, i);
            let side = if q[i] <= lo + 1e-9 {
                ("lower", model.lower[i])
            } else if q[i] >= hi - 1e-9 {
                ("upper", model.upper[i])
            } else {
                return None;
            };
            Some(format!("{} {} {:.3} rad", model.joint_name[i], side.0, side.1))
        })
        .collect();
    if names.is_empty() {
        String::new()
    } else {
        format!("; at their limits: {}", names.join(", "))
    }
}

/// Whether a flat-foot gait at a constant waist height can carry the hips over the feet: the mid-stance (both
/// ankles at the same x under the hips, feet flat, the CoM over them) derived with the hips at most at
/// `waist_ratio` of the leg length (the posture's: the gait holds the waist height). `Err` names the joints at
/// their limits or the height the hips would need.
pub fn midstance(model: &Model, contacts: &[Contact], waist_ratio: f64) -> Result<(), String> {
    let what = "the hips cannot pass over the feet at the posture's waist height (mid-stance: both ankles \
                under the hips, feet flat)";
    let mut d = Data::new(model);
    let (Some((chains, leg)), Some(support)) = (legs(model, &mut d), contacts.first()) else {
        return Err(format!("{what}: the model has no legs or the posture no support"));
    };
    let t = DeriveTargets { waist_ratio, stance: 0.0, lift: 0.0 };
    let (hard, mut q) = search(model, &mut d, &chains, leg, &contacts[..contacts.len().min(2)], &t);
    if hard > TOLERANCE {
        let limits = at_limits(model, &chains, &q);
        return Err(format!("{what} (task residual {hard:.2e}{limits})"));
    }
    place_on_ground(model, &mut q, Some(support));
    kinematics::forward_kinematics(model, &mut d, &q);
    let reached = hip_ratio(model, &d, &chains, leg);
    if reached > waist_ratio + 1e-3 {
        return Err(format!(
            "{what}: the hips would have to rise to {reached:.3} of the leg length (the posture's {waist_ratio:.3})"
        ));
    }
    Ok(())
}

/// Hip-joint height above the lowest contact point over the leg length, at the kinematics in `d`.
fn hip_ratio(model: &Model, d: &Data, chains: &[Vec<usize>; 2], leg: f64) -> f64 {
    let hip = chains[0][0];
    let sole = model
        .contact_point_indices()
        .map(|p| d.point_position(model, p)[1])
        .fold(f64::INFINITY, f64::min);
    (d.body_point(model.parent[hip], model.joint_origin[hip])[1] - sole) / leg
}

/// The start of one derivation: every knee (the leg joint nearest the middle of the hip–ankle span) bent by
/// `bend` times its leg's sign, hip and ankle by −bend/2 each, all within [`bounds`].
fn start(model: &Model, d: &Data, chains: &[Vec<usize>; 2], bend: f64, signs: [f64; 2]) -> Vec<f64> {
    let mut q = crate::dynamics::neutral(model);
    for (chain, sign) in chains.iter().zip(signs) {
        if let Some(k) = knee(model, d, chain) {
            let clamp = |i: usize, v: f64| {
                let (lo, hi) = bounds(model, i);
                v.clamp(lo, hi)
            };
            q[k] = clamp(k, sign * bend);
            q[chain[0]] = clamp(chain[0], -0.5 * q[k]);
            let a = chain[chain.len() - 1];
            q[a] = clamp(a, -0.5 * q[k]);
        }
    }
    q
}

/// Starts spread over the leg joints' bounds, tried when no structured start meets the hard tasks (limits that
/// allow only unusual legs, e.g. simple_humanoid's ankles that cannot dorsiflex).
const SCATTERED: usize = 48;

/// The `k`-th scattered start: every leg joint at the `k`-th point of a Halton sequence (one prime base per
/// joint) over its [`bounds`], the other joints at rest. Deterministic, so a derivation is reproducible.
fn scattered_start(model: &Model, chains: &[Vec<usize>; 2], k: usize) -> Vec<f64> {
    const PRIMES: [usize; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];
    let halton = |mut i: usize, b: usize| {
        let (mut f, mut x) = (1.0, 0.0);
        while i > 0 {
            f /= b as f64;
            x += f * (i % b) as f64;
            i /= b;
        }
        x
    };
    let mut q = crate::dynamics::neutral(model);
    for (n, &i) in chains.iter().flatten().enumerate() {
        let (lo, hi) = bounds(model, i);
        q[i] = lo + (hi - lo) * halton(k, PRIMES[n % PRIMES.len()]);
    }
    q
}

/// The tasks of one derivation (world frame). Hard rows: 0–2 support ankle x, z and foot pitch, 3–5 the other
/// ankle, 6 CoM x over the support's middle; soft rows: 7 hip-joint height, 8 waist pitch.
struct Task<'a> {
    model: &'a Model,
    side: [usize; 2],
    targets: [[f64; 3]; 2],
    double: bool,
    hip: usize,
    hip_z: f64,
    free: Vec<usize>,
}

impl<'a> Task<'a> {
    fn new(
        model: &'a Model,
        chains: &[Vec<usize>; 2],
        support: &Contact,
        n_contacts: usize,
        t: &DeriveTargets,
        leg: f64,
        q: &[f64],
    ) -> Self {
        let feet = model.feet.expect("feet");
        let s = support.side.index();
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, q);
        let a0 = d.origin[feet[s].foot];
        let sole0 = d.point_position(model, feet[s].ball)[1];
        let lift = if n_contacts == 2 { 0.0 } else { t.lift };
        Task {
            model,
            side: [s, 1 - s],
            targets: [[a0[0], a0[1], 0.0], [a0[0] + t.stance, a0[1] + lift, 0.0]],
            double: n_contacts == 2,
            hip: chains[0][0],
            hip_z: sole0 + t.waist_ratio * leg,
            free: (0..model.nv)
                .filter(|&i| !model.actuated[i] || chains.iter().any(|c| c.contains(&i)))
                .collect(),
        }
    }

    /// The task residuals `r` and their Jacobian `j` (all dofs) at the kinematics in `d`.
    fn residuals(&self, d: &mut Data, r: &mut DVector<f64>, j: &mut DMatrix<f64>, jc: &mut DMatrix<f64>) {
        let (model, feet) = (self.model, self.model.feet.expect("feet"));
        for (k, &side) in self.side.iter().enumerate() {
            let (b, tg, row) = (feet[side].foot, self.targets[k], 3 * k);
            r[row] = d.origin[b][0] - tg[0];
            r[row + 1] = d.origin[b][1] - tg[1];
            r[row + 2] = d.angle[b] - tg[2];
            jacobian::point_jacobian(model, d, b, [0.0, 0.0], true, row, j);
        }
        let centre = |d: &Data, side: usize| {
            let f = feet[side];
            0.5 * (d.point_position(model, f.heel)[0] + d.point_position(model, f.toe_tip)[0])
        };
        let [s, o] = self.side;
        let support_x = if self.double {
            0.5 * (centre(d, s) + centre(d, o))
        } else {
            centre(d, s)
        };
        r[6] = com::center_of_mass(model, d)[0] - support_x;
        com::com_jacobian(model, d, jc);
        let (p, local) = (model.parent[self.hip], model.joint_origin[self.hip]);
        r[7] = d.body_point(p, local)[1] - self.hip_z;
        r[8] = d.angle[p];
        // Rows 6–8: the hip point's (x, z, pitch of the waist body carrying it), then row 6 replaced by the CoM's.
        jacobian::point_jacobian(model, d, p, local, true, 6, j);
        for c in 0..model.nv {
            j[(6, c)] = jc[(0, c)];
        }
    }

    /// Prioritised Levenberg–Marquardt from `q`: the hard rows by a damped least-squares step, the soft rows in
    /// their null space; a joint pushed past its bounds is clamped and held there (an active set). A step that
    /// raises the hard residual's norm is halved (up to [`BACKTRACKS`] times; the soft rows may then move only
    /// while the hard ones stay met), so that a far start descends instead of wandering. Returns the largest hard
    /// residual and the soft residual |Δz_hip| + |waist pitch| (m + rad) at the end.
    fn run(&self, d: &mut Data, q: &mut [f64]) -> (f64, f64) {
        let model = self.model;
        let mut at = Eval::new(model);
        let mut trial = Eval::new(model);
        let mut qt = q.to_vec();
        self.eval(d, q, &mut at);
        for _ in 0..ITERATIONS {
            if at.hard < TOLERANCE && at.soft < TOLERANCE {
                break;
            }
            let Some((free, steps)) = self.active_step(&at.j, &at.r, q, at.hard) else {
                break;
            };
            let mut accepted = false;
            // The prioritised step first; when every halving of it raises the hard residual, the hard step alone.
            'steps: for mut dq in steps {
                // Short steps (at most MAX_STEP rad or m), so that a far start does not slam joints into limits.
                let big = dq.amax();
                if big > MAX_STEP {
                    dq *= MAX_STEP / big;
                }
                for _ in 0..BACKTRACKS {
                    qt.copy_from_slice(q);
                    for (k, &i) in free.iter().enumerate() {
                        qt[i] += dq[k];
                        let (lo, hi) = bounds(model, i);
                        qt[i] = qt[i].clamp(lo, hi);
                    }
                    self.eval(d, &qt, &mut trial);
                    if trial.norm <= at.norm || trial.hard < 0.5 * TOLERANCE {
                        accepted = true;
                        break 'steps;
                    }
                    dq *= 0.5;
                }
            }
            if !accepted {
                break;
            }
            q.copy_from_slice(&qt);
            std::mem::swap(&mut at, &mut trial);
        }
        (at.hard, at.soft)
    }

    /// Evaluates the tasks at `q` into `e` (kinematics in `d`).
    fn eval(&self, d: &mut Data, q: &[f64], e: &mut Eval) {
        kinematics::forward_kinematics(self.model, d, q);
        self.residuals(d, &mut e.r, &mut e.j, &mut e.jc);
        e.hard = e.r.rows(0, HARD).amax();
        e.norm = e.r.rows(0, HARD).norm();
        e.soft = e.r[7].abs() + e.r[8].abs();
    }

    /// The step on the joints free to move: a joint at a bound that the step would push further out is held
    /// for this step and the step recomputed without it (an active set, rebuilt every iteration).
    fn active_step(
        &self,
        j: &DMatrix<f64>,
        r: &DVector<f64>,
        q: &[f64],
        hard: f64,
    ) -> Option<(Vec<usize>, [DVector<f64>; 2])> {
        let mut free = self.free.clone();
        loop {
            let steps = prioritised_step(j, r, &free, hard)?;
            let dq = &steps[0];
            let held: Vec<usize> = free
                .iter()
                .enumerate()
                .filter(|&(k, &i)| {
                    let (lo, hi) = bounds(self.model, i);
                    (q[i] <= lo && dq[k] < 0.0) || (q[i] >= hi && dq[k] > 0.0)
                })
                .map(|(_, &i)| i)
                .collect();
            if held.is_empty() {
                return Some((free, steps));
            }
            free.retain(|i| !held.contains(i));
        }
    }
}

/// The tasks at one configuration: residuals, their Jacobian (and the CoM Jacobian's workspace), the largest
/// and the norm of the hard residuals, and the soft residual.
struct Eval {
    r: DVector<f64>,
    j: DMatrix<f64>,
    jc: DMatrix<f64>,
    hard: f64,
    norm: f64,
    soft: f64,
}

impl Eval {
    fn new(model: &Model) -> Self {
        Eval {
            r: DVector::zeros(ROWS),
            j: DMatrix::zeros(ROWS, model.nv),
            jc: DMatrix::zeros(2, model.nv),
            hard: f64::INFINITY,
            norm: f64::INFINITY,
            soft: f64::INFINITY,
        }
    }
}

/// Halvings of a step that raises the hard residual before the derivation stops at a local minimum.
const BACKTRACKS: usize = 12;
/// Rows of a derivation that must be met (both feet, CoM).
const HARD: usize = 7;
/// Largest change of one coordinate in one iteration, rad or m.
const MAX_STEP: f64 = 0.1;
/// Iterations of one derivation start.
const ITERATIONS: usize = 600;

/// One prioritised step on the `free` columns: Δ₁ = −J_hᵀ(J_hJ_hᵀ + λI)⁻¹ r_h (λ grows with the residual), then
/// the soft rows through B = J_s N (N the hard rows' damped null-space projector): Δ₂ = Bᵀ(BBᵀ + μI)⁻¹(−r_s −
/// J_s Δ₁). Returns [Δ₁ + Δ₂, Δ₁] (the second a descent direction of |r_h|² alone); `None` when a factorisation
/// fails.
fn prioritised_step(j: &DMatrix<f64>, r: &DVector<f64>, free: &[usize], hard: f64) -> Option<[DVector<f64>; 2]> {
    let n = free.len();
    let jh = DMatrix::from_fn(HARD, n, |a, b| j[(a, free[b])]);
    let js = DMatrix::from_fn(ROWS - HARD, n, |a, b| j[(HARD + a, free[b])]);
    let (rh, rs) = (r.rows(0, HARD).into_owned(), r.rows(HARD, ROWS - HARD).into_owned());
    let mut a = &jh * jh.transpose();
    for k in 0..HARD {
        a[(k, k)] += 1e-12 + 1e-3 * hard * hard;
    }
    let ca = a.cholesky()?;
    let dq1 = -(jh.transpose() * ca.solve(&rh));
    let nproj = DMatrix::identity(n, n) - jh.transpose() * ca.solve(&jh);
    let b = &js * &nproj;
    let mut c = &b * b.transpose();
    for k in 0..ROWS - HARD {
        c[(k, k)] += 1e-6;
    }
    let dq2 = b.transpose() * c.cholesky()?.solve(&(-rs - &js * &dq1));
    let full = &dq1 + dq2;
    Some([full, dq1])
}

/// The leg length L used by [`DeriveTargets::waist_ratio`]: the hip joint's height above the soles with every
/// joint at its rest angle, m; `None` for a model without feet or leg joints.
pub fn leg_length(model: &Model) -> Option<f64> {
    legs(model, &mut Data::new(model)).map(|(_, l)| l)
}
