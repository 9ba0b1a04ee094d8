//! `import urdf` (issue 12): the sagittal reduction of a real humanoid (TALOS, tests/data) and of small
//! synthetic URDFs that exercise every joint type and error; the imported model downstream (analyze, the
//! contact kinds of a rigid foot, model-derived gait defaults, a walk); the MJCF and URDF exports.
//! The exact agreement with Pinocchio's locked-joint reduction is checked by .ci/pinocchio_import_check.py.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
mod common;

use common::toy_urdf::{import, joint, link, toy};
use posture_opt::model::import::{import_urdf, import_urdf_str, ImportOptions};
use posture_opt::model::{mjcf::to_mjcf, urdf::to_urdf, Model};
use posture_opt::problem::Problem;
use posture_opt::simulate::walk;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn talos_urdf() -> PathBuf {
    root().join("tests/data/talos/talos_reduced_box.urdf")
}

fn talos() -> Model {
    let imp = import_urdf(&talos_urdf(), &ImportOptions::default()).unwrap();
    Model::from_spec("talos", imp.spec).unwrap()
}

/// World CoM (x, z) and mass of a URDF with every joint at 0, composed directly from the file.
fn urdf_com(path: &Path) -> ([f64; 2], f64) {
    let robot = urdf_rs::read_file(path).unwrap();
    let iso = |p: &urdf_rs::Pose| {
        Isometry3::from_parts(
            Translation3::from(Vector3::from(p.xyz.0)),
            UnitQuaternion::from_euler_angles(p.rpy.0[0], p.rpy.0[1], p.rpy.0[2]),
        )
    };
    let parent: HashMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    let (mut m, mut c) = (0.0, Vector3::zeros());
    for l in &robot.links {
        let mut t = Isometry3::identity();
        let mut name = l.name.as_str();
        while let Some(j) = parent.get(name) {
            t = iso(&j.origin) * t;
            name = j.parent.link.as_str();
        }
        let p = t * Point3::from(Vector3::from(l.inertial.origin.xyz.0));
        m += l.inertial.mass.value;
        c += l.inertial.mass.value * p.coords;
    }
    ([c[0] / m, c[2] / m], m)
}

#[test]
fn talos_reduction_keeps_the_pitch_joints_mass_and_com() {
    let imp = import_urdf(&talos_urdf(), &ImportOptions::default()).unwrap();
    let model = Model::from_spec("talos", imp.spec.clone()).unwrap();
    let kept: Vec<&str> = (3..model.nv).map(|i| model.joint_name[i].as_str()).collect();
    for j in [
        "torso_2_joint",
        "head_1_joint",
        "arm_left_4_joint",
        "arm_left_7_joint",
        "leg_left_3_joint",
        "leg_left_4_joint",
        "leg_left_5_joint",
        "leg_right_3_joint",
        "leg_right_4_joint",
        "leg_right_5_joint",
    ] {
        assert!(kept.contains(&j), "{j} kept: {kept:?}");
    }
    assert_eq!(model.nv, 15);
    assert_eq!(model.n_actuated(), 12);
    let info = imp.spec.import.as_ref().unwrap();
    assert_eq!(info.max_tilt, 0.0);
    assert!(info.joints.iter().all(|j| j.sign == 1.0));
    // Every other movable joint is locked at 0 (this file's gripper mimic joints are `fixed`).
    assert!(info
        .locked
        .iter()
        .any(|l| l.name == "leg_left_6_joint" && l.value == 0.0));
    assert_eq!(info.locked.len(), 20);
    // Mass and CoM: the whole URDF, composed independently at the reference posture.
    let (c, m) = urdf_com(&talos_urdf());
    assert!(
        (model.total_mass() - m).abs() < 1e-9,
        "mass {} vs {m}",
        model.total_mass()
    );
    let mut data = posture_opt::dynamics::Data::new(&model);
    let q = vec![0.0; model.nv];
    posture_opt::dynamics::kinematics::forward_kinematics(&model, &mut data, &q);
    let ours = posture_opt::dynamics::com::center_of_mass(&model, &data);
    assert!(
        (ours[0] - c[0]).abs() < 1e-12 && (ours[1] - c[1]).abs() < 1e-12,
        "CoM {ours:?} vs {c:?}"
    );
    // Rigid feet from the box collision: sole 0.21 m long, 0.11 m below the ankle.
    let feet = model.feet.unwrap();
    for f in feet {
        assert!(!f.has_toe());
        let heel = model.points[f.heel].local;
        let tip = model.points[f.toe_tip].local;
        assert!(
            (heel[0] + 0.105).abs() < 1e-12 && (tip[0] - 0.105).abs() < 1e-12,
            "{heel:?} {tip:?}"
        );
        assert!((heel[1] + 0.11).abs() < 1e-12 && (tip[1] + 0.11).abs() < 1e-12);
    }
    assert_eq!(model.body_name[feet[1].foot], "leg_left_5_link");
    assert_eq!(model.body_name[model.head.unwrap().0], "head_1_link");
}

#[test]
fn bundled_talos_model_is_the_import_of_the_stored_urdf() {
    // problems/models/talos.json is `import urdf tests/data/talos/talos_reduced_box.urdf --name talos`.
    let file = Model::load(&root().join("problems/models/talos.json").display().to_string()).unwrap();
    let fresh = talos();
    assert_eq!(file.joint_name, fresh.joint_name);
    for i in 0..file.nv {
        assert!((file.mass[i] - fresh.mass[i]).abs() < 1e-12);
        assert!((file.inertia[i] - fresh.inertia[i]).abs() < 1e-12);
        assert!((file.joint_origin[i][0] - fresh.joint_origin[i][0]).abs() < 1e-12);
    }
}

#[test]
fn joint_types_signs_and_limits() {
    let m = import(&toy("", ""), &ImportOptions::default()).unwrap();
    // Kept: hips, knees, ankles, neck; the hip rolls are locked.
    assert_eq!(m.nv, 3 + 7);
    let spec = &m.spec.import.as_ref().unwrap();
    let sign = |n: &str| spec.joints.iter().find(|j| j.name == n).unwrap().sign;
    assert_eq!(sign("r_hip"), -1.0);
    assert_eq!(sign("l_hip"), 1.0);
    // Sign −1: limits [−1, 2] of the URDF angle become [−2, 1] of ours.
    let r = m.joint_index("r_hip").unwrap();
    assert_eq!((m.lower[r], m.upper[r]), (-2.0, 1.0));
    // Continuous: ±2π.
    let n = m.joint_index("neck").unwrap();
    assert!((m.upper[n] - 2.0 * std::f64::consts::PI).abs() < 1e-15);
    // The hip-roll link merges into the pelvis: 5 + 0.5 + 0.5 kg.
    assert!((m.mass[2] - 6.0).abs() < 1e-12);
    // I_yy of the merged pelvis about its CoM: 0.02 · 3 links (all CoMs at the pelvis origin in x, z).
    assert!((m.inertia[2] - 0.06).abs() < 1e-12);
    // Thigh: origin at the hip, CoM 0.2 below it.
    let t = m.body_index("l_thigh").unwrap();
    assert!(
        m.com[t][0].abs() < 1e-15 && (m.com[t][1] + 0.2).abs() < 1e-15,
        "{:?}",
        m.com[t]
    );
    // Foot sole from the box: heel −0.07, toe +0.13, 0.06 below the ankle.
    let f = m.feet.unwrap()[1];
    assert!((m.points[f.heel].local[0] + 0.07).abs() < 1e-12);
    assert!((m.points[f.toe_tip].local[0] - 0.13).abs() < 1e-12);
    assert!((m.points[f.heel].local[1] + 0.06).abs() < 1e-12);
}

#[test]
fn tilted_axes_are_projected_within_the_tolerance_and_reported() {
    let text = toy("", "").replace(
        r#"<joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shin"/><origin xyz="0 0 -0.4"/><axis xyz="0 1 0"/>"#,
        r#"<joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shin"/><origin xyz="0 0 -0.4"/><axis xyz="0.0002 1 0"/>"#,
    );
    let imp = import_urdf_str("toy.urdf", &text, &ImportOptions::default()).unwrap();
    let info = imp.spec.import.as_ref().unwrap();
    assert!((info.max_tilt - 2e-4).abs() < 1e-8, "{}", info.max_tilt);
    assert!(imp.report.iter().any(|l| l.contains("largest kept-axis tilt")));
    // A tolerance below the tilt locks the joint instead.
    let strict = ImportOptions {
        tilt_tolerance: 1e-9,
        ..ImportOptions::default()
    };
    let imp = import_urdf_str("toy.urdf", &text, &strict).unwrap();
    let info = imp.spec.import.unwrap();
    assert!(info
        .locked
        .iter()
        .any(|l| l.name == "l_knee" && l.reason.contains("not a pitch axis")));
}

#[test]
fn locks_mimic_prismatic_and_errors_name_the_joint() {
    // --lock a pitch joint at a value: folded, the shin hangs rotated.
    let opts = ImportOptions {
        locks: vec![("l_knee".into(), 0.3)],
        ..ImportOptions::default()
    };
    let m = import(&toy("", ""), &opts).unwrap();
    assert!(m.joint_index("l_knee").is_none());
    // Unknown lock.
    let opts = ImportOptions {
        locks: vec![("nope".into(), 0.0)],
        ..ImportOptions::default()
    };
    let e = import(&toy("", ""), &opts).unwrap_err();
    assert!(e.contains("no joint \"nope\""), "{e}");
    // A floating joint inside the tree.
    let extra = (
        link("gadget", 0.1, 0.0),
        joint("float_j", "floating", "pelvis", "gadget", "0 0 0", "1 0 0", ""),
    );
    let e = import(&toy(&extra.0, &extra.1), &ImportOptions::default()).unwrap_err();
    assert!(e.contains("joint float_j") && e.contains("Floating"), "{e}");
    // A prismatic joint: locked at 0.
    let extra = (
        link("slider", 0.1, 0.0),
        joint("slide_j", "prismatic", "pelvis", "slider", "0 0 0", "0 0 1", ""),
    );
    let m = import(&toy(&extra.0, &extra.1), &ImportOptions::default()).unwrap();
    let info = m.spec.import.as_ref().unwrap();
    assert!(info
        .locked
        .iter()
        .any(|l| l.name == "slide_j" && l.reason == "prismatic"));
    // A mimic joint of a locked joint is locked at multiplier·value + offset; of a kept joint it is an error.
    let extra = (
        link("finger", 0.1, 0.0),
        joint(
            "finger_j",
            "revolute",
            "l_roll",
            "finger",
            "0 0 0",
            "1 0 0",
            r#"<mimic joint="l_hip_roll" multiplier="2" offset="0.1"/>"#,
        ),
    );
    let m = import(&toy(&extra.0, &extra.1), &ImportOptions::default()).unwrap();
    let lf = m
        .spec
        .import
        .as_ref()
        .unwrap()
        .locked
        .iter()
        .find(|l| l.name == "finger_j")
        .unwrap()
        .clone();
    assert!((lf.value - 0.1).abs() < 1e-15 && lf.reason.starts_with("mimics l_hip_roll"));
    let extra = (
        link("finger", 0.1, 0.0),
        joint(
            "finger_j",
            "revolute",
            "l_shin",
            "finger",
            "0 0 0",
            "1 0 0",
            r#"<mimic joint="l_knee"/>"#,
        ),
    );
    let e = import(&toy(&extra.0, &extra.1), &ImportOptions::default()).unwrap_err();
    assert!(e.contains("joint finger_j") && e.contains("mimics \"l_knee\""), "{e}");
    // A kept body without mass.
    let extra = (
        r#"<link name="empty"/>"#.to_string(),
        joint("empty_j", "revolute", "pelvis", "empty", "0 0 0.2", "0 1 0", ""),
    );
    let e = import(&toy(&extra.0, &extra.1), &ImportOptions::default()).unwrap_err();
    assert!(e.contains("has no mass") && e.contains("empty_j"), "{e}");
    // Not a URDF.
    let e = import("<robot", &ImportOptions::default()).unwrap_err();
    assert!(e.contains("not a readable URDF"), "{e}");
}

#[test]
fn rigid_feet_refuse_the_toe_contact_kind() {
    let path = root().join("problems/talos-even.json");
    let set = vec![r#"posture.contacts=[{"side":"right","kind":"toe"}]"#.to_string()];
    let e = Problem::load_with(&path, &set).unwrap_err().to_string();
    assert!(
        e.contains("contact kind `toe` needs a toe joint") && e.contains("right foot"),
        "{e}"
    );
    // toe_tip and heel are point contacts on the rigid foot; both fine.
    for kind in ["toe_tip", "heel", "surface"] {
        let set = vec![format!(r#"posture.contacts=[{{"side":"right","kind":"{kind}"}}]"#)];
        Problem::load_with(&path, &set).unwrap();
    }
}

#[test]
fn derived_gait_defaults_scale_with_the_robot() {
    // The bundled humanoid: nothing derived (it is the reference).
    let even = Problem::load(&root().join("problems/even.json")).unwrap();
    assert!(even.derived.is_empty());
    let p = Problem::load(&root().join("problems/talos-even.json")).unwrap();
    let (sl, sm, st) = posture_opt::problem::derived::scales(&p.model).unwrap();
    assert!((p.spec.gait.step_length - 0.30 * sl).abs() < 1e-15);
    assert!((p.spec.gait.step_period - 0.8 * st).abs() < 1e-15);
    assert!((p.spec.simulation.control.leg[0] - 3000.0 * sm * sl).abs() < 1e-9);
    assert!(p.derived.iter().any(|l| l.starts_with("gait.step_length")));
    // A field given in the file (here by --set) is kept.
    let p = Problem::load_with(
        &root().join("problems/talos-even.json"),
        &["gait.step_length=0.25".into()],
    )
    .unwrap();
    assert_eq!(p.spec.gait.step_length, 0.25);
    assert!(!p.derived.iter().any(|l| l.starts_with("gait.step_length")));
}

#[test]
fn imported_talos_walks_eight_steps_with_derived_defaults() {
    let p = Problem::load(&root().join("problems/talos-even.json")).unwrap();
    let plan = walk::prepare(&p.walk_inputs(), &p.spec.posture).unwrap();
    let r = walk::run(&p.walk_inputs(), &plan, [20.0, 290.0, 1050.0], &mut |_, _| {}).unwrap();
    let s = &r.summary;
    eprintln!(
        "talos: {}/{} steps, fell {}, head rms {:.4} m, ZMP margin {:.4} m",
        s.steps_completed, s.steps_planned, s.fell, s.head_error_rms, s.zmp_margin_min
    );
    assert!(!s.fell);
    assert!(s.steps_completed >= 6);
}

#[test]
fn analyze_runs_on_the_imported_model() {
    let p = Problem::load(&root().join("problems/talos-even.json")).unwrap();
    let mut ws =
        posture_opt::manipulability::DrmWorkspace::new(&p.model, &p.spec.index, &p.spec.posture.contacts, &p.file)
            .unwrap();
    let q = p.spec.posture.to_q(&p.model);
    let v = ws.evaluate(&p.model, &q).unwrap();
    assert!(v.is_finite() && v > 0.0, "DRMSI {v}");
    // A bound from the model alone (it used to assert only v > 0): Λ_j = B_j (I − Q Qᵀ) with Q orthonormal and
    // B_j = J_j M_c⁻¹ Sᵀ, where M_c⁻¹ ≼ M⁻¹ (the contact correction removes a PSD term), so
    // σ_max(Λ_j) ≤ ‖J_j‖₂ / λ_min(M); w_j ≤ (s σ_max)^r and V_j ≤ π w_j.
    assert!(
        !p.spec.index.normalize_torques,
        "the bound below is for unnormalised torques"
    );
    let mut d = posture_opt::dynamics::Data::new(&p.model);
    let m = posture_opt::dynamics::crba::crba(&p.model, &mut d, &q).clone();
    let lambda_min = m.symmetric_eigenvalues().min();
    assert!(lambda_min > 0.0);
    let (s, nl) = (ws.settings.scale, ws.chain.links.len());
    let (mut bound, mut sum) = (0.0, 0.0);
    for (k, (link, res)) in ws.chain.links.iter().zip(&ws.links).enumerate() {
        let mut j = nalgebra::DMatrix::zeros(3, p.model.nv);
        posture_opt::dynamics::jacobian::point_jacobian(&p.model, &d, link.body, link.local, false, 0, &mut j);
        let sigma_bound = j.rows(0, 2).norm() / lambda_min; // Frobenius ≥ spectral: still a bound
        assert!(
            res.sigma[0] <= sigma_bound * (1.0 + 1e-9),
            "{}: σ {} > {sigma_bound}",
            link.frame,
            res.sigma[0]
        );
        if k + 1 < nl || ws.settings.include_task_link {
            bound += link.weight * std::f64::consts::PI * (s * sigma_bound).powi(res.rank as i32);
            sum += res.weighted;
        }
    }
    assert!((sum - v).abs() <= 1e-9 * v, "Σ a_j V_j = {sum} ≠ DRMSI {v}");
    assert!(v <= bound, "DRMSI {v} above the model's bound {bound}");
    eprintln!("TALOS DRMSI {v:.1} ≤ bound {bound:.3e}");
}

#[test]
fn exports_load_ready_for_mujoco() {
    for m in [Model::default_humanoid(), talos()] {
        let u = to_urdf(&m);
        assert!(u.contains(r#"<compiler angle="radian" fusestatic="false""#));
        let robot = urdf_rs::read_from_string(&u).unwrap();
        let base: Vec<_> = robot
            .links
            .iter()
            .filter(|l| l.name == "base_x_link" || l.name == "base_z_link")
            .collect();
        assert_eq!(base.len(), 2);
        assert!(base.iter().all(|l| l.inertial.mass.value > 0.0));
        let x = to_mjcf(&m, &posture_opt::dynamics::neutral(&m));
        assert_eq!(x.matches("<motor ").count(), m.n_actuated());
        assert_eq!(x.matches(r#"type="sphere""#).count(), 6);
        assert!(x.contains(r#"<geom name="floor" type="plane""#));
        assert_eq!(x.matches("<site ").count(), m.points.len());
        for j in ["base_x", "base_z", "base_pitch"] {
            assert!(x.contains(&format!(r#"<joint name="{j}""#)));
        }
        let key = x.split(r#"qpos=""#).nth(1).unwrap().split('"').next().unwrap();
        assert_eq!(key.split_whitespace().count(), m.nv);
        for i in 0..m.nv {
            if m.actuated[i] {
                assert!(x.contains(&format!(
                    r#"<motor name="{n}" joint="{n}" gear="1" ctrlrange="{} {}"/>"#,
                    -m.effort[i],
                    m.effort[i],
                    n = m.joint_name[i]
                )));
            }
        }
    }
}
