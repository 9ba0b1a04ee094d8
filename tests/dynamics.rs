//! Dynamics core against closed forms, finite differences and its own identities.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use posture_opt::dynamics::{aba, com, crba, jacobian, kinematics, rnea, Data};
use posture_opt::Model;

const G: f64 = 9.81;

/// Single pendulum: M = I + m c², and q̈ = (τ − m g c sin q) / M (hanging down, q about +y).
#[test]
fn single_pendulum_matches_closed_form() {
    let (l, m, c, i) = (0.8, 2.5, 0.3, 0.07);
    let model = Model::from_json("pendulum", &pendulum_json(&[l], &[m], &[c], &[i])).unwrap();
    let mut d = Data::new(&model);
    for &(q, qd, tau) in &[(0.3, 0.0, 0.0), (-1.2, 2.0, 1.5), (2.9, -0.7, -3.0)] {
        let mm = crba::crba(&model, &mut d, &[q])[(0, 0)];
        assert!((mm - (i + m * c * c)).abs() < 1e-12, "M = {mm}");
        let qdd = aba::aba(&model, &mut d, &[q], &[qd], &[tau], &[])[0];
        let expect = (tau - m * G * c * f64::sin(q)) / (i + m * c * c);
        assert!((qdd - expect).abs() < 1e-12, "q̈ = {qdd}, expected {expect}");
    }
}

/// Double pendulum: M(q) = [[I1 + m1c1² + I2 + m2(l1² + c2² + 2 l1 c2 cos q2), I2 + m2(c2² + l1 c2 cos q2)], [·, I2 +
/// m2 c2²]], Coriolis h = b sin q2 [−(2 q̇1 q̇2 + q̇2²), q̇1²] with b = m2 l1 c2, gravity from V = Σ m g z.
#[test]
fn double_pendulum_matches_closed_form() {
    let (l1, l2, m1, m2, c1, c2, i1, i2) = (0.6, 0.5, 3.0, 1.7, 0.25, 0.2, 0.09, 0.04);
    let model = Model::from_json("double", &pendulum_json(&[l1, l2], &[m1, m2], &[c1, c2], &[i1, i2])).unwrap();
    let mut d = Data::new(&model);
    let mut rng = Rng::new(7);
    for _ in 0..20 {
        let q = rng.vec(2, -3.0, 3.0);
        let qd = rng.vec(2, -2.0, 2.0);
        let tau = rng.vec(2, -5.0, 5.0);
        let b = m2 * l1 * c2;
        let cq2 = q[1].cos();
        let m11 = i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cq2);
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * cq2);
        let m22 = i2 + m2 * c2 * c2;
        let mm = crba::crba(&model, &mut d, &q).clone();
        assert!(
            (mm[(0, 0)] - m11).abs() < 1e-12 && (mm[(0, 1)] - m12).abs() < 1e-12 && (mm[(1, 1)] - m22).abs() < 1e-12
        );
        assert!((mm[(1, 0)] - m12).abs() < 1e-12);
        let s2 = q[1].sin();
        let h = [-b * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), b * s2 * qd[0] * qd[0]];
        let g = [
            m1 * G * c1 * q[0].sin() + m2 * G * (l1 * q[0].sin() + c2 * (q[0] + q[1]).sin()),
            m2 * G * c2 * (q[0] + q[1]).sin(),
        ];
        let rhs = DVector::from_vec(vec![tau[0] - h[0] - g[0], tau[1] - h[1] - g[1]]);
        let closed = DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22])
            .lu()
            .solve(&rhs)
            .unwrap();
        let qdd = aba::aba(&model, &mut d, &q, &qd, &tau, &[]).clone();
        assert!(
            max_abs_diff(qdd.as_slice(), closed.as_slice()) < 1e-10,
            "ABA {qdd} vs closed form {closed}"
        );
        let bias = rnea::bias(&model, &mut d, &q, &qd).clone();
        assert!((bias[0] - h[0] - g[0]).abs() < 1e-10 && (bias[1] - h[1] - g[1]).abs() < 1e-10);
    }
}

/// Point Jacobians (x, z, pitch) and J̇q̇ of every named point against central differences, 100 random states.
#[test]
fn jacobians_and_drift_match_finite_differences() {
    let model = Model::default_humanoid();
    let n = model.nv;
    let mut d = Data::new(&model);
    let mut rng = Rng::new(11);
    let mut j = DMatrix::zeros(3, n);
    let mut jp = DMatrix::zeros(3, n);
    let mut jm = DMatrix::zeros(3, n);
    let eps = 1e-6;
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        let q = random_q(&model, &mut rng);
        let qd = rng.vec(n, -1.5, 1.5);
        for p in 0..model.points.len() {
            let pt = model.points[p].clone();
            kinematics::forward_kinematics(&model, &mut d, &q);
            jacobian::point_jacobian(&model, &d, pt.body, pt.local, true, 0, &mut j);
            let scale = j.amax().max(1.0);
            for k in 0..n {
                let mut qp = q.clone();
                qp[k] += eps;
                kinematics::forward_kinematics(&model, &mut d, &qp);
                let (pp, ap) = (d.body_point(pt.body, pt.local), d.angle[pt.body]);
                let mut qm = q.clone();
                qm[k] -= eps;
                kinematics::forward_kinematics(&model, &mut d, &qm);
                let (pm, am) = (d.body_point(pt.body, pt.local), d.angle[pt.body]);
                let fd = [
                    (pp[0] - pm[0]) / (2.0 * eps),
                    (pp[1] - pm[1]) / (2.0 * eps),
                    (ap - am) / (2.0 * eps),
                ];
                for r in 0..3 {
                    let e = (fd[r] - j[(r, k)]).abs() / scale;
                    worst = worst.max(e);
                    assert!(
                        e <= 1e-7,
                        "J point {} row {r} col {k}: fd {} vs {}",
                        pt.name,
                        fd[r],
                        j[(r, k)]
                    );
                }
            }
            // J̇q̇ = d/dε [J(q + ε q̇)] q̇ at ε = 0.
            jacobian::compute_drift(&model, &mut d, &q, &qd);
            let jd = jacobian::point_jdot_qdot(&d, pt.body, pt.local);
            let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + eps * b).collect();
            let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - eps * b).collect();
            kinematics::forward_kinematics(&model, &mut d, &qp);
            jacobian::point_jacobian(&model, &d, pt.body, pt.local, true, 0, &mut jp);
            kinematics::forward_kinematics(&model, &mut d, &qm);
            jacobian::point_jacobian(&model, &d, pt.body, pt.local, true, 0, &mut jm);
            let qdv = DVector::from_vec(qd.clone());
            let fd = (&jp * &qdv - &jm * &qdv) / (2.0 * eps);
            let scale = fd.amax().max(1.0);
            for r in 0..3 {
                let e = (fd[r] - jd[r]).abs() / scale;
                worst = worst.max(e);
                assert!(e <= 1e-7, "J̇q̇ point {} row {r}: fd {} vs {}", pt.name, fd[r], jd[r]);
            }
        }
    }
    eprintln!("worst relative Jacobian / J̇q̇ error: {worst:.2e}");
}

/// RNEA(q, q̇, q̈) = M q̈ + h + g, and ABA inverts RNEA, with and without external forces.
#[test]
fn rnea_crba_aba_are_consistent() {
    use posture_opt::dynamics::Force;
    let model = Model::default_humanoid();
    let n = model.nv;
    let mut d = Data::new(&model);
    let mut rng = Rng::new(3);
    for trial in 0..100 {
        let q = random_q(&model, &mut rng);
        let qd = rng.vec(n, -2.0, 2.0);
        let qdd = rng.vec(n, -5.0, 5.0);
        let fext: Vec<Force> = if trial % 2 == 0 {
            vec![]
        } else {
            (0..n)
                .map(|_| {
                    Force::new(
                        rng.uniform(-20.0, 20.0),
                        rng.uniform(-50.0, 50.0),
                        rng.uniform(-50.0, 50.0),
                    )
                })
                .collect()
        };
        let tau = rnea::rnea(&model, &mut d, &q, &qd, &qdd, &fext).clone();
        let m = crba::crba(&model, &mut d, &q).clone();
        let bias = rnea::bias(&model, &mut d, &q, &qd).clone();
        let mut expect = &m * DVector::from_vec(qdd.clone()) + bias;
        if !fext.is_empty() {
            // − Σ Jᵀ f: the generalised force of the external wrenches is Σ_i S_jᵀ f_i over bodies i below j.
            kinematics::forward_kinematics(&model, &mut d, &q);
            for i in 0..n {
                let mut j = i;
                while j != posture_opt::model::NONE {
                    expect[j] -= d.s[j].dot(fext[i]);
                    j = model.parent[j];
                }
            }
        }
        let scale = expect.amax().max(1.0);
        assert!(
            max_abs_diff(tau.as_slice(), expect.as_slice()) / scale < 1e-9,
            "RNEA vs M q̈ + h + g, trial {trial}"
        );
        let back = aba::aba(&model, &mut d, &q, &qd, tau.as_slice(), &fext).clone();
        let e = max_abs_diff(back.as_slice(), &qdd);
        assert!(
            e < 1e-9 * max_abs(&qdd).max(1.0),
            "ABA(RNEA(q̈)) − q̈ = {e:e}, trial {trial}"
        );
        // M is symmetric positive definite.
        assert!((&m - m.transpose()).amax() < 1e-12);
        assert!(m.clone().cholesky().is_some());
    }
}

/// Passive motion without friction or contact conserves E = ½ q̇ᵀ M q̇ + Σ m g z_c: RK4, dt = 1 ms, 1 s.
#[test]
fn passive_motion_conserves_energy() {
    let model = Model::default_humanoid();
    let n = model.nv;
    let mut d = Data::new(&model);
    let mut rng = Rng::new(5);
    let mut q = random_q(&model, &mut rng);
    q[1] = 1.5;
    let mut qd = rng.vec(n, -1.0, 1.0);
    let zero = vec![0.0; n];
    let energy = |d: &mut Data, q: &[f64], qd: &[f64]| {
        let m = crba::crba(&model, d, q);
        let v = DVector::from_column_slice(qd);
        let ke = 0.5 * v.dot(&(m * &v));
        let pe = G * model.total_mass() * com::center_of_mass(&model, d)[1];
        (ke, pe)
    };
    let (ke0, pe0) = energy(&mut d, &q, &qd);
    let e0 = ke0 + pe0;
    let dt = 1e-3;
    let acc = |d: &mut Data, q: &[f64], qd: &[f64]| aba::aba(&model, d, q, qd, &zero, &[]).as_slice().to_vec();
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        let a1 = acc(&mut d, &q, &qd);
        let q2: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * dt * qd[i]).collect();
        let v2: Vec<f64> = (0..n).map(|i| qd[i] + 0.5 * dt * a1[i]).collect();
        let a2 = acc(&mut d, &q2, &v2);
        let q3: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * dt * v2[i]).collect();
        let v3: Vec<f64> = (0..n).map(|i| qd[i] + 0.5 * dt * a2[i]).collect();
        let a3 = acc(&mut d, &q3, &v3);
        let q4: Vec<f64> = (0..n).map(|i| q[i] + dt * v3[i]).collect();
        let v4: Vec<f64> = (0..n).map(|i| qd[i] + dt * a3[i]).collect();
        let a4 = acc(&mut d, &q4, &v4);
        for i in 0..n {
            q[i] += dt / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
        let (ke, pe) = energy(&mut d, &q, &qd);
        worst = worst.max(((ke + pe) - e0).abs() / e0.abs());
    }
    eprintln!("E0 = {e0:.3} J (kinetic {ke0:.3} J), worst relative drift {worst:.2e}");
    assert!(ke0 > 1.0, "the test must move: KE0 = {ke0}");
    assert!(worst < 1e-6, "energy drift {worst:e}");
}

/// CoM of the standing default model against a hand sum of Table 1 masses at their mid-lengths.
#[test]
fn com_matches_hand_sum_of_table1() {
    let model = Model::default_humanoid();
    let mut d = Data::new(&model);
    let q = posture_opt::dynamics::neutral(&model);
    assert!(
        (q[1] - 0.85).abs() < 1e-12,
        "waist (hip) height when standing = 0.07 + 0.40 + 0.38"
    );
    kinematics::forward_kinematics(&model, &mut d, &q);
    let c = com::center_of_mass(&model, &d);
    // (mass, x, z) of each body's CoM when standing straight, hips at z = 0.85.
    let parts: [(f64, f64, f64); 19] = [
        (2.0, 0.0, 0.85),        // waist
        (7.3, 0.0, 0.85 - 0.19), // upper legs ×2 below
        (7.3, 0.0, 0.85 - 0.19),
        (3.4, 0.0, 0.47 - 0.20), // lower legs
        (3.4, 0.0, 0.47 - 0.20),
        (1.1, 0.045, 0.035), // feet
        (1.1, 0.045, 0.035),
        (0.2, 0.165, 0.0), // toes
        (0.2, 0.165, 0.0),
        (2.0, 0.0, 0.90),          // lower body
        (2.0, 0.0, 1.00),          // middle body
        (21.5, 0.0, 1.05 + 0.205), // upper body
        (4.5, 0.0, 1.46 + 0.12),   // head
        (2.3, 0.0, 1.46 - 0.155),  // upper arms
        (2.3, 0.0, 1.46 - 0.155),
        (1.4, 0.0, 1.15 - 0.12), // lower arms
        (1.4, 0.0, 1.15 - 0.12),
        (0.4, 0.0, 0.91 - 0.09), // hands
        (0.4, 0.0, 0.91 - 0.09),
    ];
    let mt: f64 = parts.iter().map(|p| p.0).sum();
    assert!((mt - 64.2).abs() < 1e-12 && (model.total_mass() - 64.2).abs() < 1e-12);
    let cx = parts.iter().map(|p| p.0 * p.1).sum::<f64>() / mt;
    let cz = parts.iter().map(|p| p.0 * p.2).sum::<f64>() / mt;
    assert!(
        (c[0] - cx).abs() < 1e-12 && (c[1] - cz).abs() < 1e-12,
        "CoM {c:?} vs hand sum [{cx}, {cz}]"
    );
    assert!((posture_opt::dynamics::standing_height(&model) - 1.70).abs() < 1e-12);
}

/// CoM Jacobian against central differences of the CoM.
#[test]
fn com_jacobian_matches_finite_differences() {
    let model = Model::default_humanoid();
    let n = model.nv;
    let mut d = Data::new(&model);
    let mut rng = Rng::new(21);
    let mut j = DMatrix::zeros(2, n);
    for _ in 0..20 {
        let q = random_q(&model, &mut rng);
        kinematics::forward_kinematics(&model, &mut d, &q);
        com::com_jacobian(&model, &mut d, &mut j);
        for k in 0..n {
            let mut qp = q.clone();
            qp[k] += 1e-6;
            kinematics::forward_kinematics(&model, &mut d, &qp);
            let cp = com::center_of_mass(&model, &d);
            let mut qm = q.clone();
            qm[k] -= 1e-6;
            kinematics::forward_kinematics(&model, &mut d, &qm);
            let cm = com::center_of_mass(&model, &d);
            for r in 0..2 {
                assert!(((cp[r] - cm[r]) / 2e-6 - j[(r, k)]).abs() < 1e-8);
            }
        }
    }
}

/// The stacked all-links Jacobian equals the per-point one, block by block.
#[test]
fn link_tip_jacobians_match_point_jacobians() {
    let model = Model::default_humanoid();
    let n = model.nv;
    let mut d = Data::new(&model);
    let mut rng = Rng::new(8);
    let q = random_q(&model, &mut rng);
    kinematics::forward_kinematics(&model, &mut d, &q);
    let mut all = DMatrix::zeros(3 * n, n);
    jacobian::link_tip_jacobians(&model, &d, &mut all);
    let mut one = DMatrix::zeros(3, n);
    for b in 0..n {
        jacobian::point_jacobian(&model, &d, b, model.tip[b], true, 0, &mut one);
        assert_eq!(all.rows(3 * b, 3), one.rows(0, 3), "body {}", model.body_name[b]);
    }
    assert!(all.amax() > 0.5, "non-trivial Jacobian");
}

/// Ladder heights: up three risers, down three, flat before and after.
#[test]
fn ladder_terrain_heights() {
    use posture_opt::terrain::{TerrainKind, TerrainSpec};
    let t = TerrainSpec {
        kind: TerrainKind::Ladder,
        rise: 0.04,
        tread: 0.3,
        start: 0.35,
        steps_up: 3,
        steps_down: 3,
    };
    let h = |x: f64| t.height(x);
    assert_eq!(h(0.0), 0.0);
    assert!((h(0.36) - 0.04).abs() < 1e-12 && (h(0.66) - 0.08).abs() < 1e-12 && (h(0.96) - 0.12).abs() < 1e-12);
    assert!((h(1.26) - 0.08).abs() < 1e-12 && (h(1.56) - 0.04).abs() < 1e-12 && h(1.86) == 0.0 && h(5.0) == 0.0);
    assert_eq!(t.edges().len(), 6);
    let flat = TerrainSpec::default();
    assert_eq!(flat.height(1.0), 0.0);
}

/// The chain kinematics (the visual-lifting swing-leg solve) gives bit-identical poses and axes to the full
/// forward kinematics on every body of the chain, and leaves the other bodies alone.
#[test]
fn chain_kinematics_equal_full_kinematics_on_the_chain() {
    let model = Model::default_humanoid();
    let foot = model.feet.unwrap()[0].foot;
    let mut chain = kinematics::chain_to_root(&model, foot);
    assert_eq!(chain[0], foot);
    chain.reverse();
    let mut rng = Rng::new(11);
    let (mut full, mut part) = (Data::new(&model), Data::new(&model));
    for _ in 0..10 {
        let q = rng.vec(model.nv, -0.5, 0.5);
        kinematics::forward_kinematics(&model, &mut full, &q);
        let before = part.origin.clone();
        kinematics::forward_kinematics_chain(&model, &mut part, &q, &chain);
        for i in 0..model.nv {
            if chain.contains(&i) {
                assert_eq!(part.origin[i], full.origin[i], "body {i}");
                assert_eq!(part.angle[i], full.angle[i], "body {i}");
                assert_eq!(part.s[i], full.s[i], "body {i}");
            } else {
                assert_eq!(part.origin[i], before[i], "body {i} off the chain");
            }
        }
    }
}
