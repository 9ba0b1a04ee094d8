//! Physical invariants of the walking simulator's plant, contact model and controller (issue 5): energy
//! conservation of passive frictionless flight, standing still, penetration, the friction cone and Coulomb
//! sliding, and the articulated-body solve with armature against the dense joint-space equation.

use posture_opt::dynamics::contact::Side;
use posture_opt::dynamics::{aba, com, crba, kinematics, rnea, Data, Force};
use posture_opt::model::Model;
use posture_opt::problem::Problem;
use posture_opt::simulate::contact::{ContactModel, FootState};
use posture_opt::simulate::controller::{Controller, Targets};
use posture_opt::simulate::integrator::{aba_armature, Actuation, Plant};
use posture_opt::simulate::{walk, SimulationSpec};
use posture_opt::terrain::TerrainSpec;
use std::path::Path;

fn even() -> Problem {
    Problem::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/even.json")).unwrap()
}

/// The default humanoid with every joint's viscous friction set to zero (a conservative system in flight).
fn frictionless() -> Model {
    let mut spec = Model::default_humanoid().spec.clone();
    for j in &mut spec.joints {
        j.damping = 0.0;
    }
    Model::from_spec("frictionless", spec).unwrap()
}

/// ABA with a diagonal armature solves `(M + diag(A)) q̈ = τ − h(q, q̇) + Σ J_kᵀ F_k` (checked against CRBA and
/// RNEA with a dense solve), and with zero armature it is exactly the dynamics module's ABA.
#[test]
fn aba_with_armature_solves_the_augmented_joint_space_equation() {
    let model = Model::default_humanoid();
    let n = model.nv;
    let mut q = posture_opt::dynamics::neutral(&model);
    for (i, x) in q.iter_mut().enumerate() {
        *x += 0.3 * ((i as f64) * 1.7).sin();
    }
    let qd: Vec<f64> = (0..n).map(|i| 0.8 * ((i as f64) * 0.9).cos()).collect();
    let tau: Vec<f64> = (0..n).map(|i| 5.0 * ((i as f64) * 2.3).sin()).collect();
    let mut fext = vec![Force::ZERO; n];
    fext[6] = Force::at_point([0.2, 0.01], [30.0, 400.0]);
    fext[10] = Force::at_point([-0.1, 0.0], [-10.0, 250.0]);
    let arm: Vec<f64> = (0..n)
        .map(|i| if i < 3 { 0.0 } else { 0.01 + 0.002 * i as f64 })
        .collect();
    let mut d = Data::new(&model);
    kinematics::forward_kinematics(&model, &mut d, &q);
    aba_armature(&model, &mut d, &qd, &tau, &fext, &vec![0.0; n]);
    let plain = d.qdd.clone();
    aba::aba(&model, &mut d, &q, &qd, &tau, &fext);
    assert!((&plain - &d.qdd).amax() < 1e-12, "zero armature differs from ABA");
    kinematics::forward_kinematics(&model, &mut d, &q);
    aba_armature(&model, &mut d, &qd, &tau, &fext, &arm);
    let qdd = d.qdd.clone();
    let mut d2 = Data::new(&model);
    rnea::rnea(&model, &mut d2, &q, &qd, &vec![0.0; n], &fext);
    let bias = d2.tau.clone();
    let mut m = crba::crba(&model, &mut d2, &q).clone();
    for i in 0..n {
        m[(i, i)] += arm[i];
    }
    let rhs = nalgebra::DVector::from_column_slice(&tau) - bias;
    let expect = m.lu().solve(&rhs).unwrap();
    let err = (&qdd - &expect).amax() / expect.amax();
    assert!(err < 1e-10, "relative error {err}");
}

/// Frictionless, contact-free, passive motion conserves mechanical energy: the robot (viscous friction zeroed)
/// thrown upwards with joint rates up to 1.5 rad/s flies for 1 s with the default step and scheme (leapfrog,
/// exact for the constant gravity force; symplectic Euler would lag the fall by g·dt·t/2, an error of 1e-4 of
/// the energy). The largest energy error over the flight must stay below 1e-4 both relative to the initial
/// mechanical energy (potential from the ground z = 0) and relative to the initial kinetic energy.
#[test]
fn passive_frictionless_flight_conserves_energy() {
    let model = frictionless();
    let n = model.nv;
    let sim = SimulationSpec::default();
    let mut q = posture_opt::dynamics::neutral(&model);
    q[1] += 2.0;
    for i in 3..n {
        q[i] = 0.5 * (model.lower[i] + model.upper[i]) + 0.2 * ((i as f64) * 0.7).sin();
    }
    let mut v = vec![0.0; n];
    v[0] = 0.3;
    v[1] = 4.9;
    v[2] = 0.4;
    for (i, x) in v.iter_mut().enumerate().skip(3) {
        *x = 1.5 * ((i as f64) * 1.3).cos();
    }
    let contact = ContactModel::new(&model, &sim.contact, &TerrainSpec::default());
    let mut plant = Plant::new(&model, contact, sim.dt, &q, &v);
    let act = Actuation::passive(&model);
    let (k0, p0) = plant.energy(&model);
    let e0 = k0 + p0;
    let mut worst: f64 = 0.0;
    let steps = (1.0 / sim.dt).round() as usize;
    for _ in 0..steps {
        plant.step(&model, &act).unwrap();
        assert!(
            plant.contact.state.iter().all(|s| !s.in_contact),
            "the flight touched the ground"
        );
        let (k, p) = plant.energy(&model);
        worst = worst.max((k + p - e0).abs());
    }
    let rel = worst / e0.abs();
    let rel_kin = worst / k0;
    eprintln!("energy: E0 = {e0:.3} J (kinetic {k0:.3} J), max |ΔE| = {worst:.3e} J, relative {rel:.2e}, to kinetic {rel_kin:.2e}");
    assert!(rel < 1e-4, "relative energy error {rel:.3e}");
    assert!(
        rel_kin < 1e-4,
        "energy error relative to the kinetic energy {rel_kin:.3e}"
    );
}

/// Standing still: the initial double-support stance of the even-ground gait held for 2 s by the joint PD with
/// contact-consistent gravity compensation and visual lifting. With exact static compensation and friction that
/// does not creep, the robot only settles into the contact springs: the CoM and the waist move less than 1 mm
/// over the 2 s (measured ≈ 0.5 mm: the feet tilt ≈ 0.35 mrad toe-down on the compliant contact because the CoM
/// is ahead of the sole's stiffness centre, and the body sways once as it settles), the head tip, 1.6 m up,
/// less than 1.5 mm; nothing slips and no contact point sinks 2 mm.
#[test]
fn standing_still_under_pd_drifts_less_than_a_millimetre() {
    let mut pb = even();
    pb.spec.simulation.control.feedforward = posture_opt::simulate::Feedforward::Gravity;
    // The stiff joint PD's physics (the tracking mode; visual_lifting's design force needs the plan's head).
    pb.spec.simulation.control.mode = posture_opt::simulate::ControlMode::Tracking;
    let model = pb.model.clone();
    let n = model.nv;
    let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
    let q0 = plan.samples[0].q.clone();
    let sim = &pb.spec.simulation;
    let contact = ContactModel::new(&model, &sim.contact, &pb.spec.terrain);
    let mut plant = Plant::new(&model, contact, sim.dt, &q0, &vec![0.0; n]);
    let mut ctrl = Controller::new(&model, &sim.control, [20.0, 290.0, 1050.0], 1050.0, &pb.file).unwrap();
    let mut act = Actuation::passive(&model);
    let vref = vec![0.0; n];
    let (_, hp) = model.head.unwrap();
    let mut d = Data::new(&model);
    kinematics::forward_kinematics(&model, &mut d, &q0);
    let head0 = d.point_position(&model, hp);
    let com0 = com::center_of_mass(&model, &d);
    let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let (mut body, mut head, mut max_pen): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let steps = (2.0 / sim.dt).round() as usize;
    for _ in 0..steps {
        plant.sense(&model);
        let t = Targets {
            q_ref: &q0,
            v_ref: &vref,
            head: head0,
            support: Side::Left,
            weights: [0.5, 0.5],
            tau_ff: None,
        };
        ctrl.compute(&model, &plant.qh, &plant.data, &t, [false, false], &mut act);
        assert!(
            ctrl.base_residual < 1e-9,
            "gravity compensation is not statically consistent"
        );
        plant.evaluate(&model, &act);
        plant.advance(&model).unwrap();
        max_pen = max_pen.max(plant.contact.max_penetration());
        kinematics::forward_kinematics(&model, &mut d, &plant.q);
        let c = com::center_of_mass(&model, &d);
        body = body
            .max(dist(c, com0))
            .max(dist([plant.q[0], plant.q[1]], [q0[0], q0[1]]));
        head = head.max(dist(d.point_position(&model, hp), head0));
    }
    plant.sense(&model);
    let feet = [plant.contact.foot(Side::Right), plant.contact.foot(Side::Left)];
    let slip = plant.contact.slip_distance();
    eprintln!("standing 2 s: CoM/waist drift {body:.3e} m, head {head:.3e} m, max penetration {max_pen:.3e} m, slip {slip:.3e} m");
    assert!(body < 1e-3, "CoM/waist drift {body:.4e} m");
    assert!(head < 1.5e-3, "head drift {head:.4e} m");
    assert!(max_pen < 2e-3, "penetration {max_pen:.4e} m");
    assert!(feet.iter().all(|f| f.state() == FootState::Surface), "feet {feet:?}");
    assert!(slip < 1e-5, "slip {slip:.3e} m");
}

/// Coulomb friction: the standing robot (joints held near-rigid by PD) launched forwards at v0 = 0.3 m/s on ground with
/// μ = 0.1 slides on both feet. While it slides the ground's horizontal force is −μN at every sliding point (the
/// clamp is active, and never exceeded), so the CoM decelerates at μg and stops after v0²/(2μg) = 45.9 mm; then
/// it sticks. A point that stays loaded slides that same distance.
#[test]
fn sliding_feet_obey_coulomb_friction() {
    let mut pb = even();
    pb.spec.simulation.control.feedforward = posture_opt::simulate::Feedforward::Gravity;
    // The stiff joint PD's physics (the tracking mode; visual_lifting's design force needs the plan's head).
    pb.spec.simulation.control.mode = posture_opt::simulate::ControlMode::Tracking;
    pb.spec.simulation.contact.friction = 0.1;
    // Near-rigid joints (the PD is implicit, so any gain is stable): the robot slides as one body.
    let c = &mut pb.spec.simulation.control;
    for g in [&mut c.leg, &mut c.toe, &mut c.trunk, &mut c.neck, &mut c.arm] {
        *g = [1e5, 2e3];
    }
    let model = pb.model.clone();
    let n = model.nv;
    let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
    let mut q0 = plan.samples[0].q.clone();
    // Start resting on the springs (weight over the six points), moving forwards.
    q0[1] -= model.total_mass() * model.gravity / (6.0 * pb.spec.simulation.contact.stiffness);
    let sim = &pb.spec.simulation;
    let mu = sim.contact.friction;
    let v0 = 0.3;
    let mut v = vec![0.0; n];
    v[0] = v0;
    let contact = ContactModel::new(&model, &sim.contact, &pb.spec.terrain);
    let mut plant = Plant::new(&model, contact, sim.dt, &q0, &v);
    let mut ctrl = Controller::new(&model, &sim.control, [0.0; 3], 1050.0, &pb.file).unwrap();
    let mut act = Actuation::passive(&model);
    let (mut d, vref) = (Data::new(&model), vec![0.0; n]);
    kinematics::forward_kinematics(&model, &mut d, &q0);
    let (_, hp) = model.head.unwrap();
    let head0 = d.point_position(&model, hp);
    let c0 = com::center_of_mass(&model, &d)[0];
    let (mut excess, mut sliding_checked, mut slip_seen): (f64, usize, bool) = (f64::NEG_INFINITY, 0, false);
    let mut stop_x = f64::NAN;
    let steps = (0.8 / sim.dt).round() as usize;
    for _ in 0..steps {
        plant.sense(&model);
        for st in &plant.contact.state {
            excess = excess.max(st.tangential_force.abs() - mu * st.normal_force);
            if st.in_contact && st.tangential_speed > 0.05 {
                // Sliding fast: the friction force is exactly μN, opposing the sliding velocity.
                let rel = (st.tangential_force.abs() - mu * st.normal_force).abs() / (mu * st.normal_force);
                assert!(rel < 1e-9, "sliding point not at the cone: {rel:e}");
                assert!(st.tangential_force * st.velocity[0] < 0.0);
                sliding_checked += 1;
            }
        }
        slip_seen |= plant.contact.foot(Side::Right).state() == FootState::Slip;
        let t = Targets {
            q_ref: &q0,
            v_ref: &vref,
            head: head0,
            support: Side::Left,
            weights: [0.5, 0.5],
            tau_ff: None,
        };
        ctrl.compute(&model, &plant.qh, &plant.data, &t, [false, false], &mut act);
        plant.evaluate(&model, &act);
        plant.advance(&model).unwrap();
        kinematics::forward_kinematics_vel(&model, &mut d, &plant.q, &plant.v);
        let mut jc = nalgebra::DMatrix::zeros(2, n);
        com::com_jacobian(&model, &mut d, &mut jc);
        let vc: f64 = (0..n).map(|j| jc[(0, j)] * plant.v[j]).sum();
        if stop_x.is_nan() && vc <= 0.0 {
            stop_x = com::center_of_mass(&model, &d)[0] - c0;
        }
    }
    let expected = v0 * v0 / (2.0 * mu * model.gravity);
    let final_v = plant.v[0];
    // Points that stay loaded slide the whole way (the heels unload as the CoP moves forward by μ·h).
    let slide = plant.contact.state.iter().map(|s| s.slide).fold(0.0, f64::max);
    eprintln!(
        "sliding: stop after {stop_x:.4} m (Coulomb {expected:.4} m), largest point slip {slide:.4} m, {sliding_checked} sliding point-steps, max |F_t| − μN = {excess:.2e} N, final base vx {final_v:.2e}"
    );
    assert!(excess <= 1e-9, "friction cone exceeded by {excess:e} N");
    assert!(sliding_checked > 1000);
    assert!(slip_seen, "no slip state reported");
    assert!(
        (stop_x - expected).abs() < 0.05 * expected,
        "stopped after {stop_x} m, Coulomb predicts {expected} m"
    );
    assert!((slide - expected).abs() < 0.1 * expected, "slip distance {slide} m");
    assert!(final_v.abs() < 1e-2, "still moving at {final_v} m/s");
}
