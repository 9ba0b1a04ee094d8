//! `posture-opt analyze`: DRMEs, ranks and DRMSI of one posture (computed by `posture_opt::scenario::analyze`).

use anyhow::Result;
use posture_opt::problem::Problem;
use posture_opt::scenario::analyze::PostureAnalysis;
pub use posture_opt::scenario::analyze::PostureChoice;

/// Loads the problem, analyses the chosen posture and prints the analysis as text or JSON.
pub fn run(args: &crate::ProblemArgs, posture: PostureChoice, as_json: bool) -> Result<()> {
    let pb = Problem::load_with(&args.problem, &args.set)?;
    let (spec, described) = posture.resolve(&pb)?;
    let a = PostureAnalysis::evaluate(&pb, spec.to_q(&pb.model), &spec.contacts)?;
    if as_json {
        return super::emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&a.json(&pb, &described))?
        ));
    }
    super::emit(&a.text(&pb, &described))
}
