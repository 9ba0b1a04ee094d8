//! Sweeps of one fixed variable (the waist height or a joint): the optimal DRMSI with that variable held at each
//! value, every point warm-started from the free optimum (plus the nominal and a few random starts), so that at
//! the optimum's own value the sweep reproduces the optimum. `solve`'s sweep figure and the `sweep` command use
//! this one function.

use crate::error::Result;
use crate::optimize::{optimize, spec::Seed, Method, Optimization, SolverStatus};
use crate::problem::Problem;

/// Starts per sweep point (the warm start from the free optimum comes on top).
pub const SWEEP_STARTS: usize = 3;

/// One sweep point.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// The fixed value (m for the waist height, rad for a joint).
    pub value: f64,
    pub status: SolverStatus,
    /// Optimal DRMSI with the variable fixed (NaN when infeasible).
    pub drmsi: f64,
    pub head_error: f64,
    pub zmp_margin: Option<f64>,
    pub max_violation: f64,
    pub iterations: usize,
}

/// The q index a sweep variable names: `waist_height` (base z, floating base only) or an actuated joint.
pub fn variable_index(pb: &Problem, var: &str) -> Option<usize> {
    let m = &pb.model;
    if var == "waist_height" {
        m.floating_base.then_some(1)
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

/// Optimal DRMSI at each value of q[`index`], warm-started from the free optimum `free`.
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
        waist_height: pb.model.floating_base.then_some(free.optimal.q[1]),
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
