//! `posture_opt.Problem`: a problem file (model, posture, index, terrain, optimisation, gait, simulation).

use crate::analysis::{analyze, Analysis};
use crate::convert::{json_to_py, py_to_json, vector};
use crate::errors::{invalid, IntoPy};
use crate::model::PyModel;
use posture_opt::manipulability::{DrmCache, DrmWorkspace};
use posture_opt::problem::{PostureSpec, Problem};
use posture_opt::scenario::analyze::load_posture_file;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// A loaded, validated problem. Immutable: `analyze`, `solve` and `simulate` never change it.
#[pyclass(name = "Problem", module = "posture_opt", frozen)]
pub struct PyProblem {
    pub pb: Arc<Problem>,
    /// DRM workspaces built so far, one per contact state (building one costs a generic-posture evaluation).
    workspaces: Mutex<DrmCache>,
    /// The nominal posture (the file's projected onto the constraints), computed on first use.
    nominal: Mutex<Option<PostureSpec>>,
}

/// Which posture a call is about.
pub enum PostureArg {
    /// The problem's nominal: the file's `posture` projected onto the constraints (feet on the terrain, head at
    /// its target), as every CLI command uses it.
    Nominal,
    /// The file's `posture` section as written (not projected).
    FileSection,
    /// The optimiser's optimum (runs `solve` first).
    Optimal,
    /// A posture spec (dict or file), validated.
    Spec(PostureSpec),
    /// A configuration in q order with the nominal contacts.
    Q(Vec<f64>),
}

impl PyProblem {
    pub fn new(pb: Problem) -> Self {
        PyProblem {
            workspaces: Mutex::new(DrmCache::new(&pb.spec.index)),
            pb: Arc::new(pb),
            nominal: Mutex::new(None),
        }
    }

    /// The nominal posture (cached): `optimize::nominal`, InfeasibleError when the projection fails.
    pub fn nominal(&self) -> PyResult<PostureSpec> {
        let mut n = self.nominal.lock().unwrap_or_else(|p| p.into_inner());
        if n.is_none() {
            *n = Some(posture_opt::optimize::nominal(&self.pb.optimize_inputs()).py_err()?.0);
        }
        Ok(n.clone().unwrap_or_default())
    }

    /// Runs `f` on the cached workspace for `contacts`, building it on first use.
    pub fn with_workspace<T>(
        &self,
        contacts: &[posture_opt::dynamics::contact::Contact],
        f: impl FnOnce(&mut DrmWorkspace) -> PyResult<T>,
    ) -> PyResult<T> {
        let mut cache = self.workspaces.lock().unwrap_or_else(|p| p.into_inner());
        let pb = &self.pb;
        f(cache.workspace(&pb.model, contacts, &pb.file).py_err()?)
    }

    /// `None` / `"nominal"` / `"file"` / `"optimal"` / a posture dict / a posture file path / a q array.
    pub fn posture_arg(&self, posture: Option<&Bound<'_, PyAny>>, allow_q: bool) -> PyResult<PostureArg> {
        let Some(p) = posture.filter(|p| !p.is_none()) else {
            return Ok(PostureArg::Nominal);
        };
        let model = &self.pb.model;
        if p.is_instance_of::<PyString>() {
            let s: String = p.extract()?;
            return match s.as_str() {
                "nominal" => Ok(PostureArg::Nominal),
                "file" => Ok(PostureArg::FileSection),
                "optimal" => Ok(PostureArg::Optimal),
                path => Ok(PostureArg::Spec(
                    load_posture_file(model, std::path::Path::new(path)).py_err()?,
                )),
            };
        }
        if let Ok(d) = p.cast::<PyDict>() {
            let text = py_to_json(d.as_any(), "posture")?.to_string();
            let spec: PostureSpec = posture_opt::error::from_json_str("(posture dict)", &text).py_err()?;
            spec.validate(model, "(posture dict)", "posture").py_err()?;
            return Ok(PostureArg::Spec(spec));
        }
        if p.extract::<PathBuf>().is_ok() && !p.hasattr("__len__")? {
            let path: PathBuf = p.extract()?;
            return Ok(PostureArg::Spec(load_posture_file(model, &path).py_err()?));
        }
        if allow_q {
            return Ok(PostureArg::Q(vector(p, model.nv, "posture")?));
        }
        Err(invalid(
            "posture",
            "expected \"nominal\", \"file\", \"optimal\", a posture dict or a posture file path",
        ))
    }
}

/// `{"terrain.rise": 0.02}` → `["terrain.rise=0.02"]` (the CLI's `--set PATH=VALUE`, VALUE as JSON).
pub fn overrides_of(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut out = Vec::new();
    if let Some(d) = overrides {
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| invalid("overrides", "keys must be dotted paths such as \"terrain.rise\""))?;
            let value = py_to_json(&v, &format!("overrides[{key:?}]"))?;
            out.push(format!("{key}={value}"));
        }
    }
    Ok(out)
}

#[pymethods]
impl PyProblem {
    /// Reads and validates a problem file. `overrides` maps dotted JSON paths to values, applied before
    /// validation like the CLI's `--set PATH=VALUE`: `{"terrain.rise": 0.02, "posture.joints.r_knee": 0.4}`.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = None))]
    fn load(path: PathBuf, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let o = overrides_of(overrides)?;
        Ok(PyProblem::new(Problem::load_with(&path, &o).py_err()?))
    }

    /// Builds a problem from a dict with the problem file's layout; a relative `model` path is resolved
    /// against `base_dir` (default: the current folder). Errors name the file `(dict)`.
    #[staticmethod]
    #[pyo3(signature = (d, base_dir = None))]
    fn from_dict(d: &Bound<'_, PyDict>, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let text = py_to_json(d.as_any(), "d")?.to_string();
        Ok(PyProblem::new(
            Problem::from_json("(dict)", &text, base_dir.as_deref()).py_err()?,
        ))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.pb.spec.name
    }

    /// The file it was read from (`(dict)` for `from_dict`).
    #[getter]
    fn file(&self) -> &str {
        &self.pb.file
    }

    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.pb.overrides.clone()
    }

    /// The robot model.
    #[getter]
    fn model(&self) -> PyModel {
        PyModel::new(Arc::new(self.pb.model.clone()))
    }

    /// The nominal posture's q, q order (m, rad): the file's posture projected onto the constraints (feet on
    /// the terrain, head at its target). Raises InfeasibleError when the projection cannot reach them.
    #[getter]
    fn nominal_q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        Ok(crate::convert::array1(py, &self.nominal()?.to_q(&self.pb.model)))
    }

    /// The file's `posture` section as written (not projected), q order.
    #[getter]
    fn file_q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        crate::convert::array1(py, &self.pb.spec.posture.to_q(&self.pb.model))
    }

    /// The problem as a dict (after overrides), the layout of the file.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.pb.json)
    }

    /// DRMEs, ranks and DRMSI of a posture (`posture-opt analyze --posture …`): `None`/"nominal" (the file's
    /// posture projected onto the constraints), "file" (as written), "optimal", a posture dict, a posture file
    /// path, or q (numpy, q order) with the nominal contacts.
    #[pyo3(signature = (posture = None))]
    fn analyze(&self, py: Python<'_>, posture: Option<&Bound<'_, PyAny>>) -> PyResult<Analysis> {
        let arg = self.posture_arg(posture, true)?;
        analyze(py, self, arg)
    }

    /// Optimises the posture (`posture-opt solve` without the walks and the report). `method`: "sqp",
    /// "nelder_mead" or None (the file's). Raises InfeasibleError when no posture meets the constraints,
    /// RuntimeError on a numerical failure. Releases the GIL; Ctrl-C raises KeyboardInterrupt.
    #[pyo3(signature = (method = None))]
    fn solve(&self, py: Python<'_>, method: Option<&str>) -> PyResult<crate::solution::Solution> {
        crate::solution::solve(py, &self.pb, method)
    }

    /// Simulates one walk (`posture-opt simulate --posture … --gain KX,KY,KZ --engine …`) of `posture`
    /// (None/"optimal", "nominal", "file", a posture dict or file) with the visual-lifting gain K_p = diag(gain)
    /// in N/m, on `engine`: "posture-opt" (our simulator) or "mujoco" (MuJoCo 3.17 on the exported robot with
    /// the same controller; a package built with the `mujoco` feature, else NotImplementedError). Releases the
    /// GIL; Ctrl-C raises KeyboardInterrupt.
    #[pyo3(signature = (posture = None, gain = (20.0, 290.0, 1050.0), engine = "posture-opt"))]
    fn simulate(
        &self,
        py: Python<'_>,
        posture: Option<&Bound<'_, PyAny>>,
        gain: (f64, f64, f64),
        engine: &str,
    ) -> PyResult<crate::simulation::Simulation> {
        let arg = match posture {
            None => PostureArg::Optimal,
            Some(p) => self.posture_arg(Some(p), false)?,
        };
        crate::simulation::simulate(py, self, arg, [gain.0, gain.1, gain.2], engine)
    }

    /// The walk's controller (issue 27) for `posture` (as `simulate`) and the visual-lifting gain K_p =
    /// diag(gain) N/m: `torques(t, q, v)` for a loop the caller runs (e.g. MuJoCo's Python bindings on
    /// `posture-opt export mjcf`), with the plan it follows. Plans the gait (releases the GIL).
    #[pyo3(signature = (posture = None, gain = (20.0, 290.0, 1050.0)))]
    fn controller(
        &self,
        py: Python<'_>,
        posture: Option<&Bound<'_, PyAny>>,
        gain: (f64, f64, f64),
    ) -> PyResult<crate::controller::Controller> {
        let arg = match posture {
            None => PostureArg::Optimal,
            Some(p) => self.posture_arg(Some(p), false)?,
        };
        crate::controller::controller(py, self, arg, [gain.0, gain.1, gain.2])
    }

    fn __repr__(&self) -> String {
        format!("Problem({:?}, file={:?})", self.pb.spec.name, self.pb.file)
    }
}
