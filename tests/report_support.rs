//! Shared builders for the report tests and `examples/report_demo.rs` (included with `#[path]`): the ladder
//! problem optimised for real, and synthetic walks whose DRMSI is evaluated for real along a posture path that
//! oscillates about the nominal or optimal posture (the simulator is not needed).
#![allow(dead_code)]

use posture_opt::dynamics::contact::Contact;
use posture_opt::dynamics::kinematics::forward_kinematics;
use posture_opt::dynamics::Data;
use posture_opt::manipulability::drm::DrmWorkspace;
use posture_opt::optimize::{optimize, IterRecord, PointReport};
use posture_opt::problem::Problem;
use posture_opt::report::{PostureFigure, ReportInputs, SweepCurve, WalkSeries};
use std::path::Path;

/// The bundled ladder problem (problems/ladder.json).
pub fn ladder() -> Problem {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/ladder.json");
    Problem::load(&p).expect("problems/ladder.json loads")
}

/// What the report needs of an optimisation (plain data, shareable between test threads).
#[derive(Clone, Debug)]
pub struct Solved {
    /// The projected nominal posture's report.
    pub nominal: PointReport,
    /// The optimum's report.
    pub optimal: PointReport,
    /// The optimiser's accepted iterations.
    pub history: Vec<IterRecord>,
    /// The contact state the index is evaluated in (support foot first).
    pub contacts: Vec<Contact>,
}

/// Optimises `pb` with its own solver settings.
pub fn solve(pb: &Problem) -> Solved {
    let o = optimize(&pb.optimize_inputs(), None, None).expect("ladder optimises");
    Solved {
        nominal: o.nominal,
        optimal: o.optimal,
        history: o.report.history,
        contacts: o.problem.contacts,
    }
}

/// Step period of the synthetic gait, s.
pub const PERIOD: f64 = 0.8;

/// Contact state of a foot at gait phase `ph` in [0, 1): heel 0–0.1, surface 0.1–0.5, toe 0.5–0.6, swing after.
fn foot_state(ph: f64) -> u8 {
    match ph {
        p if p < 0.1 => 1,
        p if p < 0.5 => 3,
        p if p < 0.6 => 2,
        _ => 0,
    }
}

/// A synthetic walk: `duration` s sampled every `dt` (the last argument is (duration, dt, snap_dt)), q(t) = q0 + amplitude·sin(…) on the actuated joints, base
/// moving forward at 0.1 m/s; DRMSI evaluated for real with the problem's index settings and the optimiser's
/// contact state. Snapshots every `snap_dt`.
pub fn synthetic_walk(
    pb: &Problem,
    opt: &Solved,
    posture: &str,
    gain: [f64; 3],
    rise: f64,
    (duration, dt, snap_dt): (f64, f64, f64),
) -> WalkSeries {
    let model = &pb.model;
    let q0 = if posture == "optimal" {
        &opt.optimal.q
    } else {
        &opt.nominal.q
    };
    let contacts = opt.contacts.clone();
    let mut ws = DrmWorkspace::new(model, &pb.spec.index, &contacts, &pb.file).expect("workspace");
    let mut data = Data::new(model);
    let (hb, hp) = model.head.expect("head");
    let amp = 0.04 * (1.0 + gain[0] / 40.0);
    let n = (duration / dt).round() as usize + 1;
    let mut w = WalkSeries {
        label: format!("{posture}, Kp = diag[{}, {}, {}]", gain[0], gain[1], gain[2]),
        posture: posture.to_string(),
        gain,
        rise,
        ..Default::default()
    };
    let mut next_snap = 0.0;
    let mut z0 = None;
    for k in 0..n {
        let t = k as f64 * dt;
        let mut q = q0.clone();
        q[0] += 0.1 * t;
        for i in 3..model.nv {
            if model.actuated[i] {
                q[i] += amp * (2.0 * std::f64::consts::PI * t / PERIOD + 0.7 * i as f64).sin();
            }
        }
        let d = ws.evaluate(model, &q).unwrap_or(f64::NAN);
        forward_kinematics(model, &mut data, &q);
        let head = data.point_position(model, hp);
        let _ = hb;
        let z_ref = *z0.get_or_insert(head[1]);
        let ph = (t / PERIOD).fract();
        let (r, l) = (foot_state(ph), foot_state((ph + 0.5).fract()));
        w.t.push(t);
        w.drmsi.push(d);
        if r == 3 && w.surface_contact.last() != Some(&true) {
            w.contact_snapshots.push((t, q.clone(), contacts.clone()));
        }
        w.surface_contact.push(r == 3);
        w.head_z.push(head[1]);
        w.head_error.push(head[1] - z_ref);
        w.zmp_x
            .push(q[0] + 0.04 * (2.0 * std::f64::consts::PI * t / PERIOD).sin());
        let double = r != 0 && l != 0;
        w.support_min.push(q[0] - 0.12);
        w.support_max.push(q[0] + if double { 0.3 } else { 0.1 });
        w.contact_right.push(r);
        w.contact_left.push(if ph > 0.93 { 4 } else { l });
        if t + 1e-9 >= next_snap {
            w.snapshots.push((t, q.clone(), contacts.clone()));
            next_snap += snap_dt;
        }
    }
    w
}

/// DRMSI along one joint about the optimum (a cheap stand-in for a real sweep: the other variables stay put).
pub fn synthetic_sweep(pb: &Problem, opt: &Solved, var: &str) -> SweepCurve {
    let model = &pb.model;
    let i = model.joint_index(var).expect("joint");
    let mut ws = DrmWorkspace::new(model, &pb.spec.index, &opt.contacts, &pb.file).expect("workspace");
    let c = opt.optimal.q[i];
    let values: Vec<f64> = (0..=20).map(|k| c - 0.3 + 0.03 * k as f64).collect();
    let drmsi = values
        .iter()
        .map(|v| {
            let mut q = opt.optimal.q.clone();
            q[i] = *v;
            ws.evaluate(model, &q).unwrap_or(f64::NAN)
        })
        .collect();
    SweepCurve {
        var: var.to_string(),
        values,
        drmsi,
        optimum: Some((c, opt.optimal.drmsi)),
    }
}

/// Full inputs: postures, history, two gain sets × nominal/optimal walks, three rises, a sweep, a table.
pub fn inputs<'a>(pb: &'a Problem, opt: &Solved) -> ReportInputs<'a> {
    let contacts = opt.contacts.clone();
    let postures = vec![
        PostureFigure {
            label: "nominal".into(),
            q: opt.nominal.q.clone(),
            contacts: contacts.clone(),
            drmsi: opt.nominal.drmsi,
        },
        PostureFigure {
            label: "optimal".into(),
            q: opt.optimal.q.clone(),
            contacts,
            drmsi: opt.optimal.drmsi,
        },
    ];
    let mut walks = Vec::new();
    for gain in [[20.0, 290.0, 1050.0], [40.0, 500.0, 2000.0]] {
        for posture in ["nominal", "optimal"] {
            walks.push(synthetic_walk(pb, opt, posture, gain, 0.04, (3.2, 0.02, 0.1)));
        }
    }
    let rises = [0.02, 0.04, 0.06]
        .iter()
        .map(|&r| {
            let mut w = synthetic_walk(
                pb,
                opt,
                "optimal",
                [20.0 + 200.0 * r, 290.0, 1050.0],
                r,
                (3.2, 0.02, 10.0),
            );
            w.label = format!("rise {r:.2} m");
            w
        })
        .collect();
    let table = posture_opt::report::Table {
        title: "Posture comparison <synthetic walks>".into(),
        header: ["", "nominal", "optimal"].map(String::from).to_vec(),
        rows: vec![vec![
            "DRMSI".into(),
            format!("{:.1}", opt.nominal.drmsi),
            format!("{:.1}", opt.optimal.drmsi),
        ]],
        ..Default::default()
    };
    ReportInputs {
        postures,
        history: opt.history.clone(),
        iterations: opt.history.last().map(|r| r.iteration + 2).unwrap_or(0),
        walks,
        rises,
        sweep: Some(synthetic_sweep(pb, opt, "r_knee")),
        tables: vec![table],
        notes: vec!["synthetic walks".into()],
        embed_images: false,
        problem_json: pb.json.clone(),
        data_files: Vec::new(),
        ..pb.report_inputs()
    }
}
