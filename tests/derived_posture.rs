//! A posture the tool derives from the model (issue 22): a problem whose `posture` gives contacts only gets
//! both feet flat on the ground, the hips at the asked fraction of the leg length, the CoM over the support and
//! every leg joint inside its limits; the optimum is the best start the gait planner accepts.

use posture_opt::dynamics::contact::{Contact, ContactKind, Side};
use posture_opt::dynamics::{com, kinematics, Data};
use posture_opt::model::Model;
use posture_opt::posture::derive::{derive, leg_length, DeriveTargets, LIMIT_MARGIN};
use posture_opt::problem::Problem;
use std::path::Path;

fn double_support() -> Vec<Contact> {
    [Side::Right, Side::Left]
        .map(|side| Contact {
            side,
            kind: ContactKind::Surface,
        })
        .to_vec()
}

/// The checks every derived posture must pass, on `model` at `ratio` and `stance`; returns the hip height over
/// the leg length.
fn check_derived(model: &Model, ratio: f64, stance: f64) -> f64 {
    let t = DeriveTargets {
        waist_ratio: ratio,
        stance,
        lift: 0.0,
    };
    let dv = derive(model, &double_support(), &t).expect("derivable");
    let mut d = Data::new(model);
    kinematics::forward_kinematics(model, &mut d, &dv.q);
    let feet = model.feet.unwrap();
    for f in feet {
        // Flat and on the ground: heel and toe tip at z = 0.
        for p in [f.heel, f.toe_tip] {
            let z = d.point_position(model, p)[1];
            assert!(z.abs() < 1e-6, "sole point at z = {z}");
        }
    }
    let ankle_dx = d.origin[feet[1].foot][0] - d.origin[feet[0].foot][0];
    assert!((ankle_dx - stance).abs() < 1e-6, "stance {ankle_dx} for {stance}");
    let centre = |f: posture_opt::model::Foot| {
        0.5 * (d.point_position(model, f.heel)[0] + d.point_position(model, f.toe_tip)[0])
    };
    let mid = 0.5 * (centre(feet[0]) + centre(feet[1]));
    let cx = com::center_of_mass(model, &d)[0];
    assert!((cx - mid).abs() < 1e-6, "CoM x {cx} over the support's middle {mid}");
    let groups = posture_opt::model::joint_groups(model);
    let neutral = posture_opt::dynamics::neutral(model);
    for i in (0..model.nv).filter(|&i| model.actuated[i]) {
        if groups[i] != posture_opt::model::JointGroup::Leg {
            assert_eq!(
                dv.q[i], neutral[i],
                "{} is not a leg joint: at rest",
                model.joint_name[i]
            );
            continue;
        }
        assert!(
            dv.q[i] >= model.lower[i] + LIMIT_MARGIN - 1e-9 && dv.q[i] <= model.upper[i] - LIMIT_MARGIN + 1e-9,
            "{} = {} outside its limits with the margin",
            model.joint_name[i],
            dv.q[i]
        );
    }
    dv.waist_ratio
}

/// On the bundled humanoid no limit binds: the hips reach the asked ratio exactly, the waist is level, and a
/// deeper crouch is lower.
#[test]
fn derived_posture_has_flat_feet_hips_at_the_ratio_and_joints_inside_their_limits() {
    let m = Model::default_humanoid();
    let high = check_derived(&m, 0.95, 0.15);
    let low = check_derived(&m, 0.85, 0.0);
    assert!(
        (high - 0.95).abs() < 1e-6,
        "hips at {high} of the leg length, asked 0.95"
    );
    assert!((low - 0.85).abs() < 1e-6, "hips at {low} of the leg length, asked 0.85");
    let l = leg_length(&m).unwrap();
    assert!(l > 0.5 && l < 1.2, "leg length {l} m");
}

/// TALOS (problems/models/talos.json): a problem with contacts only loads with derived leg joints, says so,
/// and its nominal walks in the gait planner.
#[test]
fn talos_contacts_only_problem_gets_a_derived_posture() {
    let text = r#"{"name": "t", "model": "models/talos.json", "terrain": {"type": "flat"},
        "posture": {"contacts": [{"side": "right", "kind": "surface"}, {"side": "left", "kind": "surface"}]}}"#;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    let pb = Problem::from_json("t.json", text, Some(&dir)).expect("loads");
    let line = pb
        .derived
        .iter()
        .find(|l| l.starts_with("posture.joints = derived"))
        .expect("a derived line");
    assert!(line.contains("leg_right_4_joint"), "{line}");
    let knee = pb.spec.posture.joints["leg_right_4_joint"];
    assert!(knee > 0.3 && knee < 1.5, "knee bent by {knee} rad");
    let (o, choice) = pb.optimize_walkable(None).expect("optimises");
    assert!(choice.accepted.is_some(), "a start the gait accepts: {choice:?}");
    let best = o
        .starts
        .iter()
        .map(|s| s.1)
        .filter(|d| d.is_finite())
        .fold(f64::MIN, f64::max);
    // The accepted optimum is the best start of its run, and walks; every refused start was refused by the gait
    // planner. Without a tightened waist bound the refused starts are the better ones of the same run.
    assert!(o.optimal.drmsi <= best * (1.0 + 1e-9));
    assert!(choice.rejected.iter().all(|r| r.2.contains("gait")), "{choice:?}");
    match choice.waist_bound {
        None => assert!(choice.rejected.iter().all(|r| r.1 >= o.optimal.drmsi)),
        Some(w) => assert!(
            o.optimal.q[1] <= w + 1e-9 && w > o.nominal.q[1],
            "waist {} bound {w}",
            o.optimal.q[1]
        ),
    }
    assert!(pb.walk_inputs().gait.step_length > 0.0);
    assert!(posture_opt::simulate::walk::plannable(&pb.walk_inputs(), &o.optimal.q, &pb.spec.posture.contacts).is_ok());
    assert!(
        o.optimal.drmsi > o.nominal.drmsi,
        "{} vs {}",
        o.optimal.drmsi,
        o.nominal.drmsi
    );
}

/// A derivation setting outside its range is refused naming the field.
#[test]
fn waist_ratio_out_of_range_is_refused_naming_the_field() {
    let text = r#"{"name": "t", "model": "models/talos.json", "terrain": {"type": "flat"},
        "posture": {"contacts": [{"side": "right", "kind": "surface"}], "waist_ratio": 1.5}}"#;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    let Err(e) = Problem::from_json("t.json", text, Some(&dir)) else {
        panic!("a waist ratio of 1.5 was accepted");
    };
    let e = e.to_string();
    assert!(e.contains("posture.waist_ratio"), "{e}");
}

/// `Optimization::choose`: refusing the best start makes the next-best the optimum (its DRMSI and its report);
/// refusing every start leaves the optimum as it was.
#[test]
fn choose_takes_the_best_accepted_start_and_keeps_the_optimum_when_none_is() {
    let pb = Problem::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/even.json")).unwrap();
    let mut o = posture_opt::optimize::optimize(&pb.optimize_inputs(), None, None).unwrap();
    let (best_q, best_d) = (o.optimal.q.clone(), o.optimal.drmsi);
    let none = o.choose(&mut |_| Err("no".into()));
    assert_eq!(none.accepted, None);
    assert_eq!(o.optimal.q, best_q);
    let c = o.choose(&mut |q| {
        let far = q.iter().zip(&best_q).any(|(a, b)| (a - b).abs() > 1e-6);
        if far {
            Ok(())
        } else {
            Err("the best".into())
        }
    });
    assert!(!c.rejected.is_empty() && (c.rejected[0].1 - best_d).abs() < 1e-9 * best_d);
    if let Some(label) = c.accepted {
        let d = o.starts.iter().find(|s| s.0 == label).unwrap().1;
        assert!(
            (o.optimal.drmsi - d).abs() < 1e-9 * d.abs(),
            "{} vs {d}",
            o.optimal.drmsi
        );
        assert!(o.optimal.drmsi <= best_d);
        assert_eq!(
            o.report.x,
            o.finals[o.starts.iter().position(|s| s.0 == label).unwrap()].x
        );
    }
}

/// The bundled humanoid with simple_humanoid's leg limits (example-robot-data's URDF): no ankle dorsiflexes
/// (ankles in [0, 0.9] rad), the right knee bends only forward, the left one mostly backward. With a foot flat
/// and the ankle ≥ 0 the right shin cannot lean forward over its foot, so the right ankle is at or ahead of the
/// hip and only the left foot can trail.
fn ankles_that_cannot_dorsiflex() -> Model {
    let mut m = Model::default_humanoid();
    for (name, lo, hi) in [
        ("r_ankle", 0.0, 0.9),
        ("l_ankle", 0.0, 0.9),
        ("l_hip", -0.35, 1.57),
        ("l_knee", -2.1, 0.7),
        ("r_hip", -0.52, 0.52),
    ] {
        let i = m.joint_index(name).unwrap();
        (m.lower[i], m.upper[i]) = (lo, hi);
    }
    m
}

/// Regression (simple_humanoid failed with "no leg configuration … task residual 6.71e-1"): the left foot
/// cannot stand ahead, so the derivation puts it behind and says so (`stance` negative), with both feet flat,
/// the CoM over the support and every leg joint inside its limits; the mid-stance check then says why no
/// flat-foot gait at this waist height walks it, while the bundled humanoid passes it.
#[test]
fn derivation_mirrors_the_stance_when_only_one_foot_can_lead_and_midstance_says_why_it_cannot_walk() {
    let m = ankles_that_cannot_dorsiflex();
    let t = DeriveTargets {
        waist_ratio: 0.92,
        stance: 0.13,
        lift: 0.0,
    };
    let dv = derive(&m, &double_support(), &t).expect("derivable with the left foot behind");
    assert_eq!(dv.stance, -0.13);
    let mut d = Data::new(&m);
    kinematics::forward_kinematics(&m, &mut d, &dv.q);
    let feet = m.feet.unwrap();
    let dx = d.origin[feet[1].foot][0] - d.origin[feet[0].foot][0];
    assert!((dx + 0.13).abs() < 1e-6, "left ankle {dx} m from the right");
    for p in feet.iter().flat_map(|f| [f.heel, f.toe_tip]) {
        assert!(d.point_position(&m, p)[1].abs() < 1e-6, "a sole point off the ground");
    }
    for i in (0..m.nv).filter(|&i| m.actuated[i]) {
        assert!(dv.q[i] >= m.lower[i] - 1e-12 && dv.q[i] <= m.upper[i] + 1e-12, "{}", m.joint_name[i]);
    }
    // The hips cannot go down to 0.92: a shin that cannot lean forward keeps the right leg almost straight.
    assert!(dv.waist_ratio > 0.95, "hips at {}", dv.waist_ratio);
    let why = posture_opt::posture::derive::midstance(&m, &double_support(), dv.waist_ratio).unwrap_err();
    assert!(why.contains("cannot pass over the feet"), "{why}");
    let ok = posture_opt::posture::derive::midstance(&Model::default_humanoid(), &double_support(), 0.92);
    assert_eq!(ok, Ok(()));
}

/// When neither foot can trail (both ankles without dorsiflexion and both knees bending forward only), no
/// stance puts the CoM over the support; the error names the joints at their limits.
#[test]
fn underivable_posture_names_the_joints_at_their_limits() {
    let mut m = Model::default_humanoid();
    for name in ["r_ankle", "l_ankle"] {
        let i = m.joint_index(name).unwrap();
        (m.lower[i], m.upper[i]) = (0.0, 0.9);
    }
    let t = DeriveTargets {
        waist_ratio: 0.92,
        stance: 0.13,
        lift: 0.0,
    };
    let e = derive(&m, &double_support(), &t).unwrap_err();
    assert!(e.contains("at their limits:") && e.contains("ankle lower 0.000 rad"), "{e}");
}
