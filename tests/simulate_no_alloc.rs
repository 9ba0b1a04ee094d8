//! The simulation hot path allocates nothing per step once its workspaces exist: plan lookup, contact forces,
//! controller, ABA solve with the torque-limit active set, integration and DRMSI sampling, counted by a global
//! allocator over 2000 steps of a walk (both single and double support).

use posture_opt::dynamics::contact::{Contact, ContactKind, Side};
use posture_opt::manipulability::DrmWorkspace;
use posture_opt::problem::Problem;
use posture_opt::simulate::contact::ContactModel;
use posture_opt::simulate::controller::{Controller, Targets};
use posture_opt::simulate::integrator::{Actuation, Plant};
use posture_opt::simulate::walk;
#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn simulation_steps_do_not_allocate() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/even.json");
    let pb = Problem::load(&path).unwrap();
    let model = &pb.model;
    let n = model.nv;
    let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
    let sim = &pb.spec.simulation;
    let contact = ContactModel::new(model, &sim.contact, &pb.spec.terrain);
    let mut plant = Plant::new(model, contact, sim.dt, &plan.samples[0].q, &vec![0.0; n]);
    let mut ctrl = Controller::new(model, &sim.control, [20.0, 290.0, 1050.0], 1050.0, &pb.file).unwrap();
    let mut act = Actuation::passive(model);
    let (mut qref, mut vref, mut tff) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let surface = |side| Contact {
        side,
        kind: ContactKind::Surface,
    };
    let mut ws = DrmWorkspace::new(model, &pb.spec.index, &[surface(Side::Left)], &pb.file).unwrap();
    let mut state = [None; 2];
    // Walk to the first single support (t = 1 s) without counting, then count 2000 steps (0.2 s).
    let run = |plant: &mut Plant,
               ctrl: &mut Controller,
               act: &mut Actuation,
               qref: &mut [f64],
               vref: &mut [f64],
               tff: &mut [f64]| {
        let t = plant.t;
        let i = plan.reference(t, qref, vref);
        plan.feedforward(t, tff);
        let targets = Targets {
            q_ref: qref,
            v_ref: vref,
            head: plan.head(t),
            support: plan.samples[i].support,
            weights: plan.weights(t),
            tau_ff: Some(tff),
        };
        plant.sense(model);
        ctrl.compute(model, &plant.qh, &plant.data, &targets, [false, false], act);
        plant.evaluate(model, act);
        plant.advance(model).unwrap();
    };
    for _ in 0..10_000 {
        run(&mut plant, &mut ctrl, &mut act, &mut qref, &mut vref, &mut tff);
    }
    let allocs = allocations(|| {
        for k in 0..2000 {
            run(&mut plant, &mut ctrl, &mut act, &mut qref, &mut vref, &mut tff);
            if k % 50 == 0 {
                plant.contact.contact_state(Side::Left, &mut state);
                let _ = ws.evaluate(model, &plant.qh);
            }
        }
    });
    assert_eq!(allocs, 0, "{allocs} allocations in 2000 simulation steps");
    assert!(
        plant.t > 1.19 && plant.contact.foot(Side::Right).state().name() == "none",
        "not in single support"
    );
}
