//! `posture-opt` command line: parse arguments into validated options, then run one function per subcommand.
//! Exit codes: 0 success, 1 I/O or internal failure, 2 invalid input (file, field and allowed values named),
//! 3 infeasible problem, 4 numerical failure.

mod cli;

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "posture-opt",
    version,
    about = "Humanoid walking-posture design by the DRMSI index (Shen et al.)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// A problem file and `--set` overrides, shared by every problem command.
#[derive(Args, Clone, Debug)]
pub struct ProblemArgs {
    /// Problem file (JSON).
    pub problem: PathBuf,
    /// Override a field of the problem file by its dotted JSON path, e.g. `--set terrain.rise=0.02`
    /// (repeatable; echoed in the outputs).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect a model.
    Model {
        #[command(subcommand)]
        action: ModelAction,
    },
    /// DRMEs, ranks and the DRMSI of a posture (the paper's Section 3).
    Analyze {
        #[command(flatten)]
        problem: ProblemArgs,
        /// `nominal` (the file's posture projected onto the constraints: feet on the terrain, head at its target),
        /// `file` (the file's posture as written), `optimal` (the optimiser's) or a posture JSON file.
        #[arg(long, default_value = "nominal")]
        posture: String,
        /// Print JSON (q in URDF joint order, frames, every ellipse) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Maximise DRMSI under the head task, ZMP, foot-placement and joint-limit constraints; compare nominal and
    /// optimal postures and write summary.json.
    Solve(cli::solve::SolveArgs),
    /// Optimal DRMSI as a function of one fixed variable (e.g. the waist height), as CSV.
    Sweep(cli::solve::SweepArgs),
    /// Simulate walking with visual lifting on the terrain and write a CSV time series, events and a summary.
    Simulate(cli::simulate::SimulateArgs),
    /// Run the file's `study` grid (gain sets × ladder rises × postures × fields) in parallel; one CSV row per run.
    Study(cli::study::StudyArgs),
    /// Print the JSON Schema of a problem or a model file (`problem` or `model`), for editors and checkers.
    Schema {
        /// `problem` or `model`.
        #[arg(value_parser = ["problem", "model"])]
        kind: String,
    },
    /// Write a complete, commented starter problem for a robot (contacts only: the posture is derived).
    Init(cli::init::InitArgs),
    /// Import a robot into our model format.
    Import {
        #[command(subcommand)]
        format: ImportFormat,
    },
    /// Export a model to another format.
    Export {
        #[command(subcommand)]
        format: ExportFormat,
    },
}

#[derive(Subcommand)]
enum ModelAction {
    /// Table of bodies and joints with totals (mass, standing height).
    Show {
        /// `default` (the bundled humanoid) or a model JSON path.
        #[arg(default_value = "default")]
        model: String,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum ImportFormat {
    /// A URDF humanoid, by exact sagittal reduction: pitch joints (axis ±y) kept, every other joint locked and
    /// folded, bodies merged (mass, CoM, I_yy). Writes model JSON.
    Urdf(cli::import::UrdfArgs),
}

#[derive(Subcommand)]
enum ExportFormat {
    /// URDF (joint order = q order; planar base as base_x, base_z, base_pitch).
    Urdf {
        #[arg(default_value = "default")]
        model: String,
        /// Output file (default or `-`: standard output); an existing device or FIFO is written through.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// MuJoCo MJCF, ready to simulate: planar base joints, damping, armature, motors with the effort limits, a
    /// floor and sphere geoms at every foot contact point.
    Mjcf {
        #[arg(default_value = "default")]
        model: String,
        /// Output file (default or `-`: standard output); an existing device or FIFO is written through.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Last guard only: every input error is a typed error (exit 2); a panic is a bug, reported as such (exit 4).
    match std::panic::catch_unwind(move || run(cli)) {
        Ok(code) => code,
        Err(_) => {
            eprintln!(
                "error: internal error (a bug in posture-opt, not in your input); please report it with the command \
                 line and the input files"
            );
            ExitCode::from(4)
        }
    }
}

fn run(cli: Cli) -> ExitCode {
    let result = match cli.command {
        Command::Model {
            action: ModelAction::Show { model, json },
        } => cli::model_show::run(&model, json),
        Command::Analyze { problem, posture, json } => match cli::analyze::PostureChoice::parse(&posture) {
            Ok(p) => cli::analyze::run(&problem, p, json),
            Err(e) => Err(e.into()),
        },
        Command::Solve(args) => cli::solve::solve(&args),
        Command::Sweep(args) => cli::solve::sweep(&args),
        Command::Simulate(args) => cli::simulate::run(&args),
        Command::Study(args) => cli::study::run(&args),
        Command::Schema { kind } => cli::schema::run(&kind),
        Command::Init(args) => cli::init::run(&args),
        Command::Import {
            format: ImportFormat::Urdf(args),
        } => cli::import::urdf(&args),
        Command::Export {
            format: ExportFormat::Urdf { model, output },
        } => cli::export::urdf(&model, output.as_deref()),
        Command::Export {
            format: ExportFormat::Mjcf { model, output },
        } => cli::export::mjcf(&model, output.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = cli::exit_code(&e);
            eprintln!("error: {e:#}");
            ExitCode::from(code as u8)
        }
    }
}
