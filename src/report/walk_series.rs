//! The report's walk series: one simulated walk's time series, built from the simulator's typed record
//! ([`WalkSeries::from_record`]) or from a sample table of named columns ([`WalkSeries::from_table`], for tables
//! from elsewhere).

use crate::dynamics::contact::{Contact, ContactKind};
use crate::error::{Error, Result};
use crate::simulate::record::WalkRecord;

/// The foot-state code of surface contact (0 none, 1 heel, 2 toe, 3 surface, 4 slip).
const SURFACE_STATE: u8 = 3;

/// Time series of one simulated walk. All vectors indexed like `t`.
#[derive(Clone, Debug, Default)]
pub struct WalkSeries {
    /// Legend label, e.g. "optimal, Kp = diag[20, 290, 1050]".
    pub label: String,
    /// "nominal" or "optimal".
    pub posture: String,
    /// Visual-lifting gain diagonal K_p.
    pub gain: [f64; 3],
    /// Ladder rise of this run, m (Fig. 12).
    pub rise: f64,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// DRMSI at each sample.
    pub drmsi: Vec<f64>,
    /// Support foot in surface contact at that sample.
    pub surface_contact: Vec<bool>,
    /// Head-tip height, m.
    pub head_z: Vec<f64>,
    /// Head height error against the designed head (planned − actual head z; from a record, the lifting
    /// setpoint's offset taken out), m.
    pub head_error: Vec<f64>,
    /// ZMP x, m.
    pub zmp_x: Vec<f64>,
    /// Support polygon min along x, m.
    pub support_min: Vec<f64>,
    /// Support polygon max along x, m.
    pub support_max: Vec<f64>,
    /// Contact state per foot: 0 none, 1 heel, 2 toe, 3 surface, 4 slip.
    pub contact_right: Vec<u8>,
    /// Contact state of the left foot (same codes).
    pub contact_left: Vec<u8>,
    /// (t s, q, contacts) for snapshot figures and the GIF.
    pub snapshots: Vec<(f64, Vec<f64>, Vec<Contact>)>,
    /// (t s, q, contacts) at every surface-contact instant (first sample of each run of `surface_contact`), for
    /// the Fig. 9 analogue.
    pub contact_snapshots: Vec<(f64, Vec<f64>, Vec<Contact>)>,
    /// The walk's mean DRMSI over all its samples as the simulator's summary reports it (None: the figures
    /// average the finite samples of `drmsi` themselves).
    pub drmsi_mean: Option<f64>,
    /// Numerical noise of that mean (e.g. |mean at dt − mean at dt/2|), drawn as an error bar when given.
    pub drmsi_noise: Option<f64>,
    /// The walk metrics' mean DRMSI over its surface-contact samples in the paper's 2.5–3.5 s window (the number
    /// the Fig. 10 claim and the study table give), when known: `drmsi_time` shows it instead of recomputing it.
    pub window_surface_mean: Option<f64>,
    /// How the walk went (steps, fall, slips, head error), when its summary is known: figures mark a degraded
    /// walk ([`super::truth::degraded_mark`]).
    pub health: Option<super::truth::Health>,
}

impl WalkSeries {
    /// Mean DRMSI over all samples: [`WalkSeries::drmsi_mean`] if given, else the mean of the finite samples.
    pub fn mean_drmsi(&self) -> Option<f64> {
        self.drmsi_mean.filter(|m| m.is_finite()).or_else(|| {
            let v: Vec<f64> = self.drmsi.iter().copied().filter(|d| d.is_finite()).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        })
    }
}

/// A walk's sample table as the simulator keeps it (`WalkResult::columns` / `rows`), plus what is not numeric.
#[derive(Clone, Copy, Debug)]
pub struct SampleTable<'a> {
    /// Column names: `t`, `q_<joint>` for every joint in model order, `zmp_x`, `support_min_x`, `support_max_x`,
    /// `head_z`, `head_err_z`, `drmsi` (others are ignored; all but `t` and `drmsi` optional).
    pub columns: &'a [String],
    /// Row-major samples, `columns.len()` values each.
    pub rows: &'a [f64],
    /// Foot states per sample, `[right, left]` (index = `Side::index()`), coded 0 none, 1 heel, 2 toe, 3 surface, 4 slip (may be empty).
    pub feet: &'a [[u8; 2]],
    /// DRM contact state per sample, support foot first (may be empty: then no snapshots and no surface marks).
    pub contacts: &'a [Vec<Contact>],
    /// Snapshot spacing, s (snapshots need the `q_` columns and `contacts`); 0 for none.
    pub snapshot_dt: f64,
}

impl WalkSeries {
    /// Builds a series from a sample table. Errors name the missing column or the inconsistent length.
    pub fn from_table(
        label: &str,
        posture: &str,
        gain: [f64; 3],
        rise: f64,
        model: &crate::model::Model,
        table: &SampleTable,
    ) -> Result<WalkSeries> {
        let file = "walk sample table";
        let nc = table.columns.len();
        if nc == 0 || table.rows.len() % nc != 0 {
            return Err(Error::invalid(
                file,
                "rows",
                format!("{} values do not fill rows of {nc} columns", table.rows.len()),
            ));
        }
        let n = table.rows.len() / nc;
        for (name, len) in [("feet", table.feet.len()), ("contacts", table.contacts.len())] {
            if len != 0 && len != n {
                return Err(Error::invalid(file, name, format!("{len} entries for {n} samples")));
            }
        }
        let col = |name: &str| table.columns.iter().position(|c| c == name);
        let series = |name: &str| -> Vec<f64> {
            col(name)
                .map(|k| (0..n).map(|i| table.rows[i * nc + k]).collect())
                .unwrap_or_default()
        };
        let required = |name: &str| -> Result<Vec<f64>> {
            col(name)
                .map(|k| (0..n).map(|i| table.rows[i * nc + k]).collect())
                .ok_or_else(|| Error::invalid(file, "columns", format!("no `{name}` column")))
        };
        let t = required("t")?;
        let drmsi = required("drmsi")?;
        let qcols: Option<Vec<usize>> = model.joint_name.iter().map(|j| col(&format!("q_{j}"))).collect();
        let q_of = |i: usize| -> Option<Vec<f64>> {
            qcols
                .as_ref()
                .map(|qc| qc.iter().map(|&k| table.rows[i * nc + k]).collect())
        };
        let surface_contact = surface_runs(table.feet, table.contacts);
        let snapshots = snapshots(&t, &q_of, table.contacts, table.snapshot_dt);
        let contact_snapshots = contact_snapshots(&t, &q_of, table.contacts, &surface_contact);
        Ok(WalkSeries {
            label: label.to_string(),
            posture: posture.to_string(),
            gain,
            rise,
            drmsi,
            surface_contact,
            head_z: series("head_z"),
            head_error: series("head_err_z"),
            zmp_x: series("zmp_x"),
            support_min: series("support_min_x"),
            support_max: series("support_max_x"),
            contact_right: table.feet.iter().map(|f| f[0]).collect(),
            contact_left: table.feet.iter().map(|f| f[1]).collect(),
            snapshots,
            contact_snapshots,
            drmsi_mean: None,
            drmsi_noise: None,
            window_surface_mean: None,
            health: None,
            t,
        })
    }
}

impl WalkSeries {
    /// Builds a series from the simulator's typed record (`snapshot_dt`: snapshot spacing, s; 0 for none).
    pub fn from_record(
        label: &str,
        posture: &str,
        gain: [f64; 3],
        rise: f64,
        rec: &WalkRecord,
        snapshot_dt: f64,
    ) -> WalkSeries {
        let feet: Vec<[u8; 2]> = rec
            .meta
            .iter()
            .map(|m| [m.states[0] as u8, m.states[1] as u8])
            .collect();
        let contacts: Vec<Vec<Contact>> = rec
            .meta
            .iter()
            .map(|m| m.contacts.iter().flatten().copied().collect())
            .collect();
        let q_of = |i: usize| Some(rec.q(i).to_vec());
        let surface_contact = surface_runs(&feet, &contacts);
        WalkSeries {
            label: label.to_string(),
            posture: posture.to_string(),
            gain,
            rise,
            drmsi: rec.series(|s| s.drmsi),
            snapshots: snapshots(&rec.t, &q_of, &contacts, snapshot_dt),
            contact_snapshots: contact_snapshots(&rec.t, &q_of, &contacts, &surface_contact),
            surface_contact,
            head_z: rec.series(|s| s.head[1]),
            head_error: rec.series(|s| s.head_err[1] - rec.head_setpoint_offset),
            zmp_x: rec.series(|s| s.zmp_x),
            support_min: rec.series(|s| s.support_min_x),
            support_max: rec.series(|s| s.support_max_x),
            contact_right: feet.iter().map(|f| f[0]).collect(),
            contact_left: feet.iter().map(|f| f[1]).collect(),
            drmsi_mean: None,
            drmsi_noise: None,
            window_surface_mean: None,
            health: None,
            t: rec.t.clone(),
        }
    }
}

/// A snapshot `(t, q, contacts)`.
type Snapshot = (f64, Vec<f64>, Vec<Contact>);

/// Snapshots every `dt` s from the first sample with a contact state (samples without one, e.g. before the
/// first contact detection, are skipped); none when `dt` is 0, there are no contact states or no q.
fn snapshots(t: &[f64], q_of: &dyn Fn(usize) -> Option<Vec<f64>>, contacts: &[Vec<Contact>], dt: f64) -> Vec<Snapshot> {
    let mut out = Vec::new();
    let wanted = dt > 0.0 && !contacts.is_empty();
    if !wanted {
        return out;
    }
    let mut next = f64::NEG_INFINITY;
    for i in 0..t.len() {
        if t[i] + 1e-9 >= next && !contacts[i].is_empty() {
            let Some(q) = q_of(i) else { return out };
            out.push((t[i], q, contacts[i].clone()));
            next = t[i] + dt;
        }
    }
    out
}

/// Support foot (first DRM contact) in surface contact, and that foot's own state surface when states are
/// given. The sample where the support passes to the other foot counts as not in contact, so that every new
/// support foot's surface contact starts a run (its first sample is an instant marked in Fig. 10).
fn surface_runs(feet: &[[u8; 2]], contacts: &[Vec<Contact>]) -> Vec<bool> {
    let support = |i: usize| contacts.get(i).and_then(|c| c.first().copied());
    (0..contacts.len())
        .map(|i| {
            let Some(c) = support(i) else { return false };
            let own = feet.get(i).is_none_or(|f| f[c.side.index()] == SURFACE_STATE);
            let switched = i > 0 && support(i - 1).is_some_and(|p| p.side != c.side);
            c.kind == ContactKind::Surface && own && !switched
        })
        .collect()
}

/// `(t, q, contacts)` at every surface-contact instant (first sample of each run of `surface`).
fn contact_snapshots(
    t: &[f64],
    q_of: &dyn Fn(usize) -> Option<Vec<f64>>,
    contacts: &[Vec<Contact>],
    surface: &[bool],
) -> Vec<Snapshot> {
    (0..surface.len())
        .filter(|&i| surface[i] && (i == 0 || !surface[i - 1]))
        .map_while(|i| q_of(i).map(|q| (t[i], q, contacts[i].clone())))
        .collect()
}
