//! `Problem.controller`: the walk's controller as an object (issue 27), for a loop the caller runs (MuJoCo's
//! Python bindings, another simulator, a real robot's bridge). The same gait plan, PD servos, feed-forward and
//! visual lifting (Eq. 27) as `Problem.simulate` and `posture-opt simulate --engine mujoco`.

use crate::convert::{array1, array2, vector};
use crate::errors::IntoPy;
use crate::problem::{PostureArg, PyProblem};
use posture_opt::gait::plan::GaitPlan;
use posture_opt::problem::Problem;
use posture_opt::simulate::walk;
use posture_opt::simulate::walk_controller::WalkController;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// The controller of one walk (`Problem.controller(posture, gain)`).
///
/// `torques(t, q, v)` gives the applied torques τ (nv, N·m or N, q order, 0 on the planar base) for the state
/// (q, v) at time t s: τ_ff + k_p (q_ref − q) + k_d (q̇_ref − q̇) with the visual-lifting torque J_hᵀ K_p δψ in
/// τ_ff, clamped to the joints' effort when the problem asks for torque limits. The PD is explicit here (our
/// simulator integrates it implicitly, MuJoCo's `--engine mujoco` as this object does). The contact state the
/// lifting chain needs (which foot is on its toe) is estimated from q or given as `toe_support`.
#[pyclass(module = "posture_opt", unsendable)]
pub struct Controller {
    // SAFETY: `inner` borrows `pb.model` and `*plan`. Both live behind the `Arc`s below, which this struct holds
    // for its whole life and whose heap contents never move; `inner` is declared first so that it is dropped
    // before them, and no reference with the 'static lifetime leaves this struct.
    inner: WalkController<'static>,
    plan: Arc<GaitPlan>,
    #[allow(dead_code)]
    pb: Arc<Problem>,
    /// "nominal", "file", "optimal" or "custom" (a dict or file).
    #[pyo3(get)]
    posture: String,
    /// K_p = diag(k_x, k_y, k_z), N/m.
    #[pyo3(get)]
    gain: (f64, f64, f64),
    tau: Vec<f64>,
    last: Option<Step>,
}

/// What the last `torques` call followed: plan sample, support foot, head reference ψ_d (m).
#[derive(Clone, Copy)]
struct Step {
    sample: usize,
    support: &'static str,
    head_ref: [f64; 2],
}

pub fn controller(py: Python<'_>, p: &PyProblem, arg: PostureArg, gain: [f64; 3]) -> PyResult<Controller> {
    let (label, posture) = crate::simulation::walk_posture(py, p, arg)?;
    let pb = Arc::clone(&p.pb);
    let pb2 = Arc::clone(&pb);
    let plan = Arc::new(crate::background::run(py, move |_| {
        walk::prepare(&pb2.walk_inputs(), &posture).py_err()
    })?);
    let inner = WalkController::new(&pb.walk_inputs(), &plan, gain).py_err()?;
    // SAFETY: see the field's comment; the borrow is of `pb` and `plan`, stored beside it.
    let inner: WalkController<'static> = unsafe { std::mem::transmute(inner) };
    Ok(Controller {
        inner,
        tau: vec![0.0; pb.model.nv],
        plan,
        pb,
        posture: label.to_string(),
        gain: (gain[0], gain[1], gain[2]),
        last: None,
    })
}

#[pymethods]
impl Controller {
    /// Applied torques at time `t` (s) for positions `q` and rates `v` (nv each, q order, m and rad);
    /// `toe_support`: (right, left) foot on its toe, or None to estimate it from q.
    #[pyo3(signature = (t, q, v, toe_support = None))]
    fn torques<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        toe_support: Option<(bool, bool)>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let n = self.tau.len();
        let (q, v) = (vector(q, n, "q (m, rad)")?, vector(v, n, "v (m/s, rad/s)")?);
        let toe = toe_support.map(|(r, l)| [r, l]);
        let step = self.inner.torques(t, &q, &v, toe, &mut self.tau).py_err()?;
        self.last = Some(Step {
            sample: step.sample,
            support: step.support.name(),
            head_ref: step.head_ref,
        });
        Ok(array1(py, &self.tau))
    }

    /// The plan's reference (q_ref, q̇_ref) at time `t` s (nv each, q order).
    fn reference<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> (Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>) {
        let n = self.tau.len();
        let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
        self.plan.reference(t, &mut q, &mut v);
        (array1(py, &q), array1(py, &v))
    }

    /// What the last `torques` call followed: {"sample", "support" ("right"/"left"), "head_ref" [x, z] m},
    /// or None before the first call.
    #[getter]
    fn last<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(s) = self.last else { return Ok(None) };
        let d = PyDict::new(py);
        d.set_item("sample", s.sample)?;
        d.set_item("support", s.support)?;
        d.set_item("head_ref", s.head_ref.to_vec())?;
        Ok(Some(d))
    }

    /// The gait plan followed: {"t" (s), "q" (samples × nv, m and rad), "v", "support" (list of str),
    /// "head" (samples × 2, m)} and its "duration" and "sample_time" (s).
    #[getter]
    fn plan<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (p, n) = (&self.plan, self.tau.len());
        let k = p.samples.len();
        let flat = |f: &dyn Fn(&posture_opt::gait::plan::PlanSample) -> &[f64]| {
            p.samples.iter().flat_map(|s| f(s).to_vec()).collect::<Vec<f64>>()
        };
        let d = PyDict::new(py);
        d.set_item("t", array1(py, &p.samples.iter().map(|s| s.t).collect::<Vec<_>>()))?;
        d.set_item("q", array2(py, &flat(&|s| &s.q), k, n)?)?;
        d.set_item("v", array2(py, &flat(&|s| &s.v), k, n)?)?;
        d.set_item("head", array2(py, &flat(&|s| &s.head), k, 2)?)?;
        let support: Vec<&str> = p.samples.iter().map(|s| s.support.name()).collect();
        d.set_item("support", support)?;
        d.set_item("duration", p.duration)?;
        d.set_item("sample_time", p.sample_time)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(posture={:?}, gain={:?}, duration={:.3} s)",
            self.posture, self.gain, self.plan.duration
        )
    }
}
