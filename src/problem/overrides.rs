//! Loading a problem after `--set` overrides, with errors that point into the user's file: a parse error the
//! original file already has is reported with the original's line and column; one that only the overrides cause
//! names the `--set` instead of a position in the internal one-line copy. A `--set` value that is valid JSON of
//! the wrong type where the field is a string (`--set name=true`) is taken as the string.

use super::{apply_override, Problem};
use crate::error::{Error, Result};
use std::path::Path;

/// The serde field path (`optimize.seeds[0].waist_height`) that a dotted `--set` path
/// (`optimize.seeds.0.waist_height`) addresses.
pub fn field_path(set_path: &str) -> String {
    let mut out = String::new();
    for k in set_path.split('.') {
        if !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()) {
            out.push_str(&format!("[{k}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(k);
        }
    }
    out
}

/// Removes serde_json's ` at line L column C` from a message.
pub fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) if message[i..].contains(" column ") => message[..i].to_string(),
        _ => message.to_string(),
    }
}

pub(super) fn from_overridden(
    file: &str,
    text: &str,
    mut doc: serde_json::Value,
    overrides: &[String],
    dir: Option<&Path>,
) -> Result<Problem> {
    let mut as_string = vec![false; overrides.len()];
    loop {
        let (field, message) = match Problem::from_json(file, &doc.to_string(), dir) {
            Ok(mut p) => {
                p.overrides = overrides.to_vec();
                return Ok(p);
            }
            Err(Error::Parse { field, message, .. }) => (field, message),
            Err(e) => return Err(e),
        };
        let set_of = |field: &str| {
            overrides.iter().rposition(|o| {
                let p = field_path(o.split_once('=').map_or(o.as_str(), |(p, _)| p));
                field == p || field.starts_with(&format!("{p}.")) || field.starts_with(&format!("{p}["))
            })
        };
        // `--set name=true` where `name` is a string: take the value as written.
        if message.contains("expected a string") {
            if let Some(k) = set_of(&field).filter(|&k| !as_string[k]) {
                as_string[k] = true;
                let (p, v) = overrides[k].split_once('=').unwrap_or((&overrides[k], ""));
                let quoted = serde_json::Value::String(v.to_string()).to_string();
                apply_override(&mut doc, &format!("{p}={quoted}"))
                    .map_err(|m| Error::invalid(file, format!("--set {}", overrides[k]), m))?;
                continue;
            }
        }
        // The same fault in the user's own file: report it there, with its line and column.
        if let Err(Error::Parse {
            field: f0, message: m0, ..
        }) = Problem::from_json(file, text, dir)
        {
            if f0 == field && set_of(&field).is_none() {
                return Err(Error::Parse {
                    file: file.to_string(),
                    field: f0,
                    message: m0,
                });
            }
        }
        let by = match set_of(&field) {
            Some(k) => format!(" (value from --set {})", overrides[k]),
            None => " (after the --set overrides)".to_string(),
        };
        return Err(Error::Parse {
            file: file.to_string(),
            field,
            message: format!("{}{by}", strip_position(&message)),
        });
    }
}
