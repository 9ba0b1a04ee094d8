//! The model loader on arbitrary bytes: a model or an input error (exit 2), never a panic, an abort or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use posture_opt::model::Model;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Model::from_json("fuzz.json", text) {
        Ok(m) => {
            let _ = posture_opt::dynamics::check_standing(&m);
        }
        Err(e) => assert_eq!(e.exit_code(), 2, "{e}"),
    }
});
