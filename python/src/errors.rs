//! Library errors as Python exceptions.

use pyo3::exceptions::{PyFileNotFoundError, PyNotImplementedError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;

pyo3::create_exception!(
    posture_opt,
    InfeasibleError,
    pyo3::exceptions::PyException,
    "The posture problem has no point satisfying its constraints; the message names the most violated one."
);

/// `Parse`/`Invalid` → `ValueError` (the CLI's message), `Io` → `FileNotFoundError`/`OSError`,
/// `Infeasible` →
/// `InfeasibleError`, `Numerical` → `RuntimeError`, `Unavailable` (a feature the build lacks) →
/// `NotImplementedError`.
pub fn to_py(e: posture_opt::Error) -> PyErr {
    let msg = e.to_string();
    match e {
        posture_opt::Error::Parse { .. } | posture_opt::Error::Invalid { .. } => PyValueError::new_err(msg),
        posture_opt::Error::Io { err, .. } if err.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        posture_opt::Error::Io { .. } => PyOSError::new_err(msg),
        posture_opt::Error::Infeasible { .. } => InfeasibleError::new_err(msg),
        posture_opt::Error::Numerical(_) => PyRuntimeError::new_err(msg),
        posture_opt::Error::Unavailable(_) => PyNotImplementedError::new_err(msg),
    }
}

/// A `ValueError` naming the argument and what is allowed.
pub fn invalid(field: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{field}: {message}"))
}

pub trait IntoPy<T> {
    fn py_err(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPy<T> for posture_opt::Result<T> {
    fn py_err(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}
