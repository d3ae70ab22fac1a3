//! The run's progress on stderr: the binary's [`Observer`] of a suite run, a progress bar of
//! the configurations measured (drawn only on a terminal, never with `--quiet`).

use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use skelbench_suite::observer::Observer;

/// A progress bar per suite run as an [`Observer`]: a new bar when a run starts, cleared when
/// it is over (a sweep runs the suite once per sweep).
pub struct Bar {
    shown: bool,
    bar: Mutex<Option<ProgressBar>>,
}

impl Bar {
    /// Bars on stderr when `shown`, else none.
    pub fn new(shown: bool) -> Bar {
        Bar { shown, bar: Mutex::new(None) }
    }

    fn with(&self, f: impl FnOnce(&ProgressBar)) {
        // A poisoned lock (a panic while drawing) draws nothing more.
        if let Ok(guard) = self.bar.lock() {
            if let Some(bar) = guard.as_ref() {
                f(bar);
            }
        }
    }
}

impl Observer for Bar {
    fn started(&self, total: u64) {
        let bar = if self.shown { ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr()) } else { ProgressBar::hidden() };
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        if let Ok(mut guard) = self.bar.lock() {
            *guard = Some(bar);
        }
    }

    fn working_on(&self, what: &str) {
        self.with(|b| b.set_message(what.to_owned()));
    }

    fn measured(&self) {
        self.with(|b| b.inc(1));
    }

    fn finished(&self) {
        if let Some(bar) = self.bar.lock().ok().and_then(|mut g| g.take()) {
            bar.finish_and_clear();
        }
    }
}
