//! Running cases: one run with its recorder and progress bar, and ensembles of runs in
//! parallel (rayon, one run per task; a run's own passes are gathers in a fixed order, so its
//! record is bit-identical whatever the thread count). A run that panics or blows up is recorded as diverged; the rest of the
//! ensemble keeps its finished work.

use super::progress::Progress;
use crate::records::{
    Case, Machine, Outcome, Perf, Provenance, Replay, RunReport, REPLAY_STEPS, SCHEMA_VERSION,
};
use rayon::prelude::*;
use sph_core::diagnostics::{
    self, assess, Divergence, DriftCriterion, Profile, Sample, Snapshot, Watch,
};
use sph_core::run::{run, Control, Observer, Schedule};
use sph_core::scene::{fluid_layout, layout_stats};
use sph_core::system::Health;
use sph_core::{ConfigError, RunConfig, System};
use std::time::{Duration, Instant};

/// What to run and what to record.
#[derive(Clone, Debug)]
pub struct CaseSpec {
    pub name: String,
    pub config: RunConfig,
    pub t_end: f64,
    pub sample_interval: f64,
    /// Times at which whole velocity profiles are kept.
    pub profile_times: Vec<f64>,
    /// Times at which particle positions are kept.
    pub snapshot_times: Vec<f64>,
    pub drift: DriftCriterion,
    /// End the run once the detector confirms a drift (to save the night in studies).
    pub stop_on_drift: bool,
}

/// Output that watches runs besides their records (ParaView snapshots, for one): asked for
/// an observer per run, its time left out of the run's
/// measured speed. A write error does not stop the run; the sink reports it afterwards.
pub trait Sink: Sync {
    /// Check its own parameters before anything runs.
    fn validate(&self) -> Result<(), ConfigError>;
    /// The steps, besides the recorder's, at which it observes a run ending at `end_step`.
    fn steps(&self, end_step: u64) -> Vec<u64>;
    /// Its observer of the run `name`.
    fn start<'a>(&'a self, name: &str, end_step: u64) -> Box<dyn SinkRun + 'a>;
}

/// A sink's observer of one run.
pub trait SinkRun: Observer {
    /// After the run (also one that diverged): the last state and whatever closes the output.
    fn finish(&mut self, sys: &System);
    /// Record that finishing failed in a way `finish` could not report (a panic).
    fn failed(&mut self, msg: &str);
    /// Time spent writing.
    fn elapsed(&self) -> Duration;
}

impl CaseSpec {
    pub fn new(name: impl Into<String>, config: RunConfig, t_end: f64) -> Self {
        CaseSpec {
            name: name.into(),
            config,
            t_end,
            sample_interval: 0.1,
            profile_times: Vec::new(),
            snapshot_times: Vec::new(),
            drift: DriftCriterion::for_scene(config.scene.kind),
            stop_on_drift: false,
        }
    }

    /// Check the configuration and the run's own parameters.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.config.validate()?;
        self.drift.validate()?;
        let bad = |field, value: f64, allowed| ConfigError {
            field,
            value: value.to_string(),
            allowed,
        };
        if !(self.t_end.is_finite() && self.t_end > 0.0 && self.t_end <= 1e4) {
            return Err(bad("t_end", self.t_end, "0 < t_end <= 10000 s"));
        }
        // A step count no machine finishes is refused, not started.
        if self.t_end / self.config.dt > MAX_STEPS {
            return Err(bad(
                "dt",
                self.config.dt,
                "t_end / dt <= 1e9 steps (30 s at the paper's 1e-4 s is 3e5)",
            ));
        }
        if !(self.sample_interval.is_finite()
            && self.sample_interval >= self.config.dt
            && self.sample_interval <= self.t_end.max(self.config.dt))
        {
            return Err(bad(
                "sample_interval",
                self.sample_interval,
                "dt <= sample_interval <= t_end",
            ));
        }
        Ok(())
    }
}

/// What the drift detector reads of a sample: its errors over the scene's scale, and the
/// largest speed over it (the vortex's current amplitude, else v0).
pub fn watch_of(s: &Sample, scene: &sph_core::scene::Scene) -> Watch {
    let scale = if scene.parallel() {
        scene.v0()
    } else {
        scene.amplitude(s.t)
    };
    Watch {
        t: s.t,
        linf_rel: s.linf_rel,
        // A column a record does not keep reads as NaN (a packed line's): not watched. A
        // non-finite state shows in the L-inf error, which every record keeps.
        rms_rel: s.rms_rel.is_finite().then_some(s.rms_rel),
        vy_rms_rel: s.vy_rms_rel.is_finite().then_some(s.vy_rms_rel),
        vmax_rel: Some(s.vmax / scale),
        band_rel: s.band_rel,
    }
}

/// The drift verdict of a run's samples as recorded, with each sample's departure set: what a
/// record's verdict is, whether judged as it ran or again from its record.
pub fn judge(
    samples: &mut [Sample],
    scene: &sph_core::scene::Scene,
    criterion: &DriftCriterion,
    divergence: Option<Divergence>,
) -> sph_core::diagnostics::DriftVerdict {
    let watch: Vec<Watch> = samples.iter().map(|s| watch_of(s, scene)).collect();
    let judged = assess(&watch, criterion, divergence);
    for (s, d) in samples.iter_mut().zip(&judged.departure) {
        s.departure = d.is_finite().then_some(*d);
    }
    judged.verdict
}

/// A report's verdict judged again from its own samples, its criterion and its loss: the
/// verdict of a record thinned to fewer samples, or of a record judged by an older detector.
pub fn rejudge(r: &mut RunReport) {
    let (c, d) = (r.drift.criterion, r.drift.divergence.clone());
    r.drift = judge(&mut r.samples, &r.case.config.scene, &c, d);
}

/// The most steps one run may take.
pub const MAX_STEPS: f64 = 1e9;

/// Collects samples, profiles and snapshots at their times.
struct Recorder<'a> {
    spec: &'a CaseSpec,
    samples: Vec<Sample>,
    watch: Vec<Watch>,
    profiles: Vec<Profile>,
    snapshots: Vec<Snapshot>,
    sample_every: u64,
    /// Set when the run was ended by a confirmed drift.
    stopped_on_drift: bool,
    /// The banded error's reference and growth, for the drift detector.
    bands: diagnostics::BandWatch,
    /// The step of the replay hash, and the hash once taken.
    replay_at: u64,
    replay: Option<Replay>,
}

fn at(times: &[f64], step: u64, dt: f64) -> bool {
    times.iter().any(|&t| (t / dt).round() as u64 == step)
}

impl Observer for Recorder<'_> {
    fn observe(&mut self, sys: &System) -> Control {
        let dt = sys.cfg.dt;
        // The replay hash: at its step, or where the run was lost before it.
        if self.replay.is_none() && (sys.step == self.replay_at || sys.health != Health::Ok) {
            self.replay = Some(Replay::of(sys.step, &sys.p));
        }
        if sys.step.is_multiple_of(self.sample_every)
            || sys.health != Health::Ok
            || at(&[self.spec.t_end], sys.step, dt)
        {
            let mut s = diagnostics::sample(sys);
            s.band_rel = self.bands.observe(sys);
            self.watch.push(watch_of(&s, &sys.cfg.scene));
            self.samples.push(s);
            let c = &self.spec.drift;
            if self.spec.stop_on_drift && sys.time() >= c.reference_to_s - 1e-9 {
                let v = assess(&self.watch, c, None).verdict;
                if v.onset_confirmed == Some(true) {
                    self.stopped_on_drift = true;
                    return Control::Stop;
                }
            }
        }
        if at(&self.spec.profile_times, sys.step, dt) {
            self.profiles.push(diagnostics::profile(sys));
        }
        // Beside the planned snapshots, the state a run is lost in: what its positions figure
        // shows of a run that ended before them.
        let lost = sys.health != Health::Ok && !self.spec.snapshot_times.is_empty();
        if lost || at(&self.spec.snapshot_times, sys.step, dt) {
            self.snapshots.push(diagnostics::snapshot(sys));
        }
        Control::Continue
    }
}

/// Run one case to its end (or its divergence). Panics inside the solver are caught and
/// reported as a diverged run.
pub fn run_case(spec: &CaseSpec, progress: &Progress) -> Result<RunReport, ConfigError> {
    run_case_with(spec, progress, None)
}

/// [`run_case`] with a sink watching the run: its observer sees the run at its own steps too,
/// finishes after the run, and its time is left out of the measured speed.
pub fn run_case_with(
    spec: &CaseSpec,
    progress: &Progress,
    sink: Option<&dyn Sink>,
) -> Result<RunReport, ConfigError> {
    spec.validate()?;
    if let Some(s) = sink {
        s.validate()?;
    }
    let cfg = spec.config;
    let mut sys = System::new(cfg)?;
    let limits = cfg.step_limits();
    let case = Case {
        config: cfg,
        t_end: spec.t_end,
        sample_interval: spec.sample_interval,
        sound_speed: cfg.sound_speed(),
        dt_limits: limits,
        dt_exceeds: limits
            .exceeded(cfg.dt)
            .into_iter()
            .map(Into::into)
            .collect(),
        v0: cfg.scene.v0(),
        reynolds: cfg.scene.reynolds(),
        dx: cfg.scene.dx(),
        h: cfg.h(),
        n_fluid: sys.p.n_fluid,
        n_wall: sys.p.n_wall(),
        repulsion_r0: sys.repulsion_r0(),
        terms: sys.term_names().into_iter().map(Into::into).collect(),
        layout: layout_stats(
            &cfg.scene,
            cfg.layout,
            &fluid_layout(&cfg.scene, cfg.layout, cfg.h()).unwrap_or_default(),
        ),
    };
    let mut extra: Vec<f64> = spec
        .profile_times
        .iter()
        .chain(&spec.snapshot_times)
        .cloned()
        .collect();
    extra.push(spec.t_end);
    let mut schedule = Schedule::new(cfg.dt, spec.t_end, spec.sample_interval, &extra);
    // Observers do not perturb the state, so the replay hash's step costs nothing but the hash.
    let replay_at = REPLAY_STEPS.min(schedule.end_step);
    schedule.steps.insert(replay_at);
    // The snapshot steps join the observers' steps only with snapshots: the recorder does
    // nothing at a step that is none of its own.
    if let Some(v) = sink {
        let end = schedule.end_step;
        schedule.steps.extend(v.steps(end));
    }
    let bar = progress.bar(&spec.name, schedule.end_step);
    let mut rec = Recorder {
        spec,
        samples: Vec::new(),
        watch: Vec::new(),
        profiles: Vec::new(),
        snapshots: Vec::new(),
        sample_every: ((spec.sample_interval / cfg.dt).round() as u64).max(1),
        stopped_on_drift: false,
        bands: diagnostics::BandWatch::new(&spec.drift),
        replay_at,
        replay: None,
    };
    let mut tick = bar.observer();
    let mut watcher = sink.map(|v| v.start(&spec.name, schedule.end_step));
    let start = Instant::now();
    let ended = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut rec, &mut tick];
        if let Some(w) = watcher.as_mut() {
            observers.push(&mut **w);
        }
        run(&mut sys, &schedule, &mut observers)
    }));
    let mut wall_s = start.elapsed().as_secs_f64();
    if let Some(w) = watcher.as_mut() {
        let in_loop = w.elapsed().as_secs_f64();
        // The last state (a run can end between snapshot steps) and the index; a state left
        // by a panic may itself make the snapshot panic.
        let finished =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| w.finish(&sys))).is_ok();
        if !finished {
            w.failed("writing the last state panicked");
        }
        wall_s = (wall_s - in_loop).max(0.0);
    }
    bar.finish();
    let diverged = |kind, reason: String, particle| Divergence {
        t: sys.time(),
        step: Some(sys.step),
        kind,
        reason,
        particle,
    };
    let (outcome, divergence) = match &ended {
        Ok(end) if end.health == Health::Ok && rec.stopped_on_drift => {
            (Outcome::StoppedOnDrift, None)
        }
        Ok(end) if end.health == Health::Ok => (Outcome::Completed, None),
        Ok(end) => (
            Outcome::Diverged(end.health),
            Some(diverged(
                end.health.kind().into(),
                end.health.to_string(),
                end.health.particle(),
            )),
        ),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            let outcome = Outcome::Panicked(msg);
            let reason = outcome.to_string();
            (outcome, Some(diverged("panicked".into(), reason, None)))
        }
    };
    let drift = judge(&mut rec.samples, &cfg.scene, &spec.drift, divergence);
    let steps = sys.step;
    let perf = Perf {
        wall_s,
        steps,
        particle_steps_per_s: (steps as f64 * sys.p.n_fluid as f64) / wall_s.max(1e-12),
        pair_evals_per_s: sys.counters.pair_evals as f64 / wall_s.max(1e-12),
        neighbour_builds: sys.counters.neighbour_builds,
        threads: 1,
        machine: Some(Machine::current()),
    };
    Ok(RunReport {
        schema_version: SCHEMA_VERSION,
        name: spec.name.clone(),
        provenance: Provenance::current(),
        case,
        outcome,
        samples: rec.samples,
        profiles: rec.profiles,
        snapshots: rec.snapshots,
        drift,
        perf,
        replay: rec.replay,
    })
}

/// Run every case, in parallel across cases; results in the order of `specs`. All specs are
/// validated before any runs.
pub fn run_ensemble(
    specs: &[CaseSpec],
    progress: &Progress,
) -> Result<Vec<RunReport>, ConfigError> {
    run_ensemble_with(specs, progress, None)
}

/// [`run_ensemble`] with a sink watching every run.
pub fn run_ensemble_with(
    specs: &[CaseSpec],
    progress: &Progress,
    sink: Option<&dyn Sink>,
) -> Result<Vec<RunReport>, ConfigError> {
    for s in specs {
        s.validate()?;
    }
    if let Some(s) = sink {
        s.validate()?;
    }
    specs
        .par_iter()
        .map(|s| run_case_with(s, progress, sink))
        .collect()
}
