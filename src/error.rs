//! Library errors. Every input error names the file, the field (a JSON path such as `bodies[3].mass`) and what is
//! allowed; the binary maps each kind to a distinct exit code (see [`Error::exit_code`]).

use std::fmt;

/// Errors of the library. Solver outcomes (converged, infeasible, …) are statuses, not errors.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{file}: {err}")]
    Io { file: String, err: std::io::Error },
    /// Malformed JSON, a wrong type, an unknown field or a missing one.
    #[error("{file}: {field}: {message}")]
    Parse {
        file: String,
        field: String,
        message: String,
    },
    /// Well-formed input whose value is not allowed (negative mass, unknown body name, a cycle, …).
    #[error("{file}: {field}: {message}")]
    Invalid {
        file: String,
        field: String,
        message: String,
    },
    /// A well-formed problem whose constraints cannot all hold (an unreachable head target, a ZMP margin wider
    /// than the support polygon, …): the constraint named, with its violation.
    #[error("{file}: the posture problem is infeasible: {constraint} (violated by {violation:.3e}); nothing written")]
    Infeasible {
        file: String,
        constraint: String,
        violation: f64,
    },
    /// A numerical failure the caller could not have prevented by validating input (singular matrix, …).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

impl Error {
    pub fn invalid(file: impl fmt::Display, field: impl fmt::Display, message: impl fmt::Display) -> Self {
        Error::Invalid {
            file: file.to_string(),
            field: field.to_string(),
            message: message.to_string(),
        }
    }

    /// Process exit code for this error: 1 for I/O failures, 2 for bad input (parse or validation), 3 for an
    /// infeasible problem, 4 for numerical failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Parse { .. } | Error::Invalid { .. } => 2,
            Error::Io { .. } => 1,
            Error::Infeasible { .. } => 3,
            Error::Numerical(_) => 4,
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// Parses JSON text into `T`, reporting the JSON path of the first offending field.
pub fn from_json_str<T: serde::de::DeserializeOwned>(file: &str, text: &str) -> Result<T> {
    let de = &mut serde_json::Deserializer::from_str(text);
    match serde_path_to_error::deserialize::<_, T>(de) {
        Ok(v) => Ok(v),
        Err(e) => {
            let path = e.path().to_string();
            let field = if path.is_empty() || path == "." {
                "(top level)".to_string()
            } else {
                path
            };
            let inner = e.into_inner();
            let mut message = inner.to_string();
            // JSON has no NaN or infinity; say so instead of serde_json's bare "expected value".
            if let Some(line) = text.lines().nth(inner.line().saturating_sub(1)) {
                let near: String = line.chars().skip(inner.column().saturating_sub(3)).take(10).collect();
                if ["NaN", "nan", "Infinity", "inf"].iter().any(|w| near.contains(w)) {
                    message = format!("NaN and infinity are not allowed, a finite number is required ({message})");
                }
            }
            Err(Error::Parse {
                file: file.to_string(),
                field,
                message,
            })
        }
    }
}

/// Reads a whole file, mapping failures to [`Error::Io`].
pub fn read_file(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|err| Error::Io {
        file: path.display().to_string(),
        err,
    })
}
