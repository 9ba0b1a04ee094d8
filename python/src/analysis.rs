//! `Problem.analyze`: the DRMEs, ranks and DRMSI of one posture (`posture-opt analyze`), as numpy arrays.

use crate::convert::{array1, array2};
use crate::problem::{PostureArg, PyProblem};
use numpy::{PyArray1, PyArray2};
use posture_opt::dynamics::contact::Contact;
use posture_opt::manipulability::drm::LinkDrm;
use posture_opt::manipulability::ellipse::Ellipse;
use posture_opt::posture::posture_from_q;
use posture_opt::scenario::analyze::PostureAnalysis;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Result of `Problem.analyze`: one entry per index link (the prior-task link last), in chain order.
///
/// σ are in m/s² per N·m, or per unit normalised torque when `index.normalize_torques` (see `sigma_unit`);
/// w_j = Π s·σ, V_j = c·w_j; `drmsi` = Σ a_j V_j over the links in the index.
#[pyclass(module = "posture_opt", frozen)]
pub struct Analysis {
    /// DRMSI of the posture.
    #[pyo3(get)]
    drmsi: f64,
    /// Link (body) names, chain order, the task link last.
    #[pyo3(get)]
    links: Vec<String>,
    /// Tip frame of each link.
    #[pyo3(get)]
    tip_frames: Vec<String>,
    /// The prior-task link, frame and components ("x", "z", "pitch").
    #[pyo3(get)]
    task_link: String,
    #[pyo3(get)]
    task_frame: String,
    #[pyo3(get)]
    task_components: Vec<String>,
    #[pyo3(get)]
    task_rank: usize,
    #[pyo3(get)]
    sigma_unit: &'static str,
    /// Contact state, support first: [(side, kind), …].
    #[pyo3(get)]
    contacts: Vec<(String, String)>,
    /// Structural rank of each link (its rank at generic postures).
    #[pyo3(get)]
    structural_ranks: Vec<usize>,
    /// Whether each link is summed in the DRMSI (the task link only with `index.include_task_link`).
    #[pyo3(get)]
    in_index: Vec<bool>,
    q: Vec<f64>,
    weights: Vec<f64>,
    res: Vec<LinkDrm>,
}

fn cols<const N: usize>(res: &[LinkDrm], f: impl Fn(&LinkDrm) -> [f64; N]) -> Vec<f64> {
    res.iter().flat_map(f).collect()
}

#[pymethods]
impl Analysis {
    /// The posture analysed, q order (m, rad).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.q)
    }
    /// Singular values of Λ_j, (n_links, 2), descending.
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &cols(&self.res, |l| l.sigma), self.res.len(), 2)
    }
    /// Singular values of B_j (the DME, no prior task), (n_links, 2).
    #[getter]
    fn dme_sigma<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &cols(&self.res, |l| l.dme_sigma), self.res.len(), 2)
    }
    /// Tip positions [x, z], m, world, (n_links, 2).
    #[getter]
    fn tips<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &cols(&self.res, |l| l.tip), self.res.len(), 2)
    }
    /// Rank a_j used for w_j (structural or numeric per `index.rank`).
    #[getter]
    fn ranks(&self) -> Vec<usize> {
        self.res.iter().map(|l| l.rank).collect()
    }
    /// Numeric rank at this posture.
    #[getter]
    fn numeric_ranks(&self) -> Vec<usize> {
        self.res.iter().map(|l| l.numeric_rank).collect()
    }
    /// DRMM w_j = Π_{i ≤ a_j} s σ_{j,i}.
    #[getter]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &cols(&self.res, |l| [l.w]))
    }
    /// Volumes V_j = c w_j.
    #[getter]
    fn volumes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &cols(&self.res, |l| [l.volume]))
    }
    /// Index weights a_j.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.weights)
    }
    /// a_j V_j.
    #[getter]
    fn weighted_volumes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &cols(&self.res, |l| [l.weighted]))
    }
    /// DRME of each link: {"link", "centre" [x, z] m, "semi_axes" (σ1, σ2 unscaled), "angle" rad from +x to +z}.
    #[getter]
    fn ellipses<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.res
            .iter()
            .zip(&self.links)
            .map(|(l, name)| {
                let e = Ellipse::drme(l, 1.0);
                let d = PyDict::new(py);
                d.set_item("link", name)?;
                d.set_item("centre", array1(py, &e.centre))?;
                d.set_item("semi_axes", array1(py, &e.semi_axes))?;
                d.set_item("angle", e.angle)?;
                Ok(d)
            })
            .collect()
    }
    /// Volumes by link name.
    fn volume_by_link(&self) -> std::collections::BTreeMap<String, f64> {
        self.links
            .iter()
            .cloned()
            .zip(self.res.iter().map(|l| l.volume))
            .collect()
    }
    fn __repr__(&self) -> String {
        format!("Analysis(drmsi={:.6}, links={})", self.drmsi, self.links.len())
    }
}

/// Evaluates the DRMSI of a posture on the problem's cached workspace for its contact state.
pub fn analyze(py: Python<'_>, p: &PyProblem, arg: PostureArg) -> PyResult<Analysis> {
    let pb = &p.pb;
    let model = &pb.model;
    let (q, contacts): (Vec<f64>, Vec<Contact>) = match arg {
        PostureArg::Nominal => {
            let s = p.nominal()?;
            (s.to_q(model), s.contacts)
        }
        PostureArg::FileSection => (pb.spec.posture.to_q(model), pb.spec.posture.contacts.clone()),
        PostureArg::Spec(s) => (s.to_q(model), s.contacts),
        PostureArg::Q(q) => (q, pb.spec.posture.contacts.clone()),
        PostureArg::Optimal => {
            // The CLI's route: the optimum as a posture (joints and base written out), then its q.
            let o = crate::solution::optimize_bg(py, pb, None)?;
            let s = posture_from_q(model, &o.optimal.q, &pb.spec.posture.contacts);
            (s.to_q(model), s.contacts)
        }
    };
    p.with_workspace(&contacts, |ws| {
        let drmsi = ws
            .evaluate(model, &q)
            .map_err(|e| PyRuntimeError::new_err(format!("numerical failure: {e}")))?;
        let a = PostureAnalysis::of_workspace(model, &pb.spec.index, ws, q, drmsi);
        Ok(Analysis {
            drmsi: a.drmsi,
            links: a.links,
            tip_frames: a.tip_frames,
            task_link: a.task_link,
            task_frame: a.task_frame,
            task_components: a.task_components.into_iter().map(String::from).collect(),
            task_rank: a.task_rank,
            sigma_unit: a.sigma_unit,
            contacts: a
                .contacts
                .iter()
                .map(|c| (c.side.name().to_string(), c.kind.name().to_string()))
                .collect(),
            structural_ranks: a.structural_ranks,
            in_index: a.in_index,
            q: a.q,
            weights: a.weights,
            res: a.res,
        })
    })
}
