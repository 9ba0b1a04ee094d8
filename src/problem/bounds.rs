//! Upper bounds on the work and memory a problem can ask for, checked at load (exit 2) before anything is
//! allocated. Each bound is documented on its field; this module holds the numbers and the checks that involve
//! more than one field (the walk's step count and its estimated memory).

use super::ProblemSpec;
use crate::error::{Error, Result};
use crate::model::Model;

/// Smallest integration step, s (`simulation.dt ≥ 1e-5`).
pub use crate::simulate::MIN_DT;
/// Most integration steps in one walk (duration / dt): 1e7, i.e. 1000 s at the default dt.
pub const MAX_WALK_STEPS: f64 = 1e7;
/// Most memory one walk may reserve for its sampled series, bytes (512 MiB).
pub const MAX_WALK_BYTES: f64 = 512.0 * 1024.0 * 1024.0;
/// Most risers of a ladder, each way (`terrain.steps_up`, `terrain.steps_down`).
pub const MAX_TERRAIN_STEPS: usize = 1000;
/// Most generated starts of the optimiser (`optimize.solver.starts`).
pub const MAX_STARTS: usize = 1000;
/// Most iterations of the optimiser (`optimize.solver.max_iterations`).
pub const MAX_ITERATIONS: usize = 100_000;
/// Most explicit seeds (`optimize.solver.seeds`).
pub const MAX_SEEDS: usize = 1000;
/// Most gain sets (`simulation.gains`, `study.gains`).
pub const MAX_GAIN_SETS: usize = 100;
/// Largest visual-lifting gain, N/m (gains name output files; 1e7 keeps every label short).
pub const MAX_GAIN: f64 = 1e7;
/// Most study runs (gain sets × rises × postures × field values).
pub const MAX_STUDY_RUNS: usize = 10_000;
/// Longest problem name (it names the output folder).
pub const MAX_NAME_LEN: usize = 64;

/// Estimated bytes of one walk's sampled series: one row of f64 columns per sample (time, q, q̇, τ, contact
/// forces, head, ZMP, DRMSI, …) plus its per-sample metadata; an over-estimate of the buffers `walk` reserves.
pub fn walk_bytes(model: &Model, samples: f64) -> f64 {
    let columns = 4 * model.nv + 4 * model.points.len() + 40;
    samples * (8 * columns + 96) as f64
}

/// The walk's simulated time, s: `simulation.duration`, or (0) the whole gait.
pub fn walk_duration(spec: &ProblemSpec) -> f64 {
    let g = &spec.gait;
    if spec.simulation.duration > 0.0 {
        spec.simulation.duration
    } else {
        g.initial_stand + g.steps as f64 * g.step_period + g.final_stand
    }
}

fn bad(file: &str, field: &str, msg: String) -> Error {
    Error::invalid(file, field, msg)
}

/// The problem name: it names the output folder `out/<name>/`, so no path, no leading dot, 1–64 characters.
pub fn check_name(file: &str, name: &str) -> Result<()> {
    let ok_char = |c: char| c.is_ascii_alphanumeric() || "-_.+".contains(c);
    if name.is_empty() || name.len() > MAX_NAME_LEN || name.starts_with('.') || !name.chars().all(ok_char) {
        let shown: String = name.chars().take(40).collect();
        return Err(bad(
            file,
            "name",
            format!(
                "must be 1–{MAX_NAME_LEN} characters of letters, digits, `-`, `_`, `.`, `+`, not starting with `.` \
                 (it names the output folder; got {shown:?}{})",
                if name.chars().count() > 40 { "…" } else { "" }
            ),
        ));
    }
    Ok(())
}

/// Checks the bounds of every field that sets an amount of work or memory.
pub fn check(spec: &ProblemSpec, model: &Model, file: &str) -> Result<()> {
    let sim = &spec.simulation;
    let t = &spec.terrain;
    for (f, n) in [("terrain.steps_up", t.steps_up), ("terrain.steps_down", t.steps_down)] {
        if n > MAX_TERRAIN_STEPS {
            return Err(bad(file, f, format!("must be in [0, {MAX_TERRAIN_STEPS}] (got {n})")));
        }
    }
    let s = &spec.optimize.solver;
    if s.starts > MAX_STARTS {
        return Err(bad(
            file,
            "optimize.solver.starts",
            format!("must be in [1, {MAX_STARTS}] (got {})", s.starts),
        ));
    }
    if s.max_iterations > MAX_ITERATIONS {
        return Err(bad(
            file,
            "optimize.solver.max_iterations",
            format!("must be in [1, {MAX_ITERATIONS}] (got {})", s.max_iterations),
        ));
    }
    if s.seeds.len() > MAX_SEEDS {
        return Err(bad(
            file,
            "optimize.solver.seeds",
            format!("at most {MAX_SEEDS} seeds (got {})", s.seeds.len()),
        ));
    }
    for (f, gains) in [("simulation.gains", &sim.gains), ("study.gains", &spec.study.gains)] {
        if gains.len() > MAX_GAIN_SETS {
            return Err(bad(
                file,
                f,
                format!("at most {MAX_GAIN_SETS} gain sets (got {})", gains.len()),
            ));
        }
        for (i, g) in gains.iter().enumerate() {
            if g.iter().any(|v| *v > MAX_GAIN) {
                return Err(bad(
                    file,
                    &format!("{f}[{i}]"),
                    format!("each gain must be in [0, {MAX_GAIN:e}] N/m (got {g:?})"),
                ));
            }
            if let Some(j) = gains[..i].iter().position(|h| h == g) {
                return Err(bad(
                    file,
                    &format!("{f}[{i}]"),
                    format!("{g:?} repeats {f}[{j}]; each gain set must differ (their output files are named by it)"),
                ));
            }
        }
    }
    let st = &spec.study;
    let runs = st.gains.len().max(1) as f64
        * st.rises.len().max(1) as f64
        * st.postures.len().max(1) as f64
        * st.fields.values().map(|v| v.len().max(1) as f64).product::<f64>();
    if runs > MAX_STUDY_RUNS as f64 {
        return Err(bad(
            file,
            "study",
            format!("the grid has {runs:.0} runs; at most {MAX_STUDY_RUNS} are allowed"),
        ));
    }
    // The walk: integration steps and the memory of its sampled series.
    let duration = walk_duration(spec);
    if !(duration.is_finite() && duration / sim.dt <= MAX_WALK_STEPS) {
        return Err(bad(
            file,
            "simulation.duration",
            format!(
                "{duration} s at dt = {} s is {:.3e} integration steps; at most {MAX_WALK_STEPS:.0e} are allowed \
                 (duration ≤ {:.1} s at this dt)",
                sim.dt,
                duration / sim.dt,
                MAX_WALK_STEPS * sim.dt
            ),
        ));
    }
    let samples = duration * sim.output_rate.min(1.0 / sim.dt) + 2.0;
    let bytes = walk_bytes(model, samples);
    if bytes > MAX_WALK_BYTES {
        return Err(bad(
            file,
            "simulation.output_rate",
            format!(
                "duration × output_rate = {duration} s × {} Hz = {samples:.3e} samples, an estimated {:.0} MiB per \
                 walk; at most {:.0} MiB is allowed (lower simulation.duration or simulation.output_rate)",
                sim.output_rate,
                bytes / 1048576.0,
                MAX_WALK_BYTES / 1048576.0
            ),
        ));
    }
    Ok(())
}
