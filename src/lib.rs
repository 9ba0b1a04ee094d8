//! posture-opt: humanoid walking-posture design by the dynamic reconfiguration manipulability shape index
//! (DRMSI) of Shen, Li, Tian, Izawa, Minami and Matsuno.
//!
//! Layers, bottom to top, each importing only from the layers below it: [`error`] (with [`json_keys`]) →
//! [`model`] → [`terrain`] → [`dynamics`] → [`posture`] → [`manipulability`] → [`optimize`] → [`gait`] →
//! [`simulate`] → [`study`] → [`report`] → [`problem`] (with [`schema`]) → [`scenario`]; the command line sits on
//! top, in the binary. Specs go down, the loaded problem stays up: every layer's entry point takes the model, its
//! own validated spec, the terrain and the posture it needs, and [`problem::Problem`] hands them out. The layer
//! picture and the index's math contract are in `docs/architecture.md`. Conventions: SI units; world frame x
//! forward, z up, rotations about +y (a positive angle turns +z towards +x); q = [base x, base z, base pitch,
//! actuated joints] for a floating base.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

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
