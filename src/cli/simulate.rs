//! `posture-opt simulate` (walking simulation; see the simulator issue).

use crate::ProblemArgs;

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
}

pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let _ = posture_opt::problem::Problem::load_with(&args.problem.problem, &args.problem.set)?;
    anyhow::bail!("simulate is not implemented yet")
}
