//! Progress display: one bar per run with an ETA when stderr is a terminal, nothing otherwise.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use sph_core::run::{Control, Observer};
use sph_core::System;
use std::io::IsTerminal;

/// The progress display of a command.
pub struct Progress {
    multi: MultiProgress,
    enabled: bool,
}

impl Progress {
    /// Bars on stderr if it is a terminal and `quiet` is false; hidden otherwise.
    pub fn new(quiet: bool) -> Self {
        let enabled = !quiet && std::io::stderr().is_terminal();
        let target = if enabled {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        Progress {
            multi: MultiProgress::with_draw_target(target),
            enabled,
        }
    }

    /// A hidden display (for tests and libraries).
    pub fn hidden() -> Self {
        Progress {
            multi: MultiProgress::with_draw_target(ProgressDrawTarget::hidden()),
            enabled: false,
        }
    }

    /// A bar over `steps` time steps.
    pub fn bar(&self, name: &str, steps: u64) -> Bar {
        let pb = if self.enabled {
            self.multi.add(ProgressBar::new(steps))
        } else {
            ProgressBar::hidden()
        };
        pb.set_style(
            ProgressStyle::with_template("{prefix:>24} [{bar:30}] {percent:>3}% t={msg} eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        pb.set_prefix(name.to_string());
        Bar { pb }
    }

    /// The overall bar of a study: finished members out of `n`, with an ETA.
    pub fn overall(&self, name: &str, n: u64) -> Overall {
        let pb = if self.enabled {
            self.multi.insert(0, ProgressBar::new(n))
        } else {
            ProgressBar::hidden()
        };
        pb.set_style(
            ProgressStyle::with_template("{prefix:>24} [{bar:30}] {pos}/{len} members, eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        pb.set_prefix(name.to_string());
        Overall { pb }
    }

    /// Print a line without tearing the bars.
    pub fn println(&self, line: &str) {
        if self.enabled {
            let _ = self.multi.println(line);
        } else {
            eprintln!("{line}");
        }
    }
}

/// One run's bar.
pub struct Bar {
    pb: ProgressBar,
}

impl Bar {
    /// An observer that moves the bar to the run's step.
    pub fn observer(&self) -> BarObserver {
        BarObserver {
            pb: self.pb.clone(),
        }
    }

    /// Move the bar to `step` (for loops that step a system themselves).
    pub fn set(&self, step: u64) {
        if step.is_multiple_of(1000) {
            self.pb.set_position(step);
        }
    }

    pub fn finish(&self) {
        self.pb.finish_and_clear();
    }
}

pub struct BarObserver {
    pb: ProgressBar,
}

impl Observer for BarObserver {
    fn observe(&mut self, sys: &System) -> Control {
        self.pb.set_position(sys.step);
        self.pb.set_message(format!("{:.1} s", sys.time()));
        Control::Continue
    }
}

/// A study's overall bar.
pub struct Overall {
    pb: ProgressBar,
}

impl Overall {
    pub fn inc(&self) {
        self.pb.inc(1);
    }

    pub fn finish(&self) {
        self.pb.finish_and_clear();
    }
}
