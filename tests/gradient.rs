//! The exact DRMSI gradient against Richardson-extrapolated central differences, and its two tree recursions
//! (∂M/∂q and ∂J/∂q contracted with adjoints) against differences of M and J. Run with `--nocapture` to see the
//! worst errors.

mod common;
use common::*;
use nalgebra::DMatrix;
use posture_opt::dynamics::contact::{Contact, ContactKind, Side};
use posture_opt::dynamics::derivatives::{inertia_derivative_contract, point_jacobian_derivative_contract};
use posture_opt::dynamics::{crba, jacobian, kinematics, Data, Motion};
use posture_opt::manipulability::{DrmWorkspace, IndexSettings, PriorTask, TaskComponent, VolumeConstant};
use posture_opt::Model;

/// Central difference of `f` along coordinate i, extrapolated twice (Richardson: error O(h⁶)).
fn richardson(f: &mut dyn FnMut(&[f64]) -> f64, q: &[f64], i: usize, h: f64) -> f64 {
    let mut d = |h: f64| {
        let mut x = q.to_vec();
        x[i] = q[i] + h;
        let fp = f(&x);
        x[i] = q[i] - h;
        let fm = f(&x);
        (fp - fm) / (2.0 * h)
    };
    let (d1, d2, d3) = (d(h), d(h / 2.0), d(h / 4.0));
    let (r1, r2) = ((4.0 * d2 - d1) / 3.0, (4.0 * d3 - d2) / 3.0);
    (16.0 * r2 - r1) / 15.0
}

/// Worst over `count` random postures of ‖g − g_fd‖∞ / ‖g_fd‖∞. Step 1e-4 rad: random postures include
/// nearly straight limbs (σ₂ ≈ 1e-4) where σ₁σ₂ bends on that scale and a 1e-3 step sees its kink.
fn worst_error(model: &Model, settings: &IndexSettings, contacts: &[Contact], count: usize, seed: u64) -> f64 {
    let mut ws = DrmWorkspace::new(model, settings, contacts, "t").unwrap();
    let mut probe = ws.clone();
    let mut rng = Rng::new(seed);
    let mut g = vec![0.0; model.nv];
    let mut worst: f64 = 0.0;
    let mut done = 0;
    while done < count {
        let q = random_q(model, &mut rng);
        let Ok(v) = ws.value_and_gradient(model, &q, &mut g) else {
            continue;
        };
        let v2 = probe.evaluate(model, &q).unwrap();
        assert_eq!(v, v2, "value_and_gradient returns the evaluation's value");
        let mut f = |x: &[f64]| probe.evaluate(model, x).unwrap();
        let fd: Vec<f64> = (0..model.nv).map(|i| richardson(&mut f, &q, i, 1e-4)).collect();
        let scale = fd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let err = g.iter().zip(&fd).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / scale;
        assert!(scale > 0.0 && v > 0.0);
        worst = worst.max(err);
        done += 1;
    }
    worst
}

fn c(side: Side, kind: ContactKind) -> Contact {
    Contact { side, kind }
}

#[test]
fn drmsi_gradient_matches_richardson_differences_in_every_contact_state() {
    use ContactKind::*;
    let model = Model::default_humanoid();
    let states: Vec<(&str, Vec<Contact>)> = vec![
        ("surface", vec![c(Side::Right, Surface)]),
        ("toe", vec![c(Side::Right, Toe)]),
        ("toe_tip", vec![c(Side::Right, ToeTip)]),
        ("heel", vec![c(Side::Right, Heel)]),
        ("surface+surface", vec![c(Side::Right, Surface), c(Side::Left, Surface)]),
        ("toe+heel", vec![c(Side::Left, Toe), c(Side::Right, Heel)]),
        ("heel+toe_tip", vec![c(Side::Right, Heel), c(Side::Left, ToeTip)]),
    ];
    let mut all: f64 = 0.0;
    for (k, (name, contacts)) in states.iter().enumerate() {
        let e = worst_error(&model, &IndexSettings::default(), contacts, 100, 11 + k as u64);
        println!("gradient check, contact state {name:<16}: worst relative error {e:.2e} over 100 postures");
        all = all.max(e);
    }
    assert!(all <= 1e-6, "worst relative error {all:e}");
}

#[test]
fn drmsi_gradient_with_normalised_torques_pitch_task_and_paper_volume() {
    let model = Model::default_humanoid();
    let settings = IndexSettings {
        prior_task: PriorTask {
            components: vec![TaskComponent::X, TaskComponent::Z, TaskComponent::Pitch],
            ..PriorTask::default()
        },
        normalize_torques: true,
        volume_constant: VolumeConstant::Paper,
        include_task_link: true,
        ..IndexSettings::default()
    };
    let contacts = [c(Side::Left, ContactKind::Surface)];
    let e = worst_error(&model, &settings, &contacts, 30, 5);
    println!("gradient check, normalised + pitch task: worst relative error {e:.2e} over 30 postures");
    assert!(e <= 1e-6, "worst relative error {e:e}");
}

#[test]
fn inertia_and_jacobian_derivative_recursions_match_differences() {
    let model = Model::default_humanoid();
    let n = model.nv;
    let mut rng = Rng::new(3);
    let mut d = Data::new(&model);
    let mut motions = vec![Motion::ZERO; n];
    let mut out = vec![0.0; n];
    for _ in 0..10 {
        let q = random_q(&model, &mut rng);
        let h = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
        crba::crba(&model, &mut d, &q);
        inertia_derivative_contract(&model, &d, &h, &mut motions, &mut out);
        let mut dd = Data::new(&model);
        let mut f = |x: &[f64]| crba::crba(&model, &mut dd, x).component_mul(&h).sum();
        let scale = (0..n).map(|i| out[i].abs()).fold(0.0, f64::max);
        for i in 0..n {
            let fd = richardson(&mut f, &q, i, 1e-3);
            assert!((fd - out[i]).abs() <= 1e-8 * scale, "∂M/∂q_{i}: {} vs {fd}", out[i]);
        }
        // Head-tip Jacobian rows x and z.
        let (body, p) = model.head.unwrap();
        let local = model.points[p].local;
        let jbar: Vec<f64> = rng.vec(n, -1.0, 1.0);
        for comp in 0..2 {
            kinematics::forward_kinematics(&model, &mut d, &q);
            out.fill(0.0);
            point_jacobian_derivative_contract(&model, &d, body, local, comp, &jbar, &mut out);
            let mut j = DMatrix::zeros(3, n);
            let mut f = |x: &[f64]| {
                kinematics::forward_kinematics(&model, &mut dd, x);
                j.fill(0.0);
                jacobian::point_jacobian(&model, &dd, body, local, true, 0, &mut j);
                (0..n).map(|k| j[(comp, k)] * jbar[k]).sum()
            };
            let scale = (0..n).map(|i| out[i].abs()).fold(0.0, f64::max);
            assert!(scale > 1e-3, "scale {scale}");
            for i in 0..n {
                let fd = richardson(&mut f, &q, i, 1e-3);
                assert!((fd - out[i]).abs() <= 1e-8 * scale, "∂J/∂q_{i}: {} vs {fd}", out[i]);
            }
        }
    }
}
