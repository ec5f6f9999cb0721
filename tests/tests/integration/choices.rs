//! The run-time choices (`choice!`): one name per option, the same in JSON, in `FromStr`/Display
//! and on the command line; the wall treatment's tag; `RunConfig`'s JSON form.

use super::cli::{assert_no_output, read_json, s, sphx};
use sph_core::kernel::KernelKind;
use sph_core::physics::eos::Eos;
use sph_core::scene::{Layout, LayoutKind};
use sph_core::wall::{MorrisStress, RepulsiveStress, WallKind, WallTreatment};
use sph_core::{DensityModel, RunConfig, Scheme, System, Viscosity};
use std::collections::HashSet;
use std::process::ExitCode;

/// Lower-case kebab-case: `[a-z0-9]+(-[a-z0-9]+)*`.
fn is_kebab(name: &str) -> bool {
    !name.is_empty()
        && name.split('-').all(|w| {
            !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
        })
}

#[test]
fn kebab_check_refuses_what_it_should() {
    for ok in ["sph", "wendland-c2", "cubic-spline"] {
        assert!(is_kebab(ok), "{ok}");
    }
    for bad in [
        "",
        "Sph",
        "cubic_spline",
        "-sph",
        "sph-",
        "a--b",
        "leap frog",
    ] {
        assert!(!is_kebab(bad), "{bad:?}");
    }
}

/// Every value of a choice enum: its names are `expected` in order, unique and kebab-case; JSON,
/// Display and FromStr all use `name()`; unknown names are refused.
macro_rules! check_choice {
    ($t:ty, [$($name:literal),+ $(,)?]) => {{
        let expected: &[&str] = &[$($name),+];
        let names: Vec<&str> = <$t>::ALL.iter().map(|v| v.name()).collect();
        assert_eq!(names, expected, "{}::ALL", stringify!($t));
        let unique: HashSet<&str> = names.iter().copied().collect();
        assert_eq!(unique.len(), names.len(), "{}: names repeat", stringify!($t));
        for &v in <$t>::ALL {
            let name = v.name();
            assert!(is_kebab(name), "{}: {name:?} is not kebab-case", stringify!($t));
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(json, format!("\"{name}\""), "{v:?} in JSON");
            let back: $t = serde_json::from_str(&json)
                .unwrap_or_else(|e| panic!("{json} does not parse back: {e}"));
            assert_eq!(back, v, "{json}");
            assert_eq!(v.to_string(), name, "Display of {v:?}");
            assert_eq!(name.parse::<$t>(), Ok(v), "FromStr of {name:?}");
            // Names are exact: not the Rust variant's spelling, not upper case.
            let debug = format!("{v:?}");
            if debug != name {
                assert!(debug.parse::<$t>().is_err(), "FromStr accepts {debug:?}");
                assert!(
                    serde_json::from_str::<$t>(&format!("\"{debug}\"")).is_err(),
                    "JSON accepts {debug:?}"
                );
            }
            let upper = name.to_uppercase();
            assert!(upper.parse::<$t>().is_err(), "FromStr accepts {upper:?}");
        }
        let e = "no-such-choice".parse::<$t>().expect_err("an unknown name");
        for name in expected {
            assert!(e.contains(name), "error lists {name}: {e}");
        }
        assert!(serde_json::from_str::<$t>("\"no-such-choice\"").is_err());
    }};
}

#[test]
fn every_choice_has_one_name_in_json_display_and_from_str() {
    check_choice!(Scheme, ["sph", "cspm", "kgc", "fpm"]);
    check_choice!(
        KernelKind,
        [
            "cubic-spline",
            "quintic-spline",
            "wendland-c2",
            "wendland-c4",
            "gaussian"
        ]
    );
    check_choice!(WallKind, ["repulsive", "morris", "adami"]);
    check_choice!(Eos, ["linear", "offset"]);
    check_choice!(DensityModel, ["continuity", "summation"]);
    check_choice!(Viscosity, ["stress", "morris"]);
    check_choice!(LayoutKind, ["lattice", "jittered", "mesh"]);
    check_choice!(RepulsiveStress, ["own", "mirror"]);
    check_choice!(MorrisStress, ["extrapolated", "mirror"]);
    check_choice!(
        sph_core::diagnostics::drift::DriftStatus,
        [
            "lost",
            "frozen",
            "wrong-state",
            "drifting",
            "steady",
            "too-short"
        ]
    );
}

#[test]
fn wall_treatment_is_tagged_with_its_kind_name() {
    for &k in WallKind::ALL {
        let t = WallTreatment::of(k);
        assert_eq!(t.kind(), k);
        assert_eq!(t.name(), k.name());
        let v = serde_json::to_value(t).unwrap();
        assert_eq!(v["kind"], k.name(), "{v}");
        let back: WallTreatment = serde_json::from_value(v.clone()).unwrap();
        assert_eq!(back, t, "{v}");
        assert_eq!(back.kind(), k);
    }
    // The documented form of a Morris wall.
    let t: WallTreatment = serde_json::from_str(
        r#"{"kind":"morris","rows":null,"beta_max":1.5,"stress":"extrapolated"}"#,
    )
    .unwrap();
    assert_eq!(t, WallTreatment::of(WallKind::Morris));
}

#[test]
fn layout_is_tagged_with_its_kind_name() {
    let layouts = [
        Layout::Lattice,
        Layout::Jittered {
            amplitude: 0.2,
            seed: 5,
        },
        Layout::mesh(3),
    ];
    let kinds: Vec<LayoutKind> = layouts.iter().map(|l| l.kind()).collect();
    assert_eq!(kinds, LayoutKind::ALL);
    for l in layouts {
        let v = serde_json::to_value(l).unwrap();
        assert_eq!(v["kind"], l.kind().name(), "{v}");
        assert_eq!(serde_json::from_value::<Layout>(v).unwrap(), l);
    }
}

#[test]
fn a_config_naming_the_removed_integrator_is_refused() {
    // Only leap-frog exists, so the field is gone: naming it is an error, not a silent no-op.
    let e = serde_json::from_str::<RunConfig>(r#"{"integrator": "leap-frog"}"#)
        .expect_err("integrator is not a field");
    assert!(e.to_string().contains("integrator"), "{e}");
    // Beside valid fields too; without it the same text is a valid configuration.
    let with = r#"{"dt": 0.0001, "integrator": "leap-frog", "scheme": "fpm"}"#;
    let e = serde_json::from_str::<RunConfig>(with).expect_err("integrator is not a field");
    assert!(e.to_string().contains("integrator"), "{e}");
    let without: RunConfig = serde_json::from_str(r#"{"dt": 0.0001, "scheme": "fpm"}"#).unwrap();
    assert_eq!(without.scheme, Scheme::Fpm);
    assert_eq!(
        serde_json::from_str::<RunConfig>("{}").unwrap(),
        RunConfig::default()
    );
}

#[test]
fn a_config_survives_json_unchanged() {
    let d = RunConfig::default();
    let mut configs = vec![d];
    // Every choice away from its default, on one or another configuration.
    let mut c = RunConfig {
        scheme: Scheme::Kgc,
        kernel: KernelKind::WendlandC4,
        eos: Eos::Offset,
        density: DensityModel::Summation,
        viscosity: Viscosity::Morris,
        layout: Layout::Jittered {
            amplitude: 0.25,
            seed: 7,
        },
        sound_speed: Some(0.0125),
        density_diffusion: sph_core::terms::DensityDiffusion { delta: 0.1 },
        shifting: sph_core::terms::Shifting {
            c: 0.05,
            ..Default::default()
        },
        h_ratio: 1.3,
        ..d
    };
    c.wall = c.wall.with_kind(WallKind::Morris);
    if let WallTreatment::Morris(m) = &mut c.wall.treatment {
        m.rows = Some(3);
        m.stress = MorrisStress::Mirror;
    }
    c.wall.x_offset = 0.5;
    configs.push(c);
    let mut c = RunConfig {
        scheme: Scheme::Cspm,
        kernel: KernelKind::Gaussian,
        layout: Layout::mesh(11),
        ..d
    };
    c.wall = c.wall.with_kind(WallKind::Adami);
    configs.push(c);
    let mut c = RunConfig {
        scheme: Scheme::Fpm,
        ..d
    };
    if let WallTreatment::Repulsive(r) = &mut c.wall.treatment {
        r.stress = RepulsiveStress::Mirror;
        r.repulsion.d = 0.02;
    }
    configs.push(c);
    for c in configs {
        let json = serde_json::to_string(&c).unwrap();
        let back: RunConfig = serde_json::from_str(&json).unwrap_or_else(|e| panic!("{json}: {e}"));
        assert_eq!(back, c, "{json}");
    }
}

/// `reproduce fig3 --<flag> <name> --t-end 0.001`: accepted, and the report's configuration
/// holds `name` at `pointer`; the clap value of each choice is its serde name.
fn cli_takes_every_name(flag: &str, names: &[&str], pointer: &str) {
    let tmp = tempfile::tempdir().unwrap();
    for &name in names {
        let out = tmp.path().join(name);
        let code = sphx(&[
            "reproduce",
            "fig3",
            &format!("--{flag}"),
            name,
            "--t-end",
            "0.001",
            "--out",
            s(&out),
            "--quiet",
        ]);
        assert_eq!(code, ExitCode::SUCCESS, "--{flag} {name}");
        let config = &read_json(&out.join("fig3.json"))["case"]["config"];
        assert_eq!(
            config.pointer(pointer),
            Some(&serde_json::Value::from(name)),
            "--{flag} {name}"
        );
    }
    // Not a name: a parse error, nothing run.
    let upper = names[0].to_uppercase();
    for bad in ["no-such-choice", upper.as_str()] {
        let out = tmp.path().join("bad");
        let code = sphx(&[
            "reproduce",
            "fig3",
            &format!("--{flag}"),
            bad,
            "--out",
            s(&out),
        ]);
        assert_eq!(code, ExitCode::from(2), "--{flag} {bad}");
        assert_no_output(&out, &format!("--{flag} {bad}"));
    }
}

fn names<T: Copy>(all: &[T], name: fn(T) -> &'static str) -> Vec<&'static str> {
    all.iter().map(|&v| name(v)).collect()
}

#[test]
fn cli_scheme_values_are_the_serde_names() {
    cli_takes_every_name("scheme", &names(Scheme::ALL, Scheme::name), "/scheme");
}

#[test]
fn cli_kernel_values_are_the_serde_names() {
    cli_takes_every_name(
        "kernel",
        &names(KernelKind::ALL, KernelKind::name),
        "/kernel",
    );
}

#[test]
fn cli_wall_values_are_the_serde_names() {
    cli_takes_every_name(
        "wall",
        &names(WallKind::ALL, WallKind::name),
        "/wall/treatment/kind",
    );
}

#[test]
fn cli_eos_density_viscosity_values_are_the_serde_names() {
    cli_takes_every_name("eos", &names(Eos::ALL, Eos::name), "/eos");
    cli_takes_every_name(
        "density",
        &names(DensityModel::ALL, DensityModel::name),
        "/density",
    );
    cli_takes_every_name(
        "viscosity",
        &names(Viscosity::ALL, Viscosity::name),
        "/viscosity",
    );
}

#[test]
fn cli_layout_values_are_the_serde_names() {
    cli_takes_every_name(
        "layout",
        &names(LayoutKind::ALL, LayoutKind::name),
        "/layout/kind",
    );
}

/// The optional physics as one list (`RunConfig::optional`): every entry is a field of the
/// configuration, off by default (no words in a description, nothing installed), and when set
/// it installs one piece into the step and says so in words; its named option and `--set`
/// give the same configuration.
#[test]
fn every_piece_of_optional_physics_is_one_field_off_by_default() {
    let d = RunConfig::default();
    let json = serde_json::to_value(d).unwrap();
    let on = [
        ("viscosity", "morris"),
        ("pressure_gradient", "conservative"),
        ("density_diffusion", "0.1"),
        ("shifting", "0.1"),
        ("xsph", "0.3"),
        ("transport_velocity", "1.0"),
    ];
    // The pieces that need a corrected scheme are tried with FPM, the transport velocity with
    // walls that fill the support.
    let needs_fpm = |field: &str| field == "pressure_gradient";
    let needs_rows = |field: &str| field == "transport_velocity";
    // What each installs into the step: the transport velocity is a position velocity and
    // the rate term of its extra stress.
    let installs = |field: &str| if field == "transport_velocity" { 2 } else { 1 };
    assert_eq!(d.optional().len(), on.len(), "a piece without a case here");
    let tmp = tempfile::tempdir().unwrap();
    let config_of = |args: &[&str], dir: &str| {
        let out = tmp.path().join(dir);
        let mut a = vec![
            "reproduce",
            "fig3",
            "--t-end",
            "0.001",
            "--quiet",
            "--out",
            s(&out),
        ];
        a.extend_from_slice(args);
        assert_eq!(sphx(&a), ExitCode::SUCCESS, "{args:?}");
        read_json(&out.join("fig3.json"))["case"]["config"].clone()
    };
    for (t, (field, value)) in d.optional().into_iter().zip(on) {
        assert_eq!(t.field(), field);
        assert_eq!(t.describe(), None, "{field} is on by default");
        let v: serde_json::Value = value.parse().unwrap_or_else(|_| value.into());
        let mut j = json.clone();
        if needs_fpm(field) {
            j["scheme"] = "fpm".into();
        }
        if needs_rows(field) {
            j["wall"]["treatment"] = serde_json::json!({"kind": "morris"});
        }
        // What the same configuration installs without the piece.
        let off: RunConfig = serde_json::from_value(j.clone()).unwrap();
        let base = System::new(off).unwrap().optional_names();
        j[field] = v.clone();
        let cfg: RunConfig = serde_json::from_value(j).unwrap();
        // A field of the configuration: written when on (a piece may be left out at its
        // default, so that configurations written before it read the same).
        assert_eq!(
            serde_json::to_value(cfg).unwrap()[field],
            v,
            "{field} is not a configuration field"
        );
        let words: Vec<String> = cfg.optional().iter().filter_map(|t| t.describe()).collect();
        assert_eq!(words.len(), 1, "{field}: {words:?}");
        let names = System::new(cfg).unwrap().optional_names();
        assert_eq!(
            names.len(),
            base.len() + installs(field),
            "{field}: {names:?}"
        );
        let flag = format!("--{}", t.flag().0);
        let set = format!("{field}={value}");
        let scheme: &[&str] = if needs_fpm(field) {
            &["--scheme", "fpm"]
        } else if needs_rows(field) {
            &["--wall", "morris"]
        } else {
            &[]
        };
        let named = config_of(
            &[scheme, &[&flag, value]].concat(),
            &format!("{field}-named"),
        );
        assert_eq!(named[field], v, "{flag} {value}");
        assert_eq!(
            named,
            config_of(
                &[scheme, &["--set", &set]].concat(),
                &format!("{field}-set")
            ),
            "{flag}"
        );
    }
}
