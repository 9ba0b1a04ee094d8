//! `posture-opt model show`: bodies, joints, feet and sole, head, totals and the gait defaults derived from the
//! model's size, as text (columns as wide as the longest name) or JSON.

use posture_opt::model::{JointKind, Model, NONE};
use serde_json::{json, Value};
use std::fmt::Write as _;

/// Prints the model's bodies, joints, feet, head, totals and derived gait defaults, as text or JSON.
pub fn run(model: &str, as_json: bool) -> anyhow::Result<()> {
    let m = Model::load(model)?;
    posture_opt::dynamics::check_standing(&m)?;
    let mass = m.total_mass();
    let height = posture_opt::dynamics::standing_height(&m);
    let derived = derived_defaults(&m)?;
    if as_json {
        return super::emit(&json_text(&m, mass, height, &derived)?);
    }
    let mut o = String::new();
    let _ = writeln!(
        o,
        "model {} ({}): {} dof, {} actuated",
        m.name,
        m.source,
        m.nv,
        m.n_actuated()
    );
    if let Some(imp) = &m.spec.import {
        let _ = writeln!(
            o,
            "imported from {} (URDF robot {:?}, base link {}; forward {}, up {} of its root frame)",
            imp.file, imp.robot, imp.base_link, imp.forward, imp.up
        );
    }
    let _ = writeln!(o);
    tables(&m, &mut o);
    feet_and_head(&m, &mut o);
    let _ = writeln!(o, "total mass       {mass:.1} kg");
    let _ = writeln!(o, "standing height  {height:.2} m");
    derived_text(&derived, &mut o);
    if !m.spec.assumptions.is_empty() {
        let _ = writeln!(o);
        let _ = writeln!(o, "assumptions:");
        for a in &m.spec.assumptions {
            let _ = writeln!(o, "  - {a}");
        }
    }
    super::emit(&o)
}

/// The `--json` document.
fn json_text(m: &Model, mass: f64, height: f64, derived: &Derived) -> anyhow::Result<String> {
    let bodies: Vec<_> = (0..m.nv)
        .filter(|&i| m.real_body[i])
        .map(|i| json!({"name": m.body_name[i], "length_m": m.length[i], "mass_kg": m.mass[i], "com_m": m.com[i], "inertia_kgm2": m.inertia[i], "tip_m": m.tip[i]}))
        .collect();
    let joints: Vec<_> = (0..m.nv)
        .map(|i| {
            json!({
                "q_index": i, "name": m.joint_name[i],
                "type": match m.joint_kind[i] { JointKind::Revolute => "revolute", JointKind::Prismatic(_) => "prismatic" },
                "parent": parent_name(m, i), "child": m.body_name[i], "actuated": m.actuated[i],
                "paper_number": m.paper_number[i],
                "lower": finite_or_null(m.lower[i]), "upper": finite_or_null(m.upper[i]),
                "effort_nm": finite_or_null(m.effort[i]), "damping": m.damping[i],
            })
        })
        .collect();
    let points: Vec<_> = m
        .points
        .iter()
        .map(|p| json!({"name": p.name, "body": m.body_name[p.body], "position_m": p.local}))
        .collect();
    let out = json!({
        "name": m.name, "source": m.source, "nv": m.nv, "actuated": m.n_actuated(),
        "total_mass_kg": mass, "standing_height_m": height, "gravity": m.gravity,
        "bodies": bodies, "joints": joints, "points": points, "feet": feet_json(m), "head": head_json(m),
        "derived_defaults": derived.1, "leg_length_m": derived.0.map(|d| d.0),
        "assumptions": m.spec.assumptions,
    });
    Ok(serde_json::to_string_pretty(&out)? + "\n")
}

/// Leg length, s_L and s_M (`None` for a model without legs), and the `path = value` defaults a problem on this
/// model gets where it does not set them (empty for the bundled humanoid, the reference).
type Derived = (Option<(f64, f64, f64)>, Vec<String>);

fn derived_defaults(m: &Model) -> anyhow::Result<Derived> {
    use posture_opt::problem::{derived, ProblemSpec};
    let Some((sl, sm, _)) = derived::scales(m) else {
        return Ok((None, Vec::new()));
    };
    let leg = derived::leg_length(m).unwrap_or(f64::NAN);
    let mut spec: ProblemSpec = serde_json::from_value(json!({"name": "model-show"}))?;
    Ok((Some((leg, sl, sm)), derived::apply(m, &json!({}), &mut spec)))
}

fn derived_text((scales, lines): &Derived, o: &mut String) {
    let Some((leg, sl, sm)) = scales else { return };
    let _ = writeln!(o);
    if lines.is_empty() {
        let _ = writeln!(
            o,
            "gait defaults: the built-in ones (leg length {leg:.3} m: this is the reference robot they were tuned on)"
        );
        return;
    }
    let _ = writeln!(
        o,
        "gait defaults derived from the model (leg length {leg:.3} m, s_L = {sl:.3}, s_M = {sm:.3}; a problem file's own values win):"
    );
    for l in lines {
        let _ = writeln!(o, "  {l}");
    }
}

fn parent_name(m: &Model, i: usize) -> &str {
    if m.parent[i] == NONE {
        "world"
    } else {
        m.body_name[m.parent[i]].as_str()
    }
}

/// The body and joint tables, each column as wide as its longest entry.
fn tables(m: &Model, o: &mut String) {
    let bodies: Vec<usize> = (0..m.nv).filter(|&i| m.real_body[i]).collect();
    let wb = (0..m.nv).map(|i| m.body_name[i].len()).chain([5]).max().unwrap_or(5);
    let wj = m.joint_name.iter().map(|n| n.len()).chain([5]).max().unwrap_or(5);
    let _ = writeln!(
        o,
        "{:<wb$} {:>8} {:>8} {:>17} {:>12} {:>17}",
        "body", "l [m]", "m [kg]", "com [m]", "I [kg m2]", "tip [m]"
    );
    for &i in &bodies {
        let _ = writeln!(
            o,
            "{:<wb$} {:>8.3} {:>8.3} {:>17} {:>12.6} {:>17}",
            m.body_name[i],
            m.length[i],
            m.mass[i],
            fmt2(m.com[i]),
            m.inertia[i],
            fmt2(m.tip[i])
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:>2} {:<wj$} {:<9} {:<wb$} {:<wb$} {:>5} {:>16} {:>8} {:>6}",
        "q", "joint", "type", "parent", "child", "paper", "limits [rad|m]", "τmax", "d"
    );
    for i in 0..m.nv {
        let kind = match m.joint_kind[i] {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic(_) => "prismatic",
        };
        let limits = if m.lower[i].is_finite() {
            format!("[{:.2}, {:.2}]", m.lower[i], m.upper[i])
        } else {
            "free".into()
        };
        let eff = if m.effort[i].is_finite() {
            format!("{:.0}", m.effort[i])
        } else {
            "base".into()
        };
        let num = m.paper_number[i].map(|n| n.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            o,
            "{i:>2} {:<wj$} {kind:<9} {:<wb$} {:<wb$} {num:>5} {limits:>16} {eff:>8} {:>6.2}",
            m.joint_name[i],
            parent_name(m, i),
            m.body_name[i],
            m.damping[i]
        );
    }
    let _ = writeln!(o);
}

/// Feet (body, toe segment, contact points and sole) and head (body, task point).
fn feet_and_head(m: &Model, o: &mut String) {
    if let Some(feet) = m.feet {
        let _ = writeln!(o, "feet (points [x, z] in the foot's frame, origin at the ankle):");
        for (side, f) in ["right", "left"].iter().zip(feet) {
            let p = |k: usize| format!("{} {}", m.points[k].name, fmt2(m.points[k].local));
            let toe = if f.has_toe() {
                format!("toe segment {}", m.body_name[f.toe])
            } else {
                "rigid (no toe joint)".into()
            };
            let (heel, tip) = (m.points[f.heel].local, sole_tip(m, f));
            let _ = writeln!(
                o,
                "  {side:<5} foot {}, {toe}; heel {}, ball {}, toe tip {} {}; sole {:.3} m long, {:.3} m below the ankle",
                m.body_name[f.foot],
                p(f.heel),
                p(f.ball),
                m.points[f.toe_tip].name,
                fmt2(tip),
                tip[0] - heel[0],
                -heel[1]
            );
        }
    }
    if let Some((b, p)) = m.head {
        let _ = writeln!(
            o,
            "head: body {}, task point {} {} m in its frame",
            m.body_name[b],
            m.points[p].name,
            fmt2(m.points[p].local)
        );
    }
    let _ = writeln!(o);
}

/// The toe tip in the foot's frame (through the toe joint at q = 0 for a foot with a toe segment).
fn sole_tip(m: &Model, f: posture_opt::model::Foot) -> [f64; 2] {
    let t = m.points[f.toe_tip].local;
    if f.has_toe() {
        let o = m.joint_origin[f.toe];
        [o[0] + t[0], o[1] + t[1]]
    } else {
        t
    }
}

fn feet_json(m: &Model) -> Value {
    let Some(feet) = m.feet else { return Value::Null };
    let foot = |f: posture_opt::model::Foot| {
        json!({"foot": m.body_name[f.foot], "toe": f.has_toe().then(|| m.body_name[f.toe].clone()),
               "heel": m.points[f.heel].name, "ball": m.points[f.ball].name, "toe_tip": m.points[f.toe_tip].name,
               "sole_length_m": sole_tip(m, f)[0] - m.points[f.heel].local[0],
               "sole_below_ankle_m": -m.points[f.heel].local[1]})
    };
    json!({"right": foot(feet[0]), "left": foot(feet[1])})
}

fn head_json(m: &Model) -> Value {
    match m.head {
        Some((b, p)) => json!({"body": m.body_name[b], "point": m.points[p].name, "position_m": m.points[p].local}),
        None => Value::Null,
    }
}

fn fmt2(v: [f64; 2]) -> String {
    format!("[{:.3}, {:.3}]", v[0], v[1])
}

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}
