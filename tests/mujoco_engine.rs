//! The MuJoCo engine (cargo feature `mujoco`; not part of the default `cargo test`): the same walk record as our
//! simulator, MuJoCo's contact forces carrying the robot's weight, and the two engines' walks close.
//!
//!     MUJOCO_DYNAMIC_LINK_DIR=DIR LD_LIBRARY_PATH=DIR cargo test --release --features mujoco --test mujoco_engine
#![cfg(feature = "mujoco")]

use posture_opt::problem::Problem;
use posture_opt::scenario::analyze::PostureChoice;
use posture_opt::simulate::engine::Engine;
use posture_opt::simulate::walk;
use std::path::Path;

/// even.json nominal for 1.5 s (double support, then the first step), k_z 1050, on both engines.
#[test]
fn mujoco_walk_has_our_record_and_carries_the_weight() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/even.json");
    let pb = Problem::load_with(&file, &["simulation.duration=1.5".to_string()]).unwrap();
    let (posture, _) = PostureChoice::parse("nominal").unwrap().resolve(&pb).unwrap();
    let plan = walk::prepare(&pb.walk_inputs(), &posture).unwrap();
    let gain = [20.0, 290.0, 1050.0];
    let ours = Engine::PostureOpt
        .run(&pb.walk_inputs(), &plan, gain, &mut |_, _| {})
        .unwrap();
    let mj = Engine::Mujoco
        .run(&pb.walk_inputs(), &plan, gain, &mut |_, _| {})
        .unwrap();
    assert_eq!(mj.summary.engine, "mujoco");
    assert_eq!(ours.summary.engine, "posture-opt");
    assert_eq!(mj.record.column_names(), ours.record.column_names());
    assert_eq!(mj.record.len(), ours.record.len());
    assert!(!mj.summary.fell, "MuJoCo walk fell: {:?}", mj.summary.fall_reason);
    let model = &pb.model;
    let weight = model.total_mass() * model.gravity;
    // Standing still in double support at t = 0.5 s: the contact forces carry the weight (sign and scale of
    // mj_contactForce's frame), and the head is where our engine has it within 2 mm.
    let i = mj.record.t.iter().position(|&t| t >= 0.5).unwrap();
    let fz: f64 = (0..mj.record.points.len()).map(|p| mj.record.contact(i, p)[3]).sum();
    assert!(
        (fz - weight).abs() < 0.02 * weight,
        "ΣF_z {fz} N against the weight {weight} N"
    );
    for k in 0..mj.record.len() {
        let (a, b) = (ours.record.scalars(k).head, mj.record.scalars(k).head);
        assert!(
            (a[1] - b[1]).abs() < 2e-3,
            "head z {} vs {} at t = {}",
            a[1],
            b[1],
            mj.record.t[k]
        );
    }
}
