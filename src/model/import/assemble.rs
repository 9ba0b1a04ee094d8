//! The model file of an imported robot: our joints (kept pitch joints with signs, limits and efforts), the
//! locked joints, the bodies, feet and head, with the provenance (`import`) and the report for the terminal.

use super::bodies::Body;
use super::orient::{Axis, Orientation};
use super::points::Points;
use super::tree::{Role, Tree};
use super::ImportOptions;
use crate::model::spec::*;

/// Position limits of a kept joint the URDF gives none (continuous, or missing/unordered limits), ± rad.
pub const CONTINUOUS_LIMIT: f64 = 2.0 * std::f64::consts::PI;
/// Effort limit of a kept joint the URDF gives none (missing, zero or not finite), N·m.
pub const DEFAULT_EFFORT: f64 = 1000.0;
/// Shortest link length written (a body whose tip is at its origin), m.
pub const MIN_BODY_LENGTH: f64 = 1e-3;
/// Gravity of an imported model (URDF carries none), m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// What the spec is assembled from, accumulated joint by joint.
struct Assembly {
    assumptions: Vec<String>,
    report: Vec<String>,
    joints: Vec<JointSpec>,
    imported: Vec<ImportedJoint>,
    locked: Vec<LockedJoint>,
}

/// The model spec and the report lines, from the reduced tree, the bodies and the points.
pub(crate) fn model_spec(
    file: &str,
    tree: &Tree,
    bodies: &[Body],
    pts: Points,
    orientation: &Orientation,
    opts: &ImportOptions,
) -> (ModelSpec, Vec<String>) {
    let robot = tree.robot;
    let mut out = start(file, tree, orientation, opts);
    for &k in &tree.order {
        match tree.role[k] {
            Role::Kept { sign, tilt } => kept_joint(tree, bodies, k, sign, tilt, &mut out),
            Role::Locked => locked_joint(tree, k, &mut out),
            Role::Dropped | Role::Fixed => {}
        }
    }
    if let Some(k) = (0..robot.joints.len()).find(|&k| tree.role[k] == Role::Dropped) {
        out.report.push(format!(
            "  dropped {} ({:?} from the massless root {:?}; the planar base replaces it)",
            robot.joints[k].name, robot.joints[k].joint_type, robot.links[tree.root].name
        ));
    }
    let (body_specs, merged) = body_specs(tree, bodies, &pts.tip_local, &mut out);
    out.report.extend(pts.report_feet);
    out.report.push(format!(
        "head: link {} in body {}, task point {}",
        robot.links[pts.head_link].name, bodies[pts.head_body].name, pts.head_source
    ));
    // The choices made without the user's word (a sole length, the head link), in the report and the assumptions.
    out.report
        .extend(pts.assumptions.iter().map(|a| format!("  note: {a}")));
    out.assumptions.extend(pts.assumptions);
    let max_tilt = tree.max_tilt;
    if max_tilt > 0.0 {
        out.report.push(format!(
            "largest kept-axis tilt {max_tilt:.2e} rad (projected onto ±y; the reduction is exact up to terms of this order)"
        ));
        out.assumptions.push(format!(
            "Kept joint axes tilted from ±y by up to {max_tilt:.2e} rad in the URDF were projected onto ±y."
        ));
    }
    let name = opts.name.clone().unwrap_or_else(|| robot.name.clone());
    let head_point = format!("{}_tip", bodies[pts.head_body].name);
    let spec = ModelSpec {
        schema: None,
        name,
        description: format!(
            "Sagittal model of the URDF robot {:?} ({file}), imported by `posture-opt import urdf`: {} pitch joints kept, {} joints locked.",
            robot.name,
            out.joints.len(),
            out.locked.len()
        ),
        assumptions: out.assumptions,
        gravity: STANDARD_GRAVITY,
        base: BaseSpec {
            kind: BaseKind::Floating,
            body: Some(bodies[0].name.clone()),
        },
        bodies: body_specs,
        joints: out.joints,
        points: pts.points,
        feet: Some(FeetSpec {
            right: pts.feet[0].clone(),
            left: pts.feet[1].clone(),
        }),
        head: Some(HeadSpec {
            body: bodies[pts.head_body].name.clone(),
            point: head_point,
        }),
        import: Some(ImportSpec {
            format: "urdf".into(),
            file: file.to_string(),
            robot: robot.name.clone(),
            base_link: robot.links[tree.base].name.clone(),
            forward: orientation.forward.to_string(),
            up: orientation.up.to_string(),
            max_tilt: tree.max_tilt,
            tilt_tolerance: opts.tilt_tolerance,
            joints: out.imported,
            locked: out.locked,
            bodies: merged,
        }),
    };
    (spec, out.report)
}

/// The assembly's first assumptions and report lines: the reduction, the frames, the signs, the orientation.
fn start(file: &str, tree: &Tree, orientation: &Orientation, opts: &ImportOptions) -> Assembly {
    let robot = tree.robot;
    let mut assumptions = vec![
        format!(
            "Sagittal reduction of URDF robot {:?} ({file}) at the reference posture (every joint 0 except the locked values): joints whose axis is ±y within {:.1e} rad kept as pitch joints, every other joint locked and folded (M_r = Sᵀ M S).",
            robot.name, opts.tilt_tolerance
        ),
        "Body frames are aligned with the world at the reference posture with their origin at the joint; CoM projected on the sagittal plane; inertia = I_yy about the merged CoM in world orientation.".to_string(),
        "A kept joint whose URDF axis is −y has sign −1: our angle = −(URDF angle), limits swapped (see `import.joints`).".to_string(),
    ];
    if orientation.forward != Axis::X || orientation.up != Axis::Z {
        assumptions.push(format!(
            "The robot faces {} and stands along {} of the URDF's root frame ({}): the model is the URDF turned so that these are +x and +z (`import.forward`, `import.up`).",
            orientation.forward, orientation.up, orientation.report
        ));
    }
    let report = vec![
        format!(
            "URDF robot {:?}: {} links, {} joints; base link {:?}",
            robot.name,
            robot.links.len(),
            robot.joints.len(),
            robot.links[tree.base].name
        ),
        orientation.report.clone(),
    ];
    Assembly {
        assumptions,
        report,
        joints: Vec::new(),
        imported: Vec::new(),
        locked: Vec::new(),
    }
}

/// A kept pitch joint: our joint spec (limits sign-swapped for sign −1, defaults where the URDF has none).
fn kept_joint(tree: &Tree, bodies: &[Body], k: usize, sign: f64, tilt: f64, out: &mut Assembly) {
    let j = &tree.robot.joints[k];
    let b = tree.body_of_link[tree.link_index[j.child.link.as_str()]].unwrap();
    let pb = bodies[b].parent.unwrap();
    let o = bodies[b].origin - bodies[pb].origin;
    let (mut lo, mut hi) = (j.limit.lower, j.limit.upper);
    let continuous = j.joint_type == urdf_rs::JointType::Continuous || !(lo.is_finite() && hi.is_finite()) || lo >= hi;
    if continuous {
        lo = -CONTINUOUS_LIMIT;
        hi = CONTINUOUS_LIMIT;
        out.assumptions.push(format!(
            "Joint {} has no position limits in the URDF; ±2π rad used.",
            j.name
        ));
    }
    if sign < 0.0 {
        (lo, hi) = (-hi, -lo);
    }
    let mut effort = j.limit.effort;
    if !(effort.is_finite() && effort > 0.0) {
        effort = DEFAULT_EFFORT;
        out.assumptions.push(format!(
            "Joint {} has no effort limit in the URDF; 1000 N·m used.",
            j.name
        ));
    }
    let damping = j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0).max(0.0);
    out.joints.push(JointSpec {
        name: j.name.clone(),
        kind: JointType::Revolute,
        parent: bodies[pb].name.clone(),
        child: bodies[b].name.clone(),
        origin: [o[0], o[2]],
        axis: None,
        paper_number: None,
        damping,
        lower: lo,
        upper: hi,
        effort,
    });
    out.imported.push(ImportedJoint {
        name: j.name.clone(),
        sign,
        tilt,
    });
    out.report.push(format!(
        "  kept   {:<28} {} → {}  sign {:+}  tilt {:.2e} rad  limits [{:.3}, {:.3}] rad  effort {} N·m",
        j.name, bodies[pb].name, bodies[b].name, sign as i32, tilt, lo, hi, effort
    ));
}

/// A locked joint: its value and why it is locked.
fn locked_joint(tree: &Tree, k: usize, out: &mut Assembly) {
    let j = &tree.robot.joints[k];
    let reason = if tree.locked_by_user[k] {
        "--lock".to_string()
    } else if let Some(m) = &j.mimic {
        format!(
            "mimics {} (multiplier {}, offset {})",
            m.joint,
            m.multiplier.unwrap_or(1.0),
            m.offset.unwrap_or(0.0)
        )
    } else if j.joint_type == urdf_rs::JointType::Prismatic {
        "prismatic".to_string()
    } else {
        let a = tree.axis_world[k].unwrap();
        format!(
            "not a pitch axis (world axis [{:.3}, {:.3}, {:.3}], tilt {:.3} rad)",
            a[0],
            a[1],
            a[2],
            a[1].abs().min(1.0).acos()
        )
    };
    out.report
        .push(format!("  locked {:<28} at {:<8} ({reason})", j.name, tree.value[k]));
    out.locked.push(LockedJoint {
        name: j.name.clone(),
        value: tree.value[k],
        reason,
    });
}

/// Our body specs (frames at the reference posture, CoM and tip in the body frame) and the links merged into
/// each.
fn body_specs(
    tree: &Tree,
    bodies: &[Body],
    tip_local: &[[f64; 2]],
    out: &mut Assembly,
) -> (Vec<BodySpec>, Vec<MergedBody>) {
    let robot = tree.robot;
    let mut body_specs = Vec::new();
    let mut merged = Vec::new();
    for (b, body) in bodies.iter().enumerate() {
        let o = body.origin;
        let tip = tip_local[b];
        body_specs.push(BodySpec {
            name: body.name.clone(),
            length: (tip[0] * tip[0] + tip[1] * tip[1]).sqrt().max(MIN_BODY_LENGTH),
            mass: body.mass,
            com: [body.com[0] - o[0], body.com[2] - o[2]],
            inertia: body.inertia_yy,
            tip,
            note: String::new(),
        });
        let links: Vec<String> = body.links.iter().map(|&l| robot.links[l].name.clone()).collect();
        out.report.push(format!(
            "  body {:<24} {:>8.3} kg  I_yy {:.5} kg·m²  links: {}",
            body.name,
            body.mass,
            body.inertia_yy,
            links.join(", ")
        ));
        if let Some(raw) = body.point_mass {
            let why = format!(
                "Body {} is a point mass in the URDF (merged I_yy = {raw:.1e} kg·m², zero within round-off): I_yy = {:.0e} kg·m² used (a model needs I > 0).",
                body.name,
                super::bodies::POINT_MASS_INERTIA
            );
            out.report.push(format!("  {why}"));
            out.assumptions.push(why);
        }
        merged.push(MergedBody {
            body: body.name.clone(),
            links,
        });
    }
    (body_specs, merged)
}
