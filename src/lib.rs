//! posture-opt: humanoid walking-posture design by the dynamic reconfiguration manipulability shape index
//! (DRMSI) of Shen, Li, Tian, Izawa, Minami and Matsuno.
//!
//! Modules follow the data flow [`model`] → [`dynamics`] → (later) manipulability, optimize,
//! gait, simulate, report. Conventions: SI units; world frame x forward, z up, rotations about +y (a positive
//! angle turns +z towards +x); q = [base x, base z, base pitch, actuated joints] for a floating base.

pub mod dynamics;
pub mod error;
pub mod gait;
pub mod json_keys;
pub mod manipulability;
pub mod model;
pub mod optimize;
pub mod posture;
pub mod problem;
pub mod report;
pub mod scenario;
pub mod schema;
pub mod simulate;
pub mod study;
pub mod terrain;

pub use error::{Error, Result};
pub use model::Model;
