//! Report types: what a reproduction writes as JSON, with a schema version and the build that
//! wrote it.

use serde::{Deserialize, Serialize};
use sph_core::diagnostics::{DriftStatus, DriftVerdict, Profile, Sample, Snapshot};
use sph_core::integrate::StepLimits;
use sph_core::scene::LayoutStats;
use sph_core::system::Health;
use sph_core::RunConfig;
use std::borrow::Cow;
use std::path::Path;

/// Bumped whenever a field changes meaning or disappears.
pub const SCHEMA_VERSION: u32 = 3;

/// The build that produced a report: crate version, git commit, and the physics fingerprint
/// (FNV-1a of the golden state hashes `tests/golden/state-hashes.txt`, which the determinism
/// test holds every build to): two builds with the same fingerprint run the same trajectories
/// bit for bit, so a record is rerun only when the fingerprint changes, not for every commit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub crate_version: Text,
    pub git_commit: Text,
    /// Empty in records written before it was recorded.
    #[serde(default)]
    pub physics: Text,
}

/// Text a build writes from its own constants and a record reads back as its own.
pub type Text = Cow<'static, str>;

/// FNV-1a, 64 bits (Fowler, Noll & Vo), of `bytes` as 16 hex digits: the stable hash of the
/// physics fingerprint (the golden files read in turn, in the build script), of a study's
/// definition and of each member's id. The `fnv` crate's hasher, fed the bytes with `write`.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    h.write(bytes);
    format!("{:016x}", h.finish())
}

impl Provenance {
    pub fn current() -> Self {
        Provenance {
            crate_version: Cow::Borrowed(env!("CARGO_PKG_VERSION")),
            git_commit: Cow::Borrowed(env!("SPHX_GIT_COMMIT")),
            physics: Cow::Borrowed(env!("SPHX_PHYSICS")),
        }
    }
}

/// Every parameter of a run and the quantities derived from them.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Case {
    pub config: RunConfig,
    pub t_end: f64,
    pub sample_interval: f64,
    /// Sound speed in force (m/s).
    pub sound_speed: f64,
    pub dt_limits: StepLimits,
    /// Names of the limits dt exceeds.
    pub dt_exceeds: Vec<Text>,
    pub v0: f64,
    pub reynolds: f64,
    pub dx: f64,
    /// h of the lattice layouts and of the walls (m); a mesh's fluid h range is in `layout`.
    pub h: f64,
    pub n_fluid: usize,
    pub n_wall: usize,
    /// Repulsive-force cut-off in force (m), for repulsive walls.
    pub repulsion_r0: Option<f64>,
    /// The rate terms in force beyond pass 2 (the repulsive force, Laplacian viscosity,
    /// delta-SPH), by name and source.
    pub terms: Vec<Text>,
    /// The initial layout: spacing, volumes, smoothing lengths, mesh quality.
    pub layout: LayoutStats,
}

/// Speed of a run, and the machine it ran on.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Perf {
    pub wall_s: f64,
    pub steps: u64,
    /// Fluid particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Neighbour-list entries processed per second (directed pairs, skin included).
    pub pair_evals_per_s: f64,
    pub neighbour_builds: u64,
    pub threads: usize,
    /// `None` in records written before it was recorded.
    #[serde(default)]
    pub machine: Option<Machine>,
}

/// The machine a run or a bench ran on.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Machine {
    pub cpu_model: String,
    /// Logical CPUs the process may use.
    pub cores: usize,
    /// The widest vector instruction set the pair pass found.
    pub simd: Text,
}

impl Machine {
    pub fn current() -> Machine {
        let cpu_model = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split(':').nth(1))
                    .map(|m| m.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".to_string());
        Machine {
            cpu_model,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            simd: simd_level().into(),
        }
    }
}

fn simd_level() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return "avx512f";
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return "avx2";
        }
    }
    "portable"
}

/// One run, as written to `<name>.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunReport {
    pub schema_version: u32,
    pub name: String,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub case: Case,
    /// How the run ended (written as a sentence: "ok", or what ended it early).
    pub outcome: Outcome,
    pub samples: Vec<Sample>,
    pub profiles: Vec<Profile>,
    pub snapshots: Vec<Snapshot>,
    pub drift: DriftVerdict,
    pub perf: Perf,
    /// The state after the run's first steps, for `sphx verify` to replay (none in records
    /// written before it was recorded, until `sphx verify --backfill` gives them one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replay: Option<Replay>,
}

/// Steps a record's replay hash is taken after: enough for every pass, rate term, position
/// correction and post-step of the configuration to act a hundred times from the first
/// neighbour build, few enough that replaying every committed record takes minutes.
pub const REPLAY_STEPS: u64 = 100;

/// The state of a run after its first [`REPLAY_STEPS`] steps (or at its last step, if it
/// ended sooner), hashed: FNV-1a over the bits of every position, velocity and density
/// ([`sph_core::particles::Particles::state_hash`]). `sphx verify` reruns those steps from the
/// record's own configuration and compares, so that a record proves that the build reading it
/// computes what it says, on whatever physics path it took.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    /// The step the state was hashed at.
    pub steps: u64,
    /// The hash, 16 hex digits.
    pub state: String,
    /// The build that computed the hash, where it is not the record's own: a record written
    /// before replay hashes, given one by `sphx verify --backfill` once a rerun from its
    /// stored configuration gave its stored samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by: Option<Provenance>,
}

impl Replay {
    /// The hash of `p`'s state at `step`.
    pub fn of(step: u64, p: &sph_core::particles::Particles) -> Replay {
        Replay {
            steps: step,
            state: format!("{:016x}", p.state_hash()),
            by: None,
        }
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// It reached its horizon.
    Completed,
    /// It was ended once its drift was confirmed (a screening stage).
    StoppedOnDrift,
    /// The step's check found the state unphysical; the drift verdict's divergence has the
    /// time and the step.
    Diverged(Health),
    /// The solver panicked (a defect; caught so that the rest of a study goes on).
    Panicked(String),
}

impl Outcome {
    /// It ran to its horizon.
    pub fn completed(&self) -> bool {
        *self == Outcome::Completed
    }
    /// It ended because the run went wrong (diverged or panicked).
    pub fn failed(&self) -> bool {
        matches!(self, Outcome::Diverged(_) | Outcome::Panicked(_))
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Outcome::Completed => write!(f, "ok"),
            Outcome::StoppedOnDrift => write!(f, "stopped on a confirmed drift"),
            Outcome::Diverged(h) => write!(f, "{h}"),
            Outcome::Panicked(m) => write!(f, "solver panicked: {m}"),
        }
    }
}

/// Written as its sentence, so that records stay readable and comparable across versions.
impl Serialize for Outcome {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Read back from its sentence; a divergence's numbers at the printed precision.
impl<'de> Deserialize<'de> for Outcome {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Ok(match s.as_str() {
            "ok" => Outcome::Completed,
            "stopped on a confirmed drift" => Outcome::StoppedOnDrift,
            _ => match s.strip_prefix("solver panicked: ") {
                Some(m) => Outcome::Panicked(m.to_string()),
                None => Outcome::Diverged(s.parse().map_err(serde::de::Error::custom)?),
            },
        })
    }
}

impl RunReport {
    /// The sample taken for time t, if the run got there: samples fall every
    /// round(sample_interval / dt) steps, so the one for t is at the multiple of that spacing
    /// nearest t (which is not t's own step when dt does not divide the interval), and the
    /// horizon's is the last step.
    pub fn sample_at(&self, t: f64) -> Option<&Sample> {
        let dt = self.case.config.dt;
        let every = (self.case.sample_interval / dt).round().max(1.0);
        let step = if (t - self.case.t_end).abs() <= 0.5 * dt {
            (t / dt).round()
        } else {
            // Only a time on the sampling grid has a sample: 0.01 s is none of a grid of
            // 0.1 s (whose nearest sample, at 0 s, is not the state at 0.01 s).
            let k = t / self.case.sample_interval;
            if (k - k.round()).abs() > 1e-6 * k.abs().max(1.0) {
                return None;
            }
            (t / (every * dt)).round() * every
        };
        self.samples.iter().find(|s| (s.t / dt).round() == step)
    }

    /// [`Self::sample_near`] for a time the run reached: none for a time after the run was
    /// lost (the state it was lost in, within `tol` of a checkpoint, is not the flow at it).
    pub fn sample_reached(&self, t: f64, tol: f64) -> Option<&Sample> {
        match &self.drift.divergence {
            Some(d) if t > d.t + 1e-9 => None,
            _ => self.sample_near(t, tol),
        }
    }

    /// The sample nearest t within `tol` (s), if any: for records whose sampling grid is not
    /// known (a thinned member record keeps a sample a second and the last).
    pub fn sample_near(&self, t: f64, tol: f64) -> Option<&Sample> {
        self.samples
            .iter()
            .map(|s| (s, (s.t - t).abs()))
            .filter(|&(_, d)| d <= tol)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(s, _)| s)
    }
}

/// The paper's two particle distributions (Table 1's column), in the paper's order: regular
/// before irregular.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// The lattice (Fig. 2a).
    Regular,
    /// The mesh centroids (Fig. 2b).
    Irregular,
}

impl Distribution {
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Regular => "regular",
            Distribution::Irregular => "irregular",
        }
    }
}

impl std::fmt::Display for Distribution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One run behind Table 1.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Table1Run {
    pub name: String,
    /// Its report, beside the table's.
    pub file: String,
    pub drift: DriftStatus,
    pub outcome: Outcome,
    pub wall_s: f64,
}

/// One row of Table 1.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Table1Row {
    pub t: f64,
    pub layout: Distribution,
    /// Our maximum velocity (m/s), or null if the run did not reach t.
    pub vmax: Option<f64>,
    /// (vmax - v0) / v0 in percent.
    pub error_pct: Option<f64>,
    /// Why `vmax` is missing: how the run was lost before t ("lost at 17.94 s (a particle
    /// through the wall)").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub missing: Option<String>,
    pub paper_vmax: f64,
    pub paper_error_pct: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Table1 {
    pub schema_version: u32,
    #[serde(flatten)]
    pub provenance: Provenance,
    pub v0: f64,
    pub rows: Vec<Table1Row>,
    /// The runs behind the rows.
    pub runs: Vec<Table1Run>,
}

/// Write `contents` to `path` through a temporary file and a rename, so that an interrupted
/// write never leaves a truncated file behind.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    let written = (|| {
        use std::io::Write;
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        // On disk before the rename, so that a crash leaves the old file or the new one.
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        // A full disk or a path that cannot be replaced leaves nothing half-written behind.
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Text escaped for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Significant digits kept for the measured series of a report (samples, profiles,
/// snapshots, table values): far below any error they carry (the drift tolerance is 1e-2, the
/// finest Table 1 figure 1e-6 m/s), and half the bytes of full precision.
pub const SERIES_DIGITS: usize = 7;

/// Objects whose numbers are kept exact: the definition of a run (its configuration and
/// derived parameters), the study and member definitions, and the drift assessment (onset
/// times, criterion).
const EXACT_KEYS: [&str; 6] = ["case", "config", "drift", "member", "study", "definition"];

/// `x` rounded to `digits` significant digits (NaN and infinities unchanged).
pub fn round_sig(x: f64, digits: usize) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.*e}", digits.saturating_sub(1))
        .parse()
        .unwrap_or(x)
}

/// The JSON text of a report: compact; every array of sample objects stored as columns
/// (`"samples": {"t": [...], "linf_rel": [...], ...}`, one array per field), and measured
/// numbers rounded to [`SERIES_DIGITS`] outside the objects named in `EXACT_KEYS`. Non-finite floats become null.
pub fn json_text<T: Serialize>(value: &T) -> anyhow::Result<String> {
    let mut v = serde_json::to_value(value)?;
    compact_tree(&mut v, false);
    Ok(serde_json::to_string(&v)?)
}

fn compact_tree(v: &mut serde_json::Value, exact: bool) {
    use serde_json::Value;
    match v {
        Value::Number(n) if !exact => {
            if let Some(x) = n.as_f64().filter(|_| n.is_f64()) {
                if let Some(r) = serde_json::Number::from_f64(round_sig(x, SERIES_DIGITS)) {
                    *n = r;
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(|x| compact_tree(x, exact)),
        Value::Object(o) => {
            for (k, x) in o.iter_mut() {
                if k == "samples" {
                    if let Some(cols) = columns(x) {
                        *x = cols;
                    }
                }
                compact_tree(x, exact || EXACT_KEYS.contains(&k.as_str()));
            }
        }
        _ => {}
    }
}

/// An array of objects as one array per key: every key any row has (a field a row leaves out,
/// such as the banded error before its reference window ends, is `null` in that row's place,
/// which reads back as the field left out); None for anything but an array of objects.
fn columns(v: &serde_json::Value) -> Option<serde_json::Value> {
    let rows = v.as_array()?;
    rows.first()?;
    let mut keys: Vec<&String> = Vec::new();
    for r in rows {
        for k in r.as_object()?.keys() {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
    }
    let mut out = serde_json::Map::new();
    for k in keys {
        let col: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| {
                r.as_object()
                    .and_then(|o| o.get(k))
                    .cloned()
                    .unwrap_or(serde_json::Value::Null)
            })
            .collect();
        out.insert(k.clone(), serde_json::Value::Array(col));
    }
    Some(serde_json::Value::Object(out))
}

/// Write [`json_text`] atomically: to `path`, or compressed to its `.gz` form where that form
/// is the one there ([`write_text`]).
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    write_text(path, &json_text(value)?)
}

/// `path` with `.gz` after its name: the compressed form of a JSON file that a committed study
/// keeps small (`sphx pack --gzip`).
pub fn gz_path(path: &Path) -> std::path::PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".gz");
    path.with_file_name(name)
}

/// The form of `path` that is there: the file itself, or else its compressed form if that is
/// there, or else `path` (neither is).
pub fn json_form(path: &Path) -> std::path::PathBuf {
    let gz = gz_path(path);
    if !path.exists() && gz.is_file() {
        gz
    } else {
        path.to_path_buf()
    }
}

/// Write `text` atomically to the form of `path` that is there (the plain file unless only
/// the compressed one is), so that a file kept compressed stays so when it is rewritten.
pub fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    let form = json_form(path);
    let bytes = if form == path {
        text.as_bytes().to_vec()
    } else {
        gzip_bytes(text.as_bytes())?
    };
    write_atomic(&form, &bytes).map_err(|e| anyhow::anyhow!("writing {}: {e}", form.display()))
}

/// `bytes` gzip-compressed at the best level, the header without a time stamp, so that the
/// same text gives the same bytes.
pub fn gzip_bytes(bytes: &[u8]) -> anyhow::Result<Vec<u8>> {
    use std::io::Write;
    let mut z = flate2::GzBuilder::new()
        .mtime(0)
        .write(Vec::new(), flate2::Compression::best());
    z.write_all(bytes)?;
    Ok(z.finish()?)
}

/// Keep the JSON file at `path` in one form: compressed (`NAME.gz`) if `gzip`, else plain; the
/// other form is removed. Nothing is done where neither form is there.
pub fn set_json_form(path: &Path, gzip: bool) -> anyhow::Result<()> {
    let gz = gz_path(path);
    let (from, to, bytes) = if gzip {
        if !path.is_file() {
            return Ok(());
        }
        let raw =
            std::fs::read(path).map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
        (path, gz.as_path(), gzip_bytes(&raw)?)
    } else {
        if path.exists() || !gz.is_file() {
            return Ok(());
        }
        (
            gz.as_path(),
            path,
            super::read::read_text(path)?.into_bytes(),
        )
    };
    write_atomic(to, &bytes).map_err(|e| anyhow::anyhow!("writing {}: {e}", to.display()))?;
    std::fs::remove_file(from).map_err(|e| anyhow::anyhow!("removing {}: {e}", from.display()))?;
    Ok(())
}
