//! The `sphx` command line, in process: exit codes, refusal before any output, the report
//! files of a short reproduction, and the benchmark's JSON.

use serde_json::Value;
use sph_experiments::cli::main_with;
use sph_experiments::setup::paper::FIG6_TIMES;
use std::ffi::OsString;
use std::path::Path;
use std::process::ExitCode;

pub(crate) fn sphx(args: &[&str]) -> ExitCode {
    main_with(
        std::iter::once("sphx")
            .chain(args.iter().copied())
            .map(OsString::from),
    )
}

pub(crate) fn s(p: &Path) -> &str {
    p.to_str().expect("temp paths are UTF-8")
}

/// Nothing at all under `dir` (it may not even exist).
pub(crate) fn assert_no_output(dir: &Path, what: &str) {
    if dir.exists() {
        let files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        assert!(files.is_empty(), "{what}: files written: {files:?}");
    }
}

pub(crate) fn read_json(path: &Path) -> Value {
    // The plain file, or its compressed form where a committed study keeps that one.
    let text = sph_experiments::records::read_text(path).unwrap_or_else(|e| panic!("{e:#}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: not JSON: {e}", path.display()))
}

fn finite_positive(v: &Value, what: &str) -> f64 {
    let x = v
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: not a number: {v}"));
    assert!(x.is_finite() && x > 0.0, "{what} = {x}");
    x
}

#[test]
fn negative_end_time_is_refused_with_code_2_and_no_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // `--t-end=-1` (with `=`) is unambiguously the value -1 to the parser, so the refusal is
    // the validation's (t_end must be > 0), not a parse error.
    assert_eq!(
        sphx(&["reproduce", "fig3", "--t-end=-1", "--out", s(&out)]),
        ExitCode::from(2)
    );
    assert_no_output(&out, "--t-end=-1");
    // Into an existing directory as well.
    assert_eq!(
        sphx(&["reproduce", "fig3", "--t-end=-1", "--out", s(tmp.path())]),
        ExitCode::from(2)
    );
    assert_no_output(tmp.path(), "--t-end=-1 into an existing directory");
    // Written with a space, clap may read -1 as a flag; either way it is invalid input.
    assert_eq!(
        sphx(&["reproduce", "fig3", "--t-end", "-1", "--out", s(&out)]),
        ExitCode::from(2)
    );
    assert_no_output(&out, "--t-end -1");
}

#[test]
fn zero_time_step_is_refused_with_code_2_and_no_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    assert_eq!(
        sphx(&["reproduce", "fig3", "--dt", "0", "--out", s(&out)]),
        ExitCode::from(2)
    );
    assert_no_output(&out, "--dt 0");
    assert_eq!(
        sphx(&[
            "reproduce",
            "fig6",
            "--h-ratio",
            "10",
            "--t-end",
            "0.1",
            "--out",
            s(&out)
        ]),
        ExitCode::from(2)
    );
    assert_no_output(&out, "--h-ratio 10");
}

#[test]
fn bad_arguments_are_code_2() {
    assert_eq!(sphx(&["reproduce", "fig99"]), ExitCode::from(2));
    assert_eq!(sphx(&["frobnicate"]), ExitCode::from(2));
    assert_eq!(
        sphx(&["reproduce", "fig3", "--dt", "abc"]),
        ExitCode::from(2)
    );
    assert_eq!(sphx(&["bench", "--steps", "0"]), ExitCode::from(2));
    // An option without the one it needs.
    assert_eq!(
        sphx(&[
            "reproduce",
            "fig3",
            "--jitter",
            "0.2",
            "--out",
            "/nonexistent/x"
        ]),
        ExitCode::from(2)
    );
}

/// Run `sphx reproduce fig6 --t-end <t_end> --out <tmp> --quiet` and check everything it writes.
fn check_fig6(t_end: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("fig6");
    let code = sphx(&[
        "reproduce",
        "fig6",
        "--t-end",
        t_end,
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(
        code,
        ExitCode::SUCCESS,
        "sphx reproduce fig6 --t-end {t_end}"
    );
    let t_end: f64 = t_end.parse().unwrap();
    let r = read_json(&out.join("fig6.json"));
    assert_eq!(r["schema_version"], 3);
    assert_eq!(r["name"], "fpm-lattice");
    assert_eq!(r["outcome"], "ok");
    for key in ["git_commit", "crate_version"] {
        assert!(
            r[key].as_str().is_some_and(|v| !v.is_empty()),
            "{key}: {}",
            r[key]
        );
    }
    // The case records the configuration actually run.
    let case = &r["case"];
    assert_eq!(case["config"]["scheme"], "fpm");
    assert_eq!(case["t_end"], t_end);
    assert_eq!(case["n_fluid"], 800);
    assert!(case["dt_limits"]["viscous"].is_number());
    // Samples, written as columns: t, errors, vmax, v_y and disorder, from t = 0 to t_end.
    let samples = &r["samples"];
    let ts = samples["t"].as_array().expect("a t column");
    assert!(ts.len() >= 2, "{} samples", ts.len());
    for key in ["t", "linf_rel", "rms_rel", "vmax", "vy_rms_rel", "disorder"] {
        let col = samples[key].as_array().expect(key);
        assert_eq!(col.len(), ts.len(), "column {key}");
        assert!(col.iter().all(|x| x.is_number()), "column {key}: {col:?}");
    }
    assert_eq!(ts[0], 0.0);
    let last_t = ts.last().unwrap().as_f64().unwrap();
    assert!((last_t - t_end).abs() < 1e-12, "last sample at {last_t}");
    let last_linf = samples["linf_rel"].as_array().unwrap().last().unwrap();
    // FPM on the lattice tracks the start-up to 1 % (see transient.rs).
    assert!(last_linf.as_f64().unwrap() < 0.01, "{last_linf}");
    // Fig. 6 profiles at 0.01, 0.1, 1 s: those within the run, each with every fluid particle.
    let profiles = r["profiles"].as_array().expect("profiles");
    let expect: Vec<f64> = FIG6_TIMES
        .iter()
        .copied()
        .filter(|&t| t <= t_end + 1e-12)
        .collect();
    assert_eq!(profiles.len(), expect.len(), "profiles");
    for (p, t) in profiles.iter().zip(expect) {
        assert!(
            (p["t"].as_f64().unwrap() - t).abs() < 1e-12,
            "profile at {} instead of {t}",
            p["t"]
        );
        assert_eq!(p["vx"].as_array().unwrap().len(), 800);
        assert_eq!(p["y"].as_array().unwrap().len(), 800);
    }
    // Too short for the drift detector to judge the developed flow (from 1 s, for 1.5 s).
    assert_eq!(r["drift"]["status"], "too-short");
    assert_eq!(r["drift"]["criterion"]["departure_tol"], 0.01);
    finite_positive(
        &r["perf"]["particle_steps_per_s"],
        "perf.particle_steps_per_s",
    );
    // The figures (output/plot/): SVG documents.
    for f in ["fig6.svg", "fig6-positions.svg", "error.svg"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(
            text.contains("<svg") && text.trim_end().ends_with("</svg>"),
            "{f} is not an SVG document"
        );
    }
    // Nothing left behind by the atomic writes.
    let stray: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().contains(".tmp"))
        .collect();
    assert!(stray.is_empty(), "temporary files left: {stray:?}");
}

#[test]
fn short_fig6_run_writes_its_report() {
    // The requirement: a 0.02 s run (shorter than the default 0.1 s sample interval) works.
    check_fig6("0.02");
}

#[test]
fn fig6_run_to_0_1_s_writes_its_report() {
    check_fig6("0.1");
}

#[test]
fn bench_writes_every_scheme_in_every_scene_with_the_machine() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("b.json");
    assert_eq!(
        sphx(&[
            "bench",
            "--steps",
            "200",
            "--repeats",
            "1",
            "--member-horizon",
            "0.05",
            "--json",
            s(&path)
        ]),
        ExitCode::SUCCESS
    );
    let b = read_json(&path);
    // Members per hour: SPH and FPM, each one run per thread to the horizon (500 steps).
    let members = b["members"].as_array().expect("members per hour");
    assert_eq!(members.len(), 2);
    for m in members {
        assert_eq!(m["steps"].as_u64(), Some(500));
        let (wall, mph) = (
            m["wall_s"].as_f64().unwrap(),
            m["members_per_hour"].as_f64().unwrap(),
        );
        let threads = m["threads"].as_f64().unwrap();
        assert!(
            wall > 0.0 && (mph * wall / 3600.0 - threads).abs() < 1e-5 * threads, // 7 digits kept
            "{m}"
        );
    }
    let rows = b["schemes"]
        .as_array()
        .expect("an entry per scheme and scene");
    let names: Vec<String> = rows
        .iter()
        .map(|r| {
            let (scheme, scene) = (r["scheme"].as_str(), r["scene"].as_str());
            format!("{} {}", scheme.unwrap(), scene.unwrap())
        })
        .collect();
    assert_eq!(
        names,
        [
            "sph poiseuille",
            "cspm poiseuille",
            "kgc poiseuille",
            "fpm poiseuille",
            "sph kolmogorov",
            "cspm kolmogorov",
            "kgc kolmogorov",
            "fpm kolmogorov",
            "sph couette",
            "cspm couette",
            "kgc couette",
            "fpm couette"
        ]
    );
    for r in rows {
        let scheme = format!("{} {}", r["scheme"].as_str().unwrap(), r["scene"]);
        let ps = finite_positive(
            &r["particle_steps_per_s"],
            &format!("{scheme}.particle_steps_per_s"),
        );
        let pe = finite_positive(
            &r["pair_evals_per_s"],
            &format!("{scheme}.pair_evals_per_s"),
        );
        // Every fluid particle has ~12-20 listed neighbours: pair rate > particle rate.
        assert!(
            pe > 5.0 * ps,
            "{scheme}: {pe} pair evaluations/s vs {ps} particle-steps/s"
        );
        assert_eq!(r["steps"], 200);
        assert_eq!(r["n_fluid"], 800);
        finite_positive(&r["cost_vs_sph"], &format!("{scheme}.cost_vs_sph"));
    }
    assert!(b["machine"]["cores"].as_u64().unwrap() >= 1);
    assert!(!b["machine"]["cpu_model"].as_str().unwrap().is_empty());
    assert!(b["git_commit"].is_string());
}

#[test]
fn reproduce_all_writes_every_figure_the_table_and_an_index() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("reports");
    let code = sphx(&[
        "reproduce",
        "all",
        "--t-end",
        "0.02",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(code, ExitCode::SUCCESS);
    for f in [
        "fig2/fig2.svg",
        "fig2/fig2.json",
        "fig3/fig3.json",
        "fig3/fig4.svg",
        "fig5/fig5.svg",
        "fig6/fig6.json",
        "fig7/fig7.svg",
        "fig7/fig7-positions.svg",
        "fig8/fig8.svg",
        "fig8/fig8.json",
        "table1/table1.md",
        "index.html",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // Every link of the index page points at a file that exists.
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let links: Vec<&str> = html
        .split("href=\"")
        .skip(1)
        .filter_map(|t| t.split('"').next())
        .collect();
    assert!(links.len() > 10, "only {} links", links.len());
    for l in links {
        assert!(out.join(l).is_file(), "index links to missing {l}");
    }
    // Every page passes the static checks (each reachable from the index) and leads with its
    // finding.
    let pages = check_pages::check_pages_static(&out).unwrap();
    assert!(pages.passed(), "{pages}");
    assert!(pages.pages.len() >= 8, "{pages}");
    for p in &pages.pages {
        let html = std::fs::read_to_string(out.join(&p.path)).unwrap();
        let at = html.find("<section class=\"finding\">");
        assert!(
            at.is_some_and(|i| html[..i].matches("<table").count() == 0),
            "{}: no finding before the first table",
            p.path.display()
        );
    }
    // Six rows, regular and irregular; the runs only reached 0.02 s, so no values.
    let t = read_json(&out.join("table1/table1.json"));
    let rows = t["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    assert_eq!(
        rows.iter().filter(|r| r["layout"] == "irregular").count(),
        3
    );
    assert!(rows.iter().all(|r| r["vmax"].is_null()));
    // Fig. 2: the lattice and the mesh, with their statistics.
    let f2 = read_json(&out.join("fig2/fig2.json"));
    assert_eq!(f2["layouts"][0]["stats"]["n_fluid"], 800);
    let n_mesh = f2["layouts"][1]["stats"]["n_fluid"].as_u64().unwrap();
    assert!((1000..=1100).contains(&n_mesh), "{n_mesh} mesh particles");
    assert!(
        f2["layouts"][1]["stats"]["mesh_min_angle_deg"]
            .as_f64()
            .unwrap()
            > 27.5
    );
}

#[test]
fn a_variant_sets_its_choices_and_writes_beside_the_literal_results() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("v");
    let code = sphx(&[
        "reproduce",
        "fig3",
        "--variant",
        "morris-offset-summation",
        "--t-end",
        "0.01",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(code, ExitCode::SUCCESS);
    let c = &read_json(&out.join("fig3.json"))["case"]["config"];
    assert_eq!(c["wall"]["treatment"]["kind"], "morris");
    assert_eq!(c["eos"], "offset");
    assert_eq!(c["density"], "summation");
    assert_eq!(c["layout"]["kind"], "lattice");
    // Only those three: the rest stays the paper's.
    assert_eq!(c["viscosity"], "stress");
    assert_eq!(c["dt"], 1e-4);
    assert_eq!(c["scheme"], "sph");
}

#[test]
fn search_runs_the_selected_grid_points_and_classifies_them() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("search");
    let code = sphx(&[
        "search",
        "--t-end",
        "0.05",
        "--only",
        "morris-offset-continuity-dt1e-4",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(code, ExitCode::SUCCESS);
    let r = read_json(&out.join("search.json"));
    let rows = r["rows"].as_array().unwrap();
    // The eq. 14 run and its Morris-viscosity probe.
    assert_eq!(rows.len(), 2);
    for row in rows {
        assert_eq!(row["verdict"], "too-short", "{}", row["name"]);
        assert!(row["error_0_1"].is_null());
        assert!(row["series"].as_array().unwrap().len() >= 2);
    }
    assert!(out.join("search.md").is_file() && out.join("search.svg").is_file());
    // Nothing matches: an input error naming the field.
    assert_eq!(
        sphx(&["search", "--only", "no-such-setup", "--out", s(&out)]),
        ExitCode::from(2)
    );
}

/// `sphx <args> --out <tmp>`: refused as invalid input (code 2) before writing anything.
fn assert_refused(args: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut all = args.to_vec();
    all.extend(["--out", s(&out), "--quiet"]);
    let what = args.join(" ");
    assert_eq!(sphx(&all), ExitCode::from(2), "sphx {what}");
    assert_no_output(&out, &what);
}

/// `sphx reproduce <args> --out <tmp>`: exits 0; returns the `case.config` of `<json>`.
fn reproduce_config(args: &[&str], json: &str) -> Value {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut all = vec!["reproduce"];
    all.extend(args);
    all.extend(["--out", s(&out), "--quiet"]);
    let what = args.join(" ");
    assert_eq!(sphx(&all), ExitCode::SUCCESS, "sphx reproduce {what}");
    read_json(&out.join(json))["case"]["config"].clone()
}

#[test]
fn seed_is_refused_where_every_run_is_on_the_lattice() {
    // The short end time keeps a refusal that does not happen cheap.
    for which in ["fig3", "fig6"] {
        assert_refused(&["reproduce", which, "--seed", "3", "--t-end", "0.001"]);
    }
    // A lattice chosen on the command line replaces the seeded mesh of fig7 and the spectrum.
    assert_refused(&[
        "reproduce",
        "fig7",
        "--layout",
        "lattice",
        "--seed",
        "3",
        "--t-end",
        "0.001",
    ]);
    assert_refused(&[
        "spectrum", "--layout", "lattice", "--seed", "3", "--times", "0",
    ]);
}

#[test]
fn seed_is_taken_where_a_run_has_a_seeded_layout() {
    let c = reproduce_config(&["fig7", "--seed", "3", "--t-end", "0.001"], "fig7.json");
    assert_eq!(c["layout"]["kind"], "mesh");
    assert_eq!(c["layout"]["seed"], 3);
    let c = reproduce_config(
        &[
            "fig3", "--layout", "jittered", "--seed", "3", "--t-end", "0.001",
        ],
        "fig3.json",
    );
    assert_eq!(c["layout"]["kind"], "jittered");
    assert_eq!(c["layout"]["seed"], 3);
    let c = reproduce_config(
        &[
            "fig6", "--layout", "mesh", "--seed", "3", "--t-end", "0.001",
        ],
        "fig6.json",
    );
    assert_eq!(c["layout"]["kind"], "mesh");
    assert_eq!(c["layout"]["seed"], 3);
}

#[test]
fn seed_is_taken_by_all_since_some_of_its_runs_are_on_the_mesh() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("reports");
    let code = sphx(&[
        "reproduce",
        "all",
        "--seed",
        "3",
        "--t-end",
        "0.001",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(code, ExitCode::SUCCESS);
    // The mesh runs have the seed, the lattice runs stay on the lattice.
    let c = &read_json(&out.join("fig7/fig7.json"))["case"]["config"];
    assert_eq!(c["layout"]["seed"], 3);
    let c = &read_json(&out.join("fig3/fig3.json"))["case"]["config"];
    assert_eq!(c["layout"]["kind"], "lattice");
}

#[test]
fn wall_d_is_refused_without_repulsive_walls() {
    for wall in ["morris", "adami"] {
        assert_refused(&[
            "reproduce",
            "fig3",
            "--wall",
            wall,
            "--wall-d",
            "0.02",
            "--t-end",
            "0.001",
        ]);
    }
    // The variant's Morris walls, too.
    assert_refused(&[
        "reproduce",
        "fig3",
        "--variant",
        "morris-offset-summation",
        "--wall-d",
        "0.02",
        "--t-end",
        "0.001",
    ]);
    assert_refused(&[
        "spectrum", "--wall", "morris", "--wall-d", "0.02", "--times", "0",
    ]);
}

#[test]
fn wall_d_is_taken_with_repulsive_walls() {
    // The default walls are repulsive, so naming them is not needed.
    for args in [
        &["fig3", "--wall-d", "0.02", "--t-end", "0.001"][..],
        &[
            "fig3",
            "--wall",
            "repulsive",
            "--wall-d",
            "0.02",
            "--t-end",
            "0.001",
        ],
    ] {
        let c = reproduce_config(args, "fig3.json");
        let t = &c["wall"]["treatment"];
        assert_eq!(t["kind"], "repulsive", "{args:?}");
        assert_eq!(t["repulsion"]["d"], 0.02, "{args:?}");
    }
}

#[test]
fn jitter_is_refused_without_the_jittered_layout() {
    for which in ["fig3", "fig7"] {
        assert_refused(&["reproduce", which, "--jitter", "0.2", "--t-end", "0.001"]);
        assert_refused(&[
            "reproduce",
            which,
            "--layout",
            "mesh",
            "--jitter",
            "0.2",
            "--t-end",
            "0.001",
        ]);
    }
    assert_refused(&["spectrum", "--jitter", "0.2", "--times", "0"]);
    // With the jittered layout it is the amplitude.
    let c = reproduce_config(
        &[
            "fig3", "--layout", "jittered", "--jitter", "0.2", "--t-end", "0.001",
        ],
        "fig3.json",
    );
    assert_eq!(c["layout"]["kind"], "jittered");
    assert_eq!(c["layout"]["amplitude"], 0.2);
}

#[test]
fn spectrum_has_no_end_time() {
    // Its end is the last of --times; --t-end is an unknown argument to clap.
    assert_refused(&["spectrum", "--t-end", "1", "--times", "0"]);
    assert_refused(&["spectrum", "--t-end=1", "--times", "0"]);
}

#[test]
fn fig6_records_the_chosen_wall_scheme_and_kernel() {
    for (flag, value, pointer) in [
        ("--wall", "adami", "/wall/treatment/kind"),
        ("--scheme", "kgc", "/scheme"),
        ("--scheme", "cspm", "/scheme"),
        ("--kernel", "quintic-spline", "/kernel"),
        ("--kernel", "wendland-c4", "/kernel"),
        ("--kernel", "gaussian", "/kernel"),
    ] {
        let c = reproduce_config(&["fig6", flag, value, "--t-end", "0.002"], "fig6.json");
        assert_eq!(
            c.pointer(pointer),
            Some(&Value::from(value)),
            "{flag} {value}"
        );
        // The other choices stay fig6's.
        if flag != "--scheme" {
            assert_eq!(c["scheme"], "fpm", "{flag} {value}");
        }
        if flag != "--wall" {
            assert_eq!(
                c["wall"]["treatment"]["kind"], "repulsive",
                "{flag} {value}"
            );
        }
        if flag != "--kernel" {
            assert_eq!(c["kernel"], "cubic-spline", "{flag} {value}");
        }
        assert_eq!(c["layout"]["kind"], "lattice", "{flag} {value}");
    }
}

/// `reproduce all` writes every output it can: one that fails (here fig3's directory is a file)
/// is named at the end, with exit code 1, and the others are all written.
#[test]
fn reproduce_all_writes_the_rest_when_one_output_fails() {
    use sph_experiments::cli::try_main_with;
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("all");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("fig3"), "not a directory").unwrap();
    let args = [
        "sphx",
        "reproduce",
        "all",
        "--t-end",
        "0.002",
        "--out",
        s(&out),
        "--quiet",
    ];
    let f = try_main_with(args.iter().map(OsString::from)).expect_err("fig3 cannot be written");
    assert_eq!(f.code, 1, "{}", f.message);
    assert!(
        f.message.contains("fig3") && f.message.contains("1 of the outputs"),
        "{}",
        f.message
    );
    for f in [
        "fig2/fig2.json",
        "fig5/fig5.json",
        "fig6/fig6.json",
        "fig7/fig7.json",
        "fig8/fig8.json",
        "table1/table1.json",
        "index.html",
    ] {
        assert!(out.join(f).is_file(), "{f} was not written");
    }
    assert_eq!(
        std::fs::read_to_string(out.join("fig3")).unwrap(),
        "not a directory"
    );
}

/// The run of `reproduce fig6 <args> --t-end 0.01` as its JSON (config and samples).
fn fig6_record(args: &[&str]) -> Value {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut all = vec!["reproduce", "fig6", "--t-end", "0.01"];
    all.extend(args);
    all.extend(["--out", s(&out), "--quiet", "--slim"]);
    assert_eq!(sphx(&all), ExitCode::SUCCESS, "sphx {}", all.join(" "));
    read_json(&out.join("fig6.json"))
}

#[test]
fn set_reaches_a_field_by_its_path_as_the_named_option_does() {
    let by_set = fig6_record(&["--set", "kernel=wendland-c4", "--set", "h_ratio=1.0"]);
    let by_option = fig6_record(&["--kernel", "wendland-c4", "--h-ratio", "1.0"]);
    assert_eq!(by_set["case"]["config"]["kernel"], "wendland-c4");
    assert_eq!(by_set["case"]["config"]["h_ratio"], 1.0);
    assert_eq!(by_set["case"], by_option["case"]);
    assert_eq!(by_set["samples"], by_option["samples"]);
    assert_eq!(by_set["drift"], by_option["drift"]);
    // A field no option names: the wall particles' offset, and a nested limit.
    let c = reproduce_config(
        &[
            "fig3",
            "--t-end",
            "0.001",
            "--set",
            "wall.x_offset=0.5",
            "--set",
            "limits.max_fallback_fraction=0.2",
        ],
        "fig3.json",
    );
    assert_eq!(c["wall"]["x_offset"], 0.5);
    assert_eq!(c["limits"]["max_fallback_fraction"], 0.2);
}

/// `sphx <args> --out <tmp>` exits 2, writes nothing and names `field` in its message.
fn assert_refused_naming(args: &[&str], field: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut all = args.to_vec();
    all.extend(["--out", s(&out), "--quiet"]);
    let f = sph_experiments::cli::try_main_with(
        std::iter::once("sphx")
            .chain(all.iter().copied())
            .map(OsString::from),
    )
    .expect_err("refused");
    assert_eq!(f.code, 2, "{}: {}", all.join(" "), f.message);
    assert!(
        f.message.contains(field),
        "{}: the message names {field}: {}",
        all.join(" "),
        f.message
    );
    assert_no_output(&out, &all.join(" "));
}

#[test]
fn a_bad_set_is_refused_naming_the_field() {
    let run = ["reproduce", "fig3", "--t-end", "0.001"];
    let with = |set: &'static str| {
        let mut v = run.to_vec();
        v.extend(["--set", set]);
        v
    };
    // An unknown field, a value of the wrong type, a value out of range, no `=` at all.
    assert_refused_naming(&with("no_such_field=1"), "no_such_field");
    assert_refused_naming(&with("wall.no_such=1"), "wall.no_such");
    assert_refused_naming(&with("h_ratio=abc"), "h_ratio");
    assert_refused_naming(&with("kernel=no-such-kernel"), "kernel");
    assert_refused_naming(&with("scene.nx=2.5"), "scene.nx");
    assert_refused_naming(&with("h_ratio=-1"), "h_ratio");
    assert_refused_naming(&with("dt_factor=0"), "dt_factor");
    assert_refused_naming(&with("kernel"), "set");
}
