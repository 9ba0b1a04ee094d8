//! A full `solve` of problems/ladder.json with the SQP path (nominal + 7 generated starts), as the command runs it,
//! with the exact DRMSI gradient (the default) and with central differences (`solver.gradient = finite_difference`).

use criterion::{criterion_group, criterion_main, Criterion};
use posture_opt::optimize::spec::GradientKind;
use posture_opt::optimize::{optimize, Method};
use posture_opt::problem::Problem;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let pb = Problem::load(std::path::Path::new("problems/ladder.json")).unwrap();
    let mut fd = pb.clone();
    fd.spec.optimize.solver.gradient = GradientKind::FiniteDifference;
    let (inp, inp_fd) = (pb.optimize_inputs(), fd.optimize_inputs());
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    g.bench_function("ladder_sqp", |b| {
        b.iter(|| black_box(optimize(&inp, Some(Method::Sqp), None).unwrap().optimal.drmsi))
    });
    g.bench_function("ladder_sqp_finite_difference_gradient", |b| {
        b.iter(|| black_box(optimize(&inp_fd, Some(Method::Sqp), None).unwrap().optimal.drmsi))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
