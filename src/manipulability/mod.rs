//! Dynamic manipulability (DME, Eq. 8), dynamic reconfiguration manipulability (DRME, Eqs. 9–20), the measure
//! DRMM (Eq. 21), volumes (Eqs. 22–23) and the shape index DRMSI (Eqs. 24–25).
//!
//! Entry points: a [`DrmWorkspace`] per (model, [`IndexSettings`], contact state) evaluates the index at a
//! configuration without allocating; a [`DrmCache`] builds each contact state's workspace once and hands it out
//! to every user (optimiser starts, walks, figures). Imports the model, dynamics and posture layers only.

pub mod cache;
pub mod chain;
pub mod drm;
pub mod ellipse;
pub mod failure;
mod grad_scratch;
pub mod gradient;
mod kernels;
pub mod settings;

pub use cache::DrmCache;
pub use chain::{Chain, IndexLink};
pub use drm::{DrmWorkspace, LinkDrm};
pub use failure::DrmFailure;
pub use kernels::generic_posture;
pub use settings::{IndexSettings, PriorTask, RankMode, TaskComponent, VolumeConstant};
