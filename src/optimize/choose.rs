//! The optimum chosen among the starts by a test the optimiser cannot see (the gait planner's, in the
//! scenario layer): the feasible start of highest DRMSI that the test accepts.

use super::point::evaluate_point;
use super::run::Optimization;
use super::sqp;
use super::status::SolverStatus;

/// What [`Optimization::choose`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Choice {
    /// The accepted start's label (`None`: no start passed; the optimum is left as it was).
    pub accepted: Option<String>,
    /// Every start tested and refused, best DRMSI first: (label, final DRMSI, why).
    pub rejected: Vec<(String, f64, String)>,
    /// The waist-height bound (m) the optimum was re-solved with when no start was accepted (set by the caller
    /// that tightened it, e.g. `Problem::optimize_walkable`).
    pub waist_bound: Option<f64>,
}

impl Optimization {
    /// Makes the feasible start of highest final DRMSI that `accept(q)` takes (q in model order) the optimum,
    /// testing the starts best first (the first on ties) and stopping at the first taken: `optimal`, `report`
    /// and its KKT residual then describe that start. When none is taken the optimum is unchanged.
    pub fn choose(&mut self, accept: &mut dyn FnMut(&[f64]) -> Result<(), String>) -> Choice {
        let mut order: Vec<usize> = (0..self.starts.len())
            .filter(|&k| {
                let (_, d, status) = &self.starts[k];
                d.is_finite() && !matches!(status, SolverStatus::Infeasible { .. }) && k < self.finals.len()
            })
            .collect();
        order.sort_by(|&a, &b| self.starts[b].1.total_cmp(&self.starts[a].1));
        let mut choice = Choice::default();
        for k in order {
            let x = self.finals[k].x.clone();
            let q = self.problem.q_of(&x);
            let label = self.starts[k].0.clone();
            match accept(&q) {
                Ok(()) => {
                    if self.finals[k].x != self.report.x {
                        self.report = self.finals[k].clone();
                        self.report.kkt_residual = sqp::kkt_residual(&self.problem, &x);
                        self.optimal = evaluate_point(&self.problem, &x);
                    }
                    choice.accepted = Some(label);
                    break;
                }
                Err(why) => choice.rejected.push((label, self.starts[k].1, why)),
            }
        }
        choice
    }
}
