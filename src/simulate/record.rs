//! The typed walk record: every output sample of a run as column vectors, the one source the CSV writer
//! ([`super::output`]), the summary ([`super::metrics`], [`super::lifting::surface_means`]) and the report's walk
//! series read. Nothing is looked up by column name: the CSV column names are derived from it, never parsed.
//!
//! All buffers are reserved up front by [`WalkRecord::with_capacity`], so pushing a sample inside the walk loop
//! does not allocate. The record survives JSON bit for bit (study shards): every `f64` column is stored as its
//! `f64::to_bits`, so NaN (no contact state, no DRMSI) is safe too.

use super::contact::FootState;
use crate::dynamics::contact::{Contact, Side};
use crate::gait::plan::Phase;
use serde::{Deserialize, Serialize};

/// Non-numeric data of one output sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleMeta {
    /// Foot contact states, `[right, left]` (index = `Side::index()`).
    pub states: [FootState; 2],
    /// The DRM contact state (support first).
    pub contacts: [Option<Contact>; 2],
    /// Gait phase of the plan at that time.
    pub phase: Phase,
    /// Plan step index (0 during the initial stand).
    pub step: usize,
    /// The plan's support foot.
    pub support: Side,
}

/// The fixed-size numeric quantities of one output sample (world frame, sagittal plane x forward, z up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SampleScalars {
    /// ZMP as the centre of pressure of the contact forces on the plane `zmp_plane_z`, m.
    pub zmp_x: f64,
    /// ZMP from the model's momentum rate (RNEA with the simulated accelerations), m.
    pub zmp_momentum_x: f64,
    /// The plan's ZMP reference, m.
    pub zmp_ref_x: f64,
    /// Height of the plane the ZMP is taken on (terrain under the support ankle), m.
    pub zmp_plane_z: f64,
    /// Support interval along x, m (NaN without contact).
    pub support_min_x: f64,
    /// Support interval along x, m (NaN without contact).
    pub support_max_x: f64,
    /// Distance of the CoP inside the support interval, m.
    pub zmp_margin: f64,
    /// Centre of mass (x, z), m.
    pub com: [f64; 2],
    /// Head tip ψ (x, z), m.
    pub head: [f64; 2],
    /// Head-tip reference ψ_d (x, z), m.
    pub head_ref: [f64; 2],
    /// Head error δψ = ψ_d − ψ (x, z) as the controller sees it (Eq. 27), m.
    pub head_err: [f64; 2],
    /// DRMSI on the current contact state (NaN without contact).
    pub drmsi: f64,
}

/// One walk's output samples as column vectors, all indexed by sample (`q`, `v`, `tau` and `contact` with a
/// fixed stride per sample).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WalkRecord {
    /// Joint names in model (URDF) order, base first: the `q_`/`qd_` columns.
    pub joints: Vec<String>,
    /// Names of the actuated joints, in model order: the `tau_` columns.
    pub actuated: Vec<String>,
    /// Foot contact point names (heel, ball, toe tip; right foot first): the `<point>_x/_z/_fx/_fz` columns.
    pub points: Vec<String>,
    /// Sample time, s.
    #[serde(with = "bits")]
    pub t: Vec<f64>,
    /// Joint positions q, `joints.len()` per sample (m or rad).
    #[serde(with = "bits")]
    pub q: Vec<f64>,
    /// Joint velocities q̇, `joints.len()` per sample (m/s or rad/s).
    #[serde(with = "bits")]
    pub v: Vec<f64>,
    /// Applied torques of the actuated joints, `actuated.len()` per sample, N·m.
    #[serde(with = "bits")]
    pub tau: Vec<f64>,
    /// Per contact point `[x, z, fx, fz]` (position m, force on the robot N, world), `points.len()` per sample.
    #[serde(with = "bits")]
    pub contact: Vec<f64>,
    /// The fixed-size quantities, one per sample, stored flat ([`SCALARS`] values each).
    #[serde(with = "bits")]
    scalars: Vec<f64>,
    /// The non-numeric data, one per sample.
    pub meta: Vec<SampleMeta>,
    /// How far the lifting setpoint ψ_d sits above the planned (designed) head, m (the `head_ref_z` column is
    /// ψ_d; 0 in `tracking` mode): the head task's error is `head_err_z` − this.
    #[serde(default)]
    pub head_setpoint_offset: f64,
}

/// Number of `f64` values in one [`SampleScalars`].
pub const SCALARS: usize = 16;

/// CSV column names of [`SampleScalars`], in their order.
pub const SCALAR_COLUMNS: [&str; SCALARS] = [
    "zmp_x",
    "zmp_momentum_x",
    "zmp_ref_x",
    "zmp_plane_z",
    "support_min_x",
    "support_max_x",
    "zmp_margin",
    "com_x",
    "com_z",
    "head_x",
    "head_z",
    "head_ref_x",
    "head_ref_z",
    "head_err_x",
    "head_err_z",
    "drmsi",
];

impl SampleScalars {
    /// The values in [`SCALAR_COLUMNS`] order.
    pub fn to_array(&self) -> [f64; SCALARS] {
        [
            self.zmp_x,
            self.zmp_momentum_x,
            self.zmp_ref_x,
            self.zmp_plane_z,
            self.support_min_x,
            self.support_max_x,
            self.zmp_margin,
            self.com[0],
            self.com[1],
            self.head[0],
            self.head[1],
            self.head_ref[0],
            self.head_ref[1],
            self.head_err[0],
            self.head_err[1],
            self.drmsi,
        ]
    }

    fn from_slice(v: &[f64]) -> SampleScalars {
        SampleScalars {
            zmp_x: v[0],
            zmp_momentum_x: v[1],
            zmp_ref_x: v[2],
            zmp_plane_z: v[3],
            support_min_x: v[4],
            support_max_x: v[5],
            zmp_margin: v[6],
            com: [v[7], v[8]],
            head: [v[9], v[10]],
            head_ref: [v[11], v[12]],
            head_err: [v[13], v[14]],
            drmsi: v[15],
        }
    }
}

/// The numeric state of one sample as the walk loop pushes it.
pub struct SampleState<'a> {
    /// Time, s.
    pub t: f64,
    /// Joint positions (nv).
    pub q: &'a [f64],
    /// Joint velocities (nv).
    pub v: &'a [f64],
    /// Every joint's torque (nv); only the actuated ones are kept.
    pub tau: &'a [f64],
    /// Which joints are actuated (nv).
    pub actuated: &'a [bool],
}

impl WalkRecord {
    /// An empty record for `samples` samples: every buffer reserved, so [`WalkRecord::push`] does not allocate.
    pub fn with_capacity(joints: Vec<String>, actuated: Vec<String>, points: Vec<String>, samples: usize) -> Self {
        let (nq, na, np) = (joints.len(), actuated.len(), points.len());
        WalkRecord {
            t: Vec::with_capacity(samples),
            q: Vec::with_capacity(samples * nq),
            v: Vec::with_capacity(samples * nq),
            tau: Vec::with_capacity(samples * na),
            contact: Vec::with_capacity(samples * np * 4),
            scalars: Vec::with_capacity(samples * SCALARS),
            meta: Vec::with_capacity(samples),
            joints,
            actuated,
            points,
            head_setpoint_offset: 0.0,
        }
    }

    /// Appends one sample; `contact` yields `[x, z, fx, fz]` per contact point.
    pub fn push(
        &mut self,
        state: &SampleState,
        contact: impl Iterator<Item = [f64; 4]>,
        scalars: &SampleScalars,
        meta: SampleMeta,
    ) {
        self.t.push(state.t);
        self.q.extend_from_slice(state.q);
        self.v.extend_from_slice(state.v);
        for (j, tau) in state.tau.iter().enumerate() {
            if state.actuated[j] {
                self.tau.push(*tau);
            }
        }
        for c in contact {
            self.contact.extend_from_slice(&c);
        }
        self.scalars.extend_from_slice(&scalars.to_array());
        self.meta.push(meta);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Joint positions of sample `i` (model order).
    pub fn q(&self, i: usize) -> &[f64] {
        let n = self.joints.len();
        &self.q[i * n..(i + 1) * n]
    }

    /// Joint velocities of sample `i` (model order).
    pub fn v(&self, i: usize) -> &[f64] {
        let n = self.joints.len();
        &self.v[i * n..(i + 1) * n]
    }

    /// Actuated torques of sample `i`, N·m.
    pub fn tau(&self, i: usize) -> &[f64] {
        let n = self.actuated.len();
        &self.tau[i * n..(i + 1) * n]
    }

    /// Contact point `p` of sample `i`: `[x, z, fx, fz]` (m, N, world).
    pub fn contact(&self, i: usize, p: usize) -> [f64; 4] {
        let k = (i * self.points.len() + p) * 4;
        [
            self.contact[k],
            self.contact[k + 1],
            self.contact[k + 2],
            self.contact[k + 3],
        ]
    }

    /// The fixed-size quantities of sample `i`.
    pub fn scalars(&self, i: usize) -> SampleScalars {
        SampleScalars::from_slice(&self.scalars[i * SCALARS..(i + 1) * SCALARS])
    }

    /// One fixed-size quantity over every sample (`f` picks it).
    pub fn series(&self, f: impl Fn(&SampleScalars) -> f64) -> Vec<f64> {
        (0..self.len()).map(|i| f(&self.scalars(i))).collect()
    }

    /// Whether sample `i` is a surface-contact instant: single support with the support foot flat (surface state)
    /// and the other foot in the air (the paper's instants (a)-5 … of Fig. 9).
    pub fn surface_contact(&self, i: usize) -> bool {
        let m = &self.meta[i];
        let s = m.support.index();
        m.phase == Phase::Single && m.states[s] == FootState::Surface && m.states[1 - s] == FootState::None
    }

    /// The numeric CSV column names, in the order [`WalkRecord::numeric_row`] gives the values: `t`, `q_<joint>`,
    /// `qd_<joint>`, `tau_<actuated joint>`, `<point>_x/_z/_fx/_fz`, then [`SCALAR_COLUMNS`].
    pub fn column_names(&self) -> Vec<String> {
        let mut c = vec!["t".to_string()];
        c.extend(self.joints.iter().map(|j| format!("q_{j}")));
        c.extend(self.joints.iter().map(|j| format!("qd_{j}")));
        c.extend(self.actuated.iter().map(|j| format!("tau_{j}")));
        for p in &self.points {
            c.extend(["x", "z", "fx", "fz"].map(|s| format!("{p}_{s}")));
        }
        c.extend(SCALAR_COLUMNS.map(String::from));
        c
    }

    /// The numeric values of sample `i`, in [`WalkRecord::column_names`] order.
    pub fn numeric_row(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        let np = self.points.len() * 4;
        std::iter::once(self.t[i])
            .chain(self.q(i).iter().copied())
            .chain(self.v(i).iter().copied())
            .chain(self.tau(i).iter().copied())
            .chain(self.contact[i * np..(i + 1) * np].iter().copied())
            .chain(self.scalars[i * SCALARS..(i + 1) * SCALARS].iter().copied())
    }
}

impl Serialize for FootState {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for FootState {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        [
            FootState::None,
            FootState::Heel,
            FootState::Toe,
            FootState::Surface,
            FootState::Slip,
        ]
        .into_iter()
        .find(|s| s.name() == name)
        .ok_or_else(|| serde::de::Error::custom(format!("unknown foot state {name:?}")))
    }
}

/// `Vec<f64>` as the `f64::to_bits` of its values (exact, NaN-safe JSON).
mod bits {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.to_bits()))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<u64>::deserialize(d)?.into_iter().map(f64::from_bits).collect())
    }
}
