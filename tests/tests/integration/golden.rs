//! The golden states over every physics path: a matrix of configurations (every scene, scheme,
//! wall treatment, layout, kernel, equation of state, density form and optional term, each in
//! combination with the schemes and walls it runs beside), each hashed after a few steps and
//! held to `tests/golden/path-hashes.txt`. With the channel's 24 states and the wall-free ones,
//! these files are the physics fingerprint of a build; a test holds every committed record and
//! every shipped study to the paths the matrix reaches.

use rayon::prelude::*;
use sph_core::RunConfig;
use sph_experiments::setup::paths::requirements;
use sph_experiments::setup::{resolve_strict, Override};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Steps before a golden state is hashed (as the channel's 24).
const STEPS: u64 = 60;

/// The disordered start every path state runs from (the channel's golden jitter).
const JITTER: [&str; 3] = ["layout=jittered", "jitter=0.3", "seed=4"];

/// Where a path runs: each wall treatment in the channel, and the wall-free Kolmogorov flow.
const PLACES: [&str; 4] = [
    "wall=repulsive",
    "wall=morris",
    "wall=adami",
    "scene=kolmogorov",
];

/// The optional physics and the non-default choices, each added to every scheme at every
/// place ("" is the place's plain setup, the base each is compared with).
const TERMS: [&str; 10] = [
    "",
    "eos=offset",
    "density=summation",
    "viscosity=morris",
    "pressure_gradient=conservative",
    "density_diffusion=0.1",
    "shifting=0.1",
    "shifting=0.1 shifting_wall_band=1",
    "xsph=0.3",
    "transport_velocity=0.1",
];

const SCHEMES: [&str; 4] = ["sph", "cspm", "kgc", "fpm"];
const KERNELS: [&str; 4] = ["quintic-spline", "wendland-c2", "wendland-c4", "gaussian"];

/// Values set away from their defaults, as the committed records and studies set them, each
/// on a plain setup that takes it.
const VALUES: [&str; 12] = [
    "scheme=sph wall=repulsive scene.body_force=4e-4",
    "scheme=sph wall=repulsive h_ratio=1.5",
    "scheme=fpm wall=morris h_ratio=1.3 wall.treatment.beta_max=10",
    "scheme=sph wall=repulsive wall.x_offset=0.5 wall_d=0.1",
    "scheme=sph wall=morris wall.x_offset=0.5",
    "scheme=fpm wall=adami wall.x_offset=0.5 sound_speed_factor=2",
    "scheme=sph wall=repulsive dt_factor=0.5",
    "scheme=fpm wall=repulsive scene.nx=10 scene.ny=20 dt_factor=0.9",
    "scheme=kgc wall=morris wall.treatment.rows=4",
    "scheme=cspm wall=adami wall.treatment.rows=4",
    "scheme=fpm scene=taylor-green kernel=quintic-spline h_ratio=1 eos=offset shifting=0.1",
    "scheme=fpm scene=couette wall=morris dt_factor=0.5",
];

/// The matrix: every configuration by its overrides (`--set` words, which name its state in
/// the golden file).
fn matrix() -> Vec<String> {
    let mut m = Vec::new();
    let join = |parts: &[&str]| {
        parts
            .iter()
            .filter(|p| !p.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" ")
    };
    for scheme in SCHEMES {
        let s = format!("scheme={scheme}");
        // The lattice beside the channel's jittered and meshed 24.
        for wall in &PLACES[..3] {
            m.push(join(&[&s, wall, "layout=lattice"]));
        }
        for place in PLACES {
            for term in TERMS {
                m.push(join(&[&s, place, &JITTER.join(" "), term]));
            }
        }
        // Each kernel where its value W is not computed (SPH's repulsive channel) and where it
        // is (Adami's walls; FPM), and on the mesh's varying h.
        for kernel in KERNELS {
            let k = format!("kernel={kernel}");
            for wall in ["wall=repulsive", "wall=adami"] {
                m.push(join(&[&s, &k, wall, &JITTER.join(" ")]));
            }
            m.push(join(&[&s, &k, "wall=morris", "layout=mesh"]));
        }
        // The other scenes.
        m.push(join(&[&s, "scene=taylor-green", &JITTER.join(" ")]));
        m.push(join(&[
            &s,
            "scene=taylor-green",
            &JITTER.join(" "),
            "shifting=0.1",
        ]));
        m.push(join(&[
            &s,
            "scene=taylor-green",
            &JITTER.join(" "),
            "transport_velocity=0.1",
        ]));
        for wall in ["wall=morris", "wall=adami"] {
            m.push(join(&[&s, "scene=couette", wall, &JITTER.join(" ")]));
        }
    }
    m.extend(VALUES.iter().map(|v| v.to_string()));
    m
}

fn overrides(name: &str) -> Vec<Override> {
    name.split_whitespace()
        .map(|w| Override::parse(w).unwrap())
        .collect()
}

/// A configuration and its name.
type Named = (String, RunConfig);

/// The matrix resolved: each accepted configuration by name, and the names refused (a
/// combination the configuration's validation does not allow is no path).
fn resolved() -> (Vec<Named>, Vec<(String, String)>) {
    let mut ok = Vec::new();
    let mut refused = Vec::new();
    for name in matrix() {
        match resolve_strict(RunConfig::default(), &overrides(&name)) {
            Ok(cfg) => ok.push((name, cfg)),
            Err(e) => refused.push((name, e.to_string())),
        }
    }
    (ok, refused)
}

/// Each accepted state of the matrix after [`STEPS`] steps, hashed as the channel's golden
/// states are: `path <name>: <hash>`, in the matrix's order.
fn path_hashes() -> Vec<String> {
    let (ok, _) = resolved();
    ok.par_iter()
        .map(|(name, cfg)| {
            let mut sys = sph_core::System::new(*cfg).unwrap();
            for _ in 0..STEPS {
                sys.advance();
            }
            format!("path {name}: {:016x}", sys.p.state_hash())
        })
        .collect()
}

fn golden_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/path-hashes.txt")
}

/// Printed by a child process of this test binary, and by `just golden`.
#[test]
#[ignore = "run as a child process by the SIMD test below, and by `just golden`"]
fn print_path_hashes() {
    for line in path_hashes() {
        println!("{line}");
    }
}

#[test]
fn the_matrix_names_each_state_once_and_refuses_only_what_validation_refuses() {
    let m = matrix();
    let distinct: BTreeSet<&String> = m.iter().collect();
    assert_eq!(distinct.len(), m.len(), "a state named twice");
    let (ok, refused) = resolved();
    assert!(ok.len() >= 180, "{} accepted states", ok.len());
    // What is refused is what the physics cannot have: the transport velocity beside walls
    // that leave the support one-sided, the wall band without walls, delta-SPH with summed
    // densities, ... Each refusal names its field.
    for (name, why) in &refused {
        assert!(why.starts_with("invalid "), "{name}: {why}");
    }
}

/// This build's path states against the committed file: any change of a bit of any path's
/// trajectory fails here until the file is written again on purpose (`just golden`).
#[test]
fn the_path_states_are_those_of_the_committed_build() {
    let text = std::fs::read_to_string(golden_file()).unwrap();
    let want: Vec<&str> = text.lines().filter(|l| l.starts_with("path ")).collect();
    let got = path_hashes();
    assert_eq!(
        got.len(),
        want.len(),
        "{} states in the matrix, {} in {}",
        got.len(),
        want.len(),
        golden_file().display()
    );
    let differ: Vec<(&String, &&str)> = got.iter().zip(&want).filter(|(a, b)| a != b).collect();
    assert!(
        differ.is_empty(),
        "{} of {} path states changed since the committed hashes, first: {:?}",
        differ.len(),
        got.len(),
        differ.first()
    );
}

#[test]
fn every_simd_backend_gives_the_path_states_the_same_bits() {
    // The widest backend's states are the committed ones (the test above); the others are run
    // in child processes of this test binary and held to the same file.
    let text = std::fs::read_to_string(golden_file()).unwrap();
    let want: Vec<&str> = text.lines().filter(|l| l.starts_with("path ")).collect();
    assert!(want.len() >= 180, "{} lines", want.len());
    for simd in ["avx2", "portable"] {
        let other = sph_tests::child_lines("golden::print_path_hashes", simd, "path ");
        assert_eq!(other, want, "{simd} against the committed states");
    }
}

/// Every optional term and choice changes the trajectory of each setup that accepts it: none
/// is accepted and silently left out (and so each hash tells its path apart).
#[test]
fn every_term_moves_the_state_of_each_setup_it_is_added_to() {
    let hashes: BTreeMap<String, String> = path_hashes()
        .into_iter()
        .map(|l| {
            let (name, h) = l["path ".len()..].rsplit_once(": ").unwrap();
            (name.to_string(), h.to_string())
        })
        .collect();
    let mut compared = 0;
    for scheme in SCHEMES {
        for place in PLACES {
            let base = format!("scheme={scheme} {place} {}", JITTER.join(" "));
            let Some(b) = hashes.get(&base) else {
                panic!("{base}: the plain setup is not in the matrix");
            };
            for term in &TERMS[1..] {
                if let Some(h) = hashes.get(&format!("{base} {term}")) {
                    assert_ne!(h, b, "{base} with {term}: the same state as without");
                    compared += 1;
                }
            }
        }
    }
    assert!(compared >= 120, "{compared} terms compared");
}

/// FNV-1a of the golden files in the build script's order: the fingerprint this build must
/// carry.
#[test]
fn the_physics_fingerprint_is_that_of_every_golden_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("golden");
    let files = [
        "state-hashes.txt",
        "wall-free-hashes.txt",
        "path-hashes.txt",
    ]
    .map(|f| dir.join(f));
    let fp = sph_experiments::records::Provenance::current().physics;
    assert_eq!(fp, sph_tests::fnv_of_files(&files));
}

/// The hash behind the physics fingerprint, the definition hashes and the member ids is FNV-1a
/// of 64 bits: the published values of its reference test vectors (Fowler, Noll & Vo), which
/// FNV-1 (multiply before the xor) or another offset basis would not give.
#[test]
fn the_fingerprint_and_id_hash_is_fnv1a_64() {
    use sph_experiments::records::fnv1a_hex;
    assert_eq!(fnv1a_hex(b""), "cbf29ce484222325");
    assert_eq!(fnv1a_hex(b"a"), "af63dc4c8601ec8c");
    assert_eq!(fnv1a_hex(b"foobar"), "85944171f73967e8");
}

/// Every shipped study whose results are committed expands today to the members it ran as:
/// the definition hash and every member id of `reports/studies/<name>/study.json` are what
/// this build computes from `experiments/<name>.toml` (the ids name the records on disk, and
/// `--resume` and merge find a member by them).
#[test]
fn the_shipped_studies_keep_their_committed_ids_and_definition_hashes() {
    use sph_experiments::study::{Study, StudyHeader};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("experiments"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut compared = 0;
    for file in files {
        let study = Study::load(&file).unwrap_or_else(|e| panic!("{}: {e:#}", file.display()));
        let committed = root
            .join("reports/studies")
            .join(&study.name)
            .join("study.json");
        if !sph_experiments::records::json_form(&committed).is_file() {
            continue;
        }
        let head: StudyHeader = sph_experiments::records::read_json(&committed).unwrap();
        assert_eq!(
            study.definition_hash, head.study.definition_hash,
            "{}: definition hash",
            study.name
        );
        let ids: Vec<&str> = study.members.iter().map(|m| m.entry.id.as_str()).collect();
        let committed_ids: Vec<&str> = head.study.members.iter().map(|m| m.id.as_str()).collect();
        assert_eq!(ids, committed_ids, "{}: member ids", study.name);
        compared += 1;
    }
    assert!(compared >= 5, "only {compared} committed studies compared");
}

/// The run configurations inside a JSON document: every object under a key `config` that
/// reads as one.
fn configs_in(v: &serde_json::Value, at: &str, out: &mut Vec<(String, RunConfig)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                if k == "config" {
                    if let Ok(c) = serde_json::from_value::<RunConfig>(x.clone()) {
                        out.push((at.to_string(), c));
                        continue;
                    }
                }
                configs_in(x, at, out);
            }
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| configs_in(x, at, out)),
        _ => {}
    }
}

fn text_of(p: &Path) -> String {
    if p.extension().is_some_and(|e| e == "gz") {
        sph_experiments::records::read::gunzip_text(p).unwrap()
    } else {
        std::fs::read_to_string(p).unwrap()
    }
}

/// Every configuration a committed record holds (run records, member records, aggregates with
/// configurations) and every one the shipped study files, the search and the Pareto study
/// define, by where it comes from.
fn used_configs() -> Vec<(String, RunConfig)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    let mut dirs = vec![root.join("reports")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
                continue;
            }
            let name = p.to_string_lossy().to_string();
            let lines = name.ends_with(".jsonl") || name.ends_with(".jsonl.gz");
            if !(lines || name.ends_with(".json") || name.ends_with(".json.gz")) {
                continue;
            }
            let text = text_of(&p);
            let docs: Vec<&str> = if lines {
                text.lines().collect()
            } else {
                vec![&text]
            };
            for doc in docs {
                let v: serde_json::Value = serde_json::from_str(doc).unwrap();
                configs_in(&v, &name, &mut out);
            }
        }
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("experiments"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for f in files {
        let study = sph_experiments::study::Study::load(&f).unwrap();
        for m in &study.members {
            out.push((format!("{} member {}", f.display(), m.id), m.config));
        }
    }
    let base = RunConfig::default();
    for c in sph_experiments::analysis::search::grid() {
        out.push((format!("search {}", c.name()), c.apply(base).unwrap()));
    }
    for s in sph_experiments::analysis::pareto::frontier_specs(1.0)
        .into_iter()
        .chain(sph_experiments::analysis::pareto::convergence_specs(1.0))
    {
        out.push((format!("pareto {}", s.name), s.config));
    }
    for (name, _, c) in sph_experiments::analysis::pareto::budget_configs() {
        out.push((format!("pareto budget {name}"), c));
    }
    out
}

/// The states of the other golden files: the channel's 24 (every scheme and wall from the
/// 0.3 dx jitter and from the mesh, `determinism.rs`) and Kolmogorov flow's 4 (`scenes.rs`).
fn other_golden_configs() -> Vec<RunConfig> {
    let mut out = Vec::new();
    for scheme in SCHEMES {
        for layout in [JITTER.join(" "), "layout=mesh".to_string()] {
            for wall in &PLACES[..3] {
                out.push(format!("scheme={scheme} {layout} {wall}"));
            }
        }
        out.push(format!(
            "scheme={scheme} scene=kolmogorov {}",
            JITTER.join(" ")
        ));
    }
    out.iter()
        .map(|o| resolve_strict(RunConfig::default(), &overrides(o)).unwrap())
        .collect()
}

/// What the golden states reach.
fn covered() -> BTreeSet<String> {
    resolved()
        .0
        .into_iter()
        .map(|(_, c)| c)
        .chain(other_golden_configs())
        .flat_map(|c| requirements(&c).unwrap())
        .collect()
}

#[test]
fn every_committed_record_and_shipped_study_runs_on_paths_the_golden_states_reach() {
    let covered = covered();
    let used = used_configs();
    assert!(used.len() > 1000, "{} configurations found", used.len());
    let mut missing: BTreeMap<String, (usize, String)> = BTreeMap::new();
    let mut seen: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (from, c) in &used {
        let key = serde_json::to_string(c).unwrap();
        let reqs = seen
            .entry(key)
            .or_insert_with(|| requirements(c).unwrap_or_else(|e| panic!("{from}: {e}")));
        for r in reqs.difference(&covered) {
            let e = missing.entry(r.clone()).or_insert((0, from.clone()));
            e.0 += 1;
        }
    }
    assert!(
        missing.is_empty(),
        "paths no golden state reaches (requirement: configurations using it, the first):\n{}",
        missing
            .iter()
            .map(|(r, (n, from))| format!("  {r}: {n}, {from}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn a_configuration_on_a_path_no_golden_state_reaches_is_found() {
    let covered = covered();
    // A setup the matrix has, but for one value no golden state sets: the density band of the
    // health check.
    let mut c = resolve_strict(
        RunConfig::default(),
        &overrides("scheme=fpm wall=adami layout=mesh"),
    )
    .unwrap();
    c.limits.density_band = (0.5, 2.0);
    let missing: Vec<String> = requirements(&c)
        .unwrap()
        .difference(&covered)
        .cloned()
        .collect();
    assert_eq!(missing, vec!["set limits.density_band".to_string()]);
}
