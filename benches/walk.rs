//! 4 s of walking on even.json (one gain set, K_p = diag[20, 290, 1050]), in the default `visual_lifting` mode
//! and in `tracking` mode: the simulation loop (contact, controller,
//! integration at the default 10 kHz, DRMSI and CSV sampling at 200 Hz) on a prepared gait plan, and the plan
//! itself (footsteps, preview control with its multibody correction passes, whole-body IK). Target for the loop:
//! ≥ 50× faster than real time, i.e. ≤ 80 ms per simulated second (≤ 320 ms here).

use criterion::{criterion_group, criterion_main, Criterion};
use posture_opt::problem::Problem;
use posture_opt::simulate::walk;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/even.json");
    let pb = Problem::load_with(&path, &["simulation.duration=4".to_string()]).unwrap();
    let plan = walk::prepare(&pb.walk_inputs(), &pb.spec.posture).unwrap();
    let mut g = c.benchmark_group("walk");
    g.sample_size(10);
    g.bench_function("simulate_4s_even", |b| {
        b.iter(|| {
            let r = walk::run(&pb.walk_inputs(), &plan, [20.0, 290.0, 1050.0], &mut |_, _| {}).unwrap();
            assert!(!r.summary.fell);
            black_box(r.summary.steps_completed)
        })
    });
    let track = Problem::load_with(
        &path,
        &[
            "simulation.duration=4".to_string(),
            "simulation.control.mode=tracking".to_string(),
        ],
    )
    .unwrap();
    g.bench_function("simulate_4s_even_tracking", |b| {
        b.iter(|| {
            let r = walk::run(&track.walk_inputs(), &plan, [20.0, 290.0, 1050.0], &mut |_, _| {}).unwrap();
            assert!(!r.summary.fell);
            black_box(r.summary.steps_completed)
        })
    });
    g.bench_function("gait_plan_even", |b| {
        b.iter(|| {
            black_box(
                walk::prepare(&pb.walk_inputs(), &pb.spec.posture)
                    .unwrap()
                    .samples
                    .len(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
