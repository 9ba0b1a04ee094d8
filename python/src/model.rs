//! `posture_opt.Model`: the planar multibody model and its rigid-body dynamics, numpy in and out.

use crate::convert::{array1, matrix, vector};
use crate::errors::{invalid, IntoPy};
use numpy::{PyArray1, PyArray2};
use posture_opt::dynamics::{aba, com, crba, jacobian, kinematics, rnea, Data};
use posture_opt::Model;
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// A planar robot model (bodies in the x–z plane, rotations about +y; a positive angle turns +z towards +x).
///
/// q is in URDF joint order (`joint_names`); a floating base has q[0:3] = base x (m), base z (m), base pitch
/// (rad), the actuated joints follow (rad). Velocities are in the same order (m/s, rad/s); nq = nv.
#[pyclass(name = "Model", module = "posture_opt", frozen)]
pub struct PyModel {
    pub model: Arc<Model>,
    data: Mutex<Data>,
}

impl PyModel {
    pub fn new(model: Arc<Model>) -> Self {
        let data = Mutex::new(Data::new(&model));
        PyModel { model, data }
    }

    fn data(&self) -> std::sync::MutexGuard<'_, Data> {
        self.data.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// (body, local point) of a named frame: a point name (URDF fixed frame) or a body name (its joint origin).
    fn frame(&self, name: &str) -> PyResult<(usize, [f64; 2])> {
        let m = &self.model;
        if let Some(p) = m.point_index(name) {
            return Ok((m.points[p].body, m.points[p].local));
        }
        if let Some(b) = m.body_index(name) {
            return Ok((b, [0.0, 0.0]));
        }
        let points: Vec<&str> = m.points.iter().map(|p| p.name.as_str()).collect();
        Err(invalid(
            "name",
            format!(
                "unknown frame {name:?}; expected a point ({}) or a body ({})",
                points.join(", "),
                m.body_list()
            ),
        ))
    }

    fn q(&self, q: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        vector(q, self.model.nv, what)
    }
}

#[pymethods]
impl PyModel {
    /// Loads `"default"` (the bundled 18-dof humanoid) or a model JSON file. Raises ValueError for an invalid
    /// file (naming the field), FileNotFoundError for a missing one.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        let m = Model::load(&path.display().to_string()).py_err()?;
        posture_opt::dynamics::check_standing(&m).py_err()?;
        Ok(PyModel::new(Arc::new(m)))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// Number of generalised coordinates (= velocities; every joint has one dof).
    #[getter]
    fn nq(&self) -> usize {
        self.model.nv
    }

    #[getter]
    fn nv(&self) -> usize {
        self.model.nv
    }

    /// Joint names in q order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_name.clone()
    }

    /// Body names (body i is moved by joint i).
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model.body_name.clone()
    }

    /// Named points (URDF fixed frames): heels, balls, toe tips, link tips, the head tip.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.points.iter().map(|p| p.name.clone()).collect()
    }

    /// False for the three base coordinates of a floating base.
    #[getter]
    fn actuated(&self) -> Vec<bool> {
        self.model.actuated.clone()
    }

    #[getter]
    fn floating_base(&self) -> bool {
        self.model.floating_base
    }

    /// Total mass, kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Gravity magnitude, m/s² (along −z).
    #[getter]
    fn gravity(&self) -> f64 {
        self.model.gravity
    }

    /// Lower / upper position limits in q order (m or rad; ±inf for free base coordinates).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.model.lower)
    }

    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.model.upper)
    }

    /// Torque limits in q order, N·m (inf for the base).
    #[getter]
    fn effort<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.model.effort)
    }

    /// Every joint at zero, a floating base raised so that the lowest foot point touches z = 0.
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &posture_opt::dynamics::neutral(&self.model))
    }

    /// Joint-space inertia matrix M(q) (CRBA), nv × nv, kg·m² / kg / kg·m.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(q, "q")?;
        let mut d = self.data();
        matrix(py, crba::crba(&self.model, &mut d, &q))
    }

    /// Bias forces h(q, v) + g(q) (RNEA with zero acceleration), N or N·m; joint damping not included.
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v) = (self.q(q, "q")?, self.q(v, "v")?);
        let mut d = self.data();
        Ok(array1(py, rnea::bias(&self.model, &mut d, &q, &v).as_slice()))
    }

    /// Forward dynamics q̈ = M⁻¹ (τ − h − g) (ABA), m/s² or rad/s²; no damping, no contact.
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, v, tau) = (self.q(q, "q")?, self.q(v, "v")?, self.q(tau, "tau")?);
        let mut d = self.data();
        Ok(array1(py, aba::aba(&self.model, &mut d, &q, &v, &tau, &[]).as_slice()))
    }

    /// Centre of mass [x, z], m, world frame.
    fn com<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(q, "q")?;
        let mut d = self.data();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        Ok(array1(py, &com::center_of_mass(&self.model, &d)))
    }

    /// World position [x, z] (m) of a named point or of a body frame's origin.
    fn frame_position<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (b, local) = self.frame(name)?;
        let q = self.q(q, "q")?;
        let mut d = self.data();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        Ok(array1(py, &d.body_point(b, local)))
    }

    /// World Jacobian of a named point or body origin, 3 × nv: rows ẋ (m/s), ż (m/s), pitch rate (rad/s) per
    /// unit q̇ — Pinocchio's LOCAL_WORLD_ALIGNED rows 0, 2 and 4.
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (b, local) = self.frame(name)?;
        let q = self.q(q, "q")?;
        let mut d = self.data();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        let mut j = nalgebra::DMatrix::zeros(3, self.model.nv);
        jacobian::point_jacobian(&self.model, &d, b, local, true, 0, &mut j);
        matrix(py, &j)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({:?}, nq={}, mass={:.3} kg, {} base)",
            self.model.name,
            self.model.nv,
            self.model.total_mass(),
            if self.model.floating_base { "floating" } else { "fixed" }
        )
    }
}
