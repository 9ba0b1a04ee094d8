//! Subcommand implementations (binary only; anyhow lives here, the library returns typed errors).

pub mod analyze;
pub mod export;
pub mod import;
pub mod init;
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

/// Writes a single-file output: to standard output when `path` is absent or `-`, else through
/// `scenario::files::write_file` (atomic replacement of a regular file; a device or FIFO written through).
/// Returns whether a file (not standard output) was written.
pub fn write_output(path: Option<&std::path::Path>, text: &str) -> anyhow::Result<bool> {
    match path {
        Some(p) if p != std::path::Path::new("-") => {
            posture_opt::scenario::files::write_file(p, text.as_bytes())?;
            Ok(true)
        }
        _ => emit(text).map(|_| false),
    }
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
