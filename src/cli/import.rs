//! `posture-opt import urdf`.

use anyhow::{anyhow, Context};
use clap::Args;
use posture_opt::model::import::{import_urdf, Axis, ImportOptions, SoleOption};
use std::path::PathBuf;

/// Arguments of `posture-opt import urdf`.
#[derive(Args, Clone, Debug)]
pub struct UrdfArgs {
    /// The URDF file (meshes are not read).
    pub urdf: PathBuf,
    /// Lock a joint at a value (rad, or m for a prismatic joint), whatever its axis; repeatable. Every joint that
    /// is not a pitch joint is locked at 0 without this.
    #[arg(long = "lock", value_name = "JOINT=VALUE")]
    pub lock: Vec<String>,
    /// Head link and optional offset in its frame, m (default: the highest link named *head*, task point on the
    /// top of its collision geometry or at its CoM).
    #[arg(long, value_name = "LINK[@X,Y,Z]")]
    pub head: Option<String>,
    /// Left foot link (default: the lowest link with y > 0).
    #[arg(long, value_name = "LINK")]
    pub left_foot: Option<String>,
    /// Right foot link (default: the lowest link with y < 0).
    #[arg(long, value_name = "LINK")]
    pub right_foot: Option<String>,
    /// Sole of both feet where their collision geometry has no box, sphere or cylinder: heel x, toe-tip x and
    /// sole z from the ankle joint, m, world-aligned.
    #[arg(long, value_name = "HEEL_X,TOE_X,Z", allow_hyphen_values = true)]
    pub sole: Option<String>,
    /// The robot's forward axis in the URDF's root frame: x, -x, y, -y, z or -z (default: detected from the soles,
    /// else x).
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    pub forward: Option<String>,
    /// The robot's up axis in the URDF's root frame (default: detected from the feet; one other than z must be
    /// stated).
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    pub up: Option<String>,
    /// Largest angle between a kept joint's axis and ±y, rad (tilts up to it are projected away and reported).
    #[arg(long, default_value_t = 1e-3)]
    pub tilt_tolerance: f64,
    /// Model name (default: the URDF's robot name).
    #[arg(long)]
    pub name: Option<String>,
    /// Output model JSON (default or `-`: standard output; the report goes to standard error).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// No report.
    #[arg(long)]
    pub quiet: bool,
}

fn numbers(s: &str, n: usize, what: &str) -> anyhow::Result<Vec<f64>> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n => Ok(v),
        _ => Err(anyhow!(posture_opt::Error::invalid(
            "command line",
            what,
            format!("expected {n} comma-separated numbers, got {s:?}")
        ))),
    }
}

/// Imports a URDF as a sagittal model file and prints what the reduction did.
pub fn urdf(a: &UrdfArgs) -> anyhow::Result<()> {
    let mut opts = ImportOptions {
        tilt_tolerance: a.tilt_tolerance,
        left_foot: a.left_foot.clone(),
        right_foot: a.right_foot.clone(),
        name: a.name.clone(),
        ..ImportOptions::default()
    };
    for (given, flag, out) in [
        (&a.forward, "--forward", &mut opts.forward),
        (&a.up, "--up", &mut opts.up),
    ] {
        if let Some(s) = given {
            *out = Some(Axis::parse(s).ok_or_else(|| {
                posture_opt::Error::invalid(
                    "command line",
                    flag,
                    format!("expected x, -x, y, -y, z or -z, got {s:?}"),
                )
            })?);
        }
    }
    for l in &a.lock {
        let (j, v) = l.split_once('=').ok_or_else(|| {
            posture_opt::Error::invalid("command line", "--lock", format!("expected JOINT=VALUE, got {l:?}"))
        })?;
        let v: f64 = v.trim().parse().map_err(|_| {
            posture_opt::Error::invalid("command line", "--lock", format!("{v:?} is not a number (rad or m)"))
        })?;
        opts.locks.push((j.trim().to_string(), v));
    }
    if let Some(h) = &a.head {
        opts.head = Some(match h.split_once('@') {
            Some((l, o)) => {
                let v = numbers(o, 3, "--head")?;
                (l.to_string(), Some([v[0], v[1], v[2]]))
            }
            None => (h.clone(), None),
        });
    }
    if let Some(s) = &a.sole {
        let v = numbers(s, 3, "--sole")?;
        opts.sole = Some(SoleOption {
            heel_x: v[0],
            toe_x: v[1],
            z: v[2],
        });
    }
    let mut imported = import_urdf(&a.urdf, &opts)?;
    posture_opt::dynamics::check_standing(&imported.model)?;
    let summary = imported.summary(posture_opt::dynamics::standing_height(&imported.model));
    imported.report.push(summary);
    let text = serde_json::to_string_pretty(&imported.spec).context("serialising the model")? + "\n";
    if !a.quiet {
        for line in &imported.report {
            eprintln!("{line}");
        }
    }
    if super::write_output(a.output.as_deref(), &text)? && !a.quiet {
        if let Some(p) = &a.output {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}
