//! [`SimulationSpec::validate`]: every check of the `simulation` section, in one place.

use super::{SimulationSpec, MAX_DT, MIN_DT, MIN_OUTPUT_RATE};
use crate::error::{Error, Result};

/// `Ok` when `ok`, else an invalid-input error naming `simulation.<field>`, the value and what is allowed.
fn check(file: &str, field: &str, ok: bool, v: impl std::fmt::Debug, allowed: &str) -> Result<()> {
    Error::check(file, "simulation", field, ok, v, allowed)
}

impl SimulationSpec {
    /// Checks every field; errors name the field as `simulation.<field>`. Joint names in `control.joints` are
    /// checked against the model by [`super::controller::JointGains::new`]. Called once, where the
    /// problem file is loaded; the walk takes the section as valid.
    pub fn validate(&self, file: &str) -> Result<()> {
        let fin = |v: f64| v.is_finite();
        check(
            file,
            "dt",
            fin(self.dt) && self.dt >= MIN_DT && self.dt <= MAX_DT,
            self.dt,
            "in [1e-5, 0.002] s",
        )?;
        check(
            file,
            "duration",
            fin(self.duration) && self.duration >= 0.0,
            self.duration,
            "≥ 0 s",
        )?;
        check(
            file,
            "output_rate",
            fin(self.output_rate) && self.output_rate >= MIN_OUTPUT_RATE && self.output_rate * self.dt <= 1.0 + 1e-9,
            self.output_rate,
            "in [100, 1/dt] Hz",
        )?;
        let c = &self.contact;
        check(
            file,
            "contact.stiffness",
            fin(c.stiffness) && c.stiffness > 0.0,
            c.stiffness,
            "> 0 N/m",
        )?;
        check(
            file,
            "contact.damping",
            fin(c.damping) && c.damping >= 0.0,
            c.damping,
            "≥ 0 N·s/m",
        )?;
        check(
            file,
            "contact.friction",
            fin(c.friction) && c.friction >= 0.0,
            c.friction,
            "≥ 0",
        )?;
        check(
            file,
            "contact.tangential_stiffness",
            fin(c.tangential_stiffness) && c.tangential_stiffness > 0.0,
            c.tangential_stiffness,
            "> 0 N/m",
        )?;
        check(
            file,
            "contact.tangential_damping",
            fin(c.tangential_damping) && c.tangential_damping >= 0.0,
            c.tangential_damping,
            "≥ 0 N·s/m",
        )?;
        check(
            file,
            "contact.slip_speed",
            fin(c.slip_speed) && c.slip_speed > 0.0,
            c.slip_speed,
            "> 0 m/s",
        )?;
        if let Some(m) = c.mujoco_mass {
            check(
                file,
                "contact.mujoco_mass",
                fin(m) && m > 0.0,
                m,
                "> 0 kg, or null (half the robot)",
            )?;
        }
        let k = &self.control;
        for (name, pd) in [
            ("leg", k.leg),
            ("toe", k.toe),
            ("trunk", k.trunk),
            ("neck", k.neck),
            ("arm", k.arm),
        ] {
            check(
                file,
                &format!("control.{name}"),
                pd.iter().all(|g| fin(*g) && *g >= 0.0),
                pd,
                "[kp, kd] with both finite and ≥ 0",
            )?;
        }
        for (name, pd) in &k.joints {
            check(
                file,
                &format!("control.joints.{name}"),
                pd.iter().all(|g| fin(*g) && *g >= 0.0),
                pd,
                "[kp, kd] with both finite and ≥ 0",
            )?;
        }
        check(
            file,
            "control.servo_frequency",
            fin(k.servo_frequency) && (0.1..=20.0).contains(&k.servo_frequency),
            k.servo_frequency,
            "in [0.1, 20] Hz",
        )?;
        if let Some(g) = k.design_gain {
            check(file, "control.design_gain", fin(g) && g > 0.0, g, "> 0 N/m")?;
        }
        check(
            file,
            "gains",
            !self.gains.is_empty(),
            &self.gains,
            "a non-empty list of [k_x, k_y, k_z]",
        )?;
        for (i, g) in self.gains.iter().enumerate() {
            check(
                file,
                &format!("gains[{i}]"),
                g.iter().all(|v| fin(*v) && *v >= 0.0),
                g,
                "[k_x, k_y, k_z] with each finite and ≥ 0 N/m",
            )?;
        }
        let f = &self.fall;
        check(
            file,
            "fall.head_height_fraction",
            fin(f.head_height_fraction) && f.head_height_fraction > 0.0 && f.head_height_fraction < 1.0,
            f.head_height_fraction,
            "in (0, 1)",
        )?;
        check(
            file,
            "fall.trunk_pitch_deg",
            fin(f.trunk_pitch_deg) && f.trunk_pitch_deg > 0.0 && f.trunk_pitch_deg < 180.0,
            f.trunk_pitch_deg,
            "in (0, 180) degrees",
        )?;
        Ok(())
    }
}
