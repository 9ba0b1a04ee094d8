//! Subcommand implementations (binary only; anyhow lives here, the library returns typed errors).

pub mod analyze;
pub mod export;
pub mod import;
pub mod model_show;
pub mod progress;
pub mod schema;
pub mod simulate;
pub mod solve;
pub mod study;

/// Exit code of an error: the library's own classification, or 1 for anything else.
pub fn exit_code(e: &anyhow::Error) -> i32 {
    e.chain()
        .find_map(|c| c.downcast_ref::<posture_opt::Error>())
        .map(|e| e.exit_code())
        .unwrap_or(1)
}

/// Writes `contents` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &std::path::Path, contents: &[u8]) -> anyhow::Result<()> {
    Ok(posture_opt::scenario::files::write_atomic(path, contents)?)
}

/// Writes command output to stdout; a closed pipe (`| head`) ends the output quietly instead of panicking.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}
