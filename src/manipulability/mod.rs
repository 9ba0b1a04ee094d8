//! Dynamic manipulability (DME, Eq. 8), dynamic reconfiguration manipulability (DRME, Eqs. 9–20), the measure
//! DRMM (Eq. 21), volumes (Eqs. 22–23) and the shape index DRMSI (Eqs. 24–25).

pub mod chain;
pub mod drm;
pub mod ellipse;
pub mod gradient;
pub mod settings;

pub use chain::{Chain, IndexLink};
pub use drm::{DrmWorkspace, LinkDrm};
pub use settings::{IndexSettings, PriorTask, RankMode, TaskComponent, VolumeConstant};
