//! Dynamics core on the default 21-dof humanoid at a fixed random state (no allocation inside the loops).

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use posture_opt::dynamics::{aba, crba, jacobian, kinematics, rnea, Data};
use posture_opt::Model;
use std::hint::black_box;

fn state(model: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.nv;
    let mut q = posture_opt::dynamics::neutral(model);
    for (i, qi) in q.iter_mut().enumerate() {
        *qi += 0.3 * ((i as f64) * 1.7).sin();
    }
    let qd: Vec<f64> = (0..n).map(|i| 0.8 * ((i as f64) * 0.9).cos()).collect();
    let tau: Vec<f64> = (0..n).map(|i| 5.0 * ((i as f64) * 2.3).sin()).collect();
    (q, qd, tau)
}

fn bench(c: &mut Criterion) {
    let model = Model::default_humanoid();
    let mut d = Data::new(&model);
    let (q, qd, tau) = state(&model);
    let qdd = tau.clone();
    let nb = model.nv;
    let mut jall = DMatrix::zeros(3 * nb, model.nv);
    c.bench_function("fk", |b| {
        b.iter(|| kinematics::forward_kinematics(&model, &mut d, black_box(&q)))
    });
    c.bench_function("jacobians_all_links", |b| {
        b.iter(|| {
            kinematics::forward_kinematics(&model, &mut d, black_box(&q));
            jacobian::link_tip_jacobians(&model, &d, &mut jall);
            black_box(&jall);
        })
    });
    c.bench_function("crba", |b| {
        b.iter(|| black_box(crba::crba(&model, &mut d, black_box(&q))[(0, 0)]))
    });
    c.bench_function("rnea", |b| {
        b.iter(|| black_box(rnea::rnea(&model, &mut d, black_box(&q), &qd, &qdd, &[])[0]))
    });
    c.bench_function("aba", |b| {
        b.iter(|| black_box(aba::aba(&model, &mut d, black_box(&q), &qd, &tau, &[])[0]))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
