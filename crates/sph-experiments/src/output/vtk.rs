//! ParaView output: particle snapshots of a run as VTK XML PolyData (`.vtp`, one file per
//! snapshot) and a ParaView data collection (`.pvd`) that lists them with their times.
//!
//! A run with [`VtkOutput`] in its [`CaseSpec`] writes its state at step 0, at every
//! `every`-th step and at its last step (the end, a confirmed drift, a blow-up) into
//! `dir/<run>_<step>.vtp`, and at the end `dir/<run>.pvd`, `<run>` being the run's name with
//! anything but letters, digits, `-`, `_` and `.` replaced by `_`. The snapshots are taken by a
//! run-loop [`Observer`] ([`VtkWriter`]); the per-particle consistency is computed only for a
//! snapshot ([`consistency::per_particle`]), never in the step loop, and the run's steps and
//! numbers are those it has without the option.
//!
//! Each point is a particle at (x, y, 0), fluid first, then walls, with a vertex cell each
//! (Verts) so that ParaView draws it. Point data:
//!
//! | array | type | contents |
//! |---|---|---|
//! | `velocity` | Float64 x 3 | (v_x, v_y, 0) (m/s); walls do not move |
//! | `density` | Float64 | rho (kg/m^3); walls: as they showed it at the last evaluation |
//! | `pressure` | Float64 | fluid: the EOS at rho (paper eq. 15); walls: as they showed it at the last evaluation, NaN before the first |
//! | `h` | Float64 | smoothing length (m) |
//! | `mass` | Float64 | mass per unit depth (kg/m) |
//! | `kind` | UInt8 | 0 fluid, 1 wall |
//! | `kernel_sum_residual` | Float64 | sum_j V_j W_ij - 1 (eq. 6 with f = 1); NaN on walls |
//! | `first_moment` | Float64 | \|sum_j (x_j - x_i) V_j W_ij\| / h_i (eq. 4); NaN on walls |
//! | `value_residual_0` | Float64 | the scheme's value of f = 1, minus 1; NaN on walls |
//! | `value_residual_1` | Float64 | \|the scheme's value of the linear fields x - x_i, y - y_i\| / h_i; NaN on walls |
//! | `gradient_residual` | Float64 | \|\|G - I\|\|_F, G the scheme's gradient of (x, y); NaN on walls |
//! | `condition_number` | Float64 | corrected schemes only: the condition number of the scheme's matrix (FPM: the 3 x 3 of eq. 22); NaN on walls |
//! | `fell_back` | UInt8 | corrected schemes only: 1 where the row falls back to SPH |
//!
//! and the field data `TimeValue` (s). The residuals are those of
//! [`consistency::ParticleConsistency`].
//!
//! Written here, not with a crate: `vtkio`, the Rust crate for VTK files, has had no stable
//! release since 0.6.3 (March 2021; 0.7 only as release candidates, from July 2024), and
//! brings nom 3, quick-xml 0.22 with serde, base64, bytemuck and, by default, flate2, lz4_flex
//! and xz2 (the C liblzma) for what is here one fixed element structure, written and never
//! read. Arrays are inline binary (`format="binary"`): base64 (RFC 4648) of a UInt64 byte count
//! followed by the little-endian values, encoded as one stream as VTK's own writer does for
//! uncompressed data (VTK file formats, "XML File Formats", section "Binary data"). Binary keeps
//! every f64 to the bit, NaN and infinities included (no question of how a reader parses
//! their ASCII spelling), in 4 characters per 3 bytes against ~24 per number in ASCII. Every
//! file is written through [`write_atomic`], so a reader never sees a half-written one.

use crate::records::write_atomic;
use crate::run::{Sink, SinkRun};
use sph_core::diagnostics::consistency;
use sph_core::run::{Control, Observer};
use sph_core::system::Health;
use sph_core::{ConfigError, System};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

/// Where and how often runs write their ParaView snapshots: a [`Sink`] for the runner. Not
/// part of any report: it says where output goes, not what is run.
#[derive(Clone, Debug)]
pub struct VtkOutput {
    /// The folder of the `.vtp` files and the `.pvd` indexes (created if missing); with
    /// `per_run`, the folder of one subfolder per run.
    pub dir: PathBuf,
    /// Each run in its own subfolder `dir/<run name>/` (a reproduction's layout).
    pub per_run: bool,
    /// A snapshot every `every` steps (>= 1), besides the first and the last state.
    pub every: u64,
    /// The first write error of the run, if any. The run itself goes on (its reports do not
    /// depend on the snapshots); the caller asks [`VtkOutput::failure`] afterwards. Shared by
    /// the clones of one spec, as a run is one of them.
    failure: Arc<OnceLock<String>>,
}

impl VtkOutput {
    /// Every run's files in `dir`.
    pub fn new(dir: impl Into<PathBuf>, every: u64) -> Self {
        VtkOutput {
            dir: dir.into(),
            per_run: false,
            every,
            failure: Arc::default(),
        }
    }

    /// Each run's files in `dir/<run name>/`.
    pub fn per_run(dir: impl Into<PathBuf>, every: u64) -> Self {
        VtkOutput {
            per_run: true,
            ..VtkOutput::new(dir, every)
        }
    }

    /// The folder of the run named `name`.
    pub fn run_dir(&self, name: &str) -> PathBuf {
        if self.per_run {
            self.dir.join(file_stem(name))
        } else {
            self.dir.clone()
        }
    }

    /// `every` must be a positive number of steps.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ConfigError::check(
            self.every >= 1,
            "vtk",
            self.every,
            "a number of steps, a whole number >= 1",
        )
    }

    /// Why the snapshots of the run are incomplete, if they are (an I/O error).
    pub fn failure(&self) -> Option<&str> {
        self.failure.get().map(String::as_str)
    }

    /// The steps of a run ending at `end_step` that get a snapshot if the run gets there:
    /// 0, `every`, 2 `every`, ... and `end_step`.
    pub fn steps(&self, end_step: u64) -> impl Iterator<Item = u64> {
        (0..=end_step)
            .step_by(self.every.max(1) as usize)
            .chain(std::iter::once(end_step))
    }

    /// The `.pvd` index of the run named `name`.
    pub fn pvd_path(&self, name: &str) -> PathBuf {
        self.run_dir(name).join(format!("{}.pvd", file_stem(name)))
    }

    /// An error naming the folder, if a run's snapshots failed to write.
    pub fn check(&self) -> anyhow::Result<()> {
        match self.failure() {
            Some(e) => anyhow::bail!("VTK output into {}: {e}", self.dir.display()),
            None => Ok(()),
        }
    }
}

impl Sink for VtkOutput {
    fn validate(&self) -> Result<(), ConfigError> {
        VtkOutput::validate(self)
    }

    fn steps(&self, end_step: u64) -> Vec<u64> {
        VtkOutput::steps(self, end_step).collect()
    }

    fn start<'a>(&'a self, name: &str, end_step: u64) -> Box<dyn SinkRun + 'a> {
        Box::new(VtkWriter::new(self, name, end_step))
    }
}

/// A run's name as a file-name stem: letters, digits, `-`, `_` and `.`; `_` for the rest.
pub fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "run".into()
    } else {
        s
    }
}

/// The observer that writes one run's snapshots; [`VtkWriter::finish`] after the run writes the
/// last state (if the run stopped between snapshot steps) and the index.
pub struct VtkWriter<'a> {
    out: &'a VtkOutput,
    dir: PathBuf,
    stem: String,
    end_step: u64,
    /// Digits of the step in the file names (those of the last step), so that they sort.
    width: usize,
    /// (step, t, file) of every snapshot written.
    written: Vec<(u64, f64, String)>,
    /// Time spent writing, to keep out of the run's measured speed.
    pub elapsed: Duration,
    broken: bool,
}

impl<'a> VtkWriter<'a> {
    /// A writer for the run `name` ending at `end_step`: creates the folder and removes the
    /// snapshots an earlier run of the same name left there (the index lists only this run's).
    pub fn new(out: &'a VtkOutput, name: &str, end_step: u64) -> Self {
        let mut w = VtkWriter {
            out,
            dir: out.run_dir(name),
            stem: file_stem(name),
            end_step,
            width: end_step.max(1).to_string().len(),
            written: Vec::new(),
            elapsed: Duration::ZERO,
            broken: false,
        };
        if let Err(e) = w.clear() {
            let dir = w.dir.display().to_string();
            w.fail(format!("preparing {dir}: {e}"));
        }
        w
    }

    fn clear(&self) -> std::io::Result<()> {
        std::fs::create_dir_all(&self.dir)?;
        let prefix = format!("{}_", self.stem);
        for e in std::fs::read_dir(&self.dir)? {
            let path = e?.path();
            let ours = path.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                n.strip_prefix(&prefix)
                    .and_then(|r| r.strip_suffix(".vtp"))
                    .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
            });
            if ours {
                std::fs::remove_file(&path)?;
            }
        }
        Ok(())
    }

    fn fail(&mut self, msg: String) {
        self.broken = true;
        let _ = self.out.failure.set(msg);
    }

    /// Write the current state, unless it was written already or writing failed before.
    fn write(&mut self, sys: &System) {
        if self.broken || self.written.last().is_some_and(|w| w.0 == sys.step) {
            return;
        }
        let start = Instant::now();
        let file = format!("{}_{:0w$}.vtp", self.stem, sys.step, w = self.width);
        let path = self.dir.join(&file);
        match write_atomic(&path, vtp(sys).as_bytes()) {
            Ok(()) => self.written.push((sys.step, sys.time(), file)),
            Err(e) => self.fail(format!("writing {}: {e}", path.display())),
        }
        self.elapsed += start.elapsed();
    }

    /// After the run: the last state, if no snapshot has it yet, and the `.pvd` index.
    pub fn finish(&mut self, sys: &System) {
        self.write(sys);
        if self.broken {
            return;
        }
        let start = Instant::now();
        let path = self.dir.join(format!("{}.pvd", self.stem));
        let entries: Vec<(f64, &str)> = self
            .written
            .iter()
            .map(|(_, t, f)| (*t, f.as_str()))
            .collect();
        if let Err(e) = write_atomic(&path, pvd(&entries).as_bytes()) {
            self.fail(format!("writing {}: {e}", path.display()));
        }
        self.elapsed += start.elapsed();
    }

    /// Record that finishing failed in a way [`VtkWriter::finish`] could not report (a panic).
    pub fn failed(&mut self, msg: &str) {
        self.fail(msg.to_string());
    }
}

impl SinkRun for VtkWriter<'_> {
    fn finish(&mut self, sys: &System) {
        VtkWriter::finish(self, sys)
    }

    fn failed(&mut self, msg: &str) {
        VtkWriter::failed(self, msg)
    }

    fn elapsed(&self) -> Duration {
        self.elapsed
    }
}

impl Observer for VtkWriter<'_> {
    fn observe(&mut self, sys: &System) -> Control {
        if sys.step.is_multiple_of(self.out.every.max(1))
            || sys.step >= self.end_step
            || sys.health != Health::Ok
        {
            self.write(sys);
        }
        Control::Continue
    }
}

/// The `.pvd` collection of `(t, file)` entries, file names relative to the index.
pub fn pvd(entries: &[(f64, &str)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, f) in entries {
        // `{}` of an f64 is its shortest form that reads back to the same bits.
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{}\"/>",
            crate::records::esc(f)
        );
    }
    s + "  </Collection>\n</VTKFile>\n"
}

/// The `.vtp` document of the current state of `sys` (see the module comment for its arrays).
pub fn vtp(sys: &System) -> String {
    let p = &sys.p;
    let (n, nf) = (p.len(), p.n_fluid);
    let cfg = &sys.cfg;
    let c2 = cfg.sound_speed().powi(2);
    let pres = sys.pressures();
    let pressure: Vec<f64> = (0..n)
        .map(|i| {
            if i < nf {
                cfg.eos.pressure(p.rho[i], c2, cfg.scene.rho0) // eq. 15
            } else if sys.step > 0 && i < pres.len() {
                pres[i]
            } else {
                f64::NAN
            }
        })
        .collect();
    let c = consistency::per_particle(sys);
    // A fluid-only field over every point: NaN on the walls.
    let fluid = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .copied()
            .chain(std::iter::repeat_n(f64::NAN, n - nf))
            .collect()
    };
    let velocity: Vec<f64> = (0..n).flat_map(|i| [p.vx[i], p.vy[i], 0.0]).collect();
    let points: Vec<f64> = (0..n).flat_map(|i| [p.x[i], p.y[i], 0.0]).collect();
    let kind: Vec<u8> = (0..n).map(|i| u8::from(i >= nf)).collect();

    let mut s = String::new();
    s += "<?xml version=\"1.0\"?>\n";
    s += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
    s += "  <PolyData>\n    <FieldData>\n";
    array_f64(&mut s, "TimeValue", 1, &[sys.time()], Some(1));
    s += "    </FieldData>\n";
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s += "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n";
    array_f64(&mut s, "velocity", 3, &velocity, None);
    array_f64(&mut s, "density", 1, &p.rho, None);
    array_f64(&mut s, "pressure", 1, &pressure, None);
    array_f64(&mut s, "h", 1, &p.h, None);
    array_f64(&mut s, "mass", 1, &p.mass, None);
    array(&mut s, "UInt8", Some("kind"), 1, &kind, None);
    array_f64(
        &mut s,
        "kernel_sum_residual",
        1,
        &fluid(&c.kernel_sum),
        None,
    );
    array_f64(&mut s, "first_moment", 1, &fluid(&c.first_moment), None);
    array_f64(&mut s, "value_residual_0", 1, &fluid(&c.value_0), None);
    array_f64(&mut s, "value_residual_1", 1, &fluid(&c.value_1), None);
    array_f64(&mut s, "gradient_residual", 1, &fluid(&c.gradient_1), None);
    if sys.scheme().corrects() {
        array_f64(&mut s, "condition_number", 1, &fluid(&c.condition), None);
        let fb: Vec<u8> = (0..n)
            .map(|i| u8::from(c.fell_back.get(i).copied().unwrap_or(false)))
            .collect();
        array(&mut s, "UInt8", Some("fell_back"), 1, &fb, None);
    }
    s += "      </PointData>\n      <Points>\n";
    array_f64(&mut s, "", 3, &points, None);
    s += "      </Points>\n      <Verts>\n";
    let conn: Vec<u8> = (0..n as i64).flat_map(i64::to_le_bytes).collect();
    let offs: Vec<u8> = (1..=n as i64).flat_map(i64::to_le_bytes).collect();
    array(&mut s, "Int64", Some("connectivity"), 1, &conn, None);
    array(&mut s, "Int64", Some("offsets"), 1, &offs, None);
    s += "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    s
}

/// A Float64 DataArray (`name` empty: unnamed, as Points' is).
fn array_f64(s: &mut String, name: &str, components: usize, v: &[f64], tuples: Option<usize>) {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    array(
        s,
        "Float64",
        (!name.is_empty()).then_some(name),
        components,
        &bytes,
        tuples,
    );
}

/// One inline binary DataArray of `ty` holding the little-endian `bytes`.
fn array(
    s: &mut String,
    ty: &str,
    name: Option<&str>,
    components: usize,
    bytes: &[u8],
    tuples: Option<usize>,
) {
    let _ = write!(s, "        <DataArray type=\"{ty}\"");
    if let Some(name) = name {
        let _ = write!(s, " Name=\"{name}\"");
    }
    let _ = write!(s, " NumberOfComponents=\"{components}\"");
    if let Some(t) = tuples {
        let _ = write!(s, " NumberOfTuples=\"{t}\"");
    }
    s.push_str(" format=\"binary\">");
    let mut data = Vec::with_capacity(8 + bytes.len());
    data.extend((bytes.len() as u64).to_le_bytes());
    data.extend_from_slice(bytes);
    base64_encode(&data, s);
    s.push_str("</DataArray>\n");
}

/// RFC 4648 base64 (standard alphabet, `=` padding) of `data`, appended to `out`.
pub fn base64_encode(data: &[u8], out: &mut String) {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    out.reserve(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = |k: usize| u32::from(chunk.get(k).copied().unwrap_or(0));
        let triple = (b(0) << 16) | (b(1) << 8) | b(2);
        // A chunk of k bytes fills k + 1 characters; the rest of the four are padding.
        for i in 0..4 {
            out.push(if i <= chunk.len() {
                ALPHABET[((triple >> (18 - 6 * i)) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
}
