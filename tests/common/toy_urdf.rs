//! Small synthetic URDFs for the import tests (tests/import_urdf.rs, tests/import_defects.rs), and a URDF forward
//! kinematics composed directly from the file (independent of the importer).

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use posture_opt::model::import::{import_urdf_str, ImportOptions};
use posture_opt::model::Model;
use std::collections::HashMap;

pub const HEAD: &str = r#"<?xml version="1.0"?><robot name="toy">"#;

pub fn link(name: &str, mass: f64, com_z: f64) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 {com_z}"/><mass value="{mass}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>"#
    )
}

pub fn joint(name: &str, kind: &str, parent: &str, child: &str, xyz: &str, axis: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/><limit lower="-1" upper="2" effort="50" velocity="5"/>{extra}</joint>"#
    )
}

/// A toy biped: pelvis, per leg a hip roll (x), hip pitch (−y axis on the right), knee, ankle pitch and a foot
/// with a box sole; a head on a continuous pitch joint.
pub fn toy(extra_links: &str, extra_joints: &str) -> String {
    toy_with_feet(
        r#"<collision><origin xyz="0.03 0 -0.05"/><geometry><box size="0.2 0.1 0.02"/></geometry></collision>"#,
        extra_links,
        extra_joints,
    )
}

/// [`toy`] with `foot_geometry` (elements inside each `<link name="?_foot">`) instead of the box sole.
pub fn toy_with_feet(foot_geometry: &str, extra_links: &str, extra_joints: &str) -> String {
    let mut s = String::from(HEAD);
    s += &link("pelvis", 5.0, 0.0);
    for (side, y, axis) in [("l", 0.1, "0 1 0"), ("r", -0.1, "0 -1 0")] {
        s += &link(&format!("{side}_roll"), 0.5, 0.0);
        s += &link(&format!("{side}_thigh"), 3.0, -0.2);
        s += &link(&format!("{side}_shin"), 2.0, -0.2);
        s += &format!(
            r#"<link name="{side}_foot"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>{foot_geometry}</link>"#
        );
        s += &joint(
            &format!("{side}_hip_roll"),
            "revolute",
            "pelvis",
            &format!("{side}_roll"),
            &format!("0 {y} 0"),
            "1 0 0",
            "",
        );
        s += &joint(
            &format!("{side}_hip"),
            "revolute",
            &format!("{side}_roll"),
            &format!("{side}_thigh"),
            "0 0 0",
            axis,
            "",
        );
        s += &joint(
            &format!("{side}_knee"),
            "revolute",
            &format!("{side}_thigh"),
            &format!("{side}_shin"),
            "0 0 -0.4",
            "0 1 0",
            "",
        );
        s += &joint(
            &format!("{side}_ankle"),
            "revolute",
            &format!("{side}_shin"),
            &format!("{side}_foot"),
            "0 0 -0.4",
            "0 1 0",
            "",
        );
    }
    s += &link("head", 2.0, 0.1);
    s += &joint("neck", "continuous", "pelvis", "head", "0 0 0.5", "0 1 0", "");
    s += extra_links;
    s += extra_joints;
    s += "</robot>";
    s
}

/// Imports URDF text as `toy.urdf`; the error as its one-line message.
pub fn import(text: &str, opts: &ImportOptions) -> Result<Model, String> {
    import_urdf_str("toy.urdf", text, opts)
        .and_then(|i| Model::from_spec("toy", i.spec))
        .map_err(|e| e.to_string())
}

/// The isometry of a URDF `<origin>`.
pub fn origin(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(p.xyz.0)),
        UnitQuaternion::from_euler_angles(p.rpy.0[0], p.rpy.0[1], p.rpy.0[2]),
    )
}

/// World pose of every link of `robot` with the joints at `q` (URDF angles by joint name, 0 for the others), the
/// root link at the identity.
pub fn link_poses(robot: &urdf_rs::Robot, q: &HashMap<&str, f64>) -> HashMap<String, Isometry3<f64>> {
    let parent: HashMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    let mut out = HashMap::new();
    for l in &robot.links {
        let mut t = Isometry3::identity();
        let mut name = l.name.as_str();
        while let Some(j) = parent.get(name) {
            let v = q.get(j.name.as_str()).copied().unwrap_or(0.0);
            let motion = match j.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    let a = Unit::new_normalize(Vector3::from(j.axis.xyz.0));
                    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&a, v))
                }
                urdf_rs::JointType::Prismatic => Isometry3::from_parts(
                    Translation3::from(Vector3::from(j.axis.xyz.0) * v),
                    UnitQuaternion::identity(),
                ),
                _ => Isometry3::identity(),
            };
            t = origin(&j.origin) * motion * t;
            name = j.parent.link.as_str();
        }
        out.insert(l.name.clone(), t);
    }
    out
}

/// World position of link `name`'s origin at `q` (see [`link_poses`]).
pub fn link_origin(robot: &urdf_rs::Robot, q: &HashMap<&str, f64>, name: &str) -> Point3<f64> {
    link_poses(robot, q)[name] * Point3::origin()
}
