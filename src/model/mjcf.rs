//! MJCF export: a MuJoCo model of the planar robot, ready to simulate.
//!
//! * Bodies nest as the tree; each body's `pos` is its joint origin `(x, 0, z)` in the parent frame, its
//!   `<inertial>` the model's mass, CoM and inertia (`diaginertia` = I_yy on all three axes: only I_yy acts in
//!   the plane, the other two make the tensor valid). `inertiafromgeom="false"`: geoms add no mass.
//! * A floating base is three joints of the root body, in q order: `base_x` (slide x), `base_z` (slide z),
//!   `base_pitch` (hinge y), so MuJoCo's qpos = qvel = our q, q̇ (same order, same signs). A fixed base attaches
//!   the first bodies to the world.
//! * Joints: hinge about +y with the model's limits (`range`), viscous `damping` and an `armature` of
//!   [`ARMATURE`] kg·m² (not in the model: a reflected rotor inertia, typical of geared joints, which keeps
//!   the light toe and hand links well conditioned at the 1 ms time step); prismatic joints slide along their
//!   axis.
//! * Actuators: one `<motor>` per actuated joint (gear 1, so ctrl is the joint torque), `ctrlrange` = ± the
//!   joint's effort limit.
//! * Contact: a floor plane at z = 0 and a sphere of radius [`CONTACT_RADIUS`] at every foot contact point
//!   (heel, ball, toe tip), its centre raised by the radius so that the sphere touches the floor where the
//!   point does; friction μ = 0.8, an elliptic cone and `solref` matched to the simulator's default contact
//!   (k = 1e6 N/m, c = 2000 N·s/m per point, [`solref`]). Robot geoms (contype 2, conaffinity 1) collide with
//!   the floor (contype 1, conaffinity 1) and not with each other.
//! * Every named point is a `<site>` of the same name; a keyframe `stand` holds the configuration passed in
//!   (the neutral one, `dynamics::neutral`, for `export mjcf`: standing straight, lowest contact point on the
//!   floor).
//! * `<option timestep="0.001" integrator="implicitfast">`, gravity (0, 0, −g).
//! * [`to_mjcf_with`]: the same with a walk's options ([`MjcfOptions`]: its time step, contact law, servo gains,
//!   terrain boxes, armature, joint limits), what the MuJoCo engine of `simulate --engine mujoco` loads.

use super::{JointKind, Model, NONE};
use std::fmt::Write;

/// Rotor inertia added to every actuated joint, kg·m².
pub const ARMATURE: f64 = 0.01;
/// Radius of the contact spheres at the foot points, m.
pub const CONTACT_RADIUS: f64 = 0.005;

/// The contact law the MJCF's contacts are matched to (the simulator's `simulation.contact` section).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Normal stiffness k per contact point, N/m.
    pub stiffness: f64,
    /// Normal damping c per contact point, N·s/m.
    pub damping: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
}

/// The simulator's documented default contact (`simulation.contact`): k = 1e6 N/m, c = 2000 N·s/m, μ = 0.8.
pub const DEFAULT_CONTACT: ContactLaw = ContactLaw {
    stiffness: 1e6,
    damping: 2000.0,
    friction: 0.8,
};

/// What a walk's MJCF holds beyond the model (the defaults are `export mjcf`'s).
#[derive(Clone, Debug, PartialEq)]
pub struct MjcfOptions {
    /// `<option timestep>`, s. Default 0.001.
    pub timestep: f64,
    /// Rotor inertia on every actuated joint, kg·m². Default [`ARMATURE`].
    pub armature: f64,
    /// The contact law matched by the contacts' `solref` ([`solref`]) and `friction`.
    pub contact: ContactLaw,
    /// The mass (kg) `solref` maps the law with; `None`: [`contact_mass`] (half the robot).
    pub contact_mass: Option<f64>,
    /// Per dof position and rate gains (kp, kd): `<general>` actuators with affine bias `biasprm = (0, −kp, −kd)`, so
    /// ctrl = τ_ff + kp q_ref + kd q̇_ref gives τ = τ_ff + kp (q_ref − q) + kd (q̇_ref − q̇) with the kd part
    /// implicit under `implicitfast`, clamped by `forcerange` = ± effort. `None`: torque `<motor>`s.
    pub servos: Option<(Vec<f64>, Vec<f64>)>,
    /// Joint ranges enforced (`range`); off, the joints are unlimited as in the simulator. Default on.
    pub joint_limits: bool,
    /// Servo forces clamped to ± effort (`forcerange`). Default on.
    pub torque_limits: bool,
    /// Raised terrain: boxes `[x0, x1, top]` (m) standing on the floor plane, whose height is `floor`.
    pub terrain: Vec<[f64; 3]>,
    /// Floor plane height, m. Default 0.
    pub floor: f64,
}

impl Default for MjcfOptions {
    fn default() -> Self {
        MjcfOptions {
            timestep: 0.001,
            armature: ARMATURE,
            contact: DEFAULT_CONTACT,
            contact_mass: None,
            servos: None,
            joint_limits: true,
            torque_limits: true,
            terrain: Vec::new(),
            floor: 0.0,
        }
    }
}

/// MuJoCo's `solref = (timeconst, dampratio)` of a spring k and damper c per point carrying `mass` (kg): the
/// point's spring–damper has ω = √(k/m) and ζ = c / (2√(k m)); MuJoCo's reference dynamics
/// r̈ = −b ṙ − k r with b = 2/timeconst and k = 1/(timeconst² dampratio²) has the same ω and ζ for
/// timeconst = 1/(ζ ω), dampratio = ζ.
pub fn solref(law: &ContactLaw, mass: f64) -> [f64; 2] {
    let omega = (law.stiffness / mass).sqrt();
    let zeta = law.damping / (2.0 * (law.stiffness * mass).sqrt());
    [1.0 / (zeta * omega), zeta]
}

/// Renders the model as MJCF XML, with `stand` (nv entries, q order = MuJoCo's qpos) as the keyframe `stand`.
pub fn to_mjcf(model: &Model, stand: &[f64]) -> String {
    to_mjcf_with(model, stand, &MjcfOptions::default())
}

/// The mass one contact point carries in the contacts' `solref`: half the robot (single support on heel and
/// ball), kg.
pub fn contact_mass(model: &Model) -> f64 {
    0.5 * model.total_mass()
}

/// [`to_mjcf`] with `opts` (time step, armature, contact, servos, joint limits, terrain).
pub fn to_mjcf_with(model: &Model, stand: &[f64], opts: &MjcfOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!-- Generated by posture-opt {} from {}. Sagittal plane x-z, rotations about +y; qpos = our q. -->",
        env!("CARGO_PKG_VERSION"),
        model.source
    );
    let _ = writeln!(s, r#"<mujoco model="{}">"#, xml(&model.name));
    let _ = writeln!(
        s,
        r#"  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>"#
    );
    let _ = writeln!(
        s,
        r#"  <option timestep="{}" integrator="implicitfast" cone="elliptic" gravity="0 0 {}"/>"#,
        opts.timestep, -model.gravity
    );
    let [tc, zeta] = solref(&opts.contact, opts.contact_mass.unwrap_or_else(|| contact_mass(model)));
    let _ = writeln!(
        s,
        r#"  <visual><global offwidth="1280" offheight="720"/></visual>
  <default>
    <geom contype="2" conaffinity="1" condim="3" friction="{mu} 0.005 0.0001" solref="{tc} {zeta}" rgba="0.8 0.3 0.2 1"/>
  </default>
  <worldbody>
    <light name="sun" pos="0 -2 4" dir="0 0.45 -0.9" directional="true"/>
    <geom name="floor" type="plane" pos="0 0 {floor}" size="20 5 0.1" contype="1" conaffinity="1" rgba="0.85 0.85 0.85 1"/>"#,
        mu = opts.contact.friction,
        floor = opts.floor,
    );
    for (k, b) in opts.terrain.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"    <geom name="terrain{k}" type="box" pos="{} 0 {}" size="{} 5 {}" contype="1" conaffinity="1" rgba="0.75 0.75 0.75 1"/>"#,
            0.5 * (b[0] + b[1]),
            0.5 * (b[2] + opts.floor),
            0.5 * (b[1] - b[0]),
            0.5 * (b[2] - opts.floor)
        );
    }
    let contact: Vec<usize> = model.contact_point_indices().collect();
    // Bodies: the three base dofs share the root body; every other dof opens a body.
    let roots: Vec<usize> = (0..model.nv).filter(|&i| model.parent[i] == NONE).collect();
    for r in roots {
        write_body(&mut s, model, r, 2, &contact, opts);
    }
    s.push_str("  </worldbody>\n");
    write_actuators(&mut s, model, opts);
    let qs: Vec<String> = stand.iter().map(|v| format!("{v}")).collect();
    let _ = writeln!(
        s,
        "  <keyframe>\n    <key name=\"stand\" qpos=\"{}\"/>\n  </keyframe>",
        qs.join(" ")
    );
    s.push_str("</mujoco>\n");
    s
}

/// One actuator per actuated joint: a torque `<motor>` (ctrlrange ± effort) or, with servos, a `<general>`
/// position–rate servo (forcerange ± effort).
fn write_actuators(s: &mut String, model: &Model, opts: &MjcfOptions) {
    s.push_str("  <actuator>\n");
    for i in (0..model.nv).filter(|&i| model.actuated[i]) {
        let (n, e) = (xml(&model.joint_name[i]), model.effort[i]);
        let _ = match &opts.servos {
            None => writeln!(
                s,
                r#"    <motor name="{n}" joint="{n}" gear="1" ctrlrange="{} {e}"/>"#,
                -e
            ),
            Some((kp, kd)) => writeln!(
                s,
                r#"    <general name="{n}" joint="{n}" gear="1" ctrllimited="false" {} gainprm="1" biastype="affine" biasprm="0 {} {}"/>"#,
                if opts.torque_limits {
                    format!(r#"forcerange="{} {e}""#, -e)
                } else {
                    r#"forcelimited="false""#.to_string()
                },
                -kp[i],
                -kd[i]
            ),
        };
    }
    s.push_str("  </actuator>\n");
}

/// Writes body `i` (and, for the floating base, the dofs it shares) with its subtree.
fn write_body(s: &mut String, model: &Model, i: usize, depth: usize, contact: &[usize], opts: &MjcfOptions) {
    let pad = "  ".repeat(depth);
    // A floating base: dofs 0, 1, 2 are one MuJoCo body (the root body, dof 2) with three joints.
    let (body, joints): (usize, Vec<usize>) = if model.floating_base && i == 0 {
        (2, vec![0, 1, 2])
    } else {
        (i, vec![i])
    };
    let o = model.joint_origin[joints[0]];
    let _ = writeln!(
        s,
        r#"{pad}<body name="{}" pos="{} 0 {}">"#,
        xml(&model.body_name[body]),
        o[0],
        o[1]
    );
    let c = model.com[body];
    let _ = writeln!(
        s,
        r#"{pad}  <inertial pos="{} 0 {}" mass="{}" diaginertia="{i} {i} {i}"/>"#,
        c[0],
        c[1],
        model.mass[body],
        i = model.inertia[body]
    );
    for &j in &joints {
        let name = xml(&model.joint_name[j]);
        let (kind, axis) = match model.joint_kind[j] {
            JointKind::Revolute => ("hinge", [0.0, 1.0, 0.0]),
            JointKind::Prismatic(a) => ("slide", [a[0], 0.0, a[1]]),
        };
        if model.actuated[j] {
            let range = if opts.joint_limits {
                format!(r#"range="{} {}""#, model.lower[j], model.upper[j])
            } else {
                r#"limited="false""#.to_string()
            };
            let _ = writeln!(
                s,
                r#"{pad}  <joint name="{name}" type="{kind}" axis="{} {} {}" {range} damping="{}" armature="{}"/>"#,
                axis[0], axis[1], axis[2], model.damping[j], opts.armature
            );
        } else {
            let _ = writeln!(
                s,
                r#"{pad}  <joint name="{name}" type="{kind}" axis="{} {} {}" limited="false" damping="0"/>"#,
                axis[0], axis[1], axis[2]
            );
        }
    }
    for (p, pt) in model.points.iter().enumerate() {
        if pt.body != body {
            continue;
        }
        let _ = writeln!(
            s,
            r#"{pad}  <site name="{}" pos="{} 0 {}" size="0.004"/>"#,
            xml(&pt.name),
            pt.local[0],
            pt.local[1]
        );
        if contact.contains(&p) {
            let _ = writeln!(
                s,
                r#"{pad}  <geom name="{}_sphere" type="sphere" size="{CONTACT_RADIUS}" pos="{} 0 {}"/>"#,
                xml(&pt.name),
                pt.local[0],
                pt.local[1] + CONTACT_RADIUS
            );
        }
    }
    for &c in &model.children[body] {
        write_body(s, model, c, depth + 1, contact, opts);
    }
    let _ = writeln!(s, "{pad}</body>");
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MuJoCo's reference spring–damper of `solref` (b = 2/timeconst, k = 1/(timeconst² dampratio²), per unit
    /// mass) is the law's k/m and c/m.
    #[test]
    fn solref_has_the_laws_stiffness_and_damping_per_mass() {
        let law = ContactLaw {
            stiffness: 1e6,
            damping: 2000.0,
            friction: 0.8,
        };
        for m in [0.3, 32.1, 90.0] {
            let [tc, zeta] = solref(&law, m);
            assert!((1.0 / (tc * tc * zeta * zeta) - law.stiffness / m).abs() < 1e-9 * law.stiffness / m);
            assert!((2.0 / tc - law.damping / m).abs() < 1e-9 * law.damping / m, "m {m}");
        }
    }

    /// With servos: one `<general>` per actuated joint with biasprm (0, −kp, −kd), the time step, unlimited
    /// joints, the floor at its height and one box per raised tread.
    #[test]
    fn walk_options_write_servos_timestep_limits_and_terrain() {
        let m = Model::default_humanoid();
        let kp: Vec<f64> = (0..m.nv).map(|i| 100.0 + i as f64).collect();
        let kd: Vec<f64> = (0..m.nv).map(|i| 3.0 + i as f64).collect();
        let opts = MjcfOptions {
            timestep: 2e-4,
            servos: Some((kp.clone(), kd.clone())),
            joint_limits: false,
            terrain: vec![[0.0, 0.5, 0.25], [0.5, 1.5, 0.5]],
            floor: -0.25,
            ..MjcfOptions::default()
        };
        let x = to_mjcf_with(&m, &crate::dynamics::neutral(&m), &opts);
        assert!(x.contains(r#"timestep="0.0002""#));
        assert_eq!(x.matches("<general ").count(), m.n_actuated());
        assert_eq!(x.matches("<motor ").count(), 0);
        for i in (0..m.nv).filter(|&i| m.actuated[i]) {
            assert!(
                x.contains(&format!(r#"biastype="affine" biasprm="0 {} {}""#, -kp[i], -kd[i])),
                "{}",
                m.joint_name[i]
            );
        }
        assert!(!x.contains(" range=\""), "joint ranges written although off");
        assert!(x.contains(r#"type="plane" pos="0 0 -0.25""#));
        // Second tread: centre x 1, half width 0.5, from the floor (−0.25) to 0.5.
        assert!(
            x.contains(r#"name="terrain1" type="box" pos="1 0 0.125" size="0.5 5 0.375""#),
            "{x}"
        );
    }
}
