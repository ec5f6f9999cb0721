//! The run loop: advance a [`System`] to an end time, calling observers at sample steps.
//! Observers (sampling, profiles, progress) are how output stays out of the solver; any of
//! them can stop the run.

use crate::system::{Health, System};
use std::collections::BTreeSet;

/// What an observer tells the run loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// Called at every scheduled step (and once more when the run ends early).
pub trait Observer {
    fn observe(&mut self, sys: &System) -> Control;
}

/// When to stop and when to look.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// Last step.
    pub end_step: u64,
    /// Steps at which observers are called (always includes 0 and `end_step`).
    pub steps: BTreeSet<u64>,
}

impl Schedule {
    /// Steps of `dt` to `t_end`, looking every `interval` seconds and at each of `extra` times
    /// (rounded to the nearest step).
    pub fn new(dt: f64, t_end: f64, interval: f64, extra: &[f64]) -> Schedule {
        let end_step = (t_end / dt).round() as u64;
        let every = ((interval / dt).round() as u64).max(1);
        let mut steps: BTreeSet<u64> = (0..=end_step).step_by(every as usize).collect();
        steps.insert(end_step);
        for &t in extra {
            let s = (t / dt).round() as u64;
            if s <= end_step {
                steps.insert(s);
            }
        }
        Schedule { end_step, steps }
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunEnd {
    pub steps: u64,
    pub health: Health,
    /// An observer stopped the run before the end.
    pub stopped_early: bool,
}

/// Advance `sys` through `schedule`, calling every observer at each scheduled step. An
/// unhealthy step ends the run after one last round of observers.
pub fn run(sys: &mut System, schedule: &Schedule, observers: &mut [&mut dyn Observer]) -> RunEnd {
    let mut notify = |sys: &System| {
        observers.iter_mut().fold(Control::Continue, |c, o| {
            if o.observe(sys) == Control::Stop {
                Control::Stop
            } else {
                c
            }
        })
    };
    let start = sys.step;
    let mut next = schedule.steps.range(start..).copied().peekable();
    loop {
        if next.peek() == Some(&sys.step) {
            next.next();
            if notify(sys) == Control::Stop {
                return RunEnd {
                    steps: sys.step,
                    health: sys.health,
                    stopped_early: sys.step < schedule.end_step,
                };
            }
        }
        if sys.step >= schedule.end_step {
            break;
        }
        sys.advance();
        if sys.health != Health::Ok {
            notify(sys);
            break;
        }
    }
    RunEnd {
        steps: sys.step,
        health: sys.health,
        stopped_early: false,
    }
}
