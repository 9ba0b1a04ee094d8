//! A spinner on stderr that appears only if the work takes longer than a second (and not with `--quiet`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// A running spinner; [`Progress::finish`] clears it.
pub struct Progress {
    done: Arc<AtomicBool>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl Progress {
    /// Starts a spinner showing `message` (none when `quiet`).
    pub fn start(message: &str, quiet: bool) -> Progress {
        let done = Arc::new(AtomicBool::new(false));
        if quiet {
            return Progress { done, handle: None };
        }
        let d = done.clone();
        let msg = message.to_string();
        let handle = std::thread::spawn(move || {
            let t0 = std::time::Instant::now();
            while t0.elapsed() < Duration::from_secs(1) {
                if d.load(Ordering::SeqCst) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let bar = indicatif::ProgressBar::new_spinner();
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            bar.set_message(msg);
            bar.enable_steady_tick(Duration::from_millis(100));
            while !d.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(20));
            }
            bar.finish_and_clear();
        });
        Progress {
            done,
            handle: Some(handle),
        }
    }

    /// Stops and clears the spinner.
    pub fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        self.done.store(true, Ordering::SeqCst);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop();
    }
}
