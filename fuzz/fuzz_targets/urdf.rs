//! The URDF importer on arbitrary bytes, as `posture-opt import urdf` runs it (import, then the standing check): a
//! model or an input error (exit 2), never a panic, an abort, a stack overflow or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use posture_opt::model::import::{import_urdf_str, ImportOptions};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let r = import_urdf_str("fuzz.urdf", text, &ImportOptions::default())
        .and_then(|imp| posture_opt::dynamics::check_standing(&imp.model));
    if let Err(e) = r {
        assert_eq!(e.exit_code(), 2, "{e}");
    }
});
