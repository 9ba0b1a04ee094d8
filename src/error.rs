//! Library errors. Every input error names the file, the field (a JSON path such as `bodies[3].mass`) and what is
//! allowed; the binary maps each kind to a distinct exit code (see [`Error::exit_code`]).
//!
//! Exit codes of the `posture-opt` binary: 0 success; 1 an I/O failure, or an error that is not one of the
//! library's (raised by the command line itself); 2 invalid input (a parse or validation error; clap's argument
//! errors also exit 2); 3 an infeasible problem; 4 a numerical failure, or a panic (an internal error, reported
//! as a bug); 5 a feature this build lacks (`simulate --engine mujoco` without the cargo feature `mujoco`).

use std::fmt;

/// Errors of the library. Solver outcomes (converged, infeasible, …) are statuses, not errors.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{file}: {err}")]
    Io {
        /// The path read or written.
        file: String,
        /// The operating system's error.
        err: std::io::Error,
    },
    /// Malformed JSON, a wrong type, an unknown field or a missing one.
    #[error("{file}: {field}: {message}")]
    Parse {
        /// The input's name (a path, `command line`, …).
        file: String,
        /// JSON path of the offending field, or `(top level)`.
        field: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// Well-formed input whose value is not allowed (negative mass, unknown body name, a cycle, …).
    #[error("{file}: {field}: {message}")]
    Invalid {
        /// The input's name (a path, `command line`, …).
        file: String,
        /// JSON path of the offending field (or the command-line flag).
        field: String,
        /// The value found and what is allowed.
        message: String,
    },
    /// A well-formed problem whose constraints cannot all hold (an unreachable head target, a ZMP margin wider
    /// than the support polygon, …): the constraint named, with its violation.
    #[error("{file}: the posture problem is infeasible: {constraint} (violated by {violation:.3e}); nothing written")]
    Infeasible {
        /// The problem file.
        file: String,
        /// The constraint that cannot hold.
        constraint: String,
        /// Its violation at the best point found, in the constraint's unit.
        violation: f64,
    },
    /// A numerical failure the caller could not have prevented by validating input (singular matrix, …).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A feature this build does not have (e.g. `--engine mujoco` without the cargo feature `mujoco`): exit 5.
    #[error("not available in this build: {0}")]
    Unavailable(String),
}

impl Error {
    /// An [`Error::Io`] on `path` (exit code 1; the message names the file).
    pub fn io(path: &std::path::Path, err: std::io::Error) -> Self {
        Error::Io {
            file: path.display().to_string(),
            err,
        }
    }

    /// An [`Error::Invalid`] on `field` of `file`.
    pub fn invalid(file: impl fmt::Display, field: impl fmt::Display, message: impl fmt::Display) -> Self {
        Error::Invalid {
            file: file.to_string(),
            field: field.to_string(),
            message: message.to_string(),
        }
    }

    /// `Ok` when `ok`, else an invalid-input error naming `<section>.<field>` of `file`, the value `v` and what
    /// is `allowed` ("must be {allowed} (got {v:?})").
    pub fn check(file: &str, section: &str, field: &str, ok: bool, v: impl fmt::Debug, allowed: &str) -> Result<()> {
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(
                file,
                format!("{section}.{field}"),
                format!("must be {allowed} (got {v:?})"),
            ))
        }
    }

    /// Process exit code for this error: 1 for I/O failures, 2 for bad input (parse or validation), 3 for an
    /// infeasible problem, 4 for numerical failures (the binary's other codes are in the module docs).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Parse { .. } | Error::Invalid { .. } => 2,
            Error::Io { .. } => 1,
            Error::Infeasible { .. } => 3,
            Error::Numerical(_) => 4,
            Error::Unavailable(_) => 5,
        }
    }
}

/// A number as a message shows it: at most a dozen characters (1e308 is not printed as 309 digits).
pub fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() >= 1e6 || v.abs() < 1e-4) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Parses JSON text into `T`, reporting the JSON path of the first offending field.
/// A duplicate key anywhere in the document is an error naming the key, its path, line and column; a UTF-8
/// byte-order mark is skipped.
pub fn from_json_str<T: serde::de::DeserializeOwned>(file: &str, text: &str) -> Result<T> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    json_path_error::<crate::json_keys::NoDuplicateKeys>(file, text)?;
    json_path_error::<T>(file, text)
}

fn json_path_error<T: serde::de::DeserializeOwned>(file: &str, text: &str) -> Result<T> {
    let de = &mut serde_json::Deserializer::from_str(text);
    match serde_path_to_error::deserialize::<_, T>(&mut *de) {
        Ok(v) => match de.end() {
            Ok(()) => Ok(v),
            Err(e) => Err(Error::Parse {
                file: file.to_string(),
                field: "(top level)".into(),
                message: e.to_string(),
            }),
        },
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

/// Largest input file read (a problem, model, posture or URDF file), bytes: 16 MiB.
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// Reads a whole text file of at most [`MAX_INPUT_BYTES`], mapping failures to [`Error::Io`]. Only a regular file
/// is read (a FIFO, a device such as `/dev/zero` or a folder is refused before it is opened, exit 2), and a larger
/// one is refused naming the limit (exit 2); bytes that are not UTF-8 (binary garbage, another encoding) are an
/// input error ([`Error::Parse`], exit 2) saying which `kind` of text was expected.
pub fn read_text(path: &std::path::Path, kind: &str) -> Result<String> {
    read_text_max(path, kind, MAX_INPUT_BYTES)
}

/// [`read_text`] with another size limit, `max` bytes (a study shard's records may exceed 16 MiB).
pub fn read_text_max(path: &std::path::Path, kind: &str, max: u64) -> Result<String> {
    use std::io::Read;
    let file = path.display().to_string();
    let io = |err| Error::Io {
        file: file.clone(),
        err,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(Error::invalid(
            &file,
            "(file)",
            "is not a regular file (a folder, FIFO or device); input files must be regular files",
        ));
    }
    let too_big = |n: u64| {
        Error::invalid(
            &file,
            "(file)",
            format!(
                "is {n} bytes or more; {kind} is limited to {max} bytes ({} MiB)",
                max >> 20
            ),
        )
    };
    if meta.len() > max {
        return Err(too_big(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(max + 1).read_to_end(&mut bytes))
        .map_err(io)?;
    if bytes.len() as u64 > max {
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| Error::Parse {
        file: file.clone(),
        field: "(top level)".into(),
        message: format!(
            "not UTF-8 text (invalid byte at offset {}); {kind} in UTF-8 is expected",
            e.utf8_error().valid_up_to()
        ),
    })
}

/// [`read_text`] of a JSON file.
pub fn read_file(path: &std::path::Path) -> Result<String> {
    read_text(path, "a JSON file")
}
