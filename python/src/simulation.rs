//! `Problem.simulate`: one walking run (`posture-opt simulate --gain KX,KY,KZ`), its samples as numpy columns.

use crate::convert::{array1, json_to_py};
use crate::errors::IntoPy;
use crate::problem::{PostureArg, PyProblem};
use posture_opt::gait::plan::GaitPlan;
use posture_opt::posture::{posture_from_q, PostureSpec};
use posture_opt::problem::Problem;
use posture_opt::simulate::engine::Engine;
use posture_opt::simulate::{output, walk};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

/// Result of `Problem.simulate`.
///
/// `timeseries` is a dict of columns (`pd.DataFrame(sim.timeseries)`): "t" (s), "q_<joint>" (m, rad),
/// "qd_<joint>" (m/s, rad/s), "tau_<joint>" (N·m), contact points' "<point>_x/_z" (m) and "_fx/_fz" (N),
/// "zmp_x", "com_x", "head_x", … (m), "drmsi" (NaN without contact) as float64 arrays, then "state_right",
/// "state_left", "contacts", "phase" (lists of str) and "step" (int list).
#[pyclass(module = "posture_opt", frozen)]
pub struct Simulation {
    /// "nominal", "file", "optimal" or "custom" (a dict or file).
    #[pyo3(get)]
    posture: String,
    /// K_p = diag(k_x, k_y, k_z), N/m.
    #[pyo3(get)]
    gain: (f64, f64, f64),
    pb: Arc<Problem>,
    plan: Arc<GaitPlan>,
    run: Arc<walk::WalkResult>,
}

#[pymethods]
impl Simulation {
    #[getter]
    fn timeseries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.run;
        let rec = &r.record;
        let n = r.samples();
        let d = PyDict::new(py);
        let names = rec.column_names();
        let mut cols = vec![Vec::with_capacity(n); names.len()];
        for i in 0..n {
            for (c, v) in rec.numeric_row(i).enumerate() {
                cols[c].push(v);
            }
        }
        for (name, col) in names.iter().zip(&cols) {
            d.set_item(name, array1(py, col))?;
        }
        let names = |f: &dyn Fn(&walk::SampleMeta) -> String| -> Vec<String> { rec.meta.iter().map(f).collect() };
        d.set_item("state_right", names(&|m| m.states[0].name().to_string()))?;
        d.set_item("state_left", names(&|m| m.states[1].name().to_string()))?;
        d.set_item("contacts", names(&|m| output::contacts_text(&m.contacts)))?;
        d.set_item("phase", names(&|m| m.phase.name().to_string()))?;
        d.set_item("step", rec.meta.iter().map(|m| m.step).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// Contact changes, slips, completed steps and falls: dicts with "t" (s), "kind", "foot", "from", "to",
    /// "value" (step index, or the fall's offending value) and "reason".
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &serde_json::to_value(&self.run.events).unwrap_or_default())
    }

    /// The run's summary (steps completed, fall, DRMSI statistics, head error RMS m, ZMP margin m, peak torques
    /// N·m, work J, invariants), as in `summary.json`.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &serde_json::to_value(&self.run.summary).unwrap_or_default())
    }

    /// Writes the CLI's files for this run as the output set `out` (as `posture-opt simulate`: locked, staged,
    /// swapped in whole, with a manifest): `timeseries_<posture>_<label>.csv`, `events_<posture>_<label>.csv`, `columns.json` and `summary.json`.
    /// Returns the paths written.
    fn write(&self, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        let runs = std::slice::from_ref(&*self.run);
        let summary = output::summary_json(&self.pb.summary_inputs(), &self.posture, &self.plan, runs);
        let summary = serde_json::to_string_pretty(&summary).unwrap_or_default();
        posture_opt::scenario::simulation::write(&out, &self.posture, runs, &summary).map_err(crate::errors::to_py)
    }

    fn __repr__(&self) -> String {
        let s = &self.run.summary;
        format!(
            "Simulation(posture={:?}, gain={:?}, samples={}, steps {}/{}, fell={})",
            self.posture,
            self.gain,
            self.run.samples(),
            s.steps_completed,
            s.steps_planned,
            s.fell
        )
    }
}

/// The posture a walk starts from, and its label ("nominal", "file", "optimal", "custom").
pub fn walk_posture(py: Python<'_>, p: &PyProblem, arg: PostureArg) -> PyResult<(&'static str, PostureSpec)> {
    let pb = &p.pb;
    Ok(match arg {
        PostureArg::Nominal => ("nominal", p.nominal()?),
        PostureArg::FileSection => ("file", pb.spec.posture.clone()),
        PostureArg::Optimal => {
            let o = crate::solution::optimize_bg(py, pb, None)?;
            (
                "optimal",
                posture_from_q(&pb.model, &o.optimal.q, &pb.spec.posture.contacts),
            )
        }
        PostureArg::Spec(s) => ("custom", s),
        PostureArg::Q(_) => {
            return Err(crate::errors::invalid(
                "posture",
                "a walk starts from a posture dict or file, \"nominal\" or \"optimal\", not a q array",
            ))
        }
    })
}

pub fn simulate(py: Python<'_>, p: &PyProblem, arg: PostureArg, gain: [f64; 3], engine: &str) -> PyResult<Simulation> {
    let pb = &p.pb;
    let engine = Engine::parse(engine)
        .map_err(|_| crate::errors::invalid("engine", format!("\"posture-opt\" or \"mujoco\", not {engine:?}")))?;
    engine.check_available().py_err()?;
    let (label, posture) = walk_posture(py, p, arg)?;
    let pb2 = Arc::clone(pb);
    let (plan, run) = crate::background::run(py, move |cancel| {
        let plan = walk::prepare(&pb2.walk_inputs(), &posture).py_err()?;
        cancel.check()?;
        let run = engine.run(&pb2.walk_inputs(), &plan, gain, &mut |_, _| {}).py_err()?;
        Ok((plan, run))
    })?;
    Ok(Simulation {
        posture: label.to_string(),
        gain: (gain[0], gain[1], gain[2]),
        pb: Arc::clone(pb),
        plan: Arc::new(plan),
        run: Arc::new(run),
    })
}
