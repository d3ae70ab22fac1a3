//! The run's progress on stderr: the binary's [`Observer`] of a suite run, a progress bar of
//! the configurations measured (drawn only on a terminal, never with `--quiet`).

use std::cell::RefCell;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use skelbench_suite::observer::Observer;

/// A progress bar per suite run as an [`Observer`]: a new bar when a run starts, cleared when
/// it is over (a sweep runs the suite once per sweep).
pub struct Bar {
    shown: bool,
    bar: RefCell<Option<ProgressBar>>,
}

impl Bar {
    /// Bars on stderr when `shown`, else none.
    pub fn new(shown: bool) -> Bar {
        Bar { shown, bar: RefCell::new(None) }
    }

    fn with(&self, f: impl FnOnce(&ProgressBar)) {
        if let Some(bar) = self.bar.borrow().as_ref() {
            f(bar);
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
        *self.bar.borrow_mut() = Some(bar);
    }

    fn working_on(&self, what: &str) {
        self.with(|b| b.set_message(what.to_owned()));
    }

    fn measured(&self) {
        self.with(|b| b.inc(1));
    }

    fn finished(&self) {
        if let Some(bar) = self.bar.borrow_mut().take() {
            bar.finish_and_clear();
        }
    }
}
