//! Issue 22's import and export defects, one regression test each (named after what broke), on small URDFs written
//! here (tests/common/toy_urdf.rs). The real robots (TALOS, iCub, Romeo, G1, simple_humanoid, human.urdf from
//! PyPI) are checked by .ci/pinocchio_import_check.py and .ci/import_robots.sh.

mod common;

use common::toy_urdf::{import, link_origin, toy};
use posture_opt::model::import::ImportOptions;
use posture_opt::model::urdf::to_urdf;
use std::collections::HashMap;

#[test]
fn export_urdf_writes_the_original_axis_and_limits_of_sign_minus_one_joints() {
    // The toy's right hip has URDF axis 0 -1 0 and limits [-1, 2]: the import gives it sign −1 (our limits
    // [-2, 1]). The export used to write axis 0 1 0 with our limits, so a URDF angle meant the opposite motion.
    let original = urdf_rs::read_from_string(&toy("", "")).unwrap();
    let model = import(&toy("", ""), &ImportOptions::default()).unwrap();
    let exported = urdf_rs::read_from_string(&to_urdf(&model)).unwrap();
    let find = |r: &urdf_rs::Robot, n: &str| r.joints.iter().find(|j| j.name == n).unwrap().clone();
    for name in ["r_hip", "l_hip", "l_knee", "neck"] {
        let (o, e) = (find(&original, name), find(&exported, name));
        assert_eq!(e.axis.xyz.0, o.axis.xyz.0, "{name} axis");
        if name != "neck" {
            assert_eq!(
                (e.limit.lower, e.limit.upper),
                (o.limit.lower, o.limit.upper),
                "{name} limits"
            );
        }
    }
    // The same URDF angles move the robot the same way in both files: the knees and ankles (link origins of the
    // shins and feet) coincide in x and z, the exported pelvis sitting at the original's root.
    let q: HashMap<&str, f64> = [("r_hip", 0.3), ("l_hip", -0.2), ("r_knee", 0.5), ("neck", 0.1)].into();
    for link in ["r_shin", "r_foot", "l_shin", "l_foot", "head"] {
        let (a, b) = (link_origin(&original, &q, link), link_origin(&exported, &q, link));
        assert!(
            (a.x - b.x).abs() < 1e-12 && (a.z - b.z).abs() < 1e-12,
            "{link}: original {a:?}, exported {b:?}"
        );
    }
    // A rotation about −y by 0.3 rad turns −z towards +x: the right knee swings forward (0.4 sin 0.3 = 0.118 m),
    // where the old export (axis +y) put it 0.118 m behind the hip.
    let knee = link_origin(&exported, &q, "r_shin");
    assert!((knee.x - 0.4 * 0.3f64.sin()).abs() < 1e-12, "{knee:?}");
}

#[test]
fn texture_without_filename_and_other_unused_elements_no_longer_fail_the_import() {
    // example-robot-data's iCub has `<texture/>` without `filename` in its visuals: urdf-rs refused the whole file
    // ("missing field `filename`"). Visuals, materials, gazebo and transmission elements are not read any more.
    let unused = r#"<material name="grey"><color rgba="0.5 0.5 0.5 1"/><texture/></material>
<gazebo reference="head"><sensor type="camera"><bogus/></sensor></gazebo>
<transmission name="t"><type>x</type><joint name="neck"/></transmission>"#;
    let visual = r#"<visual><geometry><mesh/></geometry><material name="m"><texture/></material></visual>"#;
    let text = toy(unused, "").replace(
        r#"<link name="head"><inertial>"#,
        &format!(r#"<link name="head">{visual}<inertial>"#),
    );
    assert!(text.contains("<texture/>") && text.contains(r#"<link name="head"><visual>"#));
    assert!(
        urdf_rs::read_from_string(&text).is_err(),
        "urdf-rs alone still refuses it"
    );
    let plain = import(&toy("", ""), &ImportOptions::default()).unwrap();
    let m = import(&text, &ImportOptions::default()).unwrap();
    assert_eq!(m.joint_name, plain.joint_name);
    assert_eq!(m.mass, plain.mass);
    assert_eq!(m.inertia, plain.inertia);
}

#[test]
fn urdf_parse_errors_name_the_line_and_the_element() {
    // A malformed joint we do read: the message names its line, the element and urdf-rs's reason (it used to
    // be "not a readable URDF: …" with neither line nor element).
    let text = toy("", "").replace("<joint name=\"l_knee\"", "\n\n<joint name=\"l_knee\"");
    let line = text[..text.find("<joint name=\"l_knee\"").unwrap()]
        .matches('\n')
        .count()
        + 1;
    assert_eq!(line, 3);
    let bad = text.replacen(r#"<origin xyz="0 0 -0.4"/>"#, r#"<origin xyz="0 0 minus"/>"#, 1);
    let e = import(&bad, &ImportOptions::default()).unwrap_err();
    assert!(
        e.contains("line 3") && e.contains(r#"<joint name="l_knee">"#) && e.contains("not a readable URDF"),
        "{e}"
    );
    // Not well-formed XML: the line of the offending markup.
    let broken = toy("", "").replacen(
        "<link name=\"head\">",
        "\n\n\n\n<link name=\"head\"><inertial></link>",
        1,
    );
    let e = import(&broken, &ImportOptions::default()).unwrap_err();
    assert!(e.contains("line 5") && e.contains("not well-formed XML"), "{e}");
    // Not a URDF at all.
    let e = import("<sdf version=\"1.6\"/>", &ImportOptions::default()).unwrap_err();
    assert!(
        e.contains("line 1") && e.contains("<sdf>") && e.contains("must be the one <robot>"),
        "{e}"
    );
}

#[test]
fn point_mass_link_with_round_off_inertia_is_accepted() {
    // A head given as a point mass whose inertia entries are round-off (I_yy = −4e-25, as example-robot-data's
    // iCub): it was refused ("no rotational inertia about the pitch axis"). Now it gets a stated tiny I_yy.
    let point = |iyy: &str| {
        toy("", "").replace(
            r#"<link name="head"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/>"#,
            &format!(r#"<link name="head"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0" ixy="0" ixz="1.4e-20" iyy="{iyy}" iyz="0" izz="0"/>"#),
        )
    };
    assert!(point("0").contains(r#"iyy="0""#));
    let m = import(&point("-4e-25"), &ImportOptions::default()).unwrap();
    let h = m.body_index("head").unwrap();
    assert_eq!(m.inertia[h], posture_opt::model::import::POINT_MASS_INERTIA);
    assert_eq!(m.mass[h], 2.0);
    assert!(m
        .spec
        .assumptions
        .iter()
        .any(|a| a.contains("Body head is a point mass")));
    // A truly negative I_yy is still an error naming the body.
    let e = import(&point("-1e-3"), &ImportOptions::default()).unwrap_err();
    assert!(e.contains("link head") && e.contains("no rotational inertia"), "{e}");
}
