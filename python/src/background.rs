//! Long calls (solve, simulate, study, report) run on a worker thread while the calling thread waits without
//! the GIL, waking every 50 ms to let Python handle signals: Ctrl-C raises `KeyboardInterrupt` at once. The
//! library has no cancellation hook inside one optimisation, walk or study grid, so an interrupted worker runs
//! to the end of its current unit in the background and its result is dropped; [`Cancel::check`] stops it at
//! the next unit boundary, in particular before anything is written to disk.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

/// Set when the caller gave up (Ctrl-C); the work checks it between units.
#[derive(Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// `Err(KeyboardInterrupt)` once the caller has given up (the error is never seen: the caller returned).
    pub fn check(&self) -> PyResult<()> {
        if self.0.load(Ordering::Relaxed) {
            return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"));
        }
        Ok(())
    }
}

/// Runs `work` on a worker thread; the GIL is released while waiting and signals are checked every 50 ms.
pub fn run<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce(&Cancel) -> PyResult<T> + Send + 'static,
{
    let cancel = Cancel::default();
    let (tx, rx) = mpsc::channel();
    // A Mutex makes the receiver Sync, as the detached closure (which borrows it) must be.
    let rx = std::sync::Mutex::new(rx);
    let c = cancel.clone();
    std::thread::Builder::new()
        .name("posture-opt".into())
        .spawn(move || {
            let _ = tx.send(work(&c));
        })
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    loop {
        match py.detach(|| {
            let rx = rx.lock().unwrap_or_else(|p| p.into_inner());
            rx.recv_timeout(Duration::from_millis(50))
        }) {
            Ok(r) => return r,
            Err(RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    cancel.0.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "the worker thread stopped without a result (a panic in the library)",
                ))
            }
        }
    }
}
