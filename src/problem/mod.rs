//! Problem files: the robot (model), a posture and the index settings. Later sections (terrain, gait, solver)
//! extend this struct; unknown fields are rejected with the list of allowed ones.

pub mod posture;

use crate::error::{from_json_str, read_file, Error, Result};
use crate::manipulability::IndexSettings;
use crate::model::Model;
pub use posture::{BasePose, PostureSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

fn default_model() -> String {
    crate::model::DEFAULT_MODEL_NAME.to_string()
}

/// A problem file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    /// Identifier used for output folders (`out/<name>/`).
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// `default` (the bundled humanoid) or a model file path, relative to the problem file's folder.
    #[serde(default = "default_model")]
    pub model: String,
    /// The nominal posture (joint angles, base pose, contact state).
    #[serde(default)]
    pub posture: PostureSpec,
    /// DRM / DRMSI settings; defaults are the paper's choices.
    #[serde(default)]
    pub index: IndexSettings,
}

/// A loaded problem: the spec, its file name (for errors) and its model.
#[derive(Clone, Debug)]
pub struct Problem {
    pub spec: ProblemSpec,
    pub file: String,
    pub model: Model,
}

impl Problem {
    /// Reads, parses and validates a problem file and its model.
    pub fn load(path: &Path) -> Result<Problem> {
        let text = read_file(path)?;
        Problem::from_json(&path.display().to_string(), &text, path.parent())
    }

    /// Parses problem JSON; `dir` resolves a relative model path.
    pub fn from_json(file: &str, text: &str, dir: Option<&Path>) -> Result<Problem> {
        let spec: ProblemSpec = from_json_str(file, text)?;
        if spec.name.is_empty() || spec.name.contains(['/', '\\']) {
            return Err(Error::invalid(
                file,
                "name",
                "must be a non-empty name without path separators",
            ));
        }
        let model = if spec.model == crate::model::DEFAULT_MODEL_NAME {
            Model::load(&spec.model)?
        } else {
            let p: PathBuf = match dir {
                Some(d) if Path::new(&spec.model).is_relative() => d.join(&spec.model),
                _ => PathBuf::from(&spec.model),
            };
            if !p.exists() {
                return Err(Error::invalid(
                    file,
                    "model",
                    format!("model file {} does not exist; give `default` or a path", p.display()),
                ));
            }
            Model::load(&p.display().to_string())?
        };
        spec.posture.validate(&model, file, "posture")?;
        crate::manipulability::drm::validate(&spec.index, file)?;
        Ok(Problem {
            spec,
            file: file.to_string(),
            model,
        })
    }
}
