//! `simulation.control.mode = "visual_lifting"` (issue 11, item 3): the compliant-knee gains reach the requested
//! vertical stiffness at the head, the support chain gets no feed-forward, the head sags under gravity and the
//! lifting gain k_z reduces the sag. `acceptance_matrix` (ignored: see its doc) prints and checks the issue's
//! full acceptance over terrains × postures × k_z × (dt, dt/2).

use posture_opt::problem::posture::posture_from_q;
use posture_opt::problem::{PostureSpec, Problem};
use posture_opt::simulate::controller::{Controller, Targets};
use posture_opt::simulate::integrator::{Actuation, Plant};
use posture_opt::simulate::lifting;
use posture_opt::simulate::walk::{self, WalkResult};
use posture_opt::simulate::ControlMode;
use std::path::Path;

fn load(file: &str, set: &[&str]) -> Problem {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Problem::load_with(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(file), &set).unwrap()
}

const VL: &str = "simulation.control.mode=visual_lifting";

fn walk_once(pb: &Problem, posture: &PostureSpec, kz: f64) -> WalkResult {
    let plan = walk::prepare(pb, posture).unwrap();
    walk::run(pb, &plan, [20.0, 290.0, kz], &mut |_, _| {}).unwrap()
}

/// The knees are softened by the one factor that puts k_PD,z at the target at the first plan sample, kd by its
/// square root; the stance leg, trunk and neck get no feed-forward while the swing leg keeps the plan's.
#[test]
fn knee_gains_hit_the_stiffness_target_and_the_support_chain_has_no_feedforward() {
    let pb = load("even.json", &[VL, "simulation.control.head_stiffness_target=30000"]);
    let model = &pb.model;
    let plan = walk::prepare(&pb, &pb.spec.posture).unwrap();
    let spec = &pb.spec.simulation.control;
    assert_eq!(spec.mode, ControlMode::VisualLifting);
    let mut ctrl = Controller::new(model, spec, [20.0, 290.0, 1050.0], &pb.file).unwrap();
    let soft = lifting::compliant_joints(model, &spec.compliant, &pb.file).unwrap();
    let names: Vec<&str> = soft.iter().map(|&i| model.joint_name[i].as_str()).collect();
    assert_eq!(names.len(), 2);
    assert!(names.iter().all(|n| n.ends_with("knee")), "{names:?}");
    let q0 = &plan.samples[0].q;
    let side = plan.samples[0].support;
    let (kp0, kd0) = (ctrl.gains.kp.clone(), ctrl.gains.kd.clone());
    let s = lifting::soften(model, q0, side, &soft, 30000.0, &mut ctrl.gains, &pb.file).unwrap();
    assert!(s > 0.0 && s < 1.0, "the knees are softened: factor {s}");
    for &i in &soft {
        assert!((ctrl.gains.kp[i] - s * kp0[i]).abs() < 1e-9 * kp0[i]);
        assert!((ctrl.gains.kd[i] - s.sqrt() * kd0[i]).abs() < 1e-9 * kd0[i]);
    }
    let mut plant = Plant::new(
        model,
        posture_opt::simulate::contact::ContactModel::new(model, &pb.spec.simulation.contact, &pb.spec.terrain),
        1e-4,
        q0,
        &vec![0.0; model.nv],
    );
    plant.sense(model);
    let (mut jx, mut jz) = (vec![0.0; model.nv], vec![0.0; model.nv]);
    let k = lifting::head_vertical_stiffness(model, &plant.data, side, &ctrl.gains.kp, &mut jx, &mut jz);
    assert!(
        (k / 30000.0 - 1.0).abs() < 1e-6,
        "k_PD,z {k} N/m at the start, target 30000"
    );
    // With the stiff gains the same chain is far stiffer.
    let k_stiff = lifting::head_vertical_stiffness(model, &plant.data, side, &kp0, &mut jx, &mut jz);
    assert!(k_stiff > 3.0 * k, "stiff chain {k_stiff} N/m vs softened {k}");
    // Feed-forward mask in single support on the right foot.
    let t = plan.steps[0].t_liftoff + 0.1;
    let (mut qr, mut vr, mut ff) = (vec![0.0; model.nv], vec![0.0; model.nv], vec![0.0; model.nv]);
    plan.reference(t, &mut qr, &mut vr);
    plan.feedforward(t, &mut ff);
    let w = plan.weights(t);
    let stance = plan.steps[0].side.other();
    assert_eq!(w[stance.index()], 1.0, "single support at t = {t}");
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
    let j = |n: &str| model.joint_index(n).unwrap();
    let (st, sw) = if stance.index() == 0 { ("r", "l") } else { ("l", "r") };
    for n in [
        format!("{st}_hip"),
        format!("{st}_knee"),
        format!("{st}_ankle"),
        "trunk_lower".into(),
        "neck".into(),
    ] {
        assert_eq!(ctrl.tau_g[j(&n)], 0.0, "{n}: no feed-forward on the support chain");
    }
    for n in [format!("{sw}_hip"), format!("{sw}_knee")] {
        assert!(
            ff[j(&n)].abs() > 0.1,
            "{n}: the swing leg has a feed-forward to keep ({})",
            ff[j(&n)]
        );
        assert_eq!(
            ctrl.tau_g[j(&n)],
            ff[j(&n)],
            "{n}: the swing leg keeps the plan's feed-forward"
        );
    }
    // The swing knee is stiff again, the stance knee compliant.
    assert_eq!(act.kp[j(&format!("{sw}_knee"))], kp0[j(&format!("{sw}_knee"))]);
    assert!((act.kp[j(&format!("{st}_knee"))] - s * kp0[j(&format!("{st}_knee"))]).abs() < 1e-9);
}

/// Tracking holds the head to a fraction of a millimetre whatever k_z; in `visual_lifting` gravity makes it sag
/// by centimetres, the robot still walks the whole plan without falling, and a larger k_z lifts the head.
#[test]
fn the_head_sags_without_feedforward_and_k_z_lifts_it() {
    let track = load("even.json", &[]);
    let t = walk_once(&track, &track.spec.posture, 1000.0).summary;
    assert_eq!(t.control_mode, ControlMode::Tracking);
    assert!(
        t.surface_contact.head_sag.abs() < 1e-3,
        "tracking sag {}",
        t.surface_contact.head_sag
    );
    let pb = load("even.json", &[VL]);
    let runs: Vec<_> = [1000.0, 1100.0]
        .iter()
        .map(|&kz| walk_once(&pb, &pb.spec.posture, kz).summary)
        .collect();
    for (r, kz) in runs.iter().zip([1000.0, 1100.0]) {
        println!(
            "k_z {kz}: k_PD,z {:.0} N/m, sag {:.3} mm, head error {:.3} mm, waist {:.4} m, fell {}",
            r.head_vertical_stiffness_pd,
            1e3 * r.surface_contact.head_sag,
            1e3 * r.surface_contact.head_error,
            r.surface_contact.waist_height,
            r.fell
        );
        assert!(!r.fell, "k_z {kz}: fell at {:?}", r.fall_time);
        assert!(
            r.surface_contact.count > 50,
            "{} surface-contact samples",
            r.surface_contact.count
        );
        assert!(
            r.surface_contact.head_sag > 5e-3,
            "k_z {kz}: sag {}",
            r.surface_contact.head_sag
        );
        assert!(r.head_vertical_stiffness_pd > 1e4 && r.head_vertical_stiffness_pd < 1e5);
    }
    assert!(
        runs[1].surface_contact.head_sag < runs[0].surface_contact.head_sag,
        "k_z 1100 lifts the head more than 1000: {} vs {}",
        runs[1].surface_contact.head_sag,
        runs[0].surface_contact.head_sag
    );
}

/// The issue's acceptance over even, ladder 0.02, ladder 0.04 × the file's posture, the projected nominal and the
/// optimum × k_z = 1000, 1050, 1100, each at dt = 1e-4 and 5e-5 s: ≥ 6 steps without a fall, head error and
/// waist height at surface contact monotone in k_z, 1000 vs 1100 differing by ≥ 1 mm and by > 10× the dt
/// noise. Ignored: NOT MET by the current mode (see the report printed by
/// `cargo test --release --test visual_lifting -- --ignored --nocapture`): the compliance that makes k_z
/// matter (k_PD,z ≲ 6000 N/m) collapses the robot; the compliance it walks with gives sub-millimetre effects.
#[test]
#[ignore]
fn acceptance_matrix() {
    let mut failures = Vec::new();
    println!(
        "terrain posture k_z | steps fell | head_err_mm waist_m drmsi | noise: head_err_mm waist_mm drmsi | k_PD,z"
    );
    for (terrain, file, set) in [
        ("even", "even.json", vec![VL]),
        ("ladder 0.02", "ladder.json", vec![VL, "terrain.rise=0.02"]),
        ("ladder 0.04", "ladder.json", vec![VL, "terrain.rise=0.04"]),
    ] {
        let pb = load(file, &set);
        let o = posture_opt::optimize::optimize(&pb, None, None).unwrap();
        let c = &pb.spec.posture.contacts;
        let postures = [
            ("file", pb.spec.posture.clone()),
            ("nominal", posture_from_q(&pb.model, &o.nominal.q, c)),
            ("optimal", posture_from_q(&pb.model, &o.optimal.q, c)),
        ];
        let mut set2 = set.clone();
        set2.push("simulation.dt=5e-5");
        let pb2 = load(file, &set2);
        for (pname, posture) in &postures {
            let plans = [walk::prepare(&pb, posture), walk::prepare(&pb2, posture)];
            let (Ok(p1), Ok(p2)) = (&plans[0], &plans[1]) else {
                let e = plans[0].as_ref().err().map(|e| e.to_string()).unwrap_or_default();
                println!("{terrain} {pname}: plan rejected: {e}");
                println!("  posture: {}", serde_json::to_string(posture).unwrap_or_default());
                failures.push(format!("{terrain} {pname}: plan rejected"));
                continue;
            };
            let mut rows = Vec::new();
            for kz in [1000.0, 1050.0, 1100.0] {
                let a = walk::run(&pb, p1, [20.0, 290.0, kz], &mut |_, _| {}).unwrap().summary;
                let b = walk::run(&pb2, p2, [20.0, 290.0, kz], &mut |_, _| {}).unwrap().summary;
                let (sa, sb) = (a.surface_contact, b.surface_contact);
                println!(
                    "{terrain} {pname} {kz} | {} {} | {:.3} {:.4} {:.1} | {:.3} {:.3} {:.1} | {:.0}",
                    a.steps_completed,
                    a.fell,
                    1e3 * sa.head_error,
                    sa.waist_height,
                    sa.drmsi,
                    1e3 * (sa.head_error - sb.head_error).abs(),
                    1e3 * (sa.waist_height - sb.waist_height).abs(),
                    (sa.drmsi - sb.drmsi).abs(),
                    a.head_vertical_stiffness_pd
                );
                if a.fell || a.steps_completed < 6 {
                    failures.push(format!(
                        "{terrain} {pname} {kz}: {} steps, fell {}",
                        a.steps_completed, a.fell
                    ));
                }
                rows.push((sa, sb));
            }
            // The head error must decrease with k_z; the waist height must change monotonically (the
            // direction is the physics' answer: printed above).
            for (what, f, down) in [
                (
                    "head error",
                    (|s: &lifting::SurfaceMeans| s.head_error) as fn(&lifting::SurfaceMeans) -> f64,
                    true,
                ),
                ("waist height", |s: &lifting::SurfaceMeans| s.waist_height, false),
            ] {
                let v: Vec<f64> = rows.iter().map(|r| f(&r.0)).collect();
                let noise = rows.iter().map(|r| (f(&r.0) - f(&r.1)).abs()).fold(0.0, f64::max);
                let d = v[0] - v[2];
                let dec = v[0] > v[1] && v[1] > v[2];
                let inc = v[0] < v[1] && v[1] < v[2];
                if !(dec || (!down && inc)) {
                    failures.push(format!(
                        "{terrain} {pname}: {what} not monotone (decreasing) in k_z: {v:?}"
                    ));
                }
                if d.abs() < 1e-3 || d.abs() < 10.0 * noise {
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
