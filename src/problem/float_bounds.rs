//! Physical ranges of the problem's positions, lengths, angles and accelerations, checked at load (exit 2, the
//! field and the range named) so that no value reaches the numerics that makes them overflow or loop (issue 24:
//! `optimize.head.height = 1e308` made `solve` busy-loop, `analyze` exit 4 and `simulate` blame another field).
//! The other checks of each field (finite, ≥ 0, ordered) are the sections' own `validate`.

use super::bounds::MAX_GAIN;
use super::ProblemSpec;
use crate::error::{Error, Result};

/// Largest magnitude of a length of the problem (heights, step lengths, clearances, margins), m: ten times the
/// longest body a model may have.
pub const MAX_LENGTH: f64 = 1000.0;
/// Largest magnitude of a horizontal position (the support foot, the gait's start, the ladder's start), m.
pub const MAX_POSITION: f64 = 1e4;
/// Largest magnitude of a joint angle or pitch, rad.
pub const MAX_ANGLE: f64 = 100.0;
/// Largest magnitude of a CoM acceleration of the ZMP constraint, m/s².
pub const MAX_ACCELERATION: f64 = 1e4;
/// Largest solver tolerance or finite-difference step, m or rad.
pub const MAX_TOLERANCE: f64 = 1.0;
/// Largest initial trust radius of the SQP, m or rad.
pub const MAX_TRUST_RADIUS: f64 = 100.0;
/// Largest `index.scale` (the paper's is 100; DRMSI grows as its square).
pub const MAX_INDEX_SCALE: f64 = 1e6;
/// Largest contact stiffness (normal and tangential), N/m: 1000 times the default.
pub const MAX_CONTACT_STIFFNESS: f64 = 1e9;
/// Largest contact damping (normal and tangential), N·s/m.
pub const MAX_CONTACT_DAMPING: f64 = 1e7;
/// Largest joint PD stiffness k_p, N·m/rad: over 1000 times the defaults (1e30 made `simulate` blow up, exit 4).
pub const MAX_PD_STIFFNESS: f64 = 1e7;
/// Largest joint PD damping k_d, N·m·s/rad.
pub const MAX_PD_DAMPING: f64 = 1e5;

pub use crate::error::num as short;

/// A bounded field: its JSON path, its value, the largest magnitude allowed and the unit.
type Field = (String, f64, f64, &'static str);

/// Checks every bounded float field of `spec`.
pub fn check(spec: &ProblemSpec, file: &str) -> Result<()> {
    let mut fields = fixed_fields(spec);
    listed_fields(spec, &mut fields);
    for (f, v, max, unit) in fields {
        if !(v.is_finite() && v.abs() <= max) {
            return Err(Error::invalid(
                file,
                f,
                format!("must be in [-{}, {}] {unit} (got {})", short(max), short(max), short(v)),
            ));
        }
    }
    Ok(())
}

/// The fields every problem has.
fn fixed_fields(spec: &ProblemSpec) -> Vec<Field> {
    let (o, g, t) = (&spec.optimize, &spec.gait, &spec.terrain);
    let (s, c) = (&o.solver, &spec.simulation.contact);
    vec![
        (
            "optimize.waist_height.lower".into(),
            o.waist_height.lower,
            MAX_LENGTH,
            "m",
        ),
        (
            "optimize.waist_height.upper".into(),
            o.waist_height.upper,
            MAX_LENGTH,
            "m",
        ),
        ("optimize.zmp.margin".into(), o.zmp.margin, MAX_LENGTH, "m"),
        (
            "optimize.stance.support_x".into(),
            o.stance.support_x,
            MAX_POSITION,
            "m",
        ),
        (
            "optimize.stance.swing_clearance".into(),
            o.stance.swing_clearance,
            MAX_LENGTH,
            "m",
        ),
        ("terrain.tread".into(), t.tread, MAX_LENGTH, "m"),
        ("terrain.start".into(), t.start, MAX_POSITION, "m"),
        ("gait.step_length".into(), g.step_length, MAX_LENGTH, "m"),
        ("gait.start_x".into(), g.start_x, MAX_POSITION, "m"),
        ("gait.swing_clearance".into(), g.swing_clearance, MAX_LENGTH, "m"),
        ("gait.edge_margin".into(), g.edge_margin, MAX_LENGTH, "m"),
        ("gait.step_range[0]".into(), g.step_range[0], MAX_LENGTH, "m"),
        ("gait.step_range[1]".into(), g.step_range[1], MAX_LENGTH, "m"),
        (
            "optimize.solver.step_tolerance".into(),
            s.step_tolerance,
            MAX_TOLERANCE,
            "m or rad",
        ),
        (
            "optimize.solver.feasibility_tolerance".into(),
            s.feasibility_tolerance,
            MAX_TOLERANCE,
            "m or rad",
        ),
        ("optimize.solver.fd_step".into(), s.fd_step, MAX_TOLERANCE, "m or rad"),
        (
            "optimize.solver.trust_radius".into(),
            s.trust_radius,
            MAX_TRUST_RADIUS,
            "m or rad",
        ),
        ("optimize.solver.start_spread".into(), s.start_spread, MAX_ANGLE, "rad"),
        ("index.scale".into(), spec.index.scale, MAX_INDEX_SCALE, "(no unit)"),
        (
            "simulation.contact.stiffness".into(),
            c.stiffness,
            MAX_CONTACT_STIFFNESS,
            "N/m",
        ),
        (
            "simulation.contact.tangential_stiffness".into(),
            c.tangential_stiffness,
            MAX_CONTACT_STIFFNESS,
            "N/m",
        ),
        (
            "simulation.contact.damping".into(),
            c.damping,
            MAX_CONTACT_DAMPING,
            "N·s/m",
        ),
        (
            "simulation.contact.tangential_damping".into(),
            c.tangential_damping,
            MAX_CONTACT_DAMPING,
            "N·s/m",
        ),
        ("simulation.contact.friction".into(), c.friction, 10.0, "(no unit)"),
        ("simulation.contact.slip_speed".into(), c.slip_speed, 10.0, "m/s"),
    ]
}

/// The optional fields and the entries of lists and maps (seeds, posture joints).
fn listed_fields(spec: &ProblemSpec, fields: &mut Vec<Field>) {
    let (o, p) = (&spec.optimize, &spec.posture);
    for (f, v, max) in [
        ("optimize.head.height", o.head.height, MAX_LENGTH),
        ("optimize.head.x", o.head.x, MAX_POSITION),
        ("optimize.stance.step_length", o.stance.step_length, MAX_LENGTH),
    ] {
        if let Some(v) = v {
            fields.push((f.into(), v, max, "m"));
        }
    }
    for (k, a) in o.zmp.com_acceleration.iter().enumerate() {
        fields.push((
            format!("optimize.zmp.com_acceleration[{k}]"),
            *a,
            MAX_ACCELERATION,
            "m/s²",
        ));
    }
    for (k, s) in o.solver.seeds.iter().enumerate() {
        if let Some(w) = s.waist_height {
            fields.push((format!("optimize.solver.seeds[{k}].waist_height"), w, MAX_LENGTH, "m"));
        }
        for (n, v) in &s.joints {
            fields.push((format!("optimize.solver.seeds[{k}].joints.{n}"), *v, MAX_ANGLE, "rad"));
        }
    }
    for (n, v) in &p.joints {
        fields.push((format!("posture.joints.{n}"), *v, MAX_ANGLE, "rad"));
    }
    for (n, v) in &p.joints_deg {
        fields.push((format!("posture.joints_deg.{n}"), *v, MAX_ANGLE.to_degrees(), "deg"));
    }
    let k = &spec.simulation.control;
    let groups = [
        ("leg", k.leg),
        ("toe", k.toe),
        ("trunk", k.trunk),
        ("neck", k.neck),
        ("arm", k.arm),
    ];
    let named = k.joints.iter().map(|(n, pd)| (format!("joints.{n}"), *pd));
    for (g, [kp, kd]) in groups.iter().map(|(g, pd)| (g.to_string(), *pd)).chain(named) {
        fields.push((format!("simulation.control.{g}[0]"), kp, MAX_PD_STIFFNESS, "N·m/rad"));
        fields.push((format!("simulation.control.{g}[1]"), kd, MAX_PD_DAMPING, "N·m·s/rad"));
    }
    if let Some(g) = k.design_gain {
        fields.push(("simulation.control.design_gain".into(), g, MAX_GAIN, "N/m"));
    }
    if let Some(b) = &p.base {
        fields.push(("posture.base.x".into(), b.x, MAX_POSITION, "m"));
        fields.push(("posture.base.z".into(), b.z, MAX_LENGTH, "m"));
        fields.push(("posture.base.pitch".into(), b.pitch, MAX_ANGLE, "rad"));
    }
}
