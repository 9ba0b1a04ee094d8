//! `posture-opt model show`: bodies, joints and totals.

use posture_opt::model::{JointKind, Model, NONE};
use serde_json::json;
use std::fmt::Write as _;

/// Prints the model's bodies, joints and totals, as text or JSON.
pub fn run(model: &str, as_json: bool) -> anyhow::Result<()> {
    let mut o = String::new();
    let m = Model::load(model)?;
    posture_opt::dynamics::check_standing(&m)?;
    let mass = m.total_mass();
    let height = posture_opt::dynamics::standing_height(&m);
    if as_json {
        let bodies: Vec<_> = (0..m.nv)
            .filter(|&i| m.real_body[i])
            .map(|i| json!({"name": m.body_name[i], "length_m": m.length[i], "mass_kg": m.mass[i], "com_m": m.com[i], "inertia_kgm2": m.inertia[i], "tip_m": m.tip[i]}))
            .collect();
        let joints: Vec<_> = (0..m.nv)
            .map(|i| {
                json!({
                    "q_index": i, "name": m.joint_name[i],
                    "type": match m.joint_kind[i] { JointKind::Revolute => "revolute", JointKind::Prismatic(_) => "prismatic" },
                    "parent": if m.parent[i] == NONE { "world".to_string() } else { m.body_name[m.parent[i]].clone() },
                    "child": m.body_name[i], "actuated": m.actuated[i], "paper_number": m.paper_number[i],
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
            "bodies": bodies, "joints": joints, "points": points, "assumptions": m.spec.assumptions,
        });
        let _ = writeln!(o, "{}", serde_json::to_string_pretty(&out)?);
        return super::emit(&o);
    }
    let _ = writeln!(
        o,
        "model {} ({}): {} dof, {} actuated",
        m.name,
        m.source,
        m.nv,
        m.n_actuated()
    );
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:<14} {:>8} {:>8} {:>17} {:>12} {:>17}",
        "body", "l [m]", "m [kg]", "com [m]", "I [kg m2]", "tip [m]"
    );
    for i in (0..m.nv).filter(|&i| m.real_body[i]) {
        let _ = writeln!(
            o,
            "{:<14} {:>8.3} {:>8.3} {:>17} {:>12.6} {:>17}",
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
        "{:>2} {:<13} {:<9} {:<13} {:<13} {:>5} {:>16} {:>8} {:>6}",
        "q", "joint", "type", "parent", "child", "paper", "limits [rad|m]", "τmax", "d"
    );
    for i in 0..m.nv {
        let kind = match m.joint_kind[i] {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic(_) => "prismatic",
        };
        let parent = if m.parent[i] == NONE {
            "world"
        } else {
            m.body_name[m.parent[i]].as_str()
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
            "{i:>2} {:<13} {kind:<9} {parent:<13} {:<13} {num:>5} {limits:>16} {eff:>8} {:>6.2}",
            m.joint_name[i], m.body_name[i], m.damping[i]
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "total mass       {mass:.1} kg");
    let _ = writeln!(o, "standing height  {height:.2} m");
    if !m.spec.assumptions.is_empty() {
        let _ = writeln!(o);
        let _ = writeln!(o, "assumptions:");
        for a in &m.spec.assumptions {
            let _ = writeln!(o, "  - {a}");
        }
    }
    super::emit(&o)
}

fn fmt2(v: [f64; 2]) -> String {
    format!("[{:.3}, {:.3}]", v[0], v[1])
}

fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
}
