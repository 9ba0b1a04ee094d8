//! Problem files: the robot (model), a posture and the index settings. Later sections (terrain, gait, solver)
//! extend this struct; unknown fields are rejected with the list of allowed ones.

pub mod bounds;
pub mod derived;
pub mod float_bounds;
mod inputs_optimize;
mod inputs_report;
mod inputs_study;
mod inputs_walk;
mod overrides;
pub mod walkable;

use crate::error::{from_json_str, read_file, Error, Result};
use crate::manipulability::IndexSettings;
use crate::model::Model;
pub use crate::posture::{BasePose, PostureSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

fn default_model() -> String {
    crate::model::DEFAULT_MODEL_NAME.to_string()
}

/// A problem file.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    /// A JSON Schema reference for editors (e.g. `"schemas/problem.schema.json"`); ignored.
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// Notes for the reader (e.g. what `posture-opt init` derived and what to edit); ignored.
    #[serde(rename = "$comment", default, skip_serializing_if = "Vec::is_empty")]
    pub comment: Vec<String>,
    /// Identifier used for output folders (`out/<name>/`): 1–64 letters, digits, `-`, `_`, `.`, `+`, not starting
    /// with `.`.
    pub name: String,
    /// Free text shown in reports.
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
    /// Ground: flat or a ladder of steps.
    #[serde(default)]
    pub terrain: crate::terrain::TerrainSpec,
    /// The posture optimisation problem (`solve`, `sweep`).
    #[serde(default)]
    pub optimize: crate::optimize::OptimizeSpec,
    /// Gait generation for walking (`simulate`).
    #[serde(default)]
    pub gait: crate::gait::GaitSpec,
    /// Walking simulation: contact, control, integration (`simulate`).
    #[serde(default)]
    pub simulation: crate::simulate::SimulationSpec,
    /// A grid of walking runs (`study`).
    #[serde(default)]
    pub study: crate::study::StudySpec,
}

/// A loaded problem: the spec, its file name (for errors), its model and the `--set` overrides applied.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The validated spec, model-size defaults applied ([`derived`]).
    pub spec: ProblemSpec,
    /// The problem file's name as given (errors and outputs name it).
    pub file: String,
    /// The robot the spec's `model` names, loaded and validated.
    pub model: Model,
    /// `PATH=VALUE` overrides applied on top of the file, in order (echoed in outputs).
    pub overrides: Vec<String>,
    /// The problem JSON after overrides (echoed in reports).
    pub json: serde_json::Value,
    /// Gait and simulation defaults scaled to the model's size (`path = value`; empty for the bundled
    /// humanoid), see [`derived`].
    pub derived: Vec<String>,
}

impl Problem {
    /// Reads, parses and validates a problem file and its model.
    pub fn load(path: &Path) -> Result<Problem> {
        Problem::load_with(path, &[])
    }

    /// [`Problem::load`] with `--set PATH=VALUE` overrides: PATH is a dotted JSON path (`terrain.rise`,
    /// `posture.joints.r_knee`, `optimize.seeds.0.waist_height`), VALUE any JSON value (a bare word is a
    /// string). Missing objects on the path are created; the result is validated like the file itself.
    pub fn load_with(path: &Path, overrides: &[String]) -> Result<Problem> {
        let file = path.display().to_string();
        let text = read_file(path)?;
        if overrides.is_empty() {
            return Problem::from_json(&file, &text, path.parent());
        }
        let mut v: serde_json::Value = from_json_str(&file, &text)?;
        for o in overrides {
            apply_override(&mut v, o).map_err(|m| Error::invalid(&file, format!("--set {o}"), m))?;
        }
        overrides::from_overridden(&file, &text, v, overrides, path.parent())
    }

    /// Parses problem JSON; `dir` resolves a relative model path.
    pub fn from_json(file: &str, text: &str, dir: Option<&Path>) -> Result<Problem> {
        let json: serde_json::Value = from_json_str(file, text)?;
        let mut spec: ProblemSpec = from_json_str(file, text)?;
        bounds::check_name(file, &spec.name)?;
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
        crate::dynamics::check_standing(&model)?;
        if model.feet.is_some() && model.gravity <= 0.0 {
            return Err(Error::invalid(
                &model.source,
                "gravity",
                format!(
                    "must be > 0 m/s² for a biped (standing, the ZMP and walking need it; got {})",
                    model.gravity
                ),
            ));
        }
        let mut derived = derived::apply(&model, &json, &mut spec);
        float_bounds::check(&spec, file)?;
        spec.posture.validate(&model, file, "posture")?;
        derived.extend(derived::posture(&model, &mut spec, file)?);
        spec.index.validate(file)?;
        spec.optimize.validate(&model, file)?;
        spec.terrain.validate(file)?;
        spec.study.validate(file)?;
        spec.gait.validate(file)?;
        spec.simulation.validate(file)?;
        bounds::check(&spec, &model, file)?;
        let given = derived::given(&json, &["gait", "step_length"]) || derived.is_empty();
        let mut pb = Problem {
            spec,
            file: file.to_string(),
            model,
            overrides: Vec::new(),
            json,
            derived,
        };
        if let Some(line) = walkable::adapt_step_length(&mut pb, given) {
            pb.derived.push(line);
        }
        Ok(pb)
    }
}

/// Applies one `PATH=VALUE` override to a JSON document.
pub fn apply_override(doc: &mut serde_json::Value, o: &str) -> std::result::Result<(), String> {
    let (path, value) = o.split_once('=').ok_or("expected PATH=VALUE, e.g. terrain.rise=0.02")?;
    if path.is_empty() {
        return Err("empty PATH".into());
    }
    let value: serde_json::Value =
        serde_json::from_str(value).unwrap_or_else(|_| serde_json::Value::String(value.to_string()));
    let keys: Vec<&str> = path.split('.').collect();
    let mut cur = doc;
    for (i, k) in keys.iter().enumerate() {
        let last = i + 1 == keys.len();
        cur = match cur {
            serde_json::Value::Object(m) => {
                if last {
                    m.insert(k.to_string(), value);
                    return Ok(());
                }
                m.entry(k.to_string())
                    .or_insert_with(|| serde_json::Value::Object(Default::default()))
            }
            serde_json::Value::Array(a) => {
                let idx: usize = k.parse().map_err(|_| format!("{k:?} is not an index into an array"))?;
                let len = a.len();
                let slot = a
                    .get_mut(idx)
                    .ok_or_else(|| format!("index {idx} out of range (length {len})"))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(format!("{:?} is not an object or an array", keys[..i].join("."))),
        };
    }
    Ok(())
}
