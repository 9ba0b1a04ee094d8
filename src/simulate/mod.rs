//! Walking simulation: compliant ground contact with friction, joint PD + gravity compensation + visual lifting
//! (τ_h = J_hᵀ K_p δψ, Eq. 27), fixed-step integration of the floating-base model, events.
//!
//! Layers (each usable alone, each allocation-free per step after construction):
//!
//! * [`contact`]: every foot contact point (heel, ball, toe tip) against the terrain; spring–damper normal law
//!   (no pulling), elastic–plastic regularised Coulomb friction (stick spring clamped to μN, slip beyond).
//! * [`integrator`]: the plant. Drift–kick–drift leapfrog (Störmer–Verlet, forces at the half-step configuration) on the
//!   floating-base model; the articulated-body algorithm with the contact forces as external forces, and the
//!   joint-space linear terms (joint PD and the model's viscous friction) taken implicitly. See [`integrator`]
//!   for why and for the default step.
//! * [`controller`]: joint PD on the gait references, contact-consistent gravity compensation, the visual-lifting
//!   torque on the chain from the support foot to the head, torque limits.
//! * [`walk`]: a whole run (gait plan → controller → plant), sampled at the output rate with DRMSI on the
//!   current contact state into a typed [`record::WalkRecord`], events (contact changes, slips, falls) and a
//!   [`summary::WalkSummary`]; [`output`] writes them, [`metrics`] reads the comparisons' figures from them.

pub mod columns;
pub mod contact;
pub mod controller;
mod drm_cache;
pub mod engine;
pub use drm_cache::walk_cache;
pub mod integrator;
pub mod lifting;
pub mod metrics;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod output;
pub mod physics;
pub mod record;
pub mod squat;
pub mod summary;
mod validate;
pub mod walk;
pub mod walk_controller;
mod walk_loop;
mod walk_state;

use crate::gait::GaitSpec;
use crate::manipulability::IndexSettings;
use crate::model::Model;
use crate::terrain::TerrainSpec;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Smallest integration step, s (`simulation.dt ≥ 1e-5`).
pub const MIN_DT: f64 = 1e-5;
/// Largest integration step, s (`simulation.dt ≤ 2e-3`).
pub const MAX_DT: f64 = 2e-3;
/// Slowest output rate, Hz (`simulation.output_rate ≥ 100`).
pub const MIN_OUTPUT_RATE: f64 = 100.0;

/// What a walk reads: the model, the terrain, the DRMSI settings, the gait and simulation sections (validated)
/// and the problem's file name for errors. `Problem::walk_inputs` borrows them from a loaded problem.
#[derive(Clone, Copy, Debug)]
pub struct WalkInputs<'a> {
    /// The robot (floating base with feet and a head).
    pub model: &'a Model,
    /// The ground.
    pub terrain: &'a TerrainSpec,
    /// DRM / DRMSI settings of the sampled DRMSI.
    pub index: &'a IndexSettings,
    /// The `gait` section.
    pub gait: &'a GaitSpec,
    /// The `simulation` section.
    pub simulation: &'a SimulationSpec,
    /// The problem file's name, for errors.
    pub file: &'a str,
    /// DRM workspaces of the walk's contact states to start from ([`walk_cache`], shared by every
    /// walk of one problem: each walk clones them instead of building its own); `None` builds them per walk.
    pub drm: Option<&'a crate::manipulability::DrmCache>,
}

/// The paper's three visual-lifting gain sets K_p = diag[k_x, k_y, k_z], N/m (Section 5, Fig. 9).
pub const PAPER_GAINS: [[f64; 3]; 3] = [[20.0, 290.0, 1000.0], [20.0, 290.0, 1050.0], [20.0, 290.0, 1100.0]];

/// The `simulation` section. Every field is optional; the defaults are documented per field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SimulationSpec {
    /// Integration step, s. Default 1e-4 (10 kHz), chosen for accuracy with a margin of 2: with the default
    /// contact (k = 1e6 N/m, c = 2000 N·s/m per point) the even-ground walk gives the same head error and ZMP
    /// margin to three digits at 1e-4 and 2e-4 s, loses 3 % of its ZMP margin at 3e-4 s and 40 % at 5e-4 s
    /// (contact transients), and stumbles at 1e-3 s (measured). Passive flight conserves energy to 1e-6 at 1e-4.
    /// Must be in [1e-5, 2e-3].
    pub dt: f64,
    /// Simulated time, s. 0 (default): the whole gait (initial stand, every step, final stand). Must be ≥ 0, with
    /// duration / dt ≤ 1e7 integration steps and the sampled series (duration × output_rate samples) estimated
    /// under 512 MiB per walk (`problem::bounds`).
    pub duration: f64,
    /// Output rate of the CSV time series and of the DRMSI sampling, Hz. Default 200. Must be in [100, 1/dt].
    pub output_rate: f64,
    /// Ground contact model.
    pub contact: ContactSpec,
    /// Joint PD gains and the other controller settings.
    pub control: ControlSpec,
    /// Visual-lifting gain sets K_p = diag[k_x, k_y, k_z] on the head position error, N/m. A run is made for each
    /// unless `--gain` picks one; at most 100 sets, no two equal. Default: the paper's [20, 290, 1000], [20, 290, 1050], [20, 290, 1100]. In the
    /// sagittal plane only k_x and k_z act; k_y (lateral) has no effect and is only echoed. Each ≥ 0.
    pub gains: Vec<[f64; 3]>,
    /// Fall detection.
    pub fall: FallSpec,
}

impl SimulationSpec {
    /// The design lifting gain k_z* (N/m): `control.design_gain`, else the median k_z of `gains` (the lower
    /// middle one for an even count).
    pub fn design_gain_z(&self) -> f64 {
        if let Some(k) = self.control.design_gain {
            return k;
        }
        let mut kz: Vec<f64> = self.gains.iter().map(|g| g[2]).collect();
        kz.sort_by(f64::total_cmp);
        kz.get(kz.len().saturating_sub(1) / 2).copied().unwrap_or(0.0)
    }
}

impl Default for SimulationSpec {
    fn default() -> Self {
        SimulationSpec {
            dt: 1e-4,
            duration: 0.0,
            output_rate: 200.0,
            contact: ContactSpec::default(),
            control: ControlSpec::default(),
            gains: PAPER_GAINS.to_vec(),
            fall: FallSpec::default(),
        }
    }
}

/// The `simulation.contact` section: one compliant contact per foot point (heel, ball, toe tip).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal stiffness k per contact point, N/m. Default 1e6: the whole standing weight (630 N) on one point
    /// compresses it 0.63 mm, so penetration stays well under 2 mm in walking. Must be > 0.
    pub stiffness: f64,
    /// Normal damping c per contact point, N·s/m: N = max(0, k·d + c·ḋ) (no pulling). Default 2000 (damping
    /// ratio ≈ 1 for a 1 kg foot on one point, ≈ 0.3 for the robot on six). Must be ≥ 0.
    pub damping: f64,
    /// Coulomb friction coefficient μ: |F_t| ≤ μ·N always. Default 0.8. Must be ≥ 0.
    pub friction: f64,
    /// Tangential (stick) stiffness, N/m: while sticking the point is held to its anchor by a spring–damper; when
    /// that force would exceed μN it is clamped to μN and the anchor slides (slip). Default 1e6. Must be > 0.
    pub tangential_stiffness: f64,
    /// Tangential damping, N·s/m. Default 2000. Must be ≥ 0.
    pub tangential_damping: f64,
    /// A contact point slips when its tangential speed exceeds this, m/s. Default 0.01. Must be > 0.
    pub slip_speed: f64,
    /// MuJoCo engine only (`--engine mujoco`): the mass, kg, with which MuJoCo's `solref` (an acceleration law in
    /// the contact's constraint space) is matched to `stiffness` and `damping`, a parameter our contact model
    /// does not have. Default (null): half the robot's mass. Must be > 0. `.ci/compare_engines.sh` reports the
    /// engines' comparison over 8 kg, the default and 128 kg.
    pub mujoco_mass: Option<f64>,
}

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            stiffness: 1e6,
            damping: 2000.0,
            friction: 0.8,
            tangential_stiffness: 1e6,
            tangential_damping: 2000.0,
            slip_speed: 0.01,
            mujoco_mass: None,
        }
    }
}

/// Joint PD gains `[kp, kd]` (N·m/rad, N·m·s/rad) for one joint group.
pub type Pd = [f64; 2];

/// The `simulation.control` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ControlSpec {
    /// Leg joints (hips, knees, ankles: the actuated ancestors of the feet). Default [3000, 100].
    pub leg: Pd,
    /// Toe joints. Default [200, 2].
    pub toe: Pd,
    /// Trunk joints (actuated ancestors of the head other than the neck). Default [3000, 100].
    pub trunk: Pd,
    /// Neck (the head's joint). Default [300, 5].
    pub neck: Pd,
    /// Every other joint (shoulders, elbows, wrists). Default [300, 5].
    pub arm: Pd,
    /// Per-joint overrides by joint name, `[kp, kd]`.
    pub joints: BTreeMap<String, Pd>,
    /// Clamp every actuated torque to the model's `effort`. Default true.
    pub torque_limits: bool,
    /// Feed-forward torque (see [`controller`]). Default `inverse_dynamics`.
    pub feedforward: Feedforward,
    /// Controller mode. Default `visual_lifting`: compliant leg servos, Eq. 27 carries a share of the weight
    /// and the lifting gains set the head height, see [`lifting`]. `tracking`: stiff joint PD + the plan's
    /// feed-forward hold the head; the lifting force is below 1 % of the weight and the gain sets cannot differ.
    pub mode: ControlMode,
    /// `visual_lifting` only: the servo model's vertical natural frequency f_s, Hz. The leg servos are modelled
    /// as a compliant leg (stiff joint position servos, soft along the leg's squat direction only, see
    /// [`squat`]) whose vertical stiffness at the head is k_s = m (2π f_s)², m the robot's mass: the robot
    /// standing on its servos alone would bob vertically at f_s. Default 1.0 Hz (k_s = 2535 N/m for the 64.2 kg
    /// humanoid): the order of the paper's lifting gains (k_z = 1000–1100 N/m, a lifting-only frequency of
    /// 0.63 Hz), which Eq. 27 needs to matter (δz ≈ F / (k_s + k_z)); a compliant, torque-controlled humanoid, not
    /// a stiff position-servoed one. Not fixed by the paper: `study` sweeps it (`study.servo_frequencies`) and
    /// the README's verdicts are given over ×0.5 … ×2 of k_s. Must be in [0.1, 20] Hz.
    pub servo_frequency: f64,
    /// `visual_lifting` only: the lifting gain k_z* (N/m) at which the designed posture is the loaded
    /// equilibrium. The weight is shared by the servo and the lifting as springs in parallel at the head, so
    /// the lifting carries F* = m g k_z* / (k_s + k_z*) at the design; the plan's feed-forward carries the rest
    /// (its torques minus J_hᵀ (0, F*)) and the lifting setpoint ψ_d sits F*/k_z* above the designed head.
    /// Default (absent): the median k_z of `simulation.gains` (1050 N/m for the paper's sets). Must be > 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design_gain: Option<f64>,
}

/// The controller mode (`simulation.control.mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControlMode {
    /// Stiff joint PD on the references plus the feed-forward on every joint, visual lifting on top (inert).
    Tracking,
    /// Compliant leg servos on the posture's references, the plan's feed-forward less the design lifting force,
    /// τ_h = J_hᵀ K_p δψ carrying its share of the weight (see [`lifting`]). Default.
    #[default]
    VisualLifting,
}

impl ControlMode {
    /// The setting's spelling (`tracking`, `visual_lifting`).
    pub fn name(self) -> &'static str {
        match self {
            ControlMode::Tracking => "tracking",
            ControlMode::VisualLifting => "visual_lifting",
        }
    }
}

/// The controller's feed-forward torque.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Feedforward {
    /// Contact-consistent inverse dynamics of the planned motion plus its viscous friction (computed with the
    /// plan). Default.
    #[default]
    InverseDynamics,
    /// Gravity compensation at the current posture, contact-consistent with the planned load weights.
    Gravity,
    /// None (PD and visual lifting only).
    None,
}

impl Default for ControlSpec {
    fn default() -> Self {
        ControlSpec {
            leg: [3000.0, 100.0],
            toe: [200.0, 2.0],
            trunk: [3000.0, 100.0],
            neck: [300.0, 5.0],
            arm: [300.0, 5.0],
            joints: BTreeMap::new(),
            torque_limits: true,
            feedforward: Feedforward::InverseDynamics,
            mode: ControlMode::VisualLifting,
            servo_frequency: 1.0,
            design_gain: None,
        }
    }
}

/// The `simulation.fall` section. A fall is any non-foot body touching the terrain, the head below
/// `head_height_fraction` of its standing height above the terrain, or |trunk pitch| above `trunk_pitch_deg`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct FallSpec {
    /// Default 0.7. Must be in (0, 1).
    pub head_height_fraction: f64,
    /// Default 45°. Must be in (0, 180).
    pub trunk_pitch_deg: f64,
    /// Stop the run at a fall. Default true.
    pub stop: bool,
}

impl Default for FallSpec {
    fn default() -> Self {
        FallSpec {
            head_height_fraction: 0.7,
            trunk_pitch_deg: 45.0,
            stop: true,
        }
    }
}
