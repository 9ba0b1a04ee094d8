//! Issue 22's import and export defects, one regression test each (named after what broke), on small URDFs written
//! here (tests/common/toy_urdf.rs). The real robots (TALOS, iCub, Romeo, G1, simple_humanoid, human.urdf from
//! PyPI) are checked by .ci/pinocchio_import_check.py and .ci/import_robots.sh.

mod common;

use common::toy_urdf::{import, link_origin, toy, toy_with_feet};
use posture_opt::model::import::{Axis, ImportOptions};
use posture_opt::model::{mjcf::to_mjcf, urdf::to_urdf};
use posture_opt::problem::Problem;
use posture_opt::scenario::analyze::PostureChoice;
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
    // A truly negative I_yy is still an error naming the link (the URDF value check, before the reduction).
    let e = import(&point("-1e-3"), &ImportOptions::default()).unwrap_err();
    assert!(
        e.contains(r#"<link name="head">"#) && e.contains("not positive semi-definite"),
        "{e}"
    );
}

/// The toy with `joint`'s URDF limits set to [lower, upper].
fn with_limits(joint: &str, lower: f64, upper: f64) -> String {
    let text = toy("", "");
    let at = text.find(&format!(r#"<joint name="{joint}""#)).unwrap();
    let (head, tail) = text.split_at(at);
    format!(
        "{head}{}",
        tail.replacen(
            r#"<limit lower="-1" upper="2""#,
            &format!(r#"<limit lower="{lower}" upper="{upper}""#),
            1
        )
    )
}

#[test]
fn joint_whose_limits_exclude_zero_is_no_longer_outside_them_in_postures_and_the_mjcf_keyframe() {
    // iCub's elbows have limits [0.26, 1.85]: a posture not naming them put them at 0, which `analyze` and `solve`
    // accepted and the walk refused, and the MJCF keyframe (the neutral configuration) held 0 as well. A joint
    // not named now rests at the nearer limit, everywhere.
    let m = import(&with_limits("l_knee", 0.26, 2.0), &ImportOptions::default()).unwrap();
    let k = m.joint_index("l_knee").unwrap();
    assert_eq!((m.lower[k], m.upper[k]), (0.26, 2.0));
    assert_eq!(m.rest_angle(k), 0.26);
    let inside = |q: &[f64]| (0..m.nv).all(|i| !m.actuated[i] || (m.lower[i]..=m.upper[i]).contains(&q[i]));
    let neutral = posture_opt::dynamics::neutral(&m);
    assert_eq!(neutral[k], 0.26);
    assert!(inside(&neutral));
    let key = to_mjcf(&m, &neutral);
    let qpos: Vec<f64> = key
        .split(r#"qpos=""#)
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(qpos[k], 0.26);
    // A problem whose posture names no joint: the file's posture and its projected nominal are inside the limits.
    let dir = std::env::temp_dir().join(format!("posture-opt-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("toy.json"), serde_json::to_string(&m.spec).unwrap()).unwrap();
    let pb = Problem::from_json(
        "toy-problem.json",
        r#"{"name": "toy", "model": "toy.json", "posture": {"contacts": [{"side": "right", "kind": "surface"}, {"side": "left", "kind": "surface"}]}}"#,
        Some(&dir),
    )
    .unwrap();
    for choice in [PostureChoice::FileSection, PostureChoice::Nominal] {
        let (posture, what) = choice.resolve(&pb).unwrap();
        let q = posture.to_q(&pb.model);
        assert!(inside(&q), "{what}: {q:?}");
        posture.validate(&pb.model, "toy", "posture").unwrap();
    }
    // A joint named outside its limits is still refused, naming the field and the limits.
    let e = Problem::from_json(
        "toy-problem.json",
        r#"{"name": "toy", "model": "toy.json", "posture": {"contacts": [{"side": "right", "kind": "surface"}], "joints": {"l_knee": 0.0}}}"#,
        Some(&dir),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("posture.joints.l_knee") && e.contains("outside the joint limits [0.26, 2]"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The toy below a massless root link `frame` that holds the pelvis turned by `rpy`: a URDF whose root frame is
/// not x forward, z up.
fn turned(rpy: &str) -> String {
    toy(
        r#"<link name="frame"/>"#,
        &format!(
            r#"<joint name="turn" type="fixed"><parent link="frame"/><child link="pelvis"/><origin xyz="0 0 0" rpy="{rpy}"/></joint>"#
        ),
    )
}

/// The two models describe the same planar robot: joints, masses, inertias, joint origins and foot points.
fn assert_same_robot(a: &posture_opt::Model, b: &posture_opt::Model) {
    assert_eq!(a.joint_name, b.joint_name);
    for i in 0..a.nv {
        assert!((a.mass[i] - b.mass[i]).abs() < 1e-12 && (a.inertia[i] - b.inertia[i]).abs() < 1e-12);
        for k in 0..2 {
            assert!(
                (a.joint_origin[i][k] - b.joint_origin[i][k]).abs() < 1e-12,
                "{}",
                a.joint_name[i]
            );
            assert!((a.com[i][k] - b.com[i][k]).abs() < 1e-12, "{}", a.body_name[i]);
        }
    }
    let (fa, fb) = (a.feet.unwrap(), b.feet.unwrap());
    for s in 0..2 {
        assert_eq!(a.body_name[fa[s].foot], b.body_name[fb[s].foot]);
        for (p, q) in [(fa[s].heel, fb[s].heel), (fa[s].toe_tip, fb[s].toe_tip)] {
            let (p, q) = (a.points[p].local, b.points[q].local);
            assert!(
                (p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12,
                "{p:?} vs {q:?}"
            );
        }
    }
}

#[test]
fn backward_facing_root_frame_is_detected_and_the_robot_turned_to_face_forward() {
    // iCub's root x points backward: the model faced backward (sole heel −0.1065, toe +0.0535 m) and its left leg
    // was the right one. The feet's names and soles now give forward = −x, and the model is the URDF turned by π.
    let plain = import(&toy("", ""), &ImportOptions::default()).unwrap();
    let m = import(&turned("0 0 3.141592653589793"), &ImportOptions::default()).unwrap();
    let info = m.spec.import.as_ref().unwrap();
    assert_eq!((info.forward.as_str(), info.up.as_str()), ("-x", "+z"));
    assert!(
        m.spec.assumptions.iter().any(|a| a.contains("faces -x")),
        "{:?}",
        m.spec.assumptions
    );
    assert_same_robot(&m, &plain);
    // The toe is ahead of the ankle: heel −0.07, toe tip +0.13 m, as in the file's foot frame.
    let f = m.feet.unwrap()[0];
    assert_eq!(m.body_name[f.foot], "r_foot");
    assert!((m.points[f.toe_tip].local[0] - 0.13).abs() < 1e-12);
    // Stating the axis the URDF's convention has (+x) overrides the detection: the robot then faces backward.
    let stated = ImportOptions {
        forward: Some(Axis::X),
        ..ImportOptions::default()
    };
    let back = import(&turned("0 0 3.141592653589793"), &stated).unwrap();
    let f = back.feet.unwrap()[0];
    assert_eq!(back.body_name[f.foot], "l_foot", "the left leg is then on the right");
}

#[test]
fn y_up_urdf_is_refused_naming_the_axis_and_imported_when_stated() {
    // example-robot-data's human.urdf stands along +y: it imported with exit 0 as nonsense (right foot =
    // left_lowerarm, standing height 0.26 m). Now the import names the axis and the options that import it.
    let text = turned("-1.5707963267948966 0 0");
    let e = import(&text, &ImportOptions::default()).unwrap_err();
    assert!(
        e.contains("--up: the robot stands along +y of the URDF's root frame") && e.contains("--up +y --forward +x"),
        "{e}"
    );
    let stated = ImportOptions {
        up: Axis::parse("y"),
        forward: Axis::parse("+x"),
        ..ImportOptions::default()
    };
    let m = import(&text, &stated).unwrap();
    assert_same_robot(&m, &import(&toy("", ""), &ImportOptions::default()).unwrap());
    let h = posture_opt::dynamics::standing_height(&m);
    assert!(
        (h - 1.46).abs() < 1e-9,
        "standing height {h} (head CoM 0.6 m above the hips, soles 0.86 m below)"
    );
}

/// The toy with mesh feet (no primitive collision) and, per foot, the links `extra(side)` fixed to it.
fn mesh_feet(extra: impl Fn(&str) -> (String, String)) -> String {
    let (mut links, mut joints) = (String::new(), String::new());
    for side in ["l", "r"] {
        let (l, j) = extra(side);
        links += &l;
        joints += &j;
    }
    toy_with_feet(
        r#"<collision><geometry><mesh filename="package://toy/foot.stl"/></geometry></collision>"#,
        &links,
        &joints,
    )
}

/// A marker link `name` of `mass` kg fixed to `side`'s foot at `xyz`.
fn marker(side: &str, name: &str, mass: f64, xyz: &str) -> (String, String) {
    (
        format!(
            r#"<link name="{name}"><inertial><mass value="{mass}"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>"#
        ),
        format!(
            r#"<joint name="{name}_joint" type="fixed"><parent link="{side}_foot"/><child link="{name}"/><origin xyz="{xyz}"/></joint>"#
        ),
    )
}

#[test]
fn mesh_feet_take_the_sole_from_a_sole_link_before_asking_for_sole() {
    // TALOS's talos_reduced.urdf has mesh feet and a 10 g `right_sole_link` 0.107 m below the ankle: the import
    // said "--right-foot: … has no box … collision geometry" although no --right-foot was given.
    let text = mesh_feet(|s| marker(s, &format!("{s}_sole_link"), 0.01, "0 0 -0.107"));
    let m = import(&text, &ImportOptions::default()).unwrap();
    let f = m.feet.unwrap()[0];
    let (heel, toe) = (m.points[f.heel].local, m.points[f.toe_tip].local);
    // Leg 0.907 m (hip at 0, sole at −0.907): sole 0.25 × 0.907 = 0.22675 m centred on the frame.
    let half = 0.5 * posture_opt::model::import::SOLE_LENGTH_PER_LEG * 0.907;
    assert!(
        (heel[0] + half).abs() < 1e-12 && (toe[0] - half).abs() < 1e-12,
        "{heel:?} {toe:?}"
    );
    assert!((heel[1] + 0.107).abs() < 1e-12 && (toe[1] + 0.107).abs() < 1e-12);
    assert!(m
        .spec
        .assumptions
        .iter()
        .any(|a| a.contains("r_sole_link") && a.contains("assumed")));
    // Force-sensor frames (massless, no geometry) at heel and toe give the sole's extent itself.
    let text = mesh_feet(|s| {
        let (a, b) = marker(s, &format!("{s}_fsr_heel"), 0.0, "-0.06 0 -0.09");
        let (c, d) = marker(s, &format!("{s}_fsr_toe"), 0.0, "0.14 0 -0.09");
        (a + &c, b + &d)
    });
    let m = import(&text, &ImportOptions::default()).unwrap();
    let f = m.feet.unwrap()[1];
    assert!((m.points[f.heel].local[0] + 0.06).abs() < 1e-12 && (m.points[f.toe_tip].local[0] - 0.14).abs() < 1e-12);
    // Without any: the error names the foot (not an option that was not given) and asks for --sole.
    let e = import(
        &mesh_feet(|_| (String::new(), String::new())),
        &ImportOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.contains(": right foot: the right foot") && !e.contains("--right-foot") && e.contains("--sole"),
        "{e}"
    );
}

#[test]
fn head_fallback_skips_the_arms_and_is_stated() {
    // simple_humanoid has no link named *head*: the import silently took the highest CoM, RARM_LINK1. Now the
    // choice is the highest CoM on the sagittal midline, stated in the report and the model's assumptions.
    let arm = (
        r#"<link name="r_arm"><inertial><origin xyz="0 0 0.4"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#,
        r#"<joint name="r_shoulder" type="revolute"><parent link="pelvis"/><child link="r_arm"/><origin xyz="0 -0.25 0.5"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="20" velocity="5"/></joint>"#,
    );
    let text = toy(arm.0, arm.1).replace(r#""head""#, r#""cranium""#);
    let imp = posture_opt::model::import::import_urdf_str("toy.urdf", &text, &ImportOptions::default()).unwrap();
    assert_eq!(imp.spec.head.as_ref().unwrap().body, "cranium");
    let said = "No URDF link is named *head*: the head is link cranium";
    assert!(
        imp.spec.assumptions.iter().any(|a| a.starts_with(said)),
        "{:?}",
        imp.spec.assumptions
    );
    assert!(imp.report.iter().any(|l| l.contains(said)));
    // Before, the arm (CoM 0.9 m, above the cranium's 0.6 m) was the head.
    let head_z = |b: &str| {
        let m = posture_opt::Model::from_spec("toy", imp.spec.clone()).unwrap();
        let i = m.body_index(b).unwrap();
        m.joint_origin[i][1] + m.com[i][1]
    };
    assert!(head_z("r_arm") > head_z("cranium"));
}

#[test]
fn model_show_lists_feet_sole_head_and_derived_gait_defaults_with_aligned_long_names() {
    // `model show` printed no feet, sole or head, and a name longer than its fixed 13-character columns pushed
    // the rest of its row out of line.
    let long = "l_knee_pitch_joint_of_a_long_name";
    let text = toy("", "").replace("\"l_knee\"", &format!("\"{long}\""));
    let m = import(&text, &ImportOptions::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("posture-opt-show-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("toy.json");
    std::fs::write(&path, serde_json::to_string(&m.spec).unwrap()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(["model", "show", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = String::from_utf8(out.stdout).unwrap();
    for want in [
        "  right foot r_foot, rigid (no toe joint); heel right_heel [-0.070, -0.060]",
        "toe tip r_foot_tip [0.130, -0.060]; sole 0.200 m long, 0.060 m below the ankle",
        "head: body head, task point head_tip [0.000, 0.100] m in its frame",
        "gait defaults derived from the model (leg length 0.860 m",
        "  gait.step_length = 0.3035 m",
        "imported from toy.urdf (URDF robot \"toy\", base link pelvis; forward +x, up +z of its root frame)",
    ] {
        assert!(s.contains(want), "missing {want:?} in\n{s}");
    }
    // Every joint row has its type column at the same place, the long name's included.
    let rows: Vec<&str> = s
        .lines()
        .filter(|l| l.contains(" revolute ") || l.contains(" prismatic "))
        .collect();
    assert_eq!(rows.len(), m.nv);
    let col = |l: &str| l.find(" revolute ").or_else(|| l.find(" prismatic ")).unwrap();
    assert!(rows.iter().all(|r| col(r) == col(rows[0])), "{rows:#?}");
    assert!(rows.iter().any(|r| r.contains(long)));
    let json = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(["model", "show", path.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["feet"]["left"]["foot"], "l_foot");
    assert!((v["feet"]["left"]["sole_length_m"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    assert_eq!(v["head"]["body"], "head");
    assert!(v["derived_defaults"]
        .as_array()
        .unwrap()
        .iter()
        .any(|l| l.as_str().unwrap().starts_with("gait.step_period")));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mjcf_export_joint_damping_is_the_models_from_the_urdf_dynamics() {
    // `export mjcf` of an imported robot must carry the URDF's `<dynamics damping>` (through the model), not 0.
    let text = toy("", "").replace(
        r#"velocity="5"/>"#,
        r#"velocity="5"/><dynamics damping="0.7" friction="0"/>"#,
    );
    let m = import(&text, &ImportOptions::default()).unwrap();
    let x = to_mjcf(&m, &posture_opt::dynamics::neutral(&m));
    for i in (0..m.nv).filter(|&i| m.actuated[i]) {
        assert_eq!(m.damping[i], 0.7, "{}", m.joint_name[i]);
        let tag = x
            .split(&format!(r#"<joint name="{}""#, m.joint_name[i]))
            .nth(1)
            .unwrap();
        let tag = &tag[..tag.find("/>").unwrap()];
        assert!(tag.contains(r#"damping="0.7""#), "{tag}");
    }
}
