//! `posture-opt schema problem|model`: prints the JSON Schema of a problem or model file.

use anyhow::Result;

/// Prints the JSON Schema of `kind` (`problem` or `model`).
pub fn run(kind: &str) -> Result<()> {
    match posture_opt::schema::schema_json(kind) {
        Some(s) => super::emit(&s),
        None => Err(posture_opt::Error::invalid("schema", kind, "expected `problem` or `model`").into()),
    }
}
