//! Where a derivation starts: knees bent by the ratio's angle (both signs per leg), and scattered starts over
//! the leg joints' bounds.

use super::{bounds, knee};
use crate::dynamics::Data;
use crate::model::Model;

/// The start of one derivation: every knee (the leg joint nearest the middle of the hip–ankle span) bent by
/// `bend` times its leg's sign, hip and ankle by −bend/2 each, all within [`bounds`].
pub(super) fn start(model: &Model, d: &Data, chains: &[Vec<usize>; 2], bend: f64, signs: [f64; 2]) -> Vec<f64> {
    let mut q = crate::dynamics::neutral(model);
    for (chain, sign) in chains.iter().zip(signs) {
        if let Some(k) = knee(model, d, chain) {
            let clamp = |i: usize, v: f64| {
                let (lo, hi) = bounds(model, i);
                v.clamp(lo, hi)
            };
            q[k] = clamp(k, sign * bend);
            q[chain[0]] = clamp(chain[0], -0.5 * q[k]);
            let a = chain[chain.len() - 1];
            q[a] = clamp(a, -0.5 * q[k]);
        }
    }
    q
}

/// Starts spread over the leg joints' bounds, tried when no structured start meets the hard tasks (limits that
/// allow only unusual legs, e.g. simple_humanoid's ankles that cannot dorsiflex).
pub(super) const SCATTERED: usize = 48;

/// The `k`-th scattered start: every leg joint at the `k`-th point of a Halton sequence (one prime base per
/// joint) over its [`bounds`], the other joints at rest. Deterministic, so a derivation is reproducible.
pub(super) fn scattered_start(model: &Model, chains: &[Vec<usize>; 2], k: usize) -> Vec<f64> {
    const PRIMES: [usize; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];
    let halton = |mut i: usize, b: usize| {
        let (mut f, mut x) = (1.0, 0.0);
        while i > 0 {
            f /= b as f64;
            x += f * (i % b) as f64;
            i /= b;
        }
        x
    };
    let mut q = crate::dynamics::neutral(model);
    for (n, &i) in chains.iter().flatten().enumerate() {
        let (lo, hi) = bounds(model, i);
        q[i] = lo + (hi - lo) * halton(k, PRIMES[n % PRIMES.len()]);
    }
    q
}
