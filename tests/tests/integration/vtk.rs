//! ParaView output (`sphx reproduce --vtk EVERY`, `CaseSpec::vtk`): the `.pvd` index lists the
//! first state, every EVERY-th step and the last state with their times; each `.vtp` holds
//! every particle with the run's own values, read back here with a small parser of the
//! format's inline binary arrays; the run's results do not change; a bad EVERY is refused.

use super::cli::{assert_no_output, read_json, s, sphx};
use clap::Parser;
use sph_core::{RunConfig, Scheme, System};
use sph_experiments::cli::Cli;
use sph_experiments::output::vtk::VtkOutput;
use sph_experiments::records::{Outcome, RunReport};
use sph_experiments::run::Progress;
use sph_experiments::run::{run_case, run_case_with, CaseSpec};
use sph_tests::{bits, jittered, sample_bits};
use std::process::ExitCode;

/// 45 steps of the default dt (1e-4 s): not a multiple of the snapshot interval, so the last
/// state is a snapshot of its own.
const STEPS: u64 = 45;
const EVERY: u64 = 10;
/// The snapshot read back against the run (a snapshot step and a report snapshot time).
const PROBE_STEP: u64 = 20;

fn spec(name: &str, cfg: RunConfig) -> CaseSpec {
    let mut s = CaseSpec::new(name, cfg, STEPS as f64 * cfg.dt);
    s.sample_interval = 10.0 * cfg.dt;
    s.snapshot_times = vec![PROBE_STEP as f64 * cfg.dt];
    s
}

/// RFC 4648 base64 (standard alphabet, padding), written from the RFC for the test.
fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {:?}", c as char),
    };
    let chars: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    assert!(
        chars.len().is_multiple_of(4),
        "base64 length {}",
        chars.len()
    );
    let mut out = Vec::new();
    for q in chars.chunks(4) {
        let pad = q.iter().filter(|&&c| c == b'=').count();
        let n = q[..4 - pad]
            .iter()
            .enumerate()
            .fold(0u32, |n, (k, &c)| n | (u32::from(value(c)) << (18 - 6 * k)));
        out.extend(&n.to_be_bytes()[1..4 - pad]);
    }
    out
}

/// The value of attribute `name` in the tag text `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// The `.pvd` index: (timestep, file) of every DataSet.
fn pvd_entries(text: &str) -> Vec<(f64, String)> {
    assert!(text.contains("<VTKFile type=\"Collection\""), "{text}");
    text.split("<DataSet ")
        .skip(1)
        .map(|tag| {
            let tag = format!(" {}", &tag[..tag.find("/>").expect("a closed DataSet tag")]);
            let t = attr(&tag, "timestep").expect("timestep");
            let file = attr(&tag, "file").expect("file");
            (t.parse().expect("a numeric timestep"), file.to_string())
        })
        .collect()
}

/// The DataArray named `name` (`None`: the first unnamed one, the Points') of a `.vtp`: its
/// type, components and payload, the UInt64 byte count of the binary header checked.
fn data_array(vtp: &str, name: Option<&str>) -> Option<(String, usize, Vec<u8>)> {
    vtp.split("<DataArray").skip(1).find_map(|rest| {
        let open = &rest[..rest.find('>')?];
        let tag = format!(" {open}");
        if attr(&tag, "Name") != name {
            return None;
        }
        assert_eq!(attr(&tag, "format"), Some("binary"), "{tag}");
        let body = &rest[open.len() + 1..rest.find("</DataArray>")?];
        let raw = base64_decode(body);
        let len = u64::from_le_bytes(raw[..8].try_into().unwrap()) as usize;
        assert_eq!(len, raw.len() - 8, "header byte count of {name:?}");
        let comps = attr(&tag, "NumberOfComponents").map_or(1, |c| c.parse().unwrap());
        Some((attr(&tag, "type")?.to_string(), comps, raw[8..].to_vec()))
    })
}

fn f64_array(vtp: &str, name: Option<&str>) -> Vec<f64> {
    let (ty, _, raw) = data_array(vtp, name).unwrap_or_else(|| panic!("no array {name:?}"));
    assert_eq!(ty, "Float64", "{name:?}");
    raw.chunks(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

fn number_of_points(vtp: &str) -> usize {
    let piece = &vtp[vtp.find("<Piece").expect("a Piece")..];
    attr(piece, "NumberOfPoints")
        .expect("NumberOfPoints")
        .parse()
        .unwrap()
}

/// Everything of a report that the numerics determine, as bits.
fn fingerprint(r: &RunReport) -> Vec<u64> {
    let mut v: Vec<u64> = r.samples.iter().flat_map(sample_bits).collect();
    for s in &r.snapshots {
        for a in [&s.x, &s.y, &s.vx, &s.vy, &s.wall_x, &s.wall_y] {
            v.extend(bits(a));
        }
    }
    v.push(r.perf.steps);
    v
}

/// The run's state after `steps` steps, for the values read back.
fn state_after(cfg: RunConfig, steps: u64) -> System {
    let mut sys = System::new(cfg).unwrap();
    for _ in 0..steps {
        sys.advance();
    }
    sys
}

/// Run `cfg` with snapshots every EVERY steps into a temporary folder and check the index, the
/// probe snapshot against the run and the last snapshot; returns the probe's `.vtp` text.
fn check_run(name: &str, cfg: RunConfig) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("vtk");
    let with = spec(name, cfg);
    let v = VtkOutput::new(&dir, EVERY);
    let progress = Progress::hidden();
    let r = run_case_with(&with, &progress, Some(&v)).unwrap();
    assert_eq!(v.failure(), None);
    assert_eq!(r.outcome, Outcome::Completed, "{name}");

    // The results are those of the same run without snapshots.
    let without = run_case(&spec(name, cfg), &progress).unwrap();
    assert!(
        fingerprint(&r) == fingerprint(&without),
        "{name}: snapshots changed the run"
    );

    // The index: steps 0, 10, 20, 30, 40 and the last, 45, at t = step dt.
    let pvd = std::fs::read_to_string(v.pvd_path(name)).expect("the .pvd index");
    let entries = pvd_entries(&pvd);
    let steps = [0, 10, 20, 30, 40, STEPS];
    assert_eq!(entries.len(), steps.len(), "{name}: {pvd}");
    for ((t, file), step) in entries.iter().zip(steps) {
        assert_eq!(*t, step as f64 * cfg.dt, "{name}: time of {file}");
        assert!(
            dir.join(file).is_file(),
            "{name}: {file} is listed, not written"
        );
    }
    let files = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(files, steps.len() + 1, "{name}: files beside the index");

    // The probe snapshot holds every particle, with the run's values at that step.
    let probe = &entries[2];
    let vtp = std::fs::read_to_string(dir.join(&probe.1)).unwrap();
    assert!(vtp.contains("<VTKFile type=\"PolyData\""));
    let n = r.case.n_fluid + r.case.n_wall;
    assert_eq!(number_of_points(&vtp), n, "{name}: NumberOfPoints");
    let nf = r.case.n_fluid;
    let snap = r
        .snapshots
        .iter()
        .find(|s| s.t == probe.0)
        .expect("the report's snapshot at the probe time");
    let vel = f64_array(&vtp, Some("velocity"));
    let pts = f64_array(&vtp, None);
    assert_eq!(vel.len(), 3 * n);
    assert_eq!(pts.len(), 3 * n);
    for i in 0..nf {
        assert_eq!(
            [vel[3 * i], vel[3 * i + 1], pts[3 * i], pts[3 * i + 1]],
            [snap.vx[i], snap.vy[i], snap.x[i], snap.y[i]],
            "{name}: fluid particle {i}"
        );
    }
    for k in 0..n - nf {
        let i = nf + k;
        assert_eq!(
            [pts[3 * i], pts[3 * i + 1]],
            [snap.wall_x[k], snap.wall_y[k]],
            "{name}: wall particle {k}"
        );
    }
    assert!((0..n).all(|i| vel[3 * i + 2] == 0.0 && pts[3 * i + 2] == 0.0));
    let sys = state_after(cfg, PROBE_STEP);
    assert_eq!(
        bits(&f64_array(&vtp, Some("density"))),
        bits(&sys.p.rho),
        "{name}: density"
    );
    assert_eq!(bits(&f64_array(&vtp, Some("h"))), bits(&sys.p.h));
    let (ty, _, kind) = data_array(&vtp, Some("kind")).expect("kind");
    assert_eq!(ty, "UInt8");
    assert!(kind
        .iter()
        .enumerate()
        .all(|(i, &k)| k == u8::from(i >= nf)));
    // The fluid's pressure is the EOS at its density (eq. 15).
    let c2 = cfg.sound_speed().powi(2);
    let pres = f64_array(&vtp, Some("pressure"));
    for (i, (&p, &rho)) in pres.iter().zip(&sys.p.rho).take(nf).enumerate() {
        assert_eq!(
            p,
            cfg.eos.pressure(rho, c2, cfg.scene.rho0),
            "{name}: pressure of {i}"
        );
    }
    // The residuals: the fluid's, NaN on the walls.
    for field in [
        "kernel_sum_residual",
        "first_moment",
        "value_residual_0",
        "value_residual_1",
        "gradient_residual",
    ] {
        let a = f64_array(&vtp, Some(field));
        assert_eq!(a.len(), n, "{field}");
        assert!(a[..nf].iter().all(|x| x.is_finite()), "{name}: {field}");
        assert!(
            a[nf..].iter().all(|x| x.is_nan()),
            "{name}: {field} on walls"
        );
    }
    // Verts: one vertex cell per particle.
    let (_, _, conn) = data_array(&vtp, Some("connectivity")).expect("connectivity");
    let (_, _, offs) = data_array(&vtp, Some("offsets")).expect("offsets");
    assert_eq!(conn.len(), 8 * n);
    assert_eq!(
        i64::from_le_bytes(offs[8 * (n - 1)..].try_into().unwrap()),
        n as i64
    );

    // The last snapshot is the last state.
    let last = std::fs::read_to_string(dir.join(&entries[5].1)).unwrap();
    assert_eq!(f64_array(&last, Some("TimeValue")), [STEPS as f64 * cfg.dt]);
    assert_eq!(
        bits(&f64_array(&last, Some("density"))),
        bits(&state_after(cfg, STEPS).p.rho),
        "{name}: density of the last state"
    );

    // Again into the same folder, every 20 steps: the old snapshots are gone.
    let again = spec(name, cfg);
    run_case_with(&again, &progress, Some(&VtkOutput::new(&dir, 20))).unwrap();
    let entries = pvd_entries(&std::fs::read_to_string(v.pvd_path(name)).unwrap());
    assert_eq!(entries.len(), 4, "{name}: steps 0, 20, 40, 45");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 5);
    vtp
}

#[test]
fn base64_encoder_writes_the_rfc_4648_vectors() {
    for (raw, enc) in [
        ("", ""),
        ("f", "Zg=="),
        ("fo", "Zm8="),
        ("foo", "Zm9v"),
        ("foob", "Zm9vYg=="),
        ("fooba", "Zm9vYmE="),
        ("foobar", "Zm9vYmFy"),
    ] {
        let mut out = String::new();
        sph_experiments::output::vtk::base64_encode(raw.as_bytes(), &mut out);
        assert_eq!(out, enc, "{raw}");
    }
    // Every byte value, through the test's own reader of the snapshots.
    let all: Vec<u8> = (0..=255).collect();
    let mut out = String::new();
    sph_experiments::output::vtk::base64_encode(&all, &mut out);
    assert_eq!(base64_decode(&out), all);
}

#[test]
fn sph_run_writes_snapshots_with_its_own_values() {
    let vtp = check_run("sph-lattice", RunConfig::default());
    // SPH has no correction matrix: no condition number.
    assert!(data_array(&vtp, Some("condition_number")).is_none());
    assert!(data_array(&vtp, Some("fell_back")).is_none());
}

#[test]
fn fpm_run_writes_its_conditioning_and_reproduces_linear_fields() {
    let cfg = RunConfig {
        scheme: Scheme::Fpm,
        ..jittered(0.2, 1)
    };
    let vtp = check_run("fpm jittered", cfg);
    let nf = System::new(cfg).unwrap().p.n_fluid;
    let cond = f64_array(&vtp, Some("condition_number"));
    assert!(
        cond[..nf].iter().all(|&c| c.is_finite() && c >= 1.0),
        "a 1-norm condition number is at least 1"
    );
    assert!(cond[nf..].iter().all(|c| c.is_nan()));
    // FPM is first-order consistent (eq. 22): a constant and linear fields are reproduced to
    // rounding, where its matrix is used.
    let (_, _, fb) = data_array(&vtp, Some("fell_back")).expect("fell_back");
    for field in ["value_residual_0", "value_residual_1", "gradient_residual"] {
        let a = f64_array(&vtp, Some(field));
        for i in (0..nf).filter(|&i| fb[i] == 0) {
            assert!(a[i].abs() < 1e-10, "{field} of {i}: {}", a[i]);
        }
    }
}

#[test]
fn reproduce_writes_snapshots_beside_its_report() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("fig3");
    let code = sphx(&[
        "reproduce",
        "fig3",
        "--t-end",
        "0.002",
        "--vtk",
        "10",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(code, ExitCode::SUCCESS);
    let dir = out.join("vtk").join("sph-lattice");
    let entries = pvd_entries(&std::fs::read_to_string(dir.join("sph-lattice.pvd")).unwrap());
    let times: Vec<f64> = entries.iter().map(|e| e.0).collect();
    assert_eq!(times, [0.0, 10.0 * 1e-4, 20.0 * 1e-4]);
    // Output only: the report does not mention it.
    let report = std::fs::read_to_string(out.join("fig3.json")).unwrap();
    assert!(!report.contains("vtk"));
    assert_eq!(read_json(&out.join("fig3.json"))["outcome"], "ok");
}

#[test]
fn a_bad_vtk_interval_is_refused_with_code_2_naming_the_option() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    for bad in ["0", "abc", "1.5", "-1"] {
        let arg = format!("--vtk={bad}");
        let args = ["reproduce", "fig3", arg.as_str(), "--out", s(&out)];
        assert_eq!(sphx(&args), ExitCode::from(2), "{arg}");
        assert_no_output(&out, &arg);
        let msg = Cli::try_parse_from(std::iter::once("sphx").chain(args))
            .expect_err(&arg)
            .to_string();
        assert!(
            msg.contains("--vtk") && msg.contains("1 or more"),
            "{arg}: {msg}"
        );
    }
    // fig2 runs no case: nothing to snapshot.
    assert_eq!(
        sphx(&["reproduce", "fig2", "--vtk", "5", "--out", s(&out)]),
        ExitCode::from(2)
    );
    assert_no_output(&out, "fig2 --vtk 5");
}

/// The snapshot steps, as [`VtkOutput::steps`] gives them to the run loop.
#[test]
fn snapshot_steps_are_every_n_with_the_first_and_the_last() {
    let steps: std::collections::BTreeSet<u64> = VtkOutput::new("x", 10).steps(45).collect();
    assert_eq!(
        steps.into_iter().collect::<Vec<_>>(),
        [0, 10, 20, 30, 40, 45]
    );
}

#[test]
fn a_run_that_blows_up_ends_its_snapshots_with_the_unhealthy_state() {
    // dt = 5e-3 s, far beyond the viscous limit: a particle leaves the channel within a few
    // steps (see divergence.rs), between the snapshot steps 0 and 100.
    let cfg = RunConfig {
        dt: 5e-3,
        ..RunConfig::default()
    };
    let tmp = tempfile::tempdir().unwrap();
    let mut spec = CaseSpec::new("blow-up", cfg, 1.0);
    spec.sample_interval = cfg.dt;
    let v = VtkOutput::new(tmp.path(), 100);
    let r = run_case_with(&spec, &Progress::hidden(), Some(&v)).unwrap();
    assert!(r.outcome.failed(), "{}", r.outcome);
    assert_eq!(v.failure(), None);
    let entries = pvd_entries(&std::fs::read_to_string(v.pvd_path("blow-up")).unwrap());
    let times: Vec<f64> = entries.iter().map(|e| e.0).collect();
    assert_eq!(times, [0.0, r.perf.steps as f64 * cfg.dt], "{}", r.outcome);
    // Binary arrays carry the state as it is, non-finite values or not.
    let last = std::fs::read_to_string(tmp.path().join(&entries[1].1)).unwrap();
    assert_eq!(number_of_points(&last), r.case.n_fluid + r.case.n_wall);
}
