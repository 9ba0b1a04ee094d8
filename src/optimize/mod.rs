//! Posture optimisation: maximise DRMSI over waist height and joint configuration subject to the head task, the
//! ZMP in the support polygon, foot placement on the terrain and joint limits.

pub mod spec;

pub use spec::OptimizeSpec;
