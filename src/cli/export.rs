//! `posture-opt export urdf`.

use posture_opt::model::{urdf::to_urdf, Model};

/// Writes the model as URDF (joint order = q order) to `output`, or to stdout (absent or `-`).
pub fn urdf(model: &str, output: Option<&std::path::Path>) -> anyhow::Result<()> {
    let m = Model::load(model)?;
    posture_opt::dynamics::check_standing(&m)?;
    let text = to_urdf(&m);
    super::write_output(output, &text).map(|_| ())
}

/// Writes the model as MJCF to `output`, or to stdout (absent or `-`).
pub fn mjcf(model: &str, output: Option<&std::path::Path>) -> anyhow::Result<()> {
    let m = Model::load(model)?;
    posture_opt::dynamics::check_standing(&m)?;
    let text = posture_opt::model::mjcf::to_mjcf(&m, &posture_opt::dynamics::neutral(&m));
    super::write_output(output, &text).map(|_| ())
}
