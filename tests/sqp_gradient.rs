//! The SQP with the exact DRMSI gradient reaches the optimum of the finite-difference path, with far fewer
//! DRMSI evaluations (a gradient counts as one), and Nelder–Mead, which uses no gradient, agrees on the optimum.

use posture_opt::optimize::spec::GradientKind;
use posture_opt::optimize::{optimize, Method};
use posture_opt::problem::Problem;

#[test]
fn ladder_optimum_is_the_same_with_exact_and_finite_difference_gradients() {
    let pb = Problem::load(std::path::Path::new("problems/ladder.json")).unwrap();
    assert_eq!(pb.spec.optimize.solver.gradient, GradientKind::Analytic, "the default");
    let mut fd = pb.clone();
    fd.spec.optimize.solver.gradient = GradientKind::FiniteDifference;
    let a = optimize(&pb.optimize_inputs(), Some(Method::Sqp), None).unwrap();
    let f = optimize(&fd.optimize_inputs(), Some(Method::Sqp), None).unwrap();
    let (da, df) = (a.optimal.drmsi, f.optimal.drmsi);
    println!(
        "optimal DRMSI: analytic {da:.6} ({} evaluations), finite differences {df:.6} ({} evaluations)",
        a.evaluations, f.evaluations
    );
    assert!(((da - df) / df).abs() <= 1e-6, "{da} vs {df}");
    // The value's provenance: Nelder–Mead, derivative-free and with its own penalty for the inequalities, from
    // the same starts (it used to be a golden 340 637.53 with no source).
    let nm = optimize(&pb.optimize_inputs(), Some(Method::NelderMead), None).unwrap();
    let dn = nm.optimal.drmsi;
    println!("Nelder–Mead optimum {dn:.6} ({} evaluations)", nm.evaluations);
    assert!(((da - dn) / dn).abs() <= 1e-6, "SQP {da} vs Nelder–Mead {dn}");
    assert!(
        a.evaluations * 10 < f.evaluations,
        "{} vs {}",
        a.evaluations,
        f.evaluations
    );
    assert!(a.report.kkt_residual <= 1e-5, "KKT residual {}", a.report.kkt_residual);
}
