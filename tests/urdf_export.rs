//! The exported URDF reads back with a standard parser (urdf-rs) with our joint order and masses.

use posture_opt::model::{urdf::to_urdf, Model};

#[test]
fn urdf_round_trips_through_urdf_rs() {
    let model = Model::default_humanoid();
    let text = to_urdf(&model);
    let robot = urdf_rs::read_from_string(&text).expect("urdf-rs parses the export");
    let movable: Vec<&urdf_rs::Joint> = robot
        .joints
        .iter()
        .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .collect();
    let names: Vec<&str> = movable.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        model.joint_name.iter().map(|s| s.as_str()).collect::<Vec<_>>(),
        "joint order = q order"
    );
    assert_eq!(&names[..3], &["base_x", "base_z", "base_pitch"]);
    assert!(matches!(movable[0].joint_type, urdf_rs::JointType::Prismatic) && movable[0].axis.xyz.0 == [1.0, 0.0, 0.0]);
    assert!(matches!(movable[1].joint_type, urdf_rs::JointType::Prismatic) && movable[1].axis.xyz.0 == [0.0, 0.0, 1.0]);
    for j in &movable[2..] {
        assert!(matches!(j.joint_type, urdf_rs::JointType::Revolute));
        assert_eq!(j.axis.xyz.0, [0.0, 1.0, 0.0]);
    }
    let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    assert!((total - 64.2).abs() < 1e-9, "URDF total mass {total}");
    for i in 0..model.nv {
        let link = robot.links.iter().find(|l| l.name == model.body_name[i]).unwrap();
        if !model.real_body[i] {
            // The planar-base links carry a token mass and inertia so that MuJoCo accepts them as moving bodies.
            assert_eq!(
                link.inertial.mass.value,
                posture_opt::model::urdf::BASE_LINK_MASS,
                "{}",
                link.name
            );
            assert_eq!(link.inertial.inertia.iyy, posture_opt::model::urdf::BASE_LINK_MASS);
            continue;
        }
        assert!(
            (link.inertial.mass.value - model.mass[i]).abs() < 1e-12,
            "{}",
            link.name
        );
        assert!((link.inertial.inertia.iyy - model.inertia[i]).abs() < 1e-12);
        assert!((link.inertial.origin.xyz.0[0] - model.com[i][0]).abs() < 1e-12);
        assert!((link.inertial.origin.xyz.0[2] - model.com[i][1]).abs() < 1e-12);
    }
    // A fixed frame for every named point: link tips and contact points.
    for p in &model.points {
        let j = robot
            .joints
            .iter()
            .find(|j| j.child.link == p.name)
            .unwrap_or_else(|| panic!("frame {}", p.name));
        assert!(matches!(j.joint_type, urdf_rs::JointType::Fixed));
        assert_eq!(j.parent.link, model.body_name[p.body]);
        assert_eq!(j.origin.xyz.0, [p.local[0], 0.0, p.local[1]]);
    }
    for name in [
        "head_tip",
        "r_heel",
        "r_ball",
        "r_toe_tip",
        "l_heel",
        "l_ball",
        "l_toe_tip",
        "r_upper_leg_tip",
    ] {
        assert!(robot.links.iter().any(|l| l.name == name), "{name}");
    }
}

#[test]
fn export_command_writes_the_file() {
    let dir = std::env::temp_dir().join(format!("posture-opt-urdf-{}", std::process::id()));
    let path = dir.join("humanoid18.urdf");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(["export", "urdf", "default", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&path).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    assert_eq!(robot.name, "humanoid18");
    assert_eq!(
        robot
            .joints
            .iter()
            .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
            .count(),
        21
    );
}

/// urdfdom (hence Pinocchio) numbers joints depth-first, visiting each link's child joints sorted by joint name.
/// The default model is laid out so that this numbering is our q order: a Pinocchio `q` is ours unpermuted.
#[test]
fn urdfdom_depth_first_order_equals_q_order() {
    let model = Model::default_humanoid();
    let robot = urdf_rs::read_from_string(&to_urdf(&model)).unwrap();
    fn visit(link: &str, robot: &urdf_rs::Robot, out: &mut Vec<String>) {
        let mut kids: Vec<&urdf_rs::Joint> = robot.joints.iter().filter(|j| j.parent.link == link).collect();
        kids.sort_by(|a, b| a.name.cmp(&b.name));
        for j in kids {
            if !matches!(j.joint_type, urdf_rs::JointType::Fixed) {
                out.push(j.name.clone());
            }
            visit(&j.child.link, robot, out);
        }
    }
    let mut order = Vec::new();
    visit("world", &robot, &mut order);
    assert_eq!(order, model.joint_name);
}
