//! The hot paths allocate nothing once their workspace exists: a counting global allocator checks it.

use posture_opt::dynamics::contact::{Contact, ContactKind, Side};
use posture_opt::dynamics::{aba, crba, jacobian, kinematics, rnea, Data};
use posture_opt::manipulability::{drm::generic_posture, DrmWorkspace, IndexSettings};
use posture_opt::Model;
#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

// One test function only: the counter is process-wide and tests run in parallel threads.
#[test]
fn hot_paths_do_not_allocate() {
    let model = Model::default_humanoid();
    let mut d = Data::new(&model);
    let q = generic_posture(&model);
    let qd: Vec<f64> = (0..model.nv).map(|i| 0.1 * i as f64).collect();
    let tau = qd.clone();
    let mut jall = nalgebra::DMatrix::zeros(3 * model.nv, model.nv);
    let n = allocations(|| {
        kinematics::forward_kinematics(&model, &mut d, &q);
        jacobian::link_tip_jacobians(&model, &d, &mut jall);
        crba::crba(&model, &mut d, &q);
        rnea::rnea(&model, &mut d, &q, &qd, &tau, &[]);
        aba::aba(&model, &mut d, &q, &qd, &tau, &[]);
    });
    assert_eq!(n, 0, "dynamics allocated {n} times");
    for contacts in [
        vec![Contact {
            side: Side::Right,
            kind: ContactKind::Surface,
        }],
        vec![
            Contact {
                side: Side::Left,
                kind: ContactKind::Toe,
            },
            Contact {
                side: Side::Right,
                kind: ContactKind::Heel,
            },
        ],
    ] {
        let mut ws = DrmWorkspace::new(&model, &IndexSettings::default(), &contacts, "t").unwrap();
        let mut drmsi = 0.0;
        let n = allocations(|| drmsi = ws.evaluate(&model, &q).unwrap());
        assert_eq!(n, 0, "DRMSI evaluation allocated {n} times");
        assert!(drmsi > 0.0);
        let mut grad = vec![0.0; model.nv];
        let mut value = 0.0;
        let n = allocations(|| value = ws.value_and_gradient(&model, &q, &mut grad).unwrap());
        assert_eq!(n, 0, "DRMSI value and gradient allocated {n} times");
        assert_eq!(value, drmsi);
        assert!(grad.iter().any(|g| g.abs() > 1.0), "gradient {grad:?}");
    }
}
