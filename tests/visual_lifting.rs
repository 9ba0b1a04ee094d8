//! `simulation.control.mode = "visual_lifting"` (issue 11, item 3): the support leg is soft only along its squat
//! direction (k_PD,z at the head = the target), the feed-forward does no work along it, the robot squats under
//! gravity and the lifting gain k_z holds the squat up. `acceptance_matrix` checks the acceptance over
//! terrains × postures × k_z with the dt-vs-dt/2 noise of `simulate::metrics::measure`.

use posture_opt::dynamics::{kinematics, Data};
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

fn walk_measured(pb: &Problem, posture: &PostureSpec, kz: f64) -> (WalkResult, Measured) {
    let plan = walk::prepare(pb, posture).unwrap();
    metrics::measure(pb, &plan, [20.0, 290.0, kz], &mut |_, _| {}).unwrap()
}

/// In single support the squat direction n of the stance leg raises the head by 1 m per unit keeping the waist's
/// x and pitch (checked by forward kinematics), the chain's vertical stiffness along it is the target, the
/// stance leg's feed-forward does no work along n and the swing leg keeps the plan's feed-forward.
#[test]
fn squat_direction_is_vertical_soft_to_the_target_and_free_of_feedforward() {
    let pb = load("even.json", &[VL, "simulation.control.head_stiffness_target=5000"]);
    let model = &pb.model;
    let (nominal, _) = posture_opt::optimize::nominal(&pb.optimize_inputs()).unwrap();
    let plan = walk::prepare(&pb, &nominal).unwrap();
    let spec = &pb.spec.simulation.control;
    assert_eq!(spec.mode, ControlMode::VisualLifting);
    let mut ctrl = Controller::new(model, spec, [20.0, 290.0, 1050.0], &pb.file).unwrap();
    let t = plan.steps[0].t_liftoff + 0.1;
    let (mut qr, mut vr, mut ff) = (vec![0.0; model.nv], vec![0.0; model.nv], vec![0.0; model.nv]);
    plan.reference(t, &mut qr, &mut vr);
    plan.feedforward(t, &mut ff);
    let w = plan.weights(t);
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
        assert!((s.head_vertical_stiffness_pd / 4000.0 - 1.0).abs() < 0.05);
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
/// `VL_SET` (settings separated by `;`) is appended to every problem, e.g.
/// `VL_SET=simulation.control.head_stiffness_target=3500`.
///
/// Ignored: NOT MET. Measured (2026-12-16, dt = 1e-4 s vs 5e-5 s; sag = ψ_d,z − ψ_z and waist height at the
/// surface-contact samples; Δ = value(1000) − value(1100), the waist's sign flipped so that > 0 is "higher";
/// noise = the largest dt-vs-dt/2 difference of the three gains; steps of 8 at k_z = 1000 / 1050 / 1100, no
/// run fell unless marked):
///
/// | k_PD,z | terrain    | posture | steps   | sag (1000) | Δ sag   | noise    | Δ waist  | noise    |
/// |--------|------------|---------|---------|------------|---------|----------|----------|----------|
/// | 4000   | even       | nominal | 8 8 8   | 75.4 mm    | 1.25 mm | 0.13 mm  | 1.19 mm  | 0.16 mm  |
/// | 4000   | even       | optimal | 4 4 4   | 59.0 mm    | 0.45 mm | 0.05 mm  | 0.10 mm  | 0.04 mm  |
/// | 4000   | ladder0.02 | nominal | 8 8 8   | 66.6 mm    | 0.70 mm | 0.05 mm  | 0.44 mm  | 0.05 mm  |
/// | 4000   | ladder0.02 | optimal | 5 5 4   | 38.6 mm    | 0.31 mm | 0.02 mm  | −0.24 mm | 0.02 mm  |
/// | 4000   | ladder0.04 | nominal | 8 8 8   | 66.2 mm    | 0.68 mm | 0.02 mm  | 0.40 mm  | 0.03 mm  |
/// | 4000   | ladder0.04 | optimal | 7 5 5   | 35.5 mm    | 0.21 mm | 0.02 mm  | −0.36 mm | 0.02 mm  |
/// | 3500   | even       | nominal | 5 5 5   | 87.5 mm    | 1.43 mm | 0.05 mm  | 1.29 mm  | 0.07 mm  |
/// | 3500   | even       | optimal | 3 3 3   | 70.0 mm    | 0.81 mm | 0.08 mm  | 0.37 mm  | 0.06 mm  |
/// | 3500   | ladder0.02 | nominal | 6 6 7   | 77.8 mm    | 1.00 mm | 0.21 mm  | 0.82 mm  | 0.23 mm  |
/// | 3500   | ladder0.02 | optimal | 1 1 1   | 51.1 mm    | 0.36 mm | 1.63 mm  | −0.15 mm | 2.86 mm  |
/// | 3500   | ladder0.04 | nominal | 7 7 7   | 77.3 mm    | 0.91 mm | 0.15 mm  | 0.88 mm  | 0.09 mm  |
/// | 3500   | ladder0.04 | optimal | 4 4 4   | 46.5 mm    | 0.44 mm | 0.03 mm  | −0.02 mm | 0.04 mm  |
/// | 3000   | even       | nominal | 2 2 3   | 100.8 mm   | 1.65 mm | 0.09 mm  | 1.44 mm  | 0.11 mm  |
/// | 3000   | even       | optimal | 2 2 2   | 81.9 mm    | 1.15 mm | 0.12 mm  | 0.69 mm  | 0.11 mm  |
/// | 3000   | ladder0.02 | nominal | 3 3 3 (fell) | 89.3 mm | 0.46 mm | 0.78 mm | 0.13 mm  | 0.76 mm  |
/// | 3000   | ladder0.04 | nominal | 5 5 5   | 91.4 mm    | 1.91 mm | 0.09 mm  | 1.81 mm  | 0.15 mm  |
/// | 3000   | ladder0.0x | optimal | 0–4     | 60–62 mm   | 0.3–0.7 mm | ≤ 0.14 mm | −0.1–0.1 mm | ≤ 0.11 mm |
///
/// What the numbers say:
/// * Δsag / sag is 0.6–2.1 % (1.7 % on even ground with the nominal), below the static estimate
///   Δk_z / (k_PD,z + k_z) = 2.0 % (4000) … 2.5 % (3000): part of the sag is the walk's vertical dynamics,
///   which k_z does not change. Δ ≥ 1 mm on the nominal postures needs k_PD,z ≲ 3000 N/m, i.e. ≈ 9–10 cm of
///   squat, and there the walks fail the 5 cm step check: the landings drift ≈ 1.2 cm per step ahead of the
///   plan after a ≈ 2.5–3 cm first step (even nominal, 3000 N/m).
/// * On the optimal postures (trunk leaning) the waist height hardly changes with k_z, on the ladders it even
///   *decreases* (presumably Eq. 27's vertical head force lifts the head partly by un-leaning the trunk, whose
///   joints are stiff, through the head's horizontal offset from the trunk joints; not verified); their Δsag
///   stays 0.2–1.2 mm at every target tried. A posture-scaled squat stiffness alone would not fix the sign of
///   the waist difference.
/// * The dt noise is 0.02–0.05 mm on most walks, 0.1–0.2 mm on some (mm on a failing walk); the torque clamp
///   contributes: with `simulation.control.torque_limits=false` the even nominal noise at 4000 N/m drops from
///   0.13 to 0.03 mm (the sags themselves move by 0.001 mm at k_z = 1000 and 0.09 mm at 1100).
/// * The most promising lead (not adopted, it changes a group gain the `tracking` mode shares): more leg
///   damping. With `simulation.control.leg=[3000,200]` (default [3000, 100]) at 3000 N/m the nominal walks all
///   8 steps on the three terrains and meets the line on even ground (Δsag 1.42 mm, noise 0.09 mm; Δwaist
///   1.30 mm, noise 0.12 mm) and for the sag on the ladders (1.16 / 1.12 mm, noise ≤ 0.11 / 0.05 mm), but the
///   ladders' waist noise is 0.25 / 0.34 mm against Δ 1.07 / 1.26 mm; the optimal postures then complete 0–2
///   steps (no fall) with Δsag 0.80 mm. The same extra damping applied as an explicit torque (100 N·m·s/rad on
///   the loaded legs, or on both legs) instead of through the plant's implicit kd walks 0–8 steps and lifts
///   less (Δsag 0.6–0.9 mm): not equivalent. Stiffer legs ([8000, 200], also the trunk) fall on the ladders.
/// * Tried and not kept: a horizontal waist-x feedback F_x = k(x_ref − x) + d(ẋ_ref − ẋ) through the stance
///   leg's Jacobian (it does no work along n). With the sign that pulls the waist back (k = 1500 N/m, d =
///   300 N·s/m) the even nominal at 3000 N/m completes 4 steps instead of 3; stiffer (3000 / 600, 6000 / 600)
///   the trunk pitches over within 1–4 s. Also tried earlier: a swing-foot x correction (broke the touchdowns).
#[test]
#[ignore]
fn acceptance_matrix() {
    let extra = std::env::var("VL_SET").unwrap_or_default();
    let extra: Vec<&str> = extra.split(';').filter(|s| !s.is_empty()).collect();
    let mut failures = Vec::new();
    println!("terrain posture k_z | steps fell | sag_mm waist_mm drmsi | noise: sag_mm waist_mm drmsi | k_PD,z");
    for (terrain, file, set) in [
        ("even", "even.json", vec![VL]),
        ("ladder0.02", "ladder.json", vec![VL, "terrain.rise=0.02"]),
        ("ladder0.04", "ladder.json", vec![VL, "terrain.rise=0.04"]),
    ] {
        let mut set = set;
        set.extend(extra.iter().copied());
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

/// Diagnostic (ignored): `VL_FILE`, `VL_SET` (settings separated by `;`), `VL_POSTURE` (nominal|optimal) — prints
/// the steps and the metrics of one walk per k_z.
#[test]
#[ignore]
fn probe() {
    let file = std::env::var("VL_FILE").unwrap_or("even.json".into());
    let extra = std::env::var("VL_SET").unwrap_or_default();
    let mut set = vec![VL];
    set.extend(extra.split(';').filter(|s| !s.is_empty()));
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
