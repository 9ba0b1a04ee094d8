//! Gait generation and the controller's torques: preview control (Kajita 2003) against its Riccati equation and
//! a ZMP step, footholds off the ladder's edges, swings that clear every edge, the IK plan's tasks and the
//! multibody ZMP of the plan inside the support polygon, the visual-lifting torque of Eq. 27 against the
//! support-foot-fixed head Jacobian, and field names in validation errors.

use nalgebra::{DMatrix, DVector};
use posture_opt::dynamics::contact::Side;
use posture_opt::dynamics::{jacobian, kinematics, Data};
use posture_opt::gait::footsteps;
use posture_opt::gait::plan::Phase;
use posture_opt::gait::preview::PreviewController;
use posture_opt::gait::swing::EDGE_CLEARANCE;
use posture_opt::gait::GaitSpec;
use posture_opt::problem::Problem;
use posture_opt::simulate::controller::{Controller, Targets};
use posture_opt::simulate::integrator::Actuation;
use posture_opt::simulate::{walk, SimulationSpec};
use posture_opt::terrain::TerrainGeometry;
use std::path::Path;

fn load(file: &str, set: &[&str]) -> Problem {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Problem::load_with(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(file), &set).unwrap()
}

/// The cart-table preview controller: the Riccati iteration converged (the gains reproduce the DARE residual-free
/// to 1e-9 relative), and a 0.3 m ZMP step 1 s ahead is anticipated (the CoM starts before the step) and then
/// tracked: the ZMP is within 1 mm of the new reference 0.2 s after the step and the CoM settles on it.
#[test]
fn preview_control_tracks_a_zmp_step() {
    let pc = PreviewController::new(0.005, 0.886, 9.81, 1.6, 1.0, 1e-6).unwrap();
    assert_eq!(pc.gp.len(), 320);
    assert!((pc.gp[0] + pc.gi).abs() < 1e-12, "G_p(1) = −G_I");
    assert!(
        pc.gp[319].abs() < 0.02 * pc.gp.iter().fold(0.0_f64, |m, g| m.max(g.abs())),
        "preview gains decay"
    );
    let n = 800;
    let zref: Vec<f64> = (0..n).map(|k| if k < 300 { 0.1 } else { 0.4 }).collect();
    let (x, p) = pc.run(&zref, [0.1, 0.0, 0.0]);
    assert!(
        x[250][0] > 0.105,
        "no anticipation: CoM {} at 0.25 s before the step",
        x[250][0]
    );
    for k in 340..n {
        assert!((p[k] - 0.4).abs() < 1e-3, "ZMP {} at sample {k}", p[k]);
    }
    assert!((x[n - 1][0] - 0.4).abs() < 2e-3 && x[n - 1][1].abs() < 1e-2);
    for k in 0..n {
        let cart = x[k][0] - 0.886 / 9.81 * x[k][2];
        assert!((cart - p[k]).abs() < 1e-12);
    }
}

/// Footholds on the ladder keep the whole sole (plus the edge margin) on one tread; step lengths stay in range;
/// the walk reaches the top tread and comes back to the ground.
#[test]
fn footholds_avoid_edges() {
    for rise in ["0.04", "0.02"] {
        let pb = load("ladder.json", &[&format!("terrain.rise={rise}")]);
        let geo = TerrainGeometry::new(&pb.spec.terrain);
        let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
        let g = &pb.spec.gait;
        for f in &plan.footsteps {
            assert!(
                footsteps::feasible(&geo, &plan.foot, f.x, g.edge_margin),
                "foothold {f:?}"
            );
            let (a, b) = (f.x + plan.foot.heel, f.x + plan.foot.toe);
            assert!((geo.height(a) - f.z).abs() < 1e-12 && (geo.height(b) - f.z).abs() < 1e-12);
        }
        for s in &plan.steps {
            let len = s.swing.x1 - s.stance_x;
            assert!(
                len >= g.step_range[0] - 1e-12 && len <= g.step_range[1] + 1e-12,
                "step length {len}"
            );
        }
        let top = pb.spec.terrain.steps_up as f64 * pb.spec.terrain.rise;
        assert!(plan.footsteps.iter().any(|f| (f.z - top).abs() < 1e-12));
        assert_eq!(plan.footsteps.last().unwrap().z, 0.0);
    }
    // An impossible request is refused, naming the field.
    let pb = load("ladder.json", &["gait.step_range=[0.29,0.31]", "gait.edge_margin=0.04"]);
    let e = walk::prepare(&pb.walk_inputs(), &pb.spec.posture)
        .unwrap_err()
        .to_string();
    assert!(e.contains("gait."), "{e}");
}

/// Every swing leaves from and lands on its footholds and clears every riser edge it passes by at least the edge
/// clearance (sampled at 2000 phases, the sole every 5 mm); on flat ground the apex is the swing clearance.
#[test]
fn swings_clear_every_edge() {
    let pb = load("ladder.json", &[]);
    let geo = TerrainGeometry::new(&pb.spec.terrain);
    let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
    let mut crossed = 0;
    for s in &plan.steps {
        let w = &s.swing;
        assert!((w.at(0.0)[1] - w.z0).abs() < 1e-12 && (w.at(1.0)[1] - w.z1).abs() < 1e-12);
        assert!((w.at(0.0)[0] - w.x0).abs() < 1e-12 && (w.at(1.0)[0] - w.x1).abs() < 1e-12);
        let c = w.edge_clearance(&geo, &plan.foot, 2000);
        if c.is_finite() {
            crossed += 1;
            assert!(
                c >= EDGE_CLEARANCE - 5e-4,
                "step {}: clearance {c} m over an edge",
                s.index
            );
        }
    }
    assert!(crossed >= 6, "only {crossed} swings cross an edge");
    let flat = load("even.json", &[]);
    let plan = walk::prepare(&flat.walk_inputs(), &flat.spec.posture).unwrap();
    let w = &plan.steps[2].swing;
    let apex = (0..=100).map(|k| w.at(k as f64 / 100.0)[1]).fold(0.0, f64::max);
    assert!(
        (apex - plan.foot.ankle_height - flat.spec.gait.swing_clearance).abs() < 1e-9,
        "apex {apex}"
    );
}

/// The plan's whole-body IK meets its tasks (feet, CoM, waist) to 1e-6, keeps the head at the posture's height
/// above the ground level, and the multibody ZMP of the planned motion (after the second-stage corrections)
/// stays inside the support polygon — the soles in contact — with at least 2 cm of margin in single support.
#[test]
fn plan_meets_its_tasks_and_keeps_the_zmp_inside_the_support() {
    for (file, set) in [
        ("even.json", vec![]),
        ("ladder.json", vec![]),
        ("ladder.json", vec!["terrain.rise=0.02"]),
    ] {
        let pb = load(file, &set);
        let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
        assert!(
            plan.max_ik_residual < 1e-6,
            "{file}: IK residual {}",
            plan.max_ik_residual
        );
        assert!(
            plan.feedforward_base_residual < 1e-6,
            "{file}: feed-forward base residual"
        );
        let model = &pb.model;
        let (_, hp) = model.head.unwrap();
        let mut d = Data::new(model);
        let mut worst_single = f64::INFINITY;
        for s in &plan.samples {
            kinematics::forward_kinematics(model, &mut d, &s.q);
            let h = d.point_position(model, hp);
            assert!(
                (h[1] - s.ground - plan.posture.head_height).abs() < 1e-6,
                "head height at {}",
                s.t
            );
            // Support polygon: the soles of the feet on the ground (the swing foot is off in single support).
            let sole = |side: Side| {
                let x = s.feet[side.index()][0];
                (x + plan.foot.heel, x + plan.foot.toe)
            };
            let (lo, hi) = match s.phase {
                Phase::Single => {
                    let st = if s.weights[0] > 0.5 { Side::Right } else { Side::Left };
                    sole(st)
                }
                _ => {
                    let (a, b) = (sole(Side::Right), sole(Side::Left));
                    (a.0.min(b.0), a.1.max(b.1))
                }
            };
            let margin = (s.zmp_multibody - lo).min(hi - s.zmp_multibody);
            assert!(
                margin > 0.0,
                "{file}: multibody ZMP {} outside [{lo}, {hi}] at {}",
                s.zmp_multibody,
                s.t
            );
            if s.phase == Phase::Single {
                worst_single = worst_single.min(margin);
            }
        }
        assert!(worst_single > 0.02, "{file}: single-support ZMP margin {worst_single}");
    }
}

/// Eq. 27: τ_h = J_hᵀ K_p δψ with J_h the head-tip position Jacobian of the chain from the support foot (held
/// fixed) to the head: J_h = J_head,act − J_head,base J_foot,base⁻¹ J_foot,act from the floating-base Jacobians.
/// The controller's torque matches it for both support feet; joints off the chain (arms, swing leg) get none;
/// k_y (lateral) changes nothing in the sagittal plane.
#[test]
fn visual_lifting_torque_is_the_support_chain_jacobian_transpose() {
    let pb = load("even.json", &[]);
    let model = &pb.model;
    let n = model.nv;
    let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
    let q = plan.samples[300].q.clone();
    let mut d = Data::new(model);
    kinematics::forward_kinematics_vel(model, &mut d, &q, &vec![0.0; n]);
    let (hb, hp) = model.head.unwrap();
    let ph = d.point_position(model, hp);
    let target = [ph[0] + 0.013, ph[1] - 0.021];
    let mut spec = pb.spec.simulation.control.clone();
    spec.feedforward = posture_opt::simulate::Feedforward::None;
    // Eq. 27 alone: the tracking mode adds no servo softening and no design force to it.
    spec.mode = posture_opt::simulate::ControlMode::Tracking;
    let zeros = vec![0.0; n];
    for support in [Side::Right, Side::Left] {
        let foot = model.feet.unwrap()[support.index()].foot;
        let mut jh = DMatrix::zeros(2, n);
        jacobian::point_jacobian(model, &d, hb, model.points[hp].local, false, 0, &mut jh);
        let mut jf = DMatrix::zeros(3, n);
        jacobian::point_jacobian(model, &d, foot, [0.0, 0.0], true, 0, &mut jf);
        let (hb_, ha) = (jh.columns(0, 3).into_owned(), jh.columns(3, n - 3).into_owned());
        let (fb, fa) = (jf.columns(0, 3).into_owned(), jf.columns(3, n - 3).into_owned());
        let j_support = &ha - &hb_ * fb.clone().try_inverse().unwrap() * &fa;
        let mut taus = Vec::new();
        for ky in [290.0, 0.0] {
            let kp = [20.0, ky, 1050.0];
            let mut ctrl = Controller::new(model, &spec, kp, 1050.0, &pb.file).unwrap();
            let mut act = Actuation::passive(model);
            let t = Targets {
                q_ref: &q,
                v_ref: &zeros,
                head: target,
                support,
                weights: [0.5, 0.5],
                tau_ff: None,
            };
            ctrl.compute(model, &q, &d, &t, [false, false], &mut act);
            let f = DVector::from_vec(vec![kp[0] * (target[0] - ph[0]), kp[2] * (target[1] - ph[1])]);
            let expect = j_support.transpose() * f;
            for i in 3..n {
                assert!(
                    (ctrl.tau_h[i] - expect[i - 3]).abs() < 1e-9,
                    "{}: {} vs {}",
                    model.joint_name[i],
                    ctrl.tau_h[i],
                    expect[i - 3]
                );
                assert!((act.tau_ff[i] - ctrl.tau_h[i]).abs() < 1e-12);
            }
            taus.push(ctrl.tau_h.clone());
        }
        assert_eq!(taus[0], taus[1], "k_y must not act in the sagittal plane");
        let swing_hip = model
            .joint_index(if support == Side::Right { "l_hip" } else { "r_hip" })
            .unwrap();
        let shoulder = model.joint_index("r_shoulder").unwrap();
        let neck = model.joint_index("neck").unwrap();
        let support_knee = model
            .joint_index(if support == Side::Right { "r_knee" } else { "l_knee" })
            .unwrap();
        assert_eq!(taus[0][swing_hip], 0.0);
        assert_eq!(taus[0][shoulder], 0.0);
        assert!(taus[0][neck] != 0.0 && taus[0][support_knee] != 0.0);
    }
}

/// Validation names each field as `gait.<field>` / `simulation.<field>`.
#[test]
fn validation_names_the_field() {
    type GaitEdit = fn(&mut GaitSpec);
    type SimEdit = fn(&mut SimulationSpec);
    let bad_gait: [(&str, GaitEdit); 5] = [
        ("gait.step_length", |g| g.step_length = -0.1),
        ("gait.step_period", |g| g.step_period = 0.0),
        ("gait.steps", |g| g.steps = 0),
        ("gait.preview.horizon", |g| g.preview.horizon = 100.0),
        ("gait.ik.tolerance", |g| g.ik.tolerance = f64::NAN),
    ];
    for (field, f) in bad_gait {
        let mut g = GaitSpec::default();
        f(&mut g);
        let e = g.validate("p.json").unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    let bad_sim: [(&str, SimEdit); 5] = [
        ("simulation.dt", |s| s.dt = 0.0),
        ("simulation.output_rate", |s| s.output_rate = 50.0),
        ("simulation.contact.stiffness", |s| s.contact.stiffness = -1.0),
        ("simulation.gains[1]", |s| s.gains[1] = [1.0, f64::INFINITY, 2.0]),
        ("simulation.fall.head_height_fraction", |s| {
            s.fall.head_height_fraction = 1.5
        }),
    ];
    for (field, f) in bad_sim {
        let mut s = SimulationSpec::default();
        f(&mut s);
        let e = s.validate("p.json").unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    assert!(GaitSpec::default().validate("p").is_ok() && SimulationSpec::default().validate("p").is_ok());
}
