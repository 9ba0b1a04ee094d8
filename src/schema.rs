//! JSON Schemas of the problem and model files, generated from the spec types ([`crate::problem::ProblemSpec`],
//! [`crate::model::ModelSpec`]) with schemars; shipped as `schemas/problem.schema.json` and
//! `schemas/model.schema.json` (kept in sync by `tests/schema.rs`). They check the structure, the types and the
//! field names; ranges and cross-field rules are checked by the loaders.

/// The schema of `kind` (`problem` or `model`) as pretty JSON with a trailing newline; `None` for another kind.
pub fn schema_json(kind: &str) -> Option<String> {
    let s = match kind {
        "problem" => schemars::schema_for!(crate::problem::ProblemSpec),
        "model" => schemars::schema_for!(crate::model::ModelSpec),
        _ => return None,
    };
    serde_json::to_string_pretty(&s).ok().map(|t| t + "\n")
}
