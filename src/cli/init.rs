//! `posture-opt init ROBOT.json [--terrain flat|ladder] [-o PROBLEM.json]`: a starter problem for a robot.

use anyhow::Result;
use clap::Args;
use posture_opt::scenario::init::{starter, StarterTerrain};
use std::path::{Path, PathBuf};

/// Arguments of `init`.
#[derive(Args)]
pub struct InitArgs {
    /// The robot's model file (e.g. written by `posture-opt import urdf`).
    pub model: PathBuf,
    /// The ground: `flat` or `ladder` (the bundled ladder scaled to the robot).
    #[arg(long, default_value = "flat")]
    pub terrain: String,
    /// Where to write the problem (default: standard output); the model path in it is relative to its folder.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// Writes the starter problem and prints what was derived for it (to standard error).
pub fn run(a: &InitArgs) -> Result<()> {
    let terrain = StarterTerrain::parse(&a.terrain)?;
    let dir = a
        .output
        .as_deref()
        .and_then(Path::parent)
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let model_ref = relative(&a.model, dir);
    let s = starter(&a.model, &model_ref, dir, terrain)?;
    let wrote = super::write_output(a.output.as_deref(), &s.json)?;
    for line in &s.derived {
        eprintln!("derived: {line}");
    }
    match &a.output {
        // `-o -` printed it; a device or FIFO was written through: nothing there to solve.
        Some(p) if wrote && std::fs::metadata(p).is_ok_and(|m| m.is_file()) => {
            eprintln!("wrote {} (run: posture-opt solve {})", p.display(), p.display())
        }
        Some(p) if wrote => eprintln!("wrote {}", p.display()),
        _ => {}
    }
    Ok(())
}

/// `path` as seen from the folder `dir` (`..` steps up to their common folder), or absolute when they share no
/// folder.
fn relative(path: &Path, dir: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (p, d) = (abs(path), abs(dir));
    let common = p.components().zip(d.components()).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return p.display().to_string();
    }
    let mut out = PathBuf::new();
    for _ in d.components().skip(common) {
        out.push("..");
    }
    for c in p.components().skip(common) {
        out.push(c);
    }
    out.display().to_string()
}
