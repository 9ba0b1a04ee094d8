//! `posture-opt export urdf`.

use posture_opt::model::{urdf::to_urdf, Model};

/// Writes the model as URDF (joint order = q order) to `output`, or to stdout.
pub fn urdf(model: &str, output: Option<&std::path::Path>) -> anyhow::Result<()> {
    let m = Model::load(model)?;
    posture_opt::dynamics::check_standing(&m)?;
    let text = to_urdf(&m);
    match output {
        Some(p) => super::write_atomic(p, text.as_bytes()),
        None => super::emit(&text),
    }
}

/// Writes the model as MJCF to `output`, or to stdout.
pub fn mjcf(model: &str, output: Option<&std::path::Path>) -> anyhow::Result<()> {
    let m = Model::load(model)?;
    posture_opt::dynamics::check_standing(&m)?;
    let text = posture_opt::model::mjcf::to_mjcf(&m, &posture_opt::dynamics::neutral(&m));
    match output {
        Some(p) => super::write_atomic(p, text.as_bytes()),
        None => super::emit(&text),
    }
}
