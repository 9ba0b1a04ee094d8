//! `Problem.solve`: the posture optimisation (`posture-opt solve` without the walks and the report).

use crate::convert::array1;
use crate::errors::{invalid, IntoPy};
use numpy::PyArray1;
use posture_opt::optimize::{Method, Optimization, PointReport};
use posture_opt::problem::Problem;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// Result of `Problem.solve`. `nominal` and `optimal` are dicts: "q" (numpy, q order, m/rad), "joints"
/// ({name: value}), "drmsi", "waist_height" (m, NaN for a fixed base), "head" ([x, z] m), "head_error" (m),
/// "com" ([x, z] m), "zmp" (x, m), "zmp_margin" (m, None without a support polygon), "max_violation",
/// "worst_constraint".
#[pyclass(module = "posture_opt", frozen)]
pub struct Solution {
    /// "converged" or "max_iterations".
    #[pyo3(get)]
    status: &'static str,
    /// "sqp" or "nelder_mead".
    #[pyo3(get)]
    solver: &'static str,
    #[pyo3(get)]
    iterations: usize,
    /// DRMSI evaluations over every start.
    #[pyo3(get)]
    evaluations: usize,
    /// Wall-clock time of the optimisation, s.
    #[pyo3(get)]
    wall_time_s: f64,
    /// ∞-norm of the Lagrangian gradient at the optimum (scaled objective units).
    #[pyo3(get)]
    kkt_residual: f64,
    /// Free decision variables (joint names; `base_z` is the waist height).
    #[pyo3(get)]
    free_variables: Vec<String>,
    /// Every start: (label, final DRMSI, status).
    #[pyo3(get)]
    starts: Vec<(String, f64, &'static str)>,
    names: Vec<String>,
    nominal: PointReport,
    optimal: PointReport,
    history: Vec<posture_opt::optimize::IterRecord>,
}

fn point<'py>(py: Python<'py>, names: &[String], r: &PointReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q", array1(py, &r.q))?;
    let j = PyDict::new(py);
    for (n, v) in names.iter().zip(&r.q) {
        j.set_item(n, v)?;
    }
    d.set_item("joints", j)?;
    d.set_item("drmsi", r.drmsi)?;
    d.set_item("waist_height", r.waist_height)?;
    d.set_item("head", array1(py, &r.head))?;
    d.set_item("head_error", r.head_error)?;
    d.set_item("com", array1(py, &r.com))?;
    d.set_item("zmp", r.zmp)?;
    d.set_item("zmp_margin", r.zmp_margin)?;
    d.set_item("max_violation", r.max_violation)?;
    d.set_item("worst_constraint", &r.worst_constraint)?;
    Ok(d)
}

#[pymethods]
impl Solution {
    /// Optimal DRMSI.
    #[getter]
    fn drmsi(&self) -> f64 {
        self.optimal.drmsi
    }
    #[getter]
    fn nominal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        point(py, &self.names, &self.nominal)
    }
    #[getter]
    fn optimal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        point(py, &self.names, &self.optimal)
    }
    /// The optimal q, q order (m, rad).
    #[getter]
    fn optimal_q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.optimal.q)
    }
    /// The nominal q placed on the constraints (feet on the terrain, head at its height).
    #[getter]
    fn nominal_q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.nominal.q)
    }
    /// Convergence history of the winning start as numpy columns: "iteration", "objective" (−DRMSI /
    /// DRMSI_nominal), "violation", "step", "trust".
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let col =
            |f: fn(&posture_opt::optimize::IterRecord) -> f64| -> Vec<f64> { self.history.iter().map(f).collect() };
        d.set_item("iteration", array1(py, &col(|r| r.iteration as f64)))?;
        d.set_item("objective", array1(py, &col(|r| r.objective)))?;
        d.set_item("violation", array1(py, &col(|r| r.violation)))?;
        d.set_item("step", array1(py, &col(|r| r.step)))?;
        d.set_item("trust", array1(py, &col(|r| r.trust)))?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Solution(status={:?}, drmsi={:.3}, nominal drmsi={:.3}, iterations={})",
            self.status, self.optimal.drmsi, self.nominal.drmsi, self.iterations
        )
    }
}

/// `method=` of `solve`/`report`: [`Method`]'s `FromStr` (the CLI's `--method`), the error naming `method`.
pub fn parse_method(method: Option<&str>) -> PyResult<Option<Method>> {
    method
        .map(|m| m.parse().map_err(|e: String| invalid("method", e)))
        .transpose()
}

/// Runs the optimisation on a worker thread (GIL released, Ctrl-C honoured).
pub fn optimize_bg(py: Python<'_>, pb: &Arc<Problem>, method: Option<Method>) -> PyResult<Optimization> {
    let pb2 = Arc::clone(pb);
    let o = crate::background::run(py, move |_| pb2.optimize_walkable(method).map(|r| r.0).py_err())?;
    // Infeasible (InfeasibleError) and numerical failure (RuntimeError) raise with the CLI's message.
    o.check_feasible(&pb.file).py_err()?;
    Ok(o)
}

pub fn solve(py: Python<'_>, pb: &Arc<Problem>, method: Option<&str>) -> PyResult<Solution> {
    let method = parse_method(method)?;
    let o = optimize_bg(py, pb, method)?;
    let m = &pb.model;
    Ok(Solution {
        status: o.report.status.name(),
        solver: o.report.solver,
        iterations: o.report.iterations,
        evaluations: o.evaluations,
        wall_time_s: o.wall_time_s,
        kkt_residual: o.report.kkt_residual,
        free_variables: o.problem.free.iter().map(|&i| m.joint_name[i].clone()).collect(),
        starts: o.starts.iter().map(|(l, d, s)| (l.clone(), *d, s.name())).collect(),
        names: m.joint_name.clone(),
        nominal: o.nominal,
        optimal: o.optimal,
        history: o.report.history,
    })
}
