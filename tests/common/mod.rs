//! Shared test helpers: a deterministic PRNG and random states.
#![allow(dead_code)]

use posture_opt::Model;

/// xorshift64* — deterministic, dependency-free.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// A random configuration inside the joint limits (base within ±0.5 m, ±0.5 rad around standing).
pub fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    let mut q = posture_opt::dynamics::neutral(model);
    for i in 0..model.nv {
        if model.actuated[i] {
            q[i] = rng.uniform(model.lower[i], model.upper[i]);
        } else {
            q[i] += rng.uniform(-0.5, 0.5);
        }
    }
    q
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// Fixed-base serial chain hanging down from the origin: link k has length `l[k]`, mass `m[k]`, CoM at `c[k]`
/// below its joint and rotational inertia `i[k]` about the CoM.
pub fn pendulum_json(l: &[f64], m: &[f64], c: &[f64], i: &[f64]) -> String {
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for k in 0..l.len() {
        bodies.push(format!(
            r#"{{"name": "link{k}", "length": {}, "mass": {}, "com": [0, {}], "inertia": {}, "tip": [0, {}]}}"#,
            l[k], m[k], -c[k], i[k], -l[k]
        ));
        let parent = if k == 0 {
            "world".to_string()
        } else {
            format!("link{}", k - 1)
        };
        let origin = if k == 0 { 0.0 } else { -l[k - 1] };
        joints.push(format!(
            r#"{{"name": "j{k}", "parent": "{parent}", "child": "link{k}", "origin": [0, {origin}], "lower": -10, "upper": 10, "effort": 100}}"#
        ));
    }
    format!(
        r#"{{"name": "pendulum", "base": {{"type": "fixed"}}, "bodies": [{}], "joints": [{}]}}"#,
        bodies.join(","),
        joints.join(",")
    )
}
pub mod toy_urdf;
