//! The problem-level pipelines that the command line and the Python package share: `solve` (optimise, walk,
//! sweep, report), `analyze` (one posture's DRMEs and DRMSI), `sweep` (one fixed variable), the study outputs, and
//! the file outputs they write (the output-set writer of every folder, single-file outputs). Each takes a loaded
//! [`crate::problem::Problem`] and returns what it computed before anything is written; the command line only
//! chooses where it goes.

pub mod analyze;
pub mod files;
pub mod init;
pub mod lock;
pub mod manifest;
pub mod simulation;
pub mod solve;
pub mod staging;
pub mod study;
pub mod study_table;
pub mod sweep;
pub mod walks;
