//! Issue 24: `solve` panicked at scenario/solve.rs ("cannot serialize tagged newtype variant
//! SolverStatus::NumericalFailure containing a string", exit 4 "internal error") when the optimiser of an imported
//! humanoid ended in a numerical failure. Every status now serialises, and a numerical failure is exit 4 with a
//! message, as from `simulate --posture optimal`.

use posture_opt::optimize::{optimize, SolverStatus};
use posture_opt::problem::Problem;
use posture_opt::scenario::solve::summary_json;
use std::path::Path;

/// One of every variant; the match fails to compile when a variant is added without a case here.
fn every_status() -> Vec<SolverStatus> {
    let all = vec![
        SolverStatus::Converged,
        SolverStatus::MaxIterations,
        SolverStatus::Infeasible {
            constraint: "head z".into(),
            violation: 0.25,
        },
        SolverStatus::NumericalFailure("singular KKT matrix".into()),
    ];
    for s in &all {
        match s {
            SolverStatus::Converged
            | SolverStatus::MaxIterations
            | SolverStatus::Infeasible { .. }
            | SolverStatus::NumericalFailure(_) => {}
        }
    }
    all
}

#[test]
fn every_solver_status_serialises_to_json_tagged_by_its_name() {
    let expected = [
        r#"{"status":"converged"}"#,
        r#"{"status":"max_iterations"}"#,
        r#"{"status":"infeasible","constraint":"head z","violation":0.25}"#,
        r#"{"status":"numerical_failure","message":"singular KKT matrix"}"#,
    ];
    for (s, want) in every_status().iter().zip(expected) {
        let text = serde_json::to_string(s).unwrap();
        assert_eq!(text, want);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["status"], s.name());
    }
}

#[test]
fn solve_ending_in_numerical_failure_writes_its_summary_and_exits_4_without_panicking() {
    let pb = Problem::load_with(
        Path::new("problems/standing.json"),
        &[
            "optimize.solver.starts=1".into(),
            "optimize.solver.max_iterations=2".into(),
        ],
    )
    .unwrap();
    let mut o = optimize(&pb.optimize_inputs(), None, None).unwrap();
    o.report.status = SolverStatus::NumericalFailure("QP step not finite".into());
    o.starts[0].2 = o.report.status.clone();
    let summary = summary_json(&pb, &o);
    assert_eq!(summary["solver"]["status"]["status"], "numerical_failure");
    assert_eq!(summary["solver"]["status"]["message"], "QP step not finite");
    assert_eq!(summary["solver"]["starts"][0]["status"], "numerical_failure");
    let e = o.check_feasible(&pb.file).unwrap_err();
    assert_eq!(e.exit_code(), 4);
    let msg = e.to_string();
    assert!(
        msg.contains("standing.json") && msg.contains("QP step not finite"),
        "{msg}"
    );
}
