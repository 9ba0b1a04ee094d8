//! `posture-opt init`: a complete, commented starter problem for a robot (e.g. one `import urdf` wrote), which
//! loads and walks without a joint angle from the user: contacts only (the posture is derived,
//! [`crate::posture::derive`]), the gait and simulation scaled to the robot ([`crate::problem::derived`]).
//!
//! The problem is loaded before it is returned, so a starter that does not load is an error here, not later.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::problem::Problem;
use serde_json::{json, Value};
use std::path::Path;

/// The ground of a starter problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StarterTerrain {
    /// Level ground.
    Flat,
    /// The bundled ladder (3 steps up, 3 down) scaled by the robot's leg length over the bundled humanoid's.
    Ladder,
}

impl StarterTerrain {
    /// `flat` or `ladder`; anything else is an error naming `--terrain`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "flat" => Ok(StarterTerrain::Flat),
            "ladder" => Ok(StarterTerrain::Ladder),
            _ => Err(Error::invalid(
                "init",
                "--terrain",
                format!("expected `flat` or `ladder` (got {s:?})"),
            )),
        }
    }

    fn name(self) -> &'static str {
        match self {
            StarterTerrain::Flat => "flat",
            StarterTerrain::Ladder => "ladder",
        }
    }
}

/// A starter problem: its JSON text and what the loader derived for it (the `derived` lines).
pub struct Starter {
    /// The problem file, pretty-printed JSON.
    pub json: String,
    /// What was derived from the model when it was loaded (posture, gait, simulation), one line each.
    pub derived: Vec<String>,
}

/// The starter problem for the model at `model_path`; `model_ref` is how the problem names it (relative to the
/// problem's folder `dir`). Errors: the model does not load, or has no feet (nothing to stand on).
pub fn starter(model_path: &Path, model_ref: &str, dir: &Path, terrain: StarterTerrain) -> Result<Starter> {
    let model = Model::load(&model_path.display().to_string())?;
    let Some((sl, _, _)) = crate::problem::derived::scales(&model) else {
        return Err(Error::invalid(
            &model.source,
            "feet",
            "a starter problem needs a biped with feet and a floating base (see `posture-opt model show`)",
        ));
    };
    let name: String = format!("{}-{}", model.name, terrain.name())
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.+".contains(c) {
                c
            } else {
                '_'
            }
        })
        .take(64)
        .collect();
    let description = format!(
        "Starter problem for {} written by `posture-opt init`: both feet on the ground, the posture derived from \
         the model, gait and simulation scaled to the robot.",
        model.name
    );
    // Fields in reading order (serde_json's maps would sort them).
    let fields: [(&str, Value); 8] = [
        ("$comment", json!(comments(&model, terrain))),
        ("name", json!(name)),
        ("description", json!(description)),
        ("model", json!(model_ref)),
        ("terrain", terrain_json(terrain, sl)),
        (
            "posture",
            json!({
                "contacts": [{"side": "right", "kind": "surface"}, {"side": "left", "kind": "surface"}],
                "waist_ratio": crate::posture::DEFAULT_WAIST_RATIO,
            }),
        ),
        ("index", json!({})),
        ("optimize", json!({})),
    ];
    let text = ordered_object(&fields)?;
    let pb = Problem::from_json(&format!("{name}.json (starter)"), &text, Some(dir))?;
    Ok(Starter {
        json: text,
        derived: pb.derived,
    })
}

/// A pretty-printed JSON object with `fields` in the given order.
fn ordered_object(fields: &[(&str, Value)]) -> Result<String> {
    let mut out = String::from("{\n");
    for (k, (key, v)) in fields.iter().enumerate() {
        let body = serde_json::to_string_pretty(v).map_err(|e| Error::Numerical(e.to_string()))?;
        let sep = if k + 1 < fields.len() { "," } else { "" };
        out += &format!("  {}: {}{sep}\n", json!(key), body.replace('\n', "\n  "));
    }
    Ok(out + "}\n")
}

/// The ground: flat, or the bundled ladder's rise, tread and start scaled by s_L.
fn terrain_json(terrain: StarterTerrain, sl: f64) -> Value {
    let r = |v: f64| (v * sl * 1e4).round() / 1e4;
    match terrain {
        StarterTerrain::Flat => json!({"type": "flat"}),
        StarterTerrain::Ladder => json!({
            "type": "ladder", "rise": r(0.04), "tread": r(0.3), "start": r(0.35), "steps_up": 3, "steps_down": 3,
        }),
    }
}

/// The `$comment` lines: what each section means and what to edit.
fn comments(model: &Model, terrain: StarterTerrain) -> Vec<String> {
    let mut c = vec![
        format!(
            "Starter problem for {} ({} dof, {:.1} kg); edit freely.",
            model.name,
            model.nv,
            model.total_mass()
        ),
        "posture: contacts only, so the tool derives the joint angles: feet flat, hips at posture.waist_ratio of \
         the leg length (1 = straight legs), the CoM over the support, other joints at rest; add \
         posture.stance_length (m) to set the distance between the ankles, or posture.joints to give angles."
            .to_string(),
        "gait, simulation: absent, so their defaults are scaled to the robot's leg length and mass (see \
         `posture-opt model show`); a derived gait.step_length is shortened until the nominal posture walks."
            .to_string(),
        "optimize: DRMSI is maximised over the waist height and the leg and trunk joints, the head held at its \
         nominal height; the optimum is the best posture the gait planner accepts."
            .to_string(),
        "Run: posture-opt solve THIS_FILE (optimise, walk both postures, compare, write the report).".to_string(),
    ];
    if terrain == StarterTerrain::Ladder {
        c.push(
            "terrain: the bundled ladder scaled to the robot (rise, tread and start × the leg-length ratio).".into(),
        );
    }
    c
}
