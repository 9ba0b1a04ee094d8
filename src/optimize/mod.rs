//! Posture optimisation: maximise DRMSI over waist height and joint configuration subject to the head task, the
//! ZMP in the support polygon, foot placement on the terrain and joint limits.
//!
//! Solvers share one interface ([`Solver`]) over any [`problem::ConstrainedProblem`]; a solver's outcome is a
//! [`SolverStatus`] (converged, max iterations, infeasible with the constraint named, numerical failure), kept
//! apart from errors (bad input), which are [`crate::Error`]s.

pub mod nelder_mead;
pub mod posture;
pub mod problem;
pub mod project;
pub mod qp;
pub mod spec;
pub mod sqp;

use crate::error::{Error, Result};
use crate::problem::{PostureSpec, Problem};
pub use posture::{nominal_q, PostureProblem};
use problem::ConstrainedProblem;
use serde::Serialize;
pub use spec::{Method, OptimizeSpec};

/// Outcome of a solve (not an error).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum SolverStatus {
    Converged,
    MaxIterations,
    /// No point satisfies the constraints: the one violated most at the end, and by how much.
    Infeasible {
        constraint: String,
        violation: f64,
    },
    NumericalFailure(String),
}

impl SolverStatus {
    pub fn name(&self) -> &'static str {
        match self {
            SolverStatus::Converged => "converged",
            SolverStatus::MaxIterations => "max_iterations",
            SolverStatus::Infeasible { .. } => "infeasible",
            SolverStatus::NumericalFailure(_) => "numerical_failure",
        }
    }
}

/// One row of the convergence history (objective in the solver's scaled units: −DRMSI / DRMSI_nominal).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct IterRecord {
    pub iteration: usize,
    pub objective: f64,
    pub violation: f64,
    pub step: f64,
    pub trust: f64,
}

/// Solver settings (from the file's `optimize.solver`).
#[derive(Clone, Debug)]
pub struct SolverSettings {
    pub max_iterations: usize,
    pub step_tolerance: f64,
    pub feasibility_tolerance: f64,
    pub trust_radius: f64,
    /// Nelder–Mead restarts (simplex size halves each time).
    pub nm_restarts: usize,
    /// SQP: finite-difference Lagrangian Hessian (true) or damped BFGS (false).
    pub exact_hessian: bool,
}

impl From<&spec::SolverSpec> for SolverSettings {
    fn from(s: &spec::SolverSpec) -> Self {
        SolverSettings {
            max_iterations: s.max_iterations,
            step_tolerance: s.step_tolerance,
            feasibility_tolerance: s.feasibility_tolerance,
            trust_radius: s.trust_radius,
            nm_restarts: 8,
            exact_hessian: s.hessian == spec::HessianKind::FiniteDifference,
        }
    }
}

/// What a solver returns.
#[derive(Clone, Debug)]
pub struct SolverReport {
    pub x: Vec<f64>,
    pub status: SolverStatus,
    pub iterations: usize,
    pub history: Vec<IterRecord>,
    /// ∞-norm of the Lagrangian gradient at the end (scaled objective units); NaN when the solver has no
    /// multipliers (Nelder–Mead).
    pub kkt_residual: f64,
    pub solver: &'static str,
}

impl SolverReport {
    fn infeasible(x: Vec<f64>, constraint: String, violation: f64, solver: &'static str) -> Self {
        SolverReport {
            x,
            status: SolverStatus::Infeasible { constraint, violation },
            iterations: 0,
            history: Vec::new(),
            kkt_residual: f64::NAN,
            solver,
        }
    }
    fn with_history(mut self, h: Vec<IterRecord>, iterations: usize) -> Self {
        self.history = h;
        self.iterations = iterations;
        self
    }
}

/// The solvers behind one interface.
pub trait Solver {
    fn name(&self) -> &'static str;
    fn solve(&self, p: &dyn ConstrainedProblem, x0: &[f64]) -> SolverReport;
}

pub struct Sqp(pub SolverSettings);
pub struct NelderMeadSolver(pub SolverSettings);

impl Solver for Sqp {
    fn name(&self) -> &'static str {
        "sqp"
    }
    fn solve(&self, p: &dyn ConstrainedProblem, x0: &[f64]) -> SolverReport {
        sqp::solve(p, x0, &self.0)
    }
}

impl Solver for NelderMeadSolver {
    fn name(&self) -> &'static str {
        "nelder_mead"
    }
    fn solve(&self, p: &dyn ConstrainedProblem, x0: &[f64]) -> SolverReport {
        nelder_mead::solve(p, x0, &self.0)
    }
}

/// The solver named by a method.
pub fn solver_for(method: Method, settings: SolverSettings) -> Box<dyn Solver> {
    match method {
        Method::Sqp => Box::new(Sqp(settings)),
        Method::NelderMead => Box::new(NelderMeadSolver(settings)),
    }
}

/// A point of the posture problem, evaluated for reports.
#[derive(Clone, Debug, Serialize)]
pub struct PointReport {
    /// q in URDF joint order.
    pub q: Vec<f64>,
    pub drmsi: f64,
    /// Base z (the hip point), m; NaN (JSON null) for a fixed base.
    pub waist_height: f64,
    pub head: [f64; 2],
    pub head_error: f64,
    pub com: [f64; 2],
    pub zmp: f64,
    /// Distance from the ZMP to the nearest support-polygon edge (positive inside), m.
    pub zmp_margin: Option<f64>,
    /// Largest constraint violation and its constraint.
    pub max_violation: f64,
    pub worst_constraint: String,
}

/// Result of [`optimize`]: nominal and optimal points, the solver run that produced the optimum, every start.
pub struct Optimization {
    pub nominal: PointReport,
    pub optimal: PointReport,
    pub report: SolverReport,
    /// (start label, final DRMSI, status) of every start.
    pub starts: Vec<(String, f64, SolverStatus)>,
    pub evaluations: usize,
    pub wall_time_s: f64,
    pub method: Method,
    pub problem: PostureProblem,
}

/// Evaluates a decision vector for reports.
pub fn evaluate_point(p: &PostureProblem, x: &[f64]) -> PointReport {
    let q = p.q_of(x);
    let drmsi = p.drmsi(x);
    let head = p.head_position(x);
    let (com, zmp) = p.com_zmp(x);
    let (max_violation, worst_constraint) = problem::violation(p, x);
    PointReport {
        waist_height: if p.model.floating_base { q[1] } else { f64::NAN },
        q,
        drmsi,
        head,
        head_error: head[1] - p.head_target(),
        com,
        zmp,
        zmp_margin: p.zmp_margin(x),
        max_violation,
        worst_constraint,
    }
}

/// Checks what can be decided before solving: a ZMP margin wider than half the support polygon.
fn precheck(p: &PostureProblem, pb: &Problem) -> Option<SolverStatus> {
    if let (Some(poly), Some([lo, hi])) = (p.polygon, p.zmp_interval) {
        if lo > hi {
            return Some(SolverStatus::Infeasible {
                constraint: format!(
                    "zmp margin {} m: the support polygon [{:.3}, {:.3}] m is only {:.3} m long",
                    pb.spec.optimize.zmp.margin,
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
    pb: &Problem,
    q_nom: &[f64],
    settings: &SolverSettings,
) -> (Vec<f64>, Option<SolverStatus>) {
    let pr = project::project(p, &p.x_of(q_nom), settings.feasibility_tolerance * 0.1, 100);
    let status = precheck(p, pb).or_else(|| {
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
pub fn nominal(pb: &Problem) -> Result<(PostureSpec, PointReport)> {
    let q_nom = nominal_q(pb);
    let p = PostureProblem::new(pb, &q_nom, None)?;
    let settings = SolverSettings::from(&pb.spec.optimize.solver);
    let (x, status) = project_nominal(&p, pb, &q_nom, &settings);
    if let Some(SolverStatus::Infeasible { constraint, violation }) = status {
        return Err(Error::Infeasible {
            file: pb.file.clone(),
            constraint,
            violation,
        });
    }
    let point = evaluate_point(&p, &x);
    let posture = crate::problem::posture::posture_from_q(&pb.model, &point.q, &pb.spec.posture.contacts);
    Ok((posture, point))
}

/// Runs the problem's optimisation (method from the file unless `method` is given) from the nominal posture and
/// every seed; the best feasible result is the optimum. `fix` fixes one q index (sweeps).
pub fn optimize(pb: &Problem, method: Option<Method>, fix: Option<(usize, f64)>) -> Result<Optimization> {
    let t0 = std::time::Instant::now();
    let q_nom = nominal_q(pb);
    let mut p = PostureProblem::new(pb, &q_nom, fix)?;
    let spec = &pb.spec.optimize;
    let method = method.unwrap_or(spec.solver.method);
    let settings = SolverSettings::from(&spec.solver);
    // The nominal posture, placed on the constraints (feet on the terrain, head at its height).
    let (x_nom, pre) = project_nominal(&p, pb, &q_nom, &settings);
    let nominal_drmsi = p.drmsi(&x_nom);
    if nominal_drmsi.is_finite() && nominal_drmsi > 0.0 {
        p.f_scale = nominal_drmsi;
    }
    let nominal = evaluate_point(&p, &x_nom);
    let solver = solver_for(method, settings.clone());
    let mut starts = Vec::new();
    let mut best: Option<SolverReport> = None;
    if let Some(st) = pre {
        let report = SolverReport {
            x: x_nom.clone(),
            status: st,
            iterations: 0,
            history: Vec::new(),
            kkt_residual: f64::NAN,
            solver: solver.name(),
        };
        starts.push(("nominal".to_string(), f64::NAN, report.status.clone()));
        best = Some(report);
    } else {
        let mut inits: Vec<(String, Vec<f64>)> = vec![("nominal".into(), x_nom.clone())];
        for (k, seed) in spec.solver.seeds.iter().enumerate() {
            let mut q = p.q_of(&x_nom);
            for (name, v) in &seed.joints {
                if let Some(i) = pb.model.joint_index(name) {
                    q[i] = *v;
                }
            }
            if let Some(h) = seed.waist_height {
                q[1] = h;
            }
            inits.push((format!("seed {k}"), p.x_of(&q)));
        }
        // Generated starts: deterministic perturbations of the nominal's actuated joints.
        let mut rng = spec.solver.start_seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut uniform = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 1..spec.solver.starts {
            let mut x = x_nom.clone();
            for (c, &i) in p.free.iter().enumerate() {
                let u = uniform();
                if pb.model.actuated[i] {
                    let (lo, hi) = (p.lower()[c], p.upper()[c]);
                    x[c] = (x[c] + spec.solver.start_spread * (2.0 * u - 1.0)).clamp(lo, hi);
                }
            }
            inits.push((format!("random {k}"), x));
        }
        // Starts are independent: each runs on its own copy of the problem (the workspaces are per copy), in
        // parallel on the current rayon pool; results are combined in start order, so the outcome does not
        // depend on the thread count.
        use rayon::prelude::*;
        let f_scale = p.f_scale;
        let runs: Vec<Result<(String, SolverReport, f64, usize)>> = inits
            .into_par_iter()
            .map(|(label, x0)| {
                let mut pk = PostureProblem::new(pb, &q_nom, fix)?;
                pk.f_scale = f_scale;
                let r = solver_for(method, settings.clone()).solve(&pk, &x0);
                let d = if matches!(r.status, SolverStatus::Infeasible { .. }) {
                    f64::NAN
                } else {
                    pk.drmsi(&r.x)
                };
                Ok((label, r, d, pk.evaluations.get()))
            })
            .collect();
        let mut best_d = f64::NAN;
        for run in runs {
            let (label, r, d, evals) = run?;
            p.evaluations.set(p.evaluations.get() + evals);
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
    }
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
    })
}

/// The optimal posture of a problem (runs the optimiser configured in its `optimize` section). An infeasible
/// or failed solve is an error here (the caller wanted a posture).
pub fn optimal_posture(problem: &Problem) -> Result<PostureSpec> {
    let o = optimize(problem, None, None)?;
    match &o.report.status {
        SolverStatus::Converged | SolverStatus::MaxIterations => Ok(crate::problem::posture::posture_from_q(
            &problem.model,
            &o.optimal.q,
            &problem.spec.posture.contacts,
        )),
        SolverStatus::Infeasible { constraint, violation } => Err(Error::Infeasible {
            file: problem.file.clone(),
            constraint: constraint.clone(),
            violation: *violation,
        }),
        SolverStatus::NumericalFailure(m) => Err(Error::Numerical(m.clone())),
    }
}
