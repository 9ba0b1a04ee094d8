//! The problem loader on arbitrary bytes: a problem or a typed error, never a panic, an abort or a hang. A loaded
//! problem is also projected to its nominal (the analyze pipeline's first step). Errors must be input (2) or
//! infeasible (3) or numerical (4), never I/O: nothing is read from disk but the bundled model.
#![no_main]

use libfuzzer_sys::fuzz_target;
use posture_opt::problem::Problem;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Problem::from_json("fuzz.json", text, None) {
        Ok(pb) => {
            if let Err(e) = posture_opt::optimize::nominal(&pb.optimize_inputs()) {
                assert!(matches!(e.exit_code(), 2..=4), "{e}");
            }
        }
        Err(e) => assert!(matches!(e.exit_code(), 1..=2), "{e}"),
    }
});
