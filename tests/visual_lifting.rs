//! `simulation.control.mode = "visual_lifting"` (issue 21), the default: compliant leg servos (each loaded leg
//! a spring along its squat direction, k_s = m (2π f_s)² at the head, preloaded with the plan's vertical
//! force), the design as the loaded equilibrium at k_z* (the feed-forward less J_hᵀ (0, F*), the setpoint
//! ψ_d = planned head + F*/k_z*), swing footholds from the plan in the world. `acceptance_matrix` checks the
//! issue's acceptance over terrains × postures × k_z with the dt-vs-dt/2 noise of `simulate::metrics::measure`.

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

/// A controller, plant and targets at the plan's configuration at `t` (q = q_ref or `q`, at rest: v = 0 and
/// the rate references 0, so that the plant's half-step configuration is q) with lifting gain `kz`,
/// the setpoint ψ_d = planned head + the design offset; returns what `compute` filled and the plan's values.
struct AtPlan {
    ctrl: Controller,
    act: Actuation,
    qr: Vec<f64>,
    ff: Vec<f64>,
    w: [f64; 2],
}

fn at_plan(pb: &Problem, plan: &GaitPlan, t: f64, kz: f64, q: Option<&[f64]>) -> AtPlan {
    let model = &pb.model;
    let sim = &pb.spec.simulation;
    let mut ctrl = Controller::new(model, &sim.control, [20.0, 290.0, kz], sim.design_gain_z(), &pb.file).unwrap();
    let (qr, _, ff, w) = plan_at(plan, model.nv, t);
    let vr = vec![0.0; model.nv];
    let contact = posture_opt::simulate::contact::ContactModel::new(model, &sim.contact, &pb.spec.terrain);
    let mut plant = Plant::new(model, contact, sim.dt, q.unwrap_or(&qr), &vr);
    plant.sense(model);
    let mut head = plan.head(t);
    head[1] += ctrl.design.offset;
    let support = if w[0] >= w[1] {
        posture_opt::dynamics::contact::Side::Right
    } else {
        posture_opt::dynamics::contact::Side::Left
    };
    let targets = Targets {
        q_ref: &qr,
        v_ref: &vr,
        head,
        support,
        weights: w,
        tau_ff: Some(&ff),
    };
    let mut act = Actuation::passive(model);
    ctrl.compute(model, &plant.qh, &plant.data, &targets, [false, false], &mut act);
    AtPlan { ctrl, act, qr, ff, w }
}

/// The design numbers follow from the servo model (k_s = m (2π f_s)², f_s = 1 Hz) and k_z* = the median gain
/// (1050 N/m): F* = m g k_z*/(k_s + k_z*), ψ_d sits F*/k_z* above the planned head. At the plan's state and
/// k_z = k_z* the lifting force cancels the design force taken out of the feed-forward joint by joint, and the
/// softening and the preload vanish: the actuator torques are the plan's, so the planned posture is the
/// loaded equilibrium. The stance leg's stiffness at the head is k_s.
#[test]
fn the_design_is_the_loaded_equilibrium_at_the_design_gain() {
    let pb = load("even.json", &[]);
    let model = &pb.model;
    assert_eq!(pb.spec.simulation.control.mode, ControlMode::VisualLifting);
    assert_eq!(pb.spec.simulation.design_gain_z(), 1050.0);
    let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
    let plan = walk::prepare(&pb.walk_inputs(), &nominal).unwrap();
    let t = plan.steps[0].t_liftoff + 0.1;
    let r = at_plan(&pb, &plan, t, 1050.0, None);
    let (m, g) = (model.total_mass(), model.gravity);
    let ks = m * (2.0 * std::f64::consts::PI).powi(2);
    let d = r.ctrl.design;
    assert!(
        (d.servo_stiffness / ks - 1.0).abs() < 1e-12,
        "k_s {}",
        d.servo_stiffness
    );
    let share = 1050.0 / (ks + 1050.0);
    assert!((d.share - share).abs() < 1e-12 && d.share > 0.1, "share {}", d.share);
    assert!((d.force - share * m * g).abs() < 1e-9, "F* {}", d.force);
    assert!((d.offset - d.force / 1050.0).abs() < 1e-12, "offset {}", d.offset);
    assert!(
        (r.ctrl.head_error[1] - d.offset).abs() < 1e-12,
        "δψ_z {}",
        r.ctrl.head_error[1]
    );
    assert_eq!(
        r.w.iter().filter(|&&w| w == 1.0).count(),
        1,
        "single support at t = {t}"
    );
    assert!(
        (r.ctrl.squat.k_pd / ks - 1.0).abs() < 1e-9,
        "k_PD,z {} vs k_s {ks}",
        r.ctrl.squat.k_pd
    );
    let scale = r.ff.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for j in (0..model.nv).filter(|&j| model.actuated[j]) {
        assert!(
            (r.act.tau_ff[j] - r.ff[j]).abs() < 1e-9 * scale,
            "{}: {} vs the plan's {}",
            model.joint_name[j],
            r.act.tau_ff[j],
            r.ff[j]
        );
    }
    // At k_z = 1100 the head is pulled up by the extra 50 N/m × offset: the torques differ from the plan's.
    let r2 = at_plan(&pb, &plan, t, 1100.0, None);
    let diff = (0..model.nv)
        .map(|j| (r2.act.tau_ff[j] - r.ff[j]).abs())
        .fold(0.0, f64::max);
    assert!(diff > 1.0, "k_z 1100 changes the torques by {diff} N·m");
}

/// Along the squat direction n the stance leg's feed-forward is the plan's vertical force f_plan = n_planᵀ τ_ff,
/// also when the leg has straightened (q moved 2 cm along n): nᵀ τ = f_plan − F* (the design lifting force
/// taken out, J_hz·n = 1), where the plan's joint torques would give a different force.
#[test]
fn the_preload_holds_the_plans_vertical_force_when_the_leg_straightens() {
    let pb = load("even.json", &[]);
    let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
    let plan = walk::prepare(&pb.walk_inputs(), &nominal).unwrap();
    let t = plan.steps[0].t_liftoff + 0.1;
    let r0 = at_plan(&pb, &plan, t, 1050.0, None);
    let s = plan.steps[0].side.other().index();
    let (js, n_plan) = (r0.ctrl.squat.joints[s], r0.ctrl.squat.n[s]);
    let f_plan: f64 = (0..3).map(|k| n_plan[k] * r0.ff[js[k]]).sum();
    let mut q = r0.qr.clone();
    for k in 0..3 {
        q[js[k]] -= 0.02 * n_plan[k];
    }
    let r = at_plan(&pb, &plan, t, 1050.0, Some(&q));
    let n = r.ctrl.squat.n[s];
    let f: f64 = (0..3).map(|k| n[k] * r.ctrl.tau_g[js[k]]).sum();
    let f_torques: f64 = (0..3).map(|k| n[k] * r.ff[js[k]]).sum();
    let want = f_plan - r.ctrl.design.force;
    assert!((f - want).abs() < 1e-9 * f_plan.abs(), "nᵀτ {f} vs {want}");
    assert!(
        (f_torques - f_plan).abs() > 0.01 * f_plan.abs(),
        "the plan's torques at the deflected leg give {f_torques} vs {f_plan}: the test must move n"
    );
}

/// The swing leg's references put the swing foot on the plan's pose in the world, reached from the robot's
/// *actual* base pose: checked by forward kinematics with the base lowered 6 cm, moved 1 cm forward and pitched
/// 0.02 rad; the support leg keeps the plan's references.
#[test]
fn swing_references_put_the_foot_on_its_planned_foothold_from_the_actual_base() {
    let pb = load("even.json", &[]);
    let model = &pb.model;
    let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
    let plan = walk::prepare(&pb.walk_inputs(), &nominal).unwrap();
    let t = plan.steps[0].t_liftoff + 0.2;
    let swing = plan.steps[0].side;
    let (qr, ..) = plan_at(&plan, model.nv, t);
    let mut q = qr.clone();
    q[0] += 0.01;
    q[1] -= 0.06;
    q[2] += 0.02;
    let r = at_plan(&pb, &plan, t, 1050.0, Some(&q));
    assert_eq!(r.w[swing.index()], 0.0, "single support at t = {t}");
    let foot = model.feet.unwrap()[swing.index()].foot;
    let pose = |q: &[f64]| {
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, q);
        (d.origin[foot], d.angle[foot])
    };
    let (p_plan, a_plan) = pose(&qr);
    let mut q_check = q.clone();
    let js = r.ctrl.squat.joints[swing.index()];
    for &j in &js {
        q_check[j] = r.act.q_ref[j];
    }
    let (p, a) = pose(&q_check);
    assert!((p[0] - p_plan[0]).abs() < 1e-9, "x {} vs {}", p[0], p_plan[0]);
    assert!((p[1] - p_plan[1]).abs() < 1e-9, "z {} vs {}", p[1], p_plan[1]);
    assert!((a - a_plan).abs() < 1e-9, "pitch {a} vs {a_plan}");
    let moved = js.iter().map(|&j| (r.act.q_ref[j] - qr[j]).abs()).fold(0.0, f64::max);
    assert!(moved > 1e-2, "the IK re-solved the swing leg: {moved} rad");
    for &j in &r.ctrl.squat.joints[swing.other().index()] {
        assert_eq!(r.act.q_ref[j], qr[j], "{}", model.joint_name[j]);
    }
}

/// What one walk of the acceptance matrix must show (issue 21), as failure lines.
fn walk_failures(case: &str, r: &WalkResult, weight: f64) -> Vec<String> {
    let s = &r.summary;
    let mut f = Vec::new();
    let mut check = |ok: bool, what: String| {
        if !ok {
            f.push(format!("{case}: {what}"));
        }
    };
    check(
        !s.fell && s.steps_completed == s.steps_planned,
        format!("{} of {} steps, fell {}", s.steps_completed, s.steps_planned, s.fell),
    );
    check(
        s.head_error_rms <= 0.015,
        format!("head RMS {:.2} mm", 1e3 * s.head_error_rms),
    );
    check(
        s.zmp_margin_min_settled >= 0.005,
        format!("ZMP margin {:.2} mm", 1e3 * s.zmp_margin_min_settled),
    );
    check(
        s.slip_distance <= 0.005,
        format!("slip {:.2} mm", 1e3 * s.slip_distance),
    );
    check(
        s.landing_error_max <= 0.01,
        format!("landing {:.2} mm", 1e3 * s.landing_error_max),
    );
    let lift = s.surface_contact.lifting_force / weight;
    check(lift >= 0.1, format!("lifting {:.1} % of the weight", 100.0 * lift));
    f
}

/// The acceptance over even, ladder 0.02, ladder 0.04 × the projected nominal and the optimum × k_z =
/// 1000, 1050, 1100, all at the defaults: 8 of 8 steps, no fall, head RMS against the design ≤ 15 mm, ZMP
/// margin ≥ 5 mm outside the 20 ms after touchdowns, slip ≤ 5 mm, landings within 1 cm, lifting ≥ 10 % of the
/// weight at surface contact; at k_z* = 1050 the head within 5 mm of its design and the waist within 5 mm of
/// the tracking walk's; the head sag monotone in k_z with 1000 − 1100 > 10× its dt-vs-dt/2 noise; no
/// integration step with a joint at its torque limit. Prints the table
/// (`-- --ignored --nocapture`). Ignored in `cargo test` (54 walks: minutes unoptimised); `.ci/run` runs it in
/// release.
#[test]
#[ignore]
fn acceptance_matrix() {
    let mut failures = Vec::new();
    println!("terrain posture k_z | steps fell | below_design_mm waist_mm (tracking) sag_mm ± noise | rms_mm margin_mm slip_mm land_mm lift_% | torque-limited (tracking)");
    for (terrain, file, set) in [
        ("even", "even.json", vec![]),
        ("ladder0.02", "ladder.json", vec!["terrain.rise=0.02"]),
        ("ladder0.04", "ladder.json", vec![]),
    ] {
        let pb = load(file, &set);
        let track = load(file, &[&set[..], &["simulation.control.mode=tracking"]].concat());
        let weight = pb.model.total_mass() * pb.model.gravity;
        let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
        let o = posture_opt::optimize::optimize(&pb.optimize_inputs(), None, None).unwrap();
        let optimal = posture_from_q(&pb.model, &o.optimal.q, &pb.spec.posture.contacts);
        for (pname, posture) in [("nominal", &nominal), ("optimal", &optimal)] {
            let tplan = walk::prepare(&track.walk_inputs(), posture).unwrap();
            let t = walk::run(&track.walk_inputs(), &tplan, [20.0, 290.0, 1050.0], &mut |_, _| {}).unwrap();
            let t_waist = t.summary.surface_contact.waist_height;
            let mut sags = Vec::new();
            for kz in [1000.0, 1050.0, 1100.0] {
                let case = format!("{terrain} {pname} {kz}");
                let (r, m) = walk_measured(&pb, posture, kz);
                let s = &r.summary;
                let sc = &s.surface_contact;
                println!(
                    "{case} | {}/{} {} | {:+.2} {:.2} ({:.2}) {:.3} ± {:.1e} | {:.2} {:.2} {:.2} {:.2} {:.1} | {} ({})",
                    s.steps_completed,
                    s.steps_planned,
                    s.fell,
                    1e3 * sc.head_below_design,
                    1e3 * sc.waist_height,
                    1e3 * t_waist,
                    1e3 * m.value.head_sag_surface_mean,
                    1e3 * m.noise.head_sag_surface_mean,
                    1e3 * s.head_error_rms,
                    1e3 * s.zmp_margin_min_settled,
                    1e3 * s.slip_distance,
                    1e3 * s.landing_error_max,
                    100.0 * sc.lifting_force / weight,
                    s.torque_limited_steps,
                    t.summary.torque_limited_steps
                );
                failures.extend(walk_failures(&case, &r, weight));
                if s.torque_limited_steps > 0 {
                    failures.push(format!(
                        "{case}: {} torque-limited steps (tracking {})",
                        s.torque_limited_steps, t.summary.torque_limited_steps
                    ));
                }
                if kz == 1050.0 {
                    if sc.head_below_design.abs() > 0.005 {
                        failures.push(format!(
                            "{case}: head {:.2} mm from its design",
                            1e3 * sc.head_below_design
                        ));
                    }
                    if (sc.waist_height - t_waist).abs() > 0.005 {
                        failures.push(format!(
                            "{case}: waist {:.2} mm from tracking's",
                            1e3 * (sc.waist_height - t_waist)
                        ));
                    }
                }
                sags.push((m.value.head_sag_surface_mean, m.noise.head_sag_surface_mean));
            }
            let noise = sags.iter().map(|s| s.1).fold(0.0, f64::max);
            let d = sags[0].0 - sags[2].0;
            if !(sags[0].0 > sags[1].0 && sags[1].0 > sags[2].0) || d <= 10.0 * noise {
                failures.push(format!(
                    "{terrain} {pname}: sag {sags:?} not monotone or 1000−1100 = {d:.2e} m ≤ 10 × {noise:.2e}"
                ));
            }
        }
    }
    for f in &failures {
        println!("NOT MET: {f}");
    }
    assert!(failures.is_empty(), "{} acceptance failures", failures.len());
}
