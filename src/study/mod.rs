//! Studies: a grid of walking runs (gain sets × ladder rises × postures × any numeric field by JSON path) run
//! in parallel (rayon), deterministic regardless of the thread count: every run is independent and results are
//! ordered by run index.

pub mod shard;

use crate::error::{Error, Result};
use crate::optimize::optimize;
use crate::posture::posture_from_q;
use crate::problem::{PostureSpec, Problem};
use crate::simulate::metrics::{self, Measured, WalkMetrics, FIELDS};
use crate::simulate::walk::{self, WalkResult};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

mod paper;
pub use paper::paper_table;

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
    pub index: usize,
    pub posture: String,
    pub gain: [f64; 3],
    pub rise: Option<f64>,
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
    pub steps_completed: usize,
    pub steps_planned: usize,
    pub fell: bool,
    /// The walk's metrics and their dt-vs-dt/2 noise.
    pub walk: Measured,
    /// DRMSI of the walked posture itself (static, its contact state): the projected nominal or the optimum.
    pub posture_drmsi: f64,
}

/// A run and its outcome (a failure is a row, not an error of the whole study).
pub struct RunResult {
    pub run: Run,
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

/// The walked posture of a run and its static DRMSI: the problem's nominal (the file's posture projected onto
/// the constraints, as `simulate --posture nominal`) or the optimiser's optimum for `optimal`.
fn posture_of(pb: &Problem, which: &str) -> std::result::Result<(PostureSpec, f64), String> {
    if which == "optimal" {
        let o = optimize(&pb.optimize_inputs(), None, None).map_err(|e| e.to_string())?;
        Ok((
            posture_from_q(&pb.model, &o.optimal.q, &pb.spec.posture.contacts),
            o.optimal.drmsi,
        ))
    } else {
        let (posture, point) = crate::optimize::nominal(&pb.optimize_inputs()).map_err(|e| e.to_string())?;
        Ok((posture, point.drmsi))
    }
}

/// Walks one grid point with a prepared posture.
fn walk_one(
    pb: &Problem,
    posture: &PostureSpec,
    d: f64,
    run: &Run,
) -> std::result::Result<(Metrics, WalkResult), String> {
    let plan = walk::prepare(pb, posture).map_err(|e| e.to_string())?;
    let (r, walk) = metrics::measure(pb, &plan, run.gain, &mut |_, _| {}).map_err(|e| e.to_string())?;
    let s = &r.summary;
    let m = Metrics {
        steps_completed: s.steps_completed,
        steps_planned: s.steps_planned,
        fell: s.fell,
        walk,
        posture_drmsi: d,
    };
    Ok((m, r))
}

/// Runs every grid point on `threads` threads (0 = all cores); `tick` is called after each run. Postures are
/// computed once per distinct (overrides, posture) pair, in parallel, then every walk runs in parallel.
pub fn run_all(
    path: &Path,
    base: &[String],
    runs: &[Run],
    threads: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<RunResult>> {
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
    type Prepared = std::result::Result<(Problem, PostureSpec, f64), String>;
    let prepared: Vec<Prepared> = pool.install(|| {
        keys.par_iter()
            .map(|(ov, which)| {
                let mut overrides = base.to_vec();
                overrides.extend(ov.iter().cloned());
                let pb = Problem::load_with(path, &overrides).map_err(|e| e.to_string())?;
                let (posture, d) = posture_of(&pb, which)?;
                Ok((pb, posture, d))
            })
            .collect()
    });
    Ok(pool.install(|| {
        runs.par_iter()
            .map(|run| {
                let k = keys.iter().position(|x| *x == key(run)).expect("every run has a key");
                let outcome = match &prepared[k] {
                    Ok((pb, posture, d)) => walk_one(pb, posture, *d, run),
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

/// The study CSV: one row per run, in index order, fixed formatting (byte-identical for identical results).
pub fn csv(results: &[RunResult]) -> String {
    let field_names: Vec<String> = results
        .first()
        .map(|r| r.run.fields.iter().map(|f| f.0.clone()).collect())
        .unwrap_or_default();
    let mut s = String::from("index,posture,k_x,k_y,k_z,rise");
    for f in &field_names {
        let _ = write!(s, ",{f}");
    }
    s.push_str(",status,steps_completed,steps_planned,fell");
    for (name, _) in FIELDS {
        let _ = write!(s, ",{name},{name}_noise");
    }
    s.push_str(",posture_drmsi\n");
    for r in results {
        let run = &r.run;
        let _ = write!(
            s,
            "{},{},{},{},{},{}",
            run.index,
            run.posture,
            run.gain[0],
            run.gain[1],
            run.gain[2],
            run.rise.map(|v| v.to_string()).unwrap_or_default()
        );
        for (_, v) in &run.fields {
            let _ = write!(s, ",{v}");
        }
        match &r.outcome {
            Ok((m, _)) => {
                let _ = write!(s, ",ok,{},{},{}", m.steps_completed, m.steps_planned, m.fell);
                let (v, n) = (m.walk.value.values(), m.walk.noise.values());
                for k in 0..FIELDS.len() {
                    let _ = write!(s, ",{:.9},{:.3e}", v[k], n[k]);
                }
                let _ = writeln!(s, ",{:.6}", m.posture_drmsi);
            }
            Err(e) => {
                let _ = writeln!(
                    s,
                    ",\"failed: {}\",,,{}",
                    e.replace('"', "'"),
                    ",".repeat(2 * FIELDS.len() + 1)
                );
            }
        }
    }
    s
}

/// A parsed study CSV row (for the README table).
#[derive(Clone, Debug)]
pub struct Row {
    pub posture: String,
    pub gain: [f64; 3],
    pub rise: Option<f64>,
    pub ok: bool,
    pub steps_completed: usize,
    pub fell: bool,
    /// The walk's metrics and their noise.
    pub walk: Measured,
}

/// Reads the rows written by [`csv`].
pub fn parse_csv(text: &str) -> Vec<Row> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n);
    let (ip, ikx, iky, ikz, ir, is) = (
        col("posture"),
        col("k_x"),
        col("k_y"),
        col("k_z"),
        col("rise"),
        col("status"),
    );
    let (isc, ifell) = (col("steps_completed"), col("fell"));
    let iv: Vec<Option<usize>> = FIELDS.iter().map(|(n, _)| col(n)).collect();
    let inoise: Vec<Option<usize>> = FIELDS.iter().map(|(n, _)| col(&format!("{n}_noise"))).collect();
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let g = |i: Option<usize>| i.and_then(|i| c.get(i)).copied().unwrap_or("");
            let f = |i: Option<usize>| g(i).parse::<f64>().unwrap_or(f64::NAN);
            Row {
                posture: g(ip).to_string(),
                gain: [f(ikx), f(iky), f(ikz)],
                rise: g(ir).parse().ok(),
                ok: g(is) == "ok",
                steps_completed: g(isc).parse().unwrap_or(0),
                fell: g(ifell) == "true",
                walk: Measured {
                    value: WalkMetrics::from_values(std::array::from_fn(|k| f(iv[k]))),
                    noise: WalkMetrics::from_values(std::array::from_fn(|k| f(inoise[k]))),
                },
            }
        })
        .collect()
}

/// README markers around the generated table.
pub const TABLE_BEGIN: &str = "<!-- paper-table:begin (generated by `cargo run --release --example paper_studies -- --write-readme`; do not edit) -->";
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
