//! `simulation.control.mode = "visual_lifting"` (issue 11, item 3): the support leg is soft only along its squat
//! direction (k_PD,z at the head = the target), the feed-forward does no work along it, the robot squats under
//! gravity and the lifting gain k_z holds the squat up. `acceptance_matrix` checks the acceptance over
//! terrains × postures × k_z with the dt-vs-dt/2 noise of `simulate::metrics::measure`.

use posture_opt::dynamics::{kinematics, Data};
use posture_opt::gait::plan::GaitPlan;
use posture_opt::posture::posture_from_q;
use posture_opt::problem::{PostureSpec, Problem};
use posture_opt::simulate::controller::{Controller, Targets};
use posture_opt::simulate::integrator::{Actuation, Plant};
use posture_opt::simulate::metrics::{self, Measured};
use posture_opt::simulate::walk::{self, WalkResult};
use posture_opt::simulate::ControlMode;
use std::path::Path;

fn load(file: &str, set: &[&str]) -> Problem {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Problem::load_with(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(file), &set).unwrap()
}

const VL: &str = "simulation.control.mode=visual_lifting";

/// The visual-lifting settings of `problems/gain-study.json` and `ladder-study.json` (checked below).
const VL_STUDY: [&str; 5] = [
    VL,
    "simulation.control.leg=[3000,85]",
    "simulation.control.trunk=[8000,300]",
    "simulation.control.neck=[1000,10]",
    "simulation.dt=5e-5",
];

fn walk_measured(pb: &Problem, posture: &PostureSpec, kz: f64) -> (WalkResult, Measured) {
    let plan = walk::prepare(&pb.walk_inputs(), posture).unwrap();
    metrics::measure(&pb.walk_inputs(), &plan, [20.0, 290.0, kz], &mut |_, _| {}).unwrap()
}

/// The plan's joint references, rates, feed-forward and load weights at `t`.
fn plan_at(plan: &GaitPlan, nv: usize, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, [f64; 2]) {
    let (mut qr, mut vr, mut ff) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv]);
    plan.reference(t, &mut qr, &mut vr);
    plan.feedforward(t, &mut ff);
    (qr, vr, ff, plan.weights(t))
}

/// In single support the squat direction n of the stance leg raises the head by 1 m per unit keeping the waist's
/// x and pitch (checked by forward kinematics), the chain's vertical stiffness along it is the target, the
/// stance leg's feed-forward does no work along n and the swing leg keeps the plan's feed-forward.
#[test]
fn squat_direction_is_vertical_soft_to_the_target_and_free_of_feedforward() {
    let pb = load("even.json", &[VL, "simulation.control.head_stiffness_target=5000"]);
    let model = &pb.model;
    let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
    let plan = walk::prepare(&pb.walk_inputs(), &nominal).unwrap();
    let spec = &pb.spec.simulation.control;
    assert_eq!(spec.mode, ControlMode::VisualLifting);
    let mut ctrl = Controller::new(model, spec, [20.0, 290.0, 1050.0], &pb.file).unwrap();
    let t = plan.steps[0].t_liftoff + 0.1;
    let (qr, vr, ff, w) = plan_at(&plan, model.nv, t);
    let stance = plan.steps[0].side.other();
    assert_eq!(w[stance.index()], 1.0, "single support at t = {t}");
    let mut plant = Plant::new(
        model,
        posture_opt::simulate::contact::ContactModel::new(model, &pb.spec.simulation.contact, &pb.spec.terrain),
        1e-4,
        &qr,
        &vec![0.0; model.nv],
    );
    plant.sense(model);
    let targets = Targets {
        q_ref: &qr,
        v_ref: &vr,
        head: plan.head(t),
        support: stance,
        weights: w,
        tau_ff: Some(&ff),
    };
    let mut act = Actuation::passive(model);
    ctrl.compute(model, &plant.qh, &plant.data, &targets, [false, false], &mut act);
    let sq = &ctrl.squat;
    let (s, o) = (stance.index(), 1 - stance.index());
    assert!(
        (sq.k_pd / 5000.0 - 1.0).abs() < 1e-9,
        "k_PD,z {} N/m, target 5000",
        sq.k_pd
    );
    assert!(sq.alpha[s] > 0.0 && sq.alpha[s] < 0.2, "α {}", sq.alpha[s]);
    // n by forward kinematics: move the stance leg by ε n and put the stance foot back where it was.
    let eps = 1e-5;
    let (head_body, head_point) = model.head.unwrap();
    let foot = model.feet.unwrap()[s].foot;
    let measure = |q: &[f64]| {
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, q);
        let ph = d.point_position(model, head_point);
        let rel = |p: [f64; 2]| [p[0] - d.origin[foot][0], p[1] - d.origin[foot][1]];
        // In the foot's frame (the foot is what stays fixed).
        let (c, sn) = (d.angle[foot].cos(), d.angle[foot].sin());
        let rot = |p: [f64; 2]| [c * p[0] - sn * p[1], sn * p[0] + c * p[1]];
        (
            rot(rel(d.origin[2])),
            rot(rel(ph)),
            d.angle[2] - d.angle[foot],
            d.angle[head_body] - d.angle[foot],
        )
    };
    let mut q1 = plant.qh.clone();
    for (k, &j) in sq.joints[s].iter().enumerate() {
        q1[j] += eps * sq.n[s][k];
    }
    let (w0, h0, p0, hp0) = measure(&plant.qh);
    let (w1, h1, p1, hp1) = measure(&q1);
    let d = |a: f64, b: f64| (b - a) / eps;
    // Flat stance foot at angle 0 in world: the foot frame's axes are the world's up to the foot angle.
    assert!(d(w0[0], w1[0]).abs() < 1e-4, "waist x moves {}", d(w0[0], w1[0]));
    assert!(
        (d(w0[1], w1[1]).abs() - 1.0).abs() < 1e-4,
        "waist z per unit {}",
        d(w0[1], w1[1])
    );
    assert!(
        (d(h0[1], h1[1]) - d(w0[1], w1[1])).abs() < 1e-4,
        "head and waist rise together"
    );
    assert!(d(p0, p1).abs() < 1e-6 && d(hp0, hp1).abs() < 1e-6, "no pitch");
    // No feed-forward along n on the stance leg; the swing leg's is the plan's.
    let nff: f64 = sq.joints[s]
        .iter()
        .enumerate()
        .map(|(k, &j)| sq.n[s][k] * ctrl.tau_g[j])
        .sum();
    let nff0: f64 = sq.joints[s].iter().enumerate().map(|(k, &j)| sq.n[s][k] * ff[j]).sum();
    assert!(nff0.abs() > 100.0, "the plan's feed-forward along n: {nff0} N");
    assert!(nff.abs() < 1e-9 * nff0.abs(), "left along n: {nff} N");
    for &j in &sq.joints[o] {
        assert_eq!(ctrl.tau_g[j], ff[j], "{}: swing leg feed-forward", model.joint_name[j]);
        assert_eq!(ctrl.tau_squat[j], 0.0, "{}: swing leg stiff", model.joint_name[j]);
    }
}

/// The swing leg's references put the swing foot, seen from the robot's *actual* base pose, at the plan's pose
/// shifted by the support foot's drift: checked by forward kinematics with the base lowered 6 cm, moved 1 cm
/// forward and pitched 0.02 rad (a linear step along n would leave the foot off by millimetres).
#[test]
fn swing_references_hold_the_planned_stride_and_clearance_from_the_actual_base() {
    let pb = load("even.json", &VL_STUDY);
    let model = &pb.model;
    let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
    let plan = walk::prepare(&pb.walk_inputs(), &nominal).unwrap();
    let spec = &pb.spec.simulation.control;
    let mut ctrl = Controller::new(model, spec, [20.0, 290.0, 1050.0], &pb.file).unwrap();
    let t = plan.steps[0].t_liftoff + 0.2;
    let (qr, vr, ff, w) = plan_at(&plan, model.nv, t);
    let swing = plan.steps[0].side;
    assert_eq!(w[swing.index()], 0.0, "single support at t = {t}");
    let mut q = qr.clone();
    q[0] += 0.01;
    q[1] -= 0.06;
    q[2] += 0.02;
    let contact =
        posture_opt::simulate::contact::ContactModel::new(model, &pb.spec.simulation.contact, &pb.spec.terrain);
    let mut plant = Plant::new(model, contact, 1e-4, &q, &vec![0.0; model.nv]);
    plant.sense(model);
    let targets = Targets {
        q_ref: &qr,
        v_ref: &vr,
        head: plan.head(t),
        support: swing.other(),
        weights: w,
        tau_ff: Some(&ff),
    };
    let mut act = Actuation::passive(model);
    ctrl.compute(model, &plant.qh, &plant.data, &targets, [false, false], &mut act);
    let feet = model.feet.unwrap();
    let (sw, st) = (feet[swing.index()], feet[swing.other().index()]);
    let pose = |q: &[f64]| {
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, q);
        (d.origin[sw.foot], d.angle[sw.foot], d.point_position(model, st.ball))
    };
    let (p_plan, a_plan, ball_plan) = pose(&qr);
    let mut q_check = q.clone();
    for &j in &ctrl.squat.joints[swing.index()] {
        q_check[j] = act.q_ref[j];
    }
    let (p, a, ball) = pose(&q_check);
    let drift = ball[0] - ball_plan[0];
    assert!(drift.abs() > 1e-3, "the test moves the support foot: drift {drift}");
    assert!(
        (p[0] - (p_plan[0] + drift)).abs() < 1e-9,
        "x {} vs {}",
        p[0],
        p_plan[0] + drift
    );
    assert!((p[1] - p_plan[1]).abs() < 1e-9, "z {} vs {}", p[1], p_plan[1]);
    assert!((a - a_plan).abs() < 1e-9, "pitch {a} vs {a_plan}");
    // The support leg keeps the plan's references.
    for &j in &ctrl.squat.joints[swing.other().index()] {
        assert_eq!(act.q_ref[j], qr[j], "{}", model.joint_name[j]);
    }
}

/// Tracking holds the head to a fraction of a millimetre; in `visual_lifting` the robot squats by centimetres
/// under gravity, walks the whole plan, and a larger k_z holds the head and the waist higher.
#[test]
fn the_robot_squats_and_k_z_lifts_it() {
    let track = load("even.json", &[]);
    let (nominal, _) = posture_opt::optimize::nominal(&track.optimize_inputs()).unwrap();
    let (t, _) = walk_measured(&track, &nominal, 1000.0);
    assert_eq!(t.summary.control_mode, ControlMode::Tracking);
    let tm = metrics::WalkMetrics::of(&t);
    assert!(
        tm.head_sag_surface_mean.abs() < 1e-3,
        "tracking sag {}",
        tm.head_sag_surface_mean
    );
    let pb = load("even.json", &[VL]);
    let runs: Vec<_> = [1000.0, 1100.0]
        .iter()
        .map(|&kz| walk_measured(&pb, &nominal, kz))
        .collect();
    for ((r, m), kz) in runs.iter().zip([1000.0, 1100.0]) {
        let s = &r.summary;
        println!(
            "k_z {kz}: k_PD,z {:.0} N/m, sag {:.2} mm, waist {:.2} mm, steps {}, fell {}",
            s.head_vertical_stiffness_pd,
            1e3 * m.value.head_sag_surface_mean,
            1e3 * m.value.waist_height_surface_mean,
            s.steps_completed,
            s.fell
        );
        assert!(!s.fell, "k_z {kz}: fell at {:?}", s.fall_time);
        assert!(s.steps_completed >= 6, "{} steps", s.steps_completed);
        assert!(
            m.value.head_sag_surface_mean > 0.04,
            "sag {}",
            m.value.head_sag_surface_mean
        );
        assert!((s.head_vertical_stiffness_pd / 2450.0 - 1.0).abs() < 0.05);
    }
    let (a, b) = (&runs[0].1.value, &runs[1].1.value);
    assert!(a.head_sag_surface_mean - b.head_sag_surface_mean > 1e-3);
    assert!(b.waist_height_surface_mean - a.waist_height_surface_mean > 1e-3);
}

/// The acceptance over even, ladder 0.02, ladder 0.04 × the projected nominal and the optimum × k_z =
/// 1000, 1050, 1100: ≥ 6 steps without a fall; head sag and waist height at surface contact monotone in k_z (the
/// sag decreasing, the waist rising), 1000 vs 1100 differing by ≥ 1 mm and by > 10× the dt-vs-dt/2 noise of
/// each. Prints the table (`-- --ignored --nocapture`).
///
/// Ignored in `cargo test` (36 walks at dt = 5e-5 s: minutes unoptimised); `.ci/run` runs it in release.
/// `VL_SET` (';'-separated settings) overrides for exploring.
#[test]
#[ignore]
fn acceptance_matrix() {
    let mut failures = Vec::new();
    println!("terrain posture k_z | steps fell | sag_mm waist_mm drmsi | noise: sag_mm waist_mm drmsi | k_PD,z");
    for (terrain, file, set) in [
        ("even", "even.json", VL_STUDY.to_vec()),
        (
            "ladder0.02",
            "ladder.json",
            [&VL_STUDY[..], &["terrain.rise=0.02"]].concat(),
        ),
        (
            "ladder0.04",
            "ladder.json",
            [&VL_STUDY[..], &["terrain.rise=0.04"]].concat(),
        ),
    ] {
        let extra = std::env::var("VL_SET").unwrap_or_default();
        let mut set = set;
        set.extend(extra.split(';').filter(|s| !s.is_empty()));
        let pb = load(file, &set);
        let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
        let o = posture_opt::optimize::optimize(&pb.optimize_inputs(), None, None).unwrap();
        let optimal = posture_from_q(&pb.model, &o.optimal.q, &pb.spec.posture.contacts);
        for (pname, posture) in [("nominal", &nominal), ("optimal", &optimal)] {
            let mut rows = Vec::new();
            for kz in [1000.0, 1050.0, 1100.0] {
                let (r, m) = walk_measured(&pb, posture, kz);
                let (s, v, e) = (&r.summary, &m.value, &m.noise);
                println!(
                    "{terrain} {pname} {kz} | {} {} | {:.2} {:.2} {:.2} | {:.3} {:.3} {:.3} | {:.0}",
                    s.steps_completed,
                    s.fell,
                    1e3 * v.head_sag_surface_mean,
                    1e3 * v.waist_height_surface_mean,
                    v.drmsi_surface_mean,
                    1e3 * e.head_sag_surface_mean,
                    1e3 * e.waist_height_surface_mean,
                    e.drmsi_surface_mean,
                    s.head_vertical_stiffness_pd
                );
                if s.fell || s.steps_completed < 6 {
                    failures.push(format!(
                        "{terrain} {pname} {kz}: {} steps, fell {}",
                        s.steps_completed, s.fell
                    ));
                }
                rows.push(m);
            }
            type Get = fn(&metrics::WalkMetrics) -> f64;
            for (what, f, sign) in [
                (
                    "head sag",
                    (|m: &metrics::WalkMetrics| m.head_sag_surface_mean) as Get,
                    1.0,
                ),
                (
                    "waist height",
                    |m: &metrics::WalkMetrics| m.waist_height_surface_mean,
                    -1.0,
                ),
            ] {
                let v: Vec<f64> = rows.iter().map(|m| sign * f(&m.value)).collect();
                let noise = rows.iter().map(|m| f(&m.noise)).fold(0.0, f64::max);
                let d = v[0] - v[2];
                if !(v[0] > v[1] && v[1] > v[2]) {
                    failures.push(format!("{terrain} {pname}: {what} not monotone in k_z: {v:?}"));
                }
                if d < 1e-3 || d < 10.0 * noise {
                    failures.push(format!(
                        "{terrain} {pname}: {what} 1000−1100 = {d:.2e} m, dt noise {noise:.2e} m"
                    ));
                }
            }
        }
    }
    for f in &failures {
        println!("NOT MET: {f}");
    }
    assert!(failures.is_empty(), "{} acceptance failures", failures.len());
}

/// Diagnostic (ignored): `VL_FILE`, `VL_SET` (comma-separated settings), `VL_POSTURE` (nominal|optimal) — prints
/// the steps and the metrics of one walk per k_z.
#[test]
#[ignore]
fn probe() {
    let file = std::env::var("VL_FILE").unwrap_or("even.json".into());
    let extra = std::env::var("VL_SET").unwrap_or_default();
    let mut set = vec![VL];
    set.extend(extra.split(',').filter(|s| !s.is_empty()));
    let pb = load(&file, &set);
    let posture = if std::env::var("VL_POSTURE").as_deref() == Ok("optimal") {
        let o = posture_opt::optimize::optimize(&pb.optimize_inputs(), None, None).unwrap();
        posture_from_q(&pb.model, &o.optimal.q, &pb.spec.posture.contacts)
    } else {
        posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap().0
    };
    println!("{}", serde_json::to_string(&posture).unwrap());
    for kz in [1000.0, 1100.0] {
        let (r, m) = walk_measured(&pb, &posture, kz);
        for s in &r.summary.steps {
            println!(
                "step {} planned {:.3} landed {:.3} ok {}",
                s.index, s.planned_x, s.landed_x, s.completed
            );
        }
        println!(
            "{kz}: fell {} {:?} {:?} {:?}",
            r.summary.fell, r.summary.fall_time, r.summary.fall_reason, m
        );
    }
}

/// The acceptance settings are the study files' (so the README's studies run the mode the matrix checks).
#[test]
fn study_files_use_the_acceptance_settings() {
    for file in ["gain-study.json", "ladder-study.json"] {
        let pb = load(file, &[]);
        let want = load(file, &VL_STUDY);
        assert_eq!(
            pb.spec.simulation.control, want.spec.simulation.control,
            "{file}: control"
        );
        assert_eq!(pb.spec.simulation.dt, want.spec.simulation.dt, "{file}: dt");
    }
}
