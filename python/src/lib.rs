//! Python bindings of posture-opt: `import posture_opt`.
//!
//! Classes [`model::PyModel`] (`Model`), [`problem::PyProblem`] (`Problem`) and the results of its `analyze`,
//! `solve` and `simulate`; every array crosses as a numpy `float64` array in q order (the URDF joint order of
//! `posture-opt export urdf`). Units are SI: m, rad, kg, N, N·m, s. Errors: `ValueError` for invalid input (the
//! CLI's one-line message), `FileNotFoundError`/`OSError` for files, `posture_opt.InfeasibleError` for an
//! infeasible posture problem, `RuntimeError` for a numerical failure, `KeyboardInterrupt` on Ctrl-C.

mod analysis;
mod background;
mod controller;
mod convert;
mod errors;
mod model;
mod pipeline;
mod problem;
mod simulation;
mod solution;

use pyo3::prelude::*;

#[pymodule]
#[pyo3(name = "posture_opt")]
fn posture_opt_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("InfeasibleError", m.py().get_type::<errors::InfeasibleError>())?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<problem::PyProblem>()?;
    m.add_class::<analysis::Analysis>()?;
    m.add_class::<solution::Solution>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<controller::Controller>()?;
    m.add_function(wrap_pyfunction!(pipeline::report, m)?)?;
    m.add_function(wrap_pyfunction!(pipeline::study, m)?)?;
    Ok(())
}
