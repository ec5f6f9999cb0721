//! Configuration validation: a bad field is refused with its dotted name, its value and the
//! allowed range, by `validate`, by `System::new` and by `CaseSpec::validate`.

use sph_core::scene::Layout;
use sph_core::{ConfigError, RunConfig, System};
use sph_experiments::run::CaseSpec;

fn refused(cfg: RunConfig, field: &str, allowed_contains: &str) -> ConfigError {
    let e = cfg.validate().expect_err(field);
    assert_eq!(e.field, field, "{e}");
    let msg = e.to_string();
    assert!(msg.contains(field), "message names the field: {msg}");
    assert!(msg.contains(&e.value), "message gives the value: {msg}");
    assert!(
        msg.contains(allowed_contains),
        "message states the allowed range ({allowed_contains}): {msg}"
    );
    assert!(
        msg.contains(e.allowed),
        "message states the allowed range: {msg}"
    );
    // The same refusal wherever a configuration enters.
    assert_eq!(System::new(cfg).err().as_ref(), Some(&e));
    assert_eq!(
        CaseSpec::new("x", cfg, 1.0).validate().err().as_ref(),
        Some(&e)
    );
    e
}

#[test]
fn defaults_are_valid() {
    RunConfig::default().validate().unwrap();
    // The boundaries of the ranges are inside them.
    RunConfig {
        h_ratio: 3.0,
        layout: Layout::Jittered {
            amplitude: 0.5,
            seed: 0,
        },
        ..RunConfig::default()
    }
    .validate()
    .unwrap();
    RunConfig {
        h_ratio: 0.5,
        ..RunConfig::default()
    }
    .validate()
    .unwrap();
}

#[test]
fn bad_fields_are_named_with_their_range() {
    let d = RunConfig::default;
    let mut c = d();
    c.scene.nu = -1.0;
    let e = refused(c, "scene.nu", "> 0");
    assert_eq!(e.value, "-1");
    let e = refused(RunConfig { dt: 0.0, ..d() }, "dt", "> 0");
    assert_eq!(e.value, "0");
    refused(
        RunConfig {
            dt: f64::NAN,
            ..d()
        },
        "dt",
        "finite",
    );
    refused(RunConfig { dt: -1e-4, ..d() }, "dt", "> 0");
    refused(
        RunConfig {
            h_ratio: 10.0,
            ..d()
        },
        "h_ratio",
        "0.5..=3.0",
    );
    refused(
        RunConfig {
            h_ratio: 3.0 + 1e-9,
            ..d()
        },
        "h_ratio",
        "0.5..=3.0",
    );
    refused(
        RunConfig {
            layout: Layout::Jittered {
                amplitude: 0.9,
                seed: 1,
            },
            ..d()
        },
        "layout.amplitude",
        "0..=0.5",
    );
    refused(
        RunConfig {
            layout: Layout::Jittered {
                amplitude: -0.1,
                seed: 1,
            },
            ..d()
        },
        "layout.amplitude",
        "0..=0.5",
    );
    refused(
        RunConfig {
            sound_speed: Some(0.0),
            ..d()
        },
        "sound_speed",
        "> 0",
    );
    refused(RunConfig { delta: 1.0, ..d() }, "delta", "0 < delta < 1");
    refused(
        RunConfig {
            skin_ratio: 3.0,
            ..d()
        },
        "skin_ratio",
        "0..=2",
    );
    refused(
        RunConfig {
            cond_limit: 0.5,
            ..d()
        },
        "cond_limit",
        ">= 1",
    );
    let mut c = d();
    c.scene.gap = f64::INFINITY;
    refused(c, "scene.gap", "finite");
    let mut c = d();
    c.scene.body_force = -2e-4;
    refused(c, "scene.body_force", ">= 0");
    // A non-square lattice: 21 columns over the paper's width.
    let mut c = d();
    c.scene.nx = 21;
    refused(c, "scene.nx", "square");
    let mut c = d();
    c.wall.spacing = 0.0;
    refused(c, "wall.spacing", "0.1..=4");
    let mut c = d();
    if let sph_core::wall::WallTreatment::Repulsive(r) = &mut c.wall.treatment {
        r.repulsion.n2 = 12;
    }
    refused(c, "wall.treatment.repulsion.n2", "0..n1");
}

#[test]
fn bad_run_parameters_are_named() {
    let e = CaseSpec::new("x", RunConfig::default(), -1.0)
        .validate()
        .unwrap_err();
    assert_eq!(e.field, "t_end");
    assert!(e.to_string().contains("0 < t_end <= 10000"), "{e}");
    let mut s = CaseSpec::new("x", RunConfig::default(), 1.0);
    s.sample_interval = 0.0;
    let e = s.validate().unwrap_err();
    assert_eq!(e.field, "sample_interval");
    assert!(e.to_string().contains("dt <= sample_interval"), "{e}");
}
