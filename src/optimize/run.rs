//! The optimiser's entry points: the nominal posture ([`nominal`]), the multi-start optimisation
//! ([`optimize`]) and the optimal posture ([`optimal_posture`]).

use super::point::{evaluate_point, PointReport};
use super::posture::PostureProblem;
use super::problem::ConstrainedProblem;
use super::solver::solver_for;
use super::spec::Method;
use super::status::{SolverReport, SolverSettings, SolverStatus};
use super::{nominal_q, project, sqp, OptimizeInputs};
use crate::error::{Error, Result};
use crate::manipulability::DrmCache;
use crate::posture::{posture_from_q, PostureSpec, WAIST_HEIGHT};

/// Projection of the nominal: tolerance factor applied to `feasibility_tolerance`, and iteration limit.
const NOMINAL_PROJECTION_TOLERANCE: f64 = 0.1;
const NOMINAL_PROJECTION_ITERATIONS: usize = 100;

/// Result of [`optimize`]: nominal and optimal points, the solver run that produced the optimum, every start.
pub struct Optimization {
    /// The nominal posture projected on the constraints.
    pub nominal: PointReport,
    /// The best feasible point over all starts (the nominal's projection when every start is infeasible).
    pub optimal: PointReport,
    /// The solver run that produced the optimum.
    pub report: SolverReport,
    /// (start label, final DRMSI, status) of every start.
    pub starts: Vec<(String, f64, SolverStatus)>,
    /// DRMSI evaluations over all starts (an exact gradient counts as one).
    pub evaluations: usize,
    /// Wall-clock time of the whole optimisation, s.
    pub wall_time_s: f64,
    /// The method used.
    pub method: Method,
    /// The posture problem (scaled by the nominal DRMSI), for reports.
    pub problem: PostureProblem,
    /// The final solver report of every start, in the order of `starts` ([`Optimization::choose`] picks among them).
    pub finals: Vec<SolverReport>,
}

impl Optimization {
    /// `Ok` when the optimum is usable; [`Error::Infeasible`] (exit 3) when no feasible posture was found,
    /// [`Error::Numerical`] (exit 4) when the optimiser failed numerically. `file` names the problem file.
    pub fn check_feasible(&self, file: &str) -> Result<()> {
        match &self.report.status {
            SolverStatus::Infeasible { constraint, violation } => Err(Error::Infeasible {
                file: file.to_string(),
                constraint: constraint.clone(),
                violation: *violation,
            }),
            SolverStatus::NumericalFailure(m) => Err(Error::Numerical(format!(
                "{file}: the posture optimiser ({}) failed: {m}; nothing written",
                self.report.solver
            ))),
            SolverStatus::Converged | SolverStatus::MaxIterations => Ok(()),
        }
    }
}

/// Checks what can be decided before solving: a ZMP margin wider than half the support polygon.
fn precheck(p: &PostureProblem, inp: &OptimizeInputs) -> Option<SolverStatus> {
    if let (Some(poly), Some([lo, hi])) = (p.polygon, p.zmp_interval) {
        if lo > hi {
            return Some(SolverStatus::Infeasible {
                constraint: format!(
                    "zmp margin {} m: the support polygon [{:.3}, {:.3}] m is only {:.3} m long",
                    inp.spec.zmp.margin,
                    poly[0],
                    poly[1],
                    poly[1] - poly[0]
                ),
                violation: lo - hi,
            });
        }
    }
    None
}

/// Projects the file's posture `q_nom` onto the constraints; the status is `Some(Infeasible)` when the ZMP margin
/// cannot fit or the projection does not reach the equalities.
fn project_nominal(
    p: &PostureProblem,
    inp: &OptimizeInputs,
    q_nom: &[f64],
    settings: &SolverSettings,
) -> (Vec<f64>, Option<SolverStatus>) {
    let pr = project::project(
        p,
        &p.x_of(q_nom),
        settings.feasibility_tolerance * NOMINAL_PROJECTION_TOLERANCE,
        NOMINAL_PROJECTION_ITERATIONS,
    );
    let status = precheck(p, inp).or_else(|| {
        (pr.residual > settings.feasibility_tolerance).then(|| SolverStatus::Infeasible {
            constraint: p.eq_name(pr.worst),
            violation: pr.residual,
        })
    });
    (pr.x, status)
}

/// The problem's nominal posture: the file's `posture` projected onto the posture problem's constraints (feet on
/// the terrain, head tip at `optimize.head.height`), the one nominal that `analyze`, `solve`, `simulate`, `study`
/// and the report all use. [`Error::Infeasible`] when the projection cannot reach the constraints.
pub fn nominal(inp: &OptimizeInputs) -> Result<(PostureSpec, PointReport)> {
    let q_nom = nominal_q(inp);
    let p = PostureProblem::new(inp, &q_nom, None)?;
    let settings = SolverSettings::from(&inp.spec.solver);
    let (x, status) = project_nominal(&p, inp, &q_nom, &settings);
    if let Some(SolverStatus::Infeasible { constraint, violation }) = status {
        return Err(Error::Infeasible {
            file: inp.file.to_string(),
            constraint,
            violation,
        });
    }
    let point = evaluate_point(&p, &x);
    let posture = posture_from_q(inp.model, &point.q, &inp.posture.contacts);
    Ok((posture, point))
}

/// The start points (label, decision vector): the nominal `x_nom`, the file's seeds, then `starts − 1`
/// deterministic perturbations of the nominal's actuated joints (xorshift, seeded by `start_seed`).
fn start_points(p: &PostureProblem, inp: &OptimizeInputs, x_nom: &[f64]) -> Vec<(String, Vec<f64>)> {
    let s = &inp.spec.solver;
    let mut inits: Vec<(String, Vec<f64>)> = vec![("nominal".into(), x_nom.to_vec())];
    for (k, seed) in s.seeds.iter().enumerate() {
        let mut q = p.q_of(x_nom);
        for (name, v) in &seed.joints {
            if let Some(i) = inp.model.joint_index(name) {
                q[i] = *v;
            }
        }
        if let Some(h) = seed.waist_height {
            q[WAIST_HEIGHT] = h;
        }
        inits.push((format!("seed {k}"), p.x_of(&q)));
    }
    let mut rng = s.start_seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut uniform = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    for k in 1..s.starts {
        let mut x = x_nom.to_vec();
        for (c, &i) in p.free.iter().enumerate() {
            let u = uniform();
            if inp.model.actuated[i] {
                let (lo, hi) = (p.lower()[c], p.upper()[c]);
                x[c] = (x[c] + s.start_spread * (2.0 * u - 1.0)).clamp(lo, hi);
            }
        }
        inits.push((format!("random {k}"), x));
    }
    inits
}

/// One finished start: label, solver report, final DRMSI (NaN if infeasible), DRMSI evaluations.
type StartRun = (String, SolverReport, f64, usize);

/// What every start shares: the inputs, the DRM cache holding the contact state's workspace, the nominal q, the
/// fixed variable, the cost scale and the solver.
struct Starts<'a> {
    inp: &'a OptimizeInputs<'a>,
    cache: &'a DrmCache,
    q_nom: &'a [f64],
    fix: Option<(usize, f64)>,
    f_scale: f64,
    method: Method,
    settings: &'a SolverSettings,
}

impl Starts<'_> {
    /// Runs every start on its own posture problem (its workspace a copy of the cached one), in parallel on the
    /// current rayon pool; results come back in start order, so the outcome does not depend on the thread count.
    fn run(&self, inits: Vec<(String, Vec<f64>)>) -> Result<Vec<StartRun>> {
        use rayon::prelude::*;
        let contacts = &self.inp.posture.contacts;
        inits
            .into_par_iter()
            .map(|(label, x0)| {
                let ws = self.cache.get(contacts).expect("built by `optimize`").clone();
                let mut pk = PostureProblem::with_workspace(self.inp, ws, self.q_nom, self.fix)?;
                pk.f_scale = self.f_scale;
                let r = solver_for(self.method, self.settings.clone()).solve(&pk, &x0);
                let d = if matches!(r.status, SolverStatus::Infeasible { .. }) {
                    f64::NAN
                } else {
                    pk.drmsi(&r.x)
                };
                Ok((label, r, d, pk.evaluations.get()))
            })
            .collect()
    }
}

/// The best start: the feasible one of highest DRMSI, the first on ties; an infeasible one only while no start
/// is feasible. Also returns every start's (label, DRMSI, status) and the evaluations summed.
fn best_start(runs: Vec<StartRun>) -> (Option<SolverReport>, Vec<(String, f64, SolverStatus)>, usize) {
    let mut best: Option<SolverReport> = None;
    let mut best_d = f64::NAN;
    let mut starts = Vec::new();
    let mut evaluations = 0;
    for (label, r, d, evals) in runs {
        evaluations += evals;
        starts.push((label, d, r.status.clone()));
        let better = match &best {
            None => true,
            Some(b) => {
                let bf = matches!(b.status, SolverStatus::Infeasible { .. });
                let rf = matches!(r.status, SolverStatus::Infeasible { .. });
                !rf && (bf || d > best_d)
            }
        };
        if better {
            best = Some(r);
            best_d = d;
        }
    }
    (best, starts, evaluations)
}

/// Runs the problem's optimisation (method from the file unless `method` is given) from the nominal posture and
/// every seed; the best feasible result is the optimum. `fix` fixes one q index at a value (sweeps; m or rad,
/// e.g. [`WAIST_HEIGHT`]). The DRM workspace of the contact state is built once and shared by every start.
pub fn optimize(inp: &OptimizeInputs, method: Option<Method>, fix: Option<(usize, f64)>) -> Result<Optimization> {
    let t0 = std::time::Instant::now();
    let q_nom = nominal_q(inp);
    let mut cache = DrmCache::new(&PostureProblem::index_settings(inp.index));
    let ws = cache.checkout(inp.model, &inp.posture.contacts, inp.file)?;
    let mut p = PostureProblem::with_workspace(inp, ws, &q_nom, fix)?;
    let method = method.unwrap_or(inp.spec.solver.method);
    let settings = SolverSettings::from(&inp.spec.solver);
    // The nominal posture, placed on the constraints (feet on the terrain, head at its height).
    let (x_nom, pre) = project_nominal(&p, inp, &q_nom, &settings);
    let nominal_drmsi = p.drmsi(&x_nom);
    if nominal_drmsi.is_finite() && nominal_drmsi > 0.0 {
        p.f_scale = nominal_drmsi;
    }
    let nominal = evaluate_point(&p, &x_nom);
    let (best, starts) = if let Some(st) = pre {
        let report = SolverReport {
            x: x_nom.clone(),
            status: st,
            iterations: 0,
            history: Vec::new(),
            kkt_residual: f64::NAN,
            solver: solver_for(method, settings.clone()).name(),
        };
        let starts = vec![("nominal".to_string(), f64::NAN, report.status.clone())];
        (Some(report.clone()), (starts, vec![report]))
    } else {
        let inits = start_points(&p, inp, &x_nom);
        let runs = Starts {
            inp,
            cache: &cache,
            q_nom: &q_nom,
            fix,
            f_scale: p.f_scale,
            method,
            settings: &settings,
        }
        .run(inits)?;
        let finals = runs.iter().map(|r| r.1.clone()).collect();
        let (best, starts, evaluations) = best_start(runs);
        p.evaluations.set(p.evaluations.get() + evaluations);
        (best, (starts, finals))
    };
    let (starts, finals) = starts;
    let mut report = best.expect("at least one start");
    if !matches!(report.status, SolverStatus::Infeasible { .. }) {
        // The same first-order measure for every solver, at the reported optimum.
        report.kkt_residual = sqp::kkt_residual(&p, &report.x);
    }
    let optimal = evaluate_point(&p, &report.x);
    Ok(Optimization {
        nominal,
        optimal,
        report,
        starts,
        evaluations: p.evaluations.get(),
        wall_time_s: t0.elapsed().as_secs_f64(),
        method,
        problem: p,
        finals,
    })
}

/// The optimal posture of a problem (runs the optimiser configured in its `optimize` section). An infeasible
/// solve is [`Error::Infeasible`], a numerical failure [`Error::Numerical`] (the caller wanted a posture).
pub fn optimal_posture(inp: &OptimizeInputs) -> Result<PostureSpec> {
    let o = optimize(inp, None, None)?;
    match &o.report.status {
        SolverStatus::Converged | SolverStatus::MaxIterations => {
            Ok(posture_from_q(inp.model, &o.optimal.q, &inp.posture.contacts))
        }
        SolverStatus::Infeasible { constraint, violation } => Err(Error::Infeasible {
            file: inp.file.to_string(),
            constraint: constraint.clone(),
            violation: *violation,
        }),
        SolverStatus::NumericalFailure(m) => Err(Error::Numerical(m.clone())),
    }
}
