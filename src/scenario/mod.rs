//! The problem-level pipelines that the command line and the Python package share: `solve` (optimise, walk,
//! sweep, report) and the file outputs they write. Each takes a loaded [`crate::problem::Problem`].

pub mod analyze;
pub mod files;
pub mod solve;
pub mod staging;
pub mod study;
pub mod sweep;
pub mod walks;
