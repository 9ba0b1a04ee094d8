//! Studies: a grid of walking runs (gain sets × ladder rises × postures × any numeric field by JSON path) run
//! in parallel (rayon), deterministic regardless of the thread count: every run is independent and results are
//! ordered by run index.

pub mod shard;

mod csv_file;
mod paper;
pub use csv_file::{csv, parse_csv, Row};
pub use paper::{paper_table, paper_table_from, study_claims, StudyCsvs, SERVO_SWEEP};

use crate::error::{Error, Result};
use crate::gait::GaitSpec;
use crate::manipulability::IndexSettings;
use crate::model::Model;
use crate::posture::PostureSpec;
use crate::simulate::metrics::{self, Measured};
use crate::simulate::walk::{self, WalkResult};
use crate::simulate::{SimulationSpec, WalkInputs};
use crate::terrain::TerrainSpec;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `study` section.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct StudySpec {
    /// Visual-lifting gain sets K_p = diag[k_x, k_y, k_z], N/m. Default: `simulation.gains`.
    pub gains: Vec<[f64; 3]>,
    /// Ladder rises δh, m (each sets `terrain.rise`). Default: the file's terrain only.
    pub rises: Vec<f64>,
    /// Postures to walk: `nominal` (the file's, placed on the constraints) and/or `optimal`. Default `["nominal"]`.
    pub postures: Vec<String>,
    /// Any other numeric field by dotted JSON path, with its values (e.g. `"gait.step_length": [0.25, 0.3]`).
    pub fields: BTreeMap<String, Vec<f64>>,
}

impl StudySpec {
    /// Checks every field once (at load); errors name the field as `study.<field>`.
    pub fn validate(&self, file: &str) -> Result<()> {
        for (k, p) in self.postures.iter().enumerate() {
            if p != "nominal" && p != "optimal" {
                return Err(Error::invalid(
                    file,
                    format!("study.postures[{k}]"),
                    format!("{p:?}: expected \"nominal\" or \"optimal\""),
                ));
            }
        }
        for (k, g) in self.gains.iter().enumerate() {
            if g.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(Error::invalid(
                    file,
                    format!("study.gains[{k}]"),
                    "three finite gains ≥ 0 N/m",
                ));
            }
        }
        for (k, r) in self.rises.iter().enumerate() {
            if !(r.is_finite() && (0.0..=0.5).contains(r)) {
                return Err(Error::invalid(
                    file,
                    format!("study.rises[{k}]"),
                    "must be in [0, 0.5] m",
                ));
            }
        }
        for (path, vs) in &self.fields {
            if vs.is_empty() || vs.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    file,
                    format!("study.fields.{path}"),
                    "need at least one finite value",
                ));
            }
        }
        Ok(())
    }
}

/// One run of the grid.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    /// Row number in the CSV (grid order of [`expand`]).
    pub index: usize,
    /// `nominal` or `optimal`.
    pub posture: String,
    /// Visual-lifting gain K_p = diag[k_x, k_y, k_z], N/m.
    pub gain: [f64; 3],
    /// Ladder rise δh of this run, m (None: the file's terrain).
    pub rise: Option<f64>,
    /// The other studied fields: (dotted JSON path, value).
    pub fields: Vec<(String, f64)>,
}

impl Run {
    /// The `--set` overrides of this run.
    pub fn overrides(&self) -> Vec<String> {
        let mut o: Vec<String> = self.rise.iter().map(|r| format!("terrain.rise={r}")).collect();
        o.extend(self.fields.iter().map(|(p, v)| format!("{p}={v}")));
        o
    }
}

/// Headline numbers of a run.
#[derive(Clone, Debug, Serialize)]
pub struct Metrics {
    /// Steps completed.
    pub steps_completed: usize,
    /// Steps planned.
    pub steps_planned: usize,
    /// Whether the robot fell.
    pub fell: bool,
    /// The walk's metrics and their dt-vs-dt/2 noise.
    pub walk: Measured,
    /// DRMSI of the walked posture itself (static, its contact state): the projected nominal or the optimum.
    pub posture_drmsi: f64,
}

/// A run and its outcome (a failure is a row, not an error of the whole study).
pub struct RunResult {
    /// The grid point.
    pub run: Run,
    /// Its metrics and walk, or why it could not run.
    pub outcome: std::result::Result<(Metrics, WalkResult), String>,
}

/// Expands the grid in a fixed order: rise, then fields (sorted by path, values in order), then posture, then
/// gain — the index is the row number of the CSV.
pub fn expand(spec: &StudySpec, default_gains: &[[f64; 3]]) -> Vec<Run> {
    let gains: Vec<[f64; 3]> = if spec.gains.is_empty() {
        default_gains.to_vec()
    } else {
        spec.gains.clone()
    };
    let rises: Vec<Option<f64>> = if spec.rises.is_empty() {
        vec![None]
    } else {
        spec.rises.iter().map(|r| Some(*r)).collect()
    };
    let postures: Vec<String> = if spec.postures.is_empty() {
        vec!["nominal".into()]
    } else {
        spec.postures.clone()
    };
    let mut combos: Vec<Vec<(String, f64)>> = vec![Vec::new()];
    for (path, vs) in &spec.fields {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                vs.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((path.clone(), *v));
                    c
                })
            })
            .collect();
    }
    let mut runs = Vec::new();
    for rise in &rises {
        for f in &combos {
            for p in &postures {
                for g in &gains {
                    runs.push(Run {
                        index: runs.len(),
                        posture: p.clone(),
                        gain: *g,
                        rise: *rise,
                        fields: f.clone(),
                    });
                }
            }
        }
    }
    runs
}

/// One prepared grid point: the problem after the run's overrides (the walk's inputs, owned) and the walked
/// posture with its static DRMSI. Built by the caller (`Problem::study_point`), once per distinct (overrides,
/// posture) pair.
#[derive(Clone, Debug)]
pub struct StudyPoint {
    /// The robot.
    pub model: Model,
    /// The ground (after `terrain.rise` overrides).
    pub terrain: TerrainSpec,
    /// DRM / DRMSI settings.
    pub index: IndexSettings,
    /// The `gait` section.
    pub gait: GaitSpec,
    /// The `simulation` section.
    pub simulation: SimulationSpec,
    /// The problem file's name, for errors.
    pub file: String,
    /// The walked posture: the projected nominal or the optimum.
    pub posture: PostureSpec,
    /// DRMSI of that posture itself (static, its contact state).
    pub posture_drmsi: f64,
    /// The DRM workspaces of the walk's contact states ([`crate::simulate::walk_cache`]), shared by this point's
    /// walks.
    pub drm: crate::manipulability::DrmCache,
}

impl StudyPoint {
    /// The walk's inputs borrowed from this point.
    pub fn walk_inputs(&self) -> WalkInputs<'_> {
        WalkInputs {
            model: &self.model,
            terrain: &self.terrain,
            index: &self.index,
            gait: &self.gait,
            simulation: &self.simulation,
            file: &self.file,
            drm: Some(&self.drm),
        }
    }
}

/// Prepares a grid point from a run's `--set` overrides ([`Run::overrides`]) and its posture name (`nominal`,
/// `optimal`); a failure is the text of that point's rows.
pub type Prepare<'a> = dyn Fn(&[String], &str) -> std::result::Result<StudyPoint, String> + Sync + 'a;

/// Walks one grid point with its prepared posture (at dt and dt/2 for the noise).
fn walk_one(p: &StudyPoint, run: &Run) -> std::result::Result<(Metrics, WalkResult), String> {
    let inputs = p.walk_inputs();
    let plan = walk::prepare(&inputs, &p.posture).map_err(|e| e.to_string())?;
    let (r, walk) = metrics::measure(&inputs, &plan, run.gain, &mut |_, _| {}).map_err(|e| e.to_string())?;
    let s = &r.summary;
    let m = Metrics {
        steps_completed: s.steps_completed,
        steps_planned: s.steps_planned,
        fell: s.fell,
        walk,
        posture_drmsi: p.posture_drmsi,
    };
    Ok((m, r))
}

/// Runs every grid point on `threads` threads (0 = all cores); `tick` is called after each run. Points are
/// prepared once per distinct (overrides, posture) pair by `prepare`, in parallel, then every walk runs in
/// parallel.
pub fn run_all(runs: &[Run], threads: usize, tick: &(dyn Fn() + Sync), prepare: &Prepare) -> Result<Vec<RunResult>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {threads} threads: {e}")))?;
    let key = |r: &Run| (r.overrides(), r.posture.clone());
    let mut keys: Vec<(Vec<String>, String)> = Vec::new();
    for r in runs {
        if !keys.contains(&key(r)) {
            keys.push(key(r));
        }
    }
    let prepared: Vec<std::result::Result<StudyPoint, String>> =
        pool.install(|| keys.par_iter().map(|(ov, which)| prepare(ov, which)).collect());
    Ok(pool.install(|| {
        runs.par_iter()
            .map(|run| {
                let k = keys.iter().position(|x| *x == key(run)).expect("every run has a key");
                let outcome = match &prepared[k] {
                    Ok(p) => walk_one(p, run),
                    Err(e) => Err(e.clone()),
                };
                tick();
                RunResult {
                    run: run.clone(),
                    outcome,
                }
            })
            .collect()
    }))
}

/// README markers around the generated table.
pub const TABLE_BEGIN: &str = "<!-- paper-table:begin (generated by `cargo run --release --example paper_studies -- --write-readme`; do not edit) -->";
/// README marker after the generated table.
pub const TABLE_END: &str = "<!-- paper-table:end -->";

/// The text between the markers (trimmed), if both are present.
pub fn marked(text: &str) -> Option<&str> {
    let a = text.find(TABLE_BEGIN)? + TABLE_BEGIN.len();
    let b = text[a..].find(TABLE_END)? + a;
    Some(text[a..b].trim())
}

/// `text` with the block between the markers replaced by `table`.
pub fn replace_marked(text: &str, table: &str) -> Option<String> {
    let a = text.find(TABLE_BEGIN)? + TABLE_BEGIN.len();
    let b = text[a..].find(TABLE_END)? + a;
    Some(format!("{}\n{}\n{}", &text[..a], table.trim(), &text[b..]))
}
