//! One full DRMSI evaluation (CRBA, contact projection, all Λ_j, SVDs) of the default humanoid, and the value with
//! its exact gradient (`<state>_value_and_gradient`; target ≤ 5× the evaluation).

use criterion::{criterion_group, criterion_main, Criterion};
use posture_opt::dynamics::contact::{Contact, ContactKind, Side};
use posture_opt::manipulability::{DrmWorkspace, IndexSettings};
use posture_opt::posture::place_on_ground;
use posture_opt::Model;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = Model::default_humanoid();
    for (label, contacts) in [
        (
            "drmsi_single_surface",
            vec![Contact {
                side: Side::Right,
                kind: ContactKind::Surface,
            }],
        ),
        (
            "drmsi_single_toe",
            vec![Contact {
                side: Side::Right,
                kind: ContactKind::Toe,
            }],
        ),
        (
            "drmsi_double_support",
            vec![
                Contact {
                    side: Side::Right,
                    kind: ContactKind::Surface,
                },
                Contact {
                    side: Side::Left,
                    kind: ContactKind::Toe,
                },
            ],
        ),
    ] {
        let mut ws = DrmWorkspace::new(&model, &IndexSettings::default(), &contacts, "bench").unwrap();
        let mut q = posture_opt::manipulability::drm::generic_posture(&model);
        place_on_ground(&model, &mut q, contacts.first());
        ws.geometry = false;
        c.bench_function(label, |b| {
            b.iter(|| black_box(ws.evaluate(&model, black_box(&q)).unwrap()))
        });
        let mut grad = vec![0.0; model.nv];
        c.bench_function(&format!("{label}_value_and_gradient"), |b| {
            b.iter(|| black_box(ws.value_and_gradient(&model, black_box(&q), &mut grad).unwrap()))
        });
        ws.geometry = true;
        c.bench_function(&format!("{label}_with_dme_geometry"), |b| {
            b.iter(|| black_box(ws.evaluate(&model, black_box(&q)).unwrap()))
        });
    }
}

/// What `posture_opt.Problem.analyze()` computes on a preloaded problem (workspace cached, nominal posture, with
/// the DME geometry): the Rust side of the Python binding's overhead measurement.
fn bench_problem(c: &mut Criterion) {
    let pb = posture_opt::problem::Problem::load(std::path::Path::new("problems/ladder.json")).unwrap();
    let mut ws = DrmWorkspace::new(&pb.model, &pb.spec.index, &pb.spec.posture.contacts, &pb.file).unwrap();
    let inp = pb.optimize_inputs();
    let q = posture_opt::optimize::nominal(&inp).unwrap().0.to_q(&pb.model);
    c.bench_function("drmsi_ladder_nominal_with_dme_geometry", |b| {
        b.iter(|| black_box(ws.evaluate(&pb.model, black_box(&q)).unwrap()))
    });
}

criterion_group!(benches, bench, bench_problem);
criterion_main!(benches);
