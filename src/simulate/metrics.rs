//! The quantities that comparisons read from a walk, defined once, and their numerical noise.
//!
//! A comparison of two walks (two gain sets, two rises, nominal vs optimal) is only meaningful where the
//! difference exceeds what the integration itself changes: [`measure`] reruns the same walk at dt/2 and takes,
//! per quantity, |Q(dt) − Q(dt/2)| as its noise. Two values are *distinguishable* when their difference
//! exceeds the sum of their noises ([`distinguishable`]).

use super::walk::{self, WalkResult};
use super::WalkInputs;
use crate::error::Result;
use crate::gait::plan::GaitPlan;
use serde::{Deserialize, Serialize};

/// Start and end of the paper's Fig. 10 window, s.
pub const PAPER_WINDOW: [f64; 2] = [2.5, 3.5];

/// The floating base's vertical joint (its q is the waist, i.e. base origin, height), m.
const BASE_Z: &str = "base_z";

/// A metric read back from JSON: `null` is NaN (serde_json writes a NaN metric, e.g. a surface-contact mean of a
/// walk without surface contact, as `null`; `study merge` read such a shard back as an error).
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// What a comparison reads from one walk. "Surface contact" samples are those of single support with the support
/// foot flat (surface state) and the other foot in the air, the paper's instants (a)-5 … of Fig. 9.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WalkMetrics {
    /// Mean DRMSI over every sample with a contact state.
    #[serde(deserialize_with = "nan_if_null")]
    pub drmsi_mean: f64,
    /// Mean DRMSI over the surface-contact samples.
    #[serde(deserialize_with = "nan_if_null")]
    pub drmsi_surface_mean: f64,
    /// Mean DRMSI over the surface-contact samples in the paper's 2.5–3.5 s window ([`PAPER_WINDOW`]).
    #[serde(deserialize_with = "nan_if_null")]
    pub drmsi_window_surface_mean: f64,
    /// Mean head sag below the designed head (planned − actual head-tip height, positive when the head is
    /// low) over the surface-contact samples, m. The lifting error is this plus the setpoint's offset
    /// (the record's `head_setpoint_offset`), and k_z times that is the lifting force.
    #[serde(deserialize_with = "nan_if_null")]
    pub head_sag_surface_mean: f64,
    /// Mean waist height (base origin, the hip point) above the support foot's ball over the surface-contact
    /// samples, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub waist_height_surface_mean: f64,
    /// RMS of the head-tip position error over every sample, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub head_error_rms: f64,
    /// Smallest ZMP margin inside the support interval, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub zmp_margin_min: f64,
}

/// The metrics by name, in table/CSV order, with their unit (the names are the CSV column names).
pub const FIELDS: [(&str, &str); 7] = [
    ("drmsi_mean", ""),
    ("drmsi_surface_mean", ""),
    ("drmsi_window_surface_mean", ""),
    ("head_sag_surface_mean_m", "m"),
    ("waist_height_surface_mean_m", "m"),
    ("head_error_rms_m", "m"),
    ("zmp_margin_min_m", "m"),
];

impl WalkMetrics {
    /// The values in [`FIELDS`] order.
    pub fn values(&self) -> [f64; 7] {
        [
            self.drmsi_mean,
            self.drmsi_surface_mean,
            self.drmsi_window_surface_mean,
            self.head_sag_surface_mean,
            self.waist_height_surface_mean,
            self.head_error_rms,
            self.zmp_margin_min,
        ]
    }

    /// From values in [`FIELDS`] order.
    pub fn from_values(v: [f64; 7]) -> WalkMetrics {
        WalkMetrics {
            drmsi_mean: v[0],
            drmsi_surface_mean: v[1],
            drmsi_window_surface_mean: v[2],
            head_sag_surface_mean: v[3],
            waist_height_surface_mean: v[4],
            head_error_rms: v[5],
            zmp_margin_min: v[6],
        }
    }
}

/// A walk's metrics and their noise (each |Q(dt) − Q(dt/2)|, same units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// The metrics at the problem's dt.
    pub value: WalkMetrics,
    /// |Q(dt) − Q(dt/2)| per metric.
    pub noise: WalkMetrics,
}

/// Mean over the finite values (NaN when there are none).
fn mean(v: impl Iterator<Item = f64>) -> f64 {
    walk::Stat::of(v).mean
}

impl WalkMetrics {
    /// Reads the metrics from a walk's record and summary.
    pub fn of(r: &WalkResult) -> WalkMetrics {
        let surface: Vec<bool> = (0..r.record.len()).map(|i| r.record.surface_contact(i)).collect();
        WalkMetrics::over(r, &surface)
    }

    /// The metrics with the surface-contact samples given by `surface` (one flag per sample of `r`'s record;
    /// [`measure`] passes the dt run's to the dt/2 run, so that both means are over the same instants).
    pub fn over(r: &WalkResult, surface: &[bool]) -> WalkMetrics {
        let rec = &r.record;
        let base_z = rec.joints.iter().position(|j| j == BASE_Z);
        // The ball point of each foot: the first named `r_…ball` / `right…ball` (and `l_`, `left`), the
        // bundled and the imported models' names.
        let ball = |prefixes: [&str; 2]| {
            rec.points
                .iter()
                .position(|p| prefixes.iter().any(|x| p.starts_with(x)) && p.ends_with("ball"))
        };
        let balls = [ball(["r_", "right"]), ball(["l_", "left"])];
        let ball_z = |i: usize| balls[rec.meta[i].support.index()].map_or(f64::NAN, |p| rec.contact(i, p)[1]);
        let waist_z = |i: usize| base_z.map_or(f64::NAN, |k| rec.q(i)[k]);
        let surface: Vec<usize> = (0..rec.len()).filter(|&i| surface[i]).collect();
        let at = |i: usize| rec.scalars(i);
        let in_window = |i: usize| (PAPER_WINDOW[0]..=PAPER_WINDOW[1]).contains(&rec.t[i]);
        WalkMetrics {
            drmsi_mean: r.summary.drmsi.all.mean,
            drmsi_surface_mean: mean(surface.iter().map(|&i| at(i).drmsi)),
            drmsi_window_surface_mean: mean(surface.iter().filter(|&&i| in_window(i)).map(|&i| at(i).drmsi)),
            head_sag_surface_mean: mean(surface.iter().map(|&i| at(i).head_err[1])) - rec.head_setpoint_offset,
            waist_height_surface_mean: mean(surface.iter().map(|&i| waist_z(i) - ball_z(i))),
            head_error_rms: r.summary.head_error_rms,
            zmp_margin_min: r.summary.zmp_margin_min,
        }
    }

    /// |self − other|, field by field.
    pub fn abs_diff(&self, o: &WalkMetrics) -> WalkMetrics {
        let (a, b) = (self.values(), o.values());
        WalkMetrics::from_values(std::array::from_fn(|k| (a[k] - b[k]).abs()))
    }
}

/// Runs the walk at the inputs' dt and again at dt/2 (same plan, same gain) and returns the dt run with its
/// metrics and their noise.
pub fn measure(
    inputs: &WalkInputs,
    plan: &GaitPlan,
    gain: [f64; 3],
    progress: &mut dyn FnMut(f64, f64),
) -> Result<(WalkResult, Measured)> {
    let r = walk::run(inputs, plan, gain, progress)?;
    let mut half_sim = inputs.simulation.clone();
    half_sim.dt *= 0.5;
    let half = WalkInputs {
        simulation: &half_sim,
        ..*inputs
    };
    let r2 = walk::run(&half, plan, gain, &mut |_, _| {})?;
    let value = WalkMetrics::of(&r);
    // The dt run's surface-contact instants, where the two runs share their output times (they do unless one
    // stopped early): a sample that changes contact state between dt and dt/2 would otherwise move a mean by
    // more than the integration error itself.
    let same_times =
        r.record.len() == r2.record.len() && r.record.t.iter().zip(&r2.record.t).all(|(a, b)| (a - b).abs() < 1e-9);
    let half_metrics = if same_times {
        let surface: Vec<bool> = (0..r.record.len()).map(|i| r.record.surface_contact(i)).collect();
        WalkMetrics::over(&r2, &surface)
    } else {
        WalkMetrics::of(&r2)
    };
    let noise = value.abs_diff(&half_metrics);
    Ok((r, Measured { value, noise }))
}

/// Whether two values with their noises differ by more than the noises together (NaN: not distinguishable).
pub fn distinguishable(a: f64, noise_a: f64, b: f64, noise_b: f64) -> bool {
    (a - b).abs() > noise_a + noise_b
}
