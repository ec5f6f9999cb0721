//! Replaying a record: its configuration rerun for its first steps, and the state hashed
//! ([`Replay`]), to show that the build at hand computes what the record says. A record written
//! before replay hashes existed is checked against its own stored samples instead, and given
//! its hash only if they agree.

use crate::records::{round_sig, Replay, SERIES_DIGITS};
use sph_core::diagnostics::{self, Sample};
use sph_core::system::Health;
use sph_core::{RunConfig, System};

/// Why a replay gave no state.
fn refused(e: sph_core::ConfigError) -> String {
    format!("its configuration is refused: {e}")
}

/// Run `f` catching a panic, as the study runner does: a replay that panics is a finding about
/// the record, not the end of the check of the others.
fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        Err(format!("the replay panicked: {msg}"))
    })
}

/// Advance `sys` to `step`, stopping where the state becomes unhealthy (as a run does).
fn advance_to(sys: &mut System, step: u64) {
    while sys.step < step && sys.health == Health::Ok {
        sys.advance();
    }
}

/// The state hash of `cfg` after `steps` steps (or where it was lost before them).
pub fn replay(cfg: RunConfig, steps: u64) -> Result<Replay, String> {
    guarded(|| {
        let mut sys = System::new(cfg).map_err(refused)?;
        advance_to(&mut sys, steps);
        Ok(Replay::of(sys.step, &sys.p))
    })
}

/// Does the replay hash of a run's report replay on this build? None where it has none.
/// What `--resume` and `merge` ask of a record written by a build of another fingerprint: the
/// fingerprint changes with the golden states, a replay shows this record's own path.
pub fn replays_here(report: &crate::records::RunReport) -> Option<bool> {
    let recorded = report.replay.as_ref()?;
    Some(
        replay(report.case.config, recorded.steps)
            .is_ok_and(|got| got.steps == recorded.steps && got.state == recorded.state),
    )
}

/// What a record keeps of its samples: every field (a full report) or only the packed
/// line's (time, L-inf error, v_max and the vortex's L1 error).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kept {
    Full,
    Packed,
}

/// A stored sample that a rerun from the stored configuration does not give.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleDiffers {
    pub t: f64,
    pub field: String,
    pub stored: String,
    pub replayed: String,
}

impl std::fmt::Display for SampleDiffers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "its stored configuration does not give its stored samples: at t = {} s, {} is {} in the record and {} replayed",
            self.t, self.field, self.stored, self.replayed
        )
    }
}

/// The fields compared, as the sample's JSON names them: all but the departure, which the
/// drift detector sets from the whole run; of a packed record, those its line keeps.
fn compared(kept: Kept) -> &'static [&'static str] {
    match kept {
        Kept::Full => &[
            "t",
            "linf_rel",
            "rms_rel",
            "vmax",
            "vy_rms_rel",
            "rho_min",
            "rho_max",
            "disorder",
            "nn_min_rel",
            "row_deviation",
            "m0_max",
            "m0_mean",
            "m1_max",
            "m1_mean",
            "cond_max",
            "cond_p99",
            "fell_back_now",
            "fallbacks",
            "l1_speed",
        ],
        Kept::Packed => &["t", "linf_rel", "vmax", "l1_speed"],
    }
}

/// A sample's value as the record writes it: rounded to the series' digits, null for a
/// non-finite float or an absent one.
fn as_written(v: Option<&serde_json::Value>) -> Option<String> {
    let v = v?;
    match v.as_f64() {
        Some(x) if v.is_f64() => x
            .is_finite()
            .then(|| round_sig(x, SERIES_DIGITS).to_string()),
        _ => (!v.is_null()).then(|| v.to_string()),
    }
}

/// The first difference between a stored sample and a replayed one over the compared fields.
fn differs(stored: &Sample, replayed: &Sample, kept: Kept) -> Option<SampleDiffers> {
    let a = serde_json::to_value(stored).ok()?;
    let b = serde_json::to_value(replayed).ok()?;
    compared(kept).iter().find_map(|&k| {
        let (x, y) = (as_written(a.get(k)), as_written(b.get(k)));
        (x != y).then(|| SampleDiffers {
            t: stored.t,
            field: k.to_string(),
            stored: x.unwrap_or_else(|| "null".into()),
            replayed: y.unwrap_or_else(|| "null".into()),
        })
    })
}

/// The samples of a record checked against a rerun of its configuration: the first at t = 0
/// and the first after it (the rerun goes no further), each at the digits the record keeps.
/// If they agree, the record's replay hash after `steps` steps, computed on the way.
pub fn check_samples(
    cfg: RunConfig,
    samples: &[Sample],
    kept: Kept,
    steps: u64,
) -> Result<Result<Replay, SampleDiffers>, String> {
    guarded(|| {
        let dt = cfg.dt;
        let step_of = |s: &Sample| (s.t / dt).round() as u64;
        let mut picked: Vec<&Sample> = samples.iter().take(1).collect();
        picked.extend(samples.iter().find(|s| step_of(s) > 0));
        let mut sys = System::new(cfg).map_err(refused)?;
        let mut hash = None;
        let mut check_at = |sys: &mut System, at: u64| {
            if hash.is_none() && at >= steps {
                advance_to(sys, steps);
                hash = Some(Replay::of(sys.step, &sys.p));
            }
            advance_to(sys, at);
        };
        for s in picked {
            check_at(&mut sys, step_of(s));
            if sys.step != step_of(s) {
                return Ok(Err(SampleDiffers {
                    t: s.t,
                    field: "the run's health".into(),
                    stored: "a sample".into(),
                    replayed: format!("lost at step {}: {}", sys.step, sys.health),
                }));
            }
            if let Some(d) = differs(s, &diagnostics::sample(&sys), kept) {
                return Ok(Err(d));
            }
        }
        check_at(&mut sys, steps);
        Ok(Ok(hash.unwrap_or_else(|| Replay::of(sys.step, &sys.p))))
    })
}
