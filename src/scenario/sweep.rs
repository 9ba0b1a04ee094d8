//! Sweeps of one fixed variable (the waist height or a joint): the optimal DRMSI with that variable held at each
//! value, every point warm-started from the free optimum (plus the nominal and a few random starts), so that at
//! the optimum's own value the sweep reproduces the optimum. `solve`'s sweep figure and the `sweep` command use
//! this one function.

use crate::error::{Error, Result};
use crate::optimize::{optimize, spec::Seed, Method, Optimization, SolverStatus};
use crate::posture::WAIST_HEIGHT;
use crate::problem::Problem;

/// Starts per sweep point (the warm start from the free optimum comes on top).
pub const SWEEP_STARTS: usize = 3;

/// One sweep point.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// The fixed value (m for the waist height, rad for a joint).
    pub value: f64,
    /// The solver's status at this point.
    pub status: SolverStatus,
    /// Optimal DRMSI with the variable fixed (NaN when infeasible).
    pub drmsi: f64,
    /// Head-tip distance from its target at the optimum, m.
    pub head_error: f64,
    /// Smallest distance of the ZMP inside its interval, m (None without a support polygon).
    pub zmp_margin: Option<f64>,
    /// Largest constraint violation at the optimum (m or rad).
    pub max_violation: f64,
    /// Solver iterations.
    pub iterations: usize,
}

/// Default sweep half-range around the free optimum for the waist height, m.
pub const HALF_RANGE_WAIST: f64 = 0.04;
/// Default sweep half-range around the free optimum for a joint angle, rad.
pub const HALF_RANGE_JOINT: f64 = 0.2;

/// The q index a sweep variable names: `waist_height` (base z, floating base only) or an actuated joint.
pub fn variable_index(pb: &Problem, var: &str) -> Option<usize> {
    let m = &pb.model;
    if var == "waist_height" {
        m.floating_base.then_some(WAIST_HEIGHT)
    } else {
        m.joint_index(var).filter(|&i| m.actuated[i])
    }
}

/// Values from `from` to `to` in `steps` even steps, with the free optimum's own value `at` inserted (in order)
/// when it lies inside and is not already a value.
pub fn values_with(from: f64, to: f64, steps: usize, at: f64) -> Vec<f64> {
    let mut v: Vec<f64> = (0..steps)
        .map(|k| from + (to - from) * k as f64 / (steps.max(2) - 1) as f64)
        .collect();
    let (lo, hi) = (from.min(to), from.max(to));
    if at.is_finite() && (lo..=hi).contains(&at) && !v.iter().any(|x| (x - at).abs() < 1e-12) {
        v.push(at);
        v.sort_by(|a, b| if from <= to { a.total_cmp(b) } else { b.total_cmp(a) });
    }
    v
}

/// Optimal DRMSI at each value of q at position `index`, warm-started from the free optimum `free`.
pub fn sweep(
    pb: &Problem,
    free: &Optimization,
    index: usize,
    values: &[f64],
    method: Option<Method>,
    tick: &mut dyn FnMut(),
) -> Result<Vec<SweepPoint>> {
    let mut quick = pb.clone();
    quick.spec.optimize.solver.starts = quick.spec.optimize.solver.starts.min(SWEEP_STARTS);
    let joints = (0..pb.model.nv)
        .filter(|&i| pb.model.actuated[i])
        .map(|i| (pb.model.joint_name[i].clone(), free.optimal.q[i]))
        .collect();
    quick.spec.optimize.solver.seeds.push(Seed {
        joints,
        waist_height: pb.model.floating_base.then_some(free.optimal.q[WAIST_HEIGHT]),
    });
    let mut out = Vec::with_capacity(values.len());
    for &v in values {
        let o = optimize(&quick.optimize_inputs(), method, Some((index, v)))?;
        let feasible = !matches!(o.report.status, SolverStatus::Infeasible { .. });
        out.push(SweepPoint {
            value: v,
            drmsi: if feasible { o.optimal.drmsi } else { f64::NAN },
            head_error: o.optimal.head_error,
            zmp_margin: o.optimal.zmp_margin,
            max_violation: o.optimal.max_violation,
            iterations: o.report.iterations,
            status: o.report.status,
        });
        tick();
    }
    Ok(out)
}

/// What the `sweep` command asks for.
#[derive(Clone, Debug)]
pub struct SweepRequest<'a> {
    /// The fixed variable: `waist_height` or an actuated joint name.
    pub var: &'a str,
    /// First value (default: the free optimum's value − 0.04 m for the waist height, − 0.2 rad for a joint).
    pub from: Option<f64>,
    /// Last value (default: the free optimum's value + 0.04 m, or + 0.2 rad).
    pub to: Option<f64>,
    /// Number of evenly spaced values (≥ 2, default 9); the free optimum's own value is added when inside.
    pub steps: Option<usize>,
    /// The solver, instead of the file's.
    pub method: Option<Method>,
}

/// A finished sweep.
pub struct SweepRun {
    /// The free optimum every point is warm-started from.
    pub free: Optimization,
    /// The free optimum's value of the variable (m or rad).
    pub at: f64,
    /// The values swept, in order.
    pub values: Vec<f64>,
    /// One point per value.
    pub points: Vec<SweepPoint>,
    /// Index into `points` of the feasible point of highest DRMSI.
    pub best: usize,
}

/// The `sweep` pipeline: checks the request, finds the free optimum, sweeps the variable over the requested values
/// warm-started from it, and picks the best point. `stage` is called with a short description before each stage.
/// An infeasible free optimum, or no feasible point, is [`Error::Infeasible`].
pub fn run(pb: &Problem, req: &SweepRequest, stage: &mut dyn FnMut(&str)) -> Result<SweepRun> {
    let idx = variable_index(pb, req.var).ok_or_else(|| {
        Error::invalid(
            "--var",
            req.var,
            "expected `waist_height` (floating base) or an actuated joint name",
        )
    })?;
    let finite = |v: Option<f64>| v.is_none_or(f64::is_finite);
    if req.steps.is_some_and(|s| s < 2) || !finite(req.from) || !finite(req.to) {
        return Err(Error::invalid(
            "--steps",
            format!("{:?}", req.steps),
            "need --steps ≥ 2 and finite --from, --to",
        ));
    }
    // The free optimum first: every point is warm-started from it, as solve's sweep figure is.
    stage(&format!("optimising {}", pb.spec.name));
    let free = optimize(&pb.optimize_inputs(), req.method, None)?;
    free.check_feasible(&pb.file)?;
    let at = free.optimal.q[idx];
    let half = if idx == WAIST_HEIGHT {
        HALF_RANGE_WAIST
    } else {
        HALF_RANGE_JOINT
    };
    let values = values_with(
        req.from.unwrap_or(at - half),
        req.to.unwrap_or(at + half),
        req.steps.unwrap_or(9),
        at,
    );
    stage(&format!("sweeping {}", req.var));
    let points = sweep(pb, &free, idx, &values, req.method, &mut || {})?;
    let best = (0..points.len())
        .filter(|&i| points[i].drmsi.is_finite())
        .max_by(|&a, &b| points[a].drmsi.total_cmp(&points[b].drmsi));
    let Some(best) = best else {
        return Err(Error::Infeasible {
            file: pb.file.clone(),
            constraint: format!(
                "at every {} value from {} to {} (smallest violation shown)",
                req.var,
                values[0],
                values[values.len() - 1]
            ),
            violation: points.iter().map(|p| p.max_violation).fold(f64::INFINITY, f64::min),
        });
    };
    Ok(SweepRun {
        free,
        at,
        values,
        points,
        best,
    })
}
