//! The posture optimiser: projection, SQP on problems with known optima, the DRMSI gradient, the bundled
//! problems with both solvers, and infeasible problems.

use nalgebra::DMatrix;
use posture_opt::optimize::problem::{central_difference, violation, ConstrainedProblem};
use posture_opt::optimize::project::project;
use posture_opt::optimize::{optimize, sqp, Method, PostureProblem, SolverSettings, SolverStatus};
use posture_opt::problem::Problem;
use std::path::Path;

fn settings() -> SolverSettings {
    SolverSettings {
        max_iterations: 200,
        step_tolerance: 1e-10,
        feasibility_tolerance: 1e-10,
        trust_radius: 0.5,
        nm_restarts: 8,
        exact_hessian: true,
    }
}

/// min ½‖x − a‖² s.t. B x = b, x₀ ≤ u₀: without the bound the answer is the projection
/// x* = a − Bᵀ(BBᵀ)⁻¹(Ba − b); the bound u₀ is chosen below that x*₀, so it is active.
struct Quadratic {
    a: Vec<f64>,
    bm: DMatrix<f64>,
    b: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl ConstrainedProblem for Quadratic {
    fn dim(&self) -> usize {
        self.a.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lo
    }
    fn upper(&self) -> &[f64] {
        &self.hi
    }
    fn cost(&self, x: &[f64]) -> f64 {
        0.5 * x.iter().zip(&self.a).map(|(x, a)| (x - a) * (x - a)).sum::<f64>()
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        for i in 0..x.len() {
            g[i] = x[i] - self.a[i];
        }
    }
    fn n_eq(&self) -> usize {
        self.b.len()
    }
    fn eq(&self, x: &[f64], c: &mut [f64]) {
        for r in 0..self.b.len() {
            c[r] = (0..x.len()).map(|k| self.bm[(r, k)] * x[k]).sum::<f64>() - self.b[r];
        }
    }
    fn eq_jacobian(&self, _x: &[f64], j: &mut DMatrix<f64>) {
        j.copy_from(&self.bm);
    }
    fn n_ineq(&self) -> usize {
        0
    }
    fn ineq(&self, _x: &[f64], _g: &mut [f64]) {}
    fn ineq_jacobian(&self, _x: &[f64], _j: &mut DMatrix<f64>) {}
}

#[test]
fn sqp_solves_equality_constrained_quadratic() {
    let bm = DMatrix::from_row_slice(2, 4, &[1.0, 2.0, 0.0, -1.0, 0.0, 1.0, 1.0, 1.0]);
    let a = vec![1.0, -2.0, 0.5, 3.0];
    let b = vec![0.3, -0.7];
    let inf = vec![f64::INFINITY; 4];
    let p = Quadratic {
        a: a.clone(),
        bm: bm.clone(),
        b: b.clone(),
        lo: vec![-f64::INFINITY; 4],
        hi: inf,
    };
    let av = nalgebra::DVector::from_vec(a);
    let bv = nalgebra::DVector::from_vec(b);
    let closed = &av - bm.transpose() * (&bm * bm.transpose()).try_inverse().unwrap() * (&bm * &av - bv);
    let r = sqp::solve(&p, &[0.0; 4], &settings());
    assert_eq!(r.status, SolverStatus::Converged);
    for i in 0..4 {
        assert!((r.x[i] - closed[i]).abs() < 1e-8, "x {:?} vs closed form {closed}", r.x);
    }
    assert!(r.kkt_residual < 1e-8, "KKT residual {}", r.kkt_residual);
    // Now with x₀ ≤ closed₀ − 0.5 active: the solution keeps x₀ at the bound and satisfies KKT.
    let mut hi = vec![f64::INFINITY; 4];
    hi[0] = closed[0] - 0.5;
    let pb = Quadratic { hi, ..p };
    let r = sqp::solve(&pb, &[-1.0; 4], &settings());
    assert_eq!(r.status, SolverStatus::Converged);
    assert!((r.x[0] - (closed[0] - 0.5)).abs() < 1e-9, "bound active: {:?}", r.x);
    assert!(violation(&pb, &r.x).0 < 1e-9);
    assert!(r.kkt_residual < 1e-7, "KKT residual {}", r.kkt_residual);
}

/// Planar 3-link arm with unit links (angles from the vertical, absolute φ_k = q₁ + … + q_k): maximise the tip
/// height subject to the tip at x = c. The answer is the straight arm leaning by asin(c/3): z* = √(9 − c²),
/// q = (asin(c/3), 0, 0).
struct ArmTip {
    c: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl ArmTip {
    fn tip(q: &[f64]) -> (f64, f64, [f64; 3], [f64; 3]) {
        let phi = [q[0], q[0] + q[1], q[0] + q[1] + q[2]];
        let x: f64 = phi.iter().map(|p| p.sin()).sum();
        let z: f64 = phi.iter().map(|p| p.cos()).sum();
        // ∂x/∂q_k = Σ_{i≥k} cos φ_i, ∂z/∂q_k = −Σ_{i≥k} sin φ_i.
        let mut dx = [0.0; 3];
        let mut dz = [0.0; 3];
        for k in 0..3 {
            for p in &phi[k..] {
                dx[k] += p.cos();
                dz[k] -= p.sin();
            }
        }
        (x, z, dx, dz)
    }
}

impl ConstrainedProblem for ArmTip {
    fn dim(&self) -> usize {
        3
    }
    fn lower(&self) -> &[f64] {
        &self.lo
    }
    fn upper(&self) -> &[f64] {
        &self.hi
    }
    fn cost(&self, q: &[f64]) -> f64 {
        -Self::tip(q).1
    }
    fn gradient(&self, q: &[f64], g: &mut [f64]) {
        let (_, _, _, dz) = Self::tip(q);
        for k in 0..3 {
            g[k] = -dz[k];
        }
    }
    fn n_eq(&self) -> usize {
        1
    }
    fn eq(&self, q: &[f64], c: &mut [f64]) {
        c[0] = Self::tip(q).0 - self.c;
    }
    fn eq_jacobian(&self, q: &[f64], j: &mut DMatrix<f64>) {
        let (_, _, dx, _) = Self::tip(q);
        for k in 0..3 {
            j[(0, k)] = dx[k];
        }
    }
    fn n_ineq(&self) -> usize {
        0
    }
    fn ineq(&self, _q: &[f64], _g: &mut [f64]) {}
    fn ineq_jacobian(&self, _q: &[f64], _j: &mut DMatrix<f64>) {}
}

#[test]
fn sqp_reaches_the_known_optimum_of_a_three_link_arm_tip_task() {
    for &c in &[0.0, 0.8, -1.5] {
        let p = ArmTip {
            c,
            lo: vec![-3.0; 3],
            hi: vec![3.0; 3],
        };
        let r = sqp::solve(&p, &[0.4, -0.6, 0.9], &settings());
        assert_eq!(r.status, SolverStatus::Converged, "c = {c}");
        let (x, z, _, _) = ArmTip::tip(&r.x);
        assert!((x - c).abs() < 1e-9);
        assert!(
            (z - (9.0 - c * c).sqrt()).abs() < 1e-7,
            "c = {c}: tip height {z} vs {}",
            (9.0 - c * c).sqrt()
        );
        assert!(
            (r.x[0] - (c / 3.0).asin()).abs() < 1e-3 && r.x[1].abs() < 1e-3 && r.x[2].abs() < 1e-3,
            "{:?}",
            r.x
        );
    }
}

fn load(name: &str) -> Problem {
    Problem::load(Path::new(&format!("problems/{name}.json"))).unwrap()
}

/// The projection lands on the constraint manifold (feet on the terrain, head at its height) from perturbed
/// starts, inside the bounds.
#[test]
fn projection_lands_on_the_constraint_manifold() {
    for name in ["even", "ladder"] {
        let pb = load(name);
        let q0 = posture_opt::optimize::nominal_q(&pb.optimize_inputs());
        let p = PostureProblem::new(&pb.optimize_inputs(), &q0, None).unwrap();
        let x0 = p.x_of(&q0);
        let mut rng = 0x1234_5678_9abc_def1u64;
        for _ in 0..20 {
            let x: Vec<f64> = x0
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    rng ^= rng << 13;
                    rng ^= rng >> 7;
                    rng ^= rng << 17;
                    let u = (rng >> 11) as f64 / (1u64 << 53) as f64;
                    (v + 0.15 * (2.0 * u - 1.0)).clamp(p.lower()[i], p.upper()[i])
                })
                .collect();
            let pr = project(&p, &x, 1e-12, 100);
            let mut c = vec![0.0; p.n_eq()];
            p.eq(&pr.x, &mut c);
            let worst = c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!(worst < 1e-11, "{name}: residual {worst:e} ({})", p.eq_name(pr.worst));
            for i in 0..p.dim() {
                assert!(pr.x[i] >= p.lower()[i] && pr.x[i] <= p.upper()[i]);
            }
            // The head really is at its target and the support foot really is level.
            assert!((p.head_position(&pr.x)[1] - p.head_target()).abs() < 1e-11);
        }
    }
}

/// The central-difference DRMSI gradient used by the solvers agrees with a Richardson-extrapolated one
/// (h and h/2, fourth order) at random feasible postures: the step is in the accurate range.
#[test]
fn drmsi_gradient_matches_finite_differences() {
    let pb = load("even");
    let q0 = posture_opt::optimize::nominal_q(&pb.optimize_inputs());
    let p = PostureProblem::new(&pb.optimize_inputs(), &q0, None).unwrap();
    let mut rng = 99u64;
    for _ in 0..10 {
        let x: Vec<f64> = p
            .x_of(&q0)
            .iter()
            .enumerate()
            .map(|(i, v)| {
                rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u = (rng >> 11) as f64 / (1u64 << 53) as f64;
                (v + 0.2 * (2.0 * u - 1.0)).clamp(p.lower()[i], p.upper()[i])
            })
            .collect();
        let x = project(&p, &x, 1e-12, 100).x;
        let n = p.dim();
        let mut g = vec![0.0; n];
        p.gradient(&x, &mut g);
        let (mut g1, mut g2) = (vec![0.0; n], vec![0.0; n]);
        central_difference(&p, &x, &mut g1, 1e-3);
        central_difference(&p, &x, &mut g2, 5e-4);
        let scale = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(scale > 0.1, "the gradient must be non-trivial");
        for i in 0..n {
            let rich = (4.0 * g2[i] - g1[i]) / 3.0;
            assert!(
                (g[i] - rich).abs() < 1e-6 * scale,
                "∂/∂x{i}: {} vs Richardson {rich}",
                g[i]
            );
        }
    }
}

/// On the bundled problems both solvers satisfy every constraint to 1e-6, improve on the nominal, agree to 1%,
/// and a second multi-start with other random starts finds nothing better.
#[test]
fn both_solvers_agree_on_bundled_problems() {
    for name in ["even", "ladder"] {
        let pb = load(name);
        let sqp = optimize(&pb.optimize_inputs(), Some(Method::Sqp), None).unwrap();
        let nm = optimize(&pb.optimize_inputs(), Some(Method::NelderMead), None).unwrap();
        for o in [&sqp, &nm] {
            assert!(
                matches!(o.report.status, SolverStatus::Converged | SolverStatus::MaxIterations),
                "{name}: {:?}",
                o.report.status
            );
            assert!(
                o.optimal.max_violation < 1e-6,
                "{name}: violation {} ({})",
                o.optimal.max_violation,
                o.optimal.worst_constraint
            );
            assert!(
                o.optimal.drmsi >= o.nominal.drmsi,
                "{name}: optimal {} < nominal {}",
                o.optimal.drmsi,
                o.nominal.drmsi
            );
            assert!(o.optimal.zmp_margin.unwrap() >= pb.spec.optimize.zmp.margin - 1e-6);
            assert!(o.optimal.head_error.abs() < 1e-6);
        }
        let rel = (sqp.optimal.drmsi - nm.optimal.drmsi).abs() / sqp.optimal.drmsi;
        assert!(
            rel < 0.01,
            "{name}: SQP {} vs Nelder–Mead {} ({:.2}%)",
            sqp.optimal.drmsi,
            nm.optimal.drmsi,
            100.0 * rel
        );
        assert!(
            sqp.report.kkt_residual < 1e-3,
            "{name}: KKT residual {}",
            sqp.report.kkt_residual
        );
        let other = Problem::load_with(
            Path::new(&format!("problems/{name}.json")),
            &[
                "optimize.solver.start_seed=977".into(),
                "optimize.solver.starts=12".into(),
                "optimize.solver.start_spread=0.5".into(),
            ],
        )
        .unwrap();
        let ms = optimize(&other.optimize_inputs(), Some(Method::Sqp), None).unwrap();
        for (label, d, _) in &ms.starts {
            assert!(
                d.is_nan() || *d <= sqp.optimal.drmsi * (1.0 + 1e-6),
                "{name}: start {label} found {d} > reported {}",
                sqp.optimal.drmsi
            );
        }
    }
}

#[test]
fn unreachable_head_is_infeasible_and_named() {
    let pb = Problem::load_with(Path::new("problems/even.json"), &["optimize.head.height=2.5".into()]).unwrap();
    let o = optimize(&pb.optimize_inputs(), None, None).unwrap();
    match &o.report.status {
        SolverStatus::Infeasible { constraint, violation } => {
            assert!(constraint.contains("head height"), "{constraint}");
            assert!(*violation > 0.5, "the head is ≥ 0.7 m short: {violation}");
        }
        s => panic!("expected infeasible, got {s:?}"),
    }
}

#[test]
fn zmp_margin_wider_than_the_foot_is_infeasible() {
    let pb = Problem::load_with(Path::new("problems/standing.json"), &["optimize.zmp.margin=0.2".into()]).unwrap();
    let o = optimize(&pb.optimize_inputs(), None, None).unwrap();
    match &o.report.status {
        SolverStatus::Infeasible { constraint, .. } => assert!(constraint.contains("zmp margin"), "{constraint}"),
        s => panic!("expected infeasible, got {s:?}"),
    }
}

/// The CLI: exit code 3, the constraint named, and nothing written.
#[test]
fn infeasible_cli_exits_3_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("posture-opt-infeasible-{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args([
            "solve",
            "problems/even.json",
            "--quiet",
            "--set",
            "optimize.head.height=2.5",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("infeasible") && err.contains("head height"), "{err}");
    assert!(!dir.exists(), "nothing may be written");
}

/// `sweep` fixes the waist height at each value, re-optimises, and writes one CSV row per value; inside the
/// reachable window every row is feasible, and its optimal DRMSI is no better than the free optimum.
#[test]
fn sweep_writes_one_feasible_row_per_value() {
    let dir = std::env::temp_dir().join(format!("posture-opt-sweep-{}", std::process::id()));
    let csv = dir.join("sweep.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args([
            "sweep",
            "problems/even.json",
            "--var",
            "waist_height",
            "--from",
            "0.75",
            "--to",
            "0.79",
            "--steps",
            "3",
            "--quiet",
            "--out",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let all: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let free = optimize(&load("even").optimize_inputs(), Some(Method::Sqp), None).unwrap();
    let h = free.optimal.waist_height;
    // The grid's three values, plus the free optimum's own height when it lies inside the range.
    let rows: Vec<&Vec<&str>> = all
        .iter()
        .filter(|r| (r[0].parse::<f64>().unwrap() - h).abs() > 1e-12)
        .collect();
    assert_eq!(rows.len(), 3);
    assert_eq!(all.len(), 3 + usize::from((0.75..=0.79).contains(&h)));
    let free = free.optimal.drmsi;
    for (k, r) in rows.iter().enumerate() {
        let v: f64 = r[0].parse().unwrap();
        assert!((v - (0.75 + 0.02 * k as f64)).abs() < 1e-12);
        assert_eq!(r[2], "converged", "row {k}: {r:?}");
        let d: f64 = r[1].parse().unwrap();
        assert!(
            d > 0.0 && d <= free * (1.0 + 1e-6),
            "row {k}: {d} vs free optimum {free}"
        );
        let viol: f64 = r[5].parse().unwrap();
        assert!(viol < 1e-6);
    }
}

/// Regression (issue 11): `sweep` started cold and disagreed with solve's sweep figure (best 336679 at 0.78 m
/// against the optimum 340637.5 at 0.8028 m). Warm-started from the free optimum, the default sweep contains the
/// optimum's waist height and finds the optimum there within 1e-6 relative.
#[test]
fn sweep_finds_the_solve_optimum_at_its_waist_height() {
    let dir = std::env::temp_dir().join(format!("posture-opt-sweep-warm-{}", std::process::id()));
    let csv = dir.join("sweep.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args([
            "sweep",
            "problems/ladder.json",
            "--var",
            "waist_height",
            "--quiet",
            "--out",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let free = optimize(&load("ladder").optimize_inputs(), Some(Method::Sqp), None)
        .unwrap()
        .optimal;
    let text = std::fs::read_to_string(&csv).unwrap();
    let row: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(2).map(|c| c.parse().unwrap()).collect::<Vec<f64>>())
        .find(|r| (r[0] - free.waist_height).abs() < 1e-12)
        .expect("the sweep has the optimum's waist height");
    assert!(
        (row[1] - free.drmsi).abs() <= 1e-6 * free.drmsi,
        "sweep {} vs solve {}",
        row[1],
        free.drmsi
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Regression (issue 11): an all-infeasible sweep exited 0 with `best waist_height = NaN`; it is exit 3 now.
#[test]
fn all_infeasible_sweep_exits_3() {
    let dir = std::env::temp_dir().join(format!("posture-opt-sweep-infeasible-{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args([
            "sweep",
            "problems/ladder.json",
            "--var",
            "waist_height",
            "--from",
            "1.2",
            "--to",
            "1.3",
        ])
        .args(["--steps", "3", "--quiet", "--out"])
        .arg(dir.join("sweep.csv"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("infeasible"));
    assert!(!dir.exists(), "nothing may be written");
}
