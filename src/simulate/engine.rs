//! Which engine walks a robot (`simulate --engine`): ours ([`super::walk::run`] on [`super::physics::Native`]) or
//! MuJoCo's (`simulate::mujoco`, cargo feature `mujoco`). Above both, so that neither engine depends on the choice.

/// Which engine walks the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// Our simulator ([`super::physics::Native`]).
    PostureOpt,
    /// MuJoCo 3.17 on the exported robot (`simulate::mujoco`, cargo feature `mujoco`).
    Mujoco,
}

impl Engine {
    /// `posture-opt` (also `native`) or `mujoco`; anything else is invalid input naming `--engine`.
    pub fn parse(s: &str) -> crate::error::Result<Self> {
        match s {
            "posture-opt" | "native" => Ok(Engine::PostureOpt),
            "mujoco" => Ok(Engine::Mujoco),
            _ => Err(crate::error::Error::invalid(
                "(command line)",
                "--engine",
                format!("expected posture-opt or mujoco (got {s:?})"),
            )),
        }
    }

    /// The engine's name in outputs (the summary's `engine`, the comparison's `engine` column).
    pub fn name(self) -> &'static str {
        match self {
            Engine::PostureOpt => "posture-opt",
            Engine::Mujoco => "mujoco",
        }
    }

    /// This build has the engine; else [`crate::error::Error::Unavailable`] (exit 5) saying how to get it.
    pub fn check_available(self) -> crate::error::Result<()> {
        if self == Engine::PostureOpt || cfg!(feature = "mujoco") {
            Ok(())
        } else {
            Err(crate::error::Error::Unavailable(
                "the MuJoCo engine (--engine mujoco): rebuild with `--features mujoco` and MUJOCO_DYNAMIC_LINK_DIR = \
                 the folder of libmujoco.so 3.17.0 (PyPI's mujoco==3.17.0 wheel; see .ci/compare_engines.sh)"
                    .into(),
            ))
        }
    }

    /// One walk on this engine ([`super::walk::run`] or `simulate::mujoco::run`). Errors
    /// ([`crate::error::Error::Unavailable`], exit 5) for MuJoCo in a build without the feature `mujoco`.
    pub fn run(
        self,
        inputs: &super::WalkInputs,
        plan: &crate::gait::plan::GaitPlan,
        gain: [f64; 3],
        progress: &mut dyn FnMut(f64, f64),
    ) -> crate::error::Result<super::walk::WalkResult> {
        match self {
            Engine::PostureOpt => super::walk::run(inputs, plan, gain, progress),
            #[cfg(feature = "mujoco")]
            Engine::Mujoco => super::mujoco::run(inputs, plan, gain, progress),
            #[cfg(not(feature = "mujoco"))]
            Engine::Mujoco => Err(self
                .check_available()
                .err()
                .unwrap_or(crate::error::Error::Unavailable("the MuJoCo engine".into()))),
        }
    }
}
