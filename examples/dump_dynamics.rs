//! Dumps our dynamics (M, bias, ABA, point positions, CoM) of the default humanoid at 20 deterministic
//! pseudo-random states as one JSON document on stdout, for the cross-check against Pinocchio in
//! `.ci/pinocchio_check.py`.
//!
//! ```text
//! cargo run --release --quiet --example dump_dynamics [MODEL] > dyn.json
//! ```
//!
//! `MODEL` is `default` (the bundled humanoid, the default) or a model JSON path (e.g. an imported robot).
//!
//! All vectors are in our q order (= the URDF's movable-joint order, names in `joint_names`).

use posture_opt::dynamics::{aba, com, crba, kinematics, rnea, Data};
use posture_opt::Model;
use serde_json::{json, Value};

const N_STATES: usize = 20;

/// xorshift64* (no extra crates); `uniform` in [lo, hi).
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "default".into());
    let model = match Model::load(&arg) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let n = model.nv;
    let neutral = posture_opt::dynamics::neutral(&model);
    let mut data = Data::new(&model);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut states = Vec::with_capacity(N_STATES);
    for _ in 0..N_STATES {
        let mut q = vec![0.0; n];
        let mut qd = vec![0.0; n];
        let mut tau = vec![0.0; n];
        for i in 0..n {
            q[i] = if model.actuated[i] {
                rng.uniform(model.lower[i], model.upper[i])
            } else {
                // Base near the neutral stance: ±0.2 m in x/z, ±0.3 rad in pitch.
                let r = if i == 2 { 0.3 } else { 0.2 };
                neutral[i] + rng.uniform(-r, r)
            };
            qd[i] = rng.uniform(-2.0, 2.0);
            tau[i] = if model.actuated[i] {
                rng.uniform(-30.0, 30.0)
            } else {
                rng.uniform(-5.0, 5.0)
            };
        }

        let m = crba::crba(&model, &mut data, &q).clone();
        let m_rows: Vec<Vec<f64>> = (0..n).map(|r| (0..n).map(|c| m[(r, c)]).collect()).collect();
        let bias: Vec<f64> = rnea::bias(&model, &mut data, &q, &qd).iter().copied().collect();
        let qdd: Vec<f64> = aba::aba(&model, &mut data, &q, &qd, &tau, &[])
            .iter()
            .copied()
            .collect();

        kinematics::forward_kinematics(&model, &mut data, &q);
        let points: Vec<Value> = (0..model.points.len())
            .map(|p| {
                json!({
                    "name": model.points[p].name,
                    "position": data.point_position(&model, p),
                })
            })
            .collect();
        let c = com::center_of_mass(&model, &data);

        states.push(json!({
            "q": q,
            "qd": qd,
            "tau": tau,
            "M": m_rows,
            "bias": bias,
            "qdd": qdd,
            "points": points,
            "com": c,
        }));
    }
    let doc = json!({
        "model": model.name,
        "nv": n,
        "gravity": model.gravity,
        "joint_names": model.joint_name,
        "states": states,
    });
    println!("{}", serde_json::to_string_pretty(&doc).expect("JSON serialisation"));
}
