//! The options that change a case, shared by `reproduce` and `spectrum`: a named setup, the
//! common choices by name, and `--set FIELD=VALUE` for any other field. All of them become one
//! list of overrides for the one resolver ([`crate::setup::resolve`]), so an option and its
//! `--set` spelling give the same configuration.

use crate::setup::resolve::{resolve, Override, SetupError, SETUP_DEPENDENT};
use crate::setup::Variant;
use clap::builder::{PossibleValue, PossibleValuesParser};
use clap::{Arg, ArgMatches, Args, FromArgMatches, ValueEnum};
use serde_json::Value;
use sph_core::kernel::KernelKind;
use sph_core::physics::eos::Eos;
use sph_core::scene::{LayoutKind, SceneKind};
use sph_core::wall::WallKind;
use sph_core::{DensityModel, RunConfig, Scheme};

/// Options that change a reproduction's case; unset ones keep the reproduction's defaults. The
/// named options are [`CASE_OPTIONS`] and the optional physics' own (one per entry of
/// [`RunConfig::optional`]), each declared once: its flag, the resolver's key, its values and
/// its help give the command line, the overrides and the folder name alike.
#[derive(Args, Debug, Clone, Default)]
pub struct CaseOpts {
    /// A named setup, applied before the other options [default: literal].
    #[arg(long, value_enum)]
    pub variant: Option<Variant>,
    #[command(flatten)]
    pub given: Given,
    /// Any field of the run configuration by its JSON path, or a study file's shorthand
    /// (scene, layout, jitter, seed, wall, wall_d, shifting_wall_band, sound_speed_factor,
    /// dt_factor), e.g.
    /// `--set wall.x_offset=0.5 --set kernel=wendland-c4`; repeatable, applied after the
    /// options above in the order given.
    #[arg(long = "set", value_name = "FIELD=VALUE", value_parser = parse_set)]
    pub set: Vec<Override>,
    /// Hide the progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Write the runs' JSON without the per-particle profiles and snapshots (the figures are
    /// still drawn from them): for variants kept beside the literal results.
    #[arg(long)]
    pub slim: bool,
}

/// What a named case option takes.
#[derive(Clone, Copy)]
pub enum Takes {
    /// One of the names of a core choice (its serde name), each with its own words.
    Choice(fn() -> Vec<PossibleValue>),
    /// A real number.
    Real,
    /// A whole number.
    Whole,
}

/// A named case option: `--<flag> VALUE`, the override `key = VALUE` for the one resolver, and
/// `<flag>-<value>` in a folder name.
pub struct CaseOption {
    pub flag: &'static str,
    pub key: &'static str,
    pub takes: Takes,
    pub help: &'static str,
}

/// A core choice's names with their words, as clap shows them.
fn names<T: ValueEnum>() -> Vec<PossibleValue> {
    T::value_variants()
        .iter()
        .filter_map(ValueEnum::to_possible_value)
        .collect()
}

/// The named case options before the optional physics' (in the help, the overrides and a
/// folder name, the order is this table's, then the optional physics', then [`CASE_OPTIONS_AFTER`]).
pub const CASE_OPTIONS: [CaseOption; 5] = [
    CaseOption {
        flag: "scene",
        key: "scene",
        takes: Takes::Choice(names::<SceneKind>),
        help:
            "The flow, with its default box, fluid and forcing [default: poiseuille, the paper's]",
    },
    CaseOption {
        flag: "scheme",
        key: "scheme",
        takes: Takes::Choice(names::<Scheme>),
        help: "The particle approximation (consistency correction)",
    },
    CaseOption {
        flag: "wall",
        key: "wall",
        takes: Takes::Choice(names::<WallKind>),
        help: "The wall treatment, with its default parameters",
    },
    CaseOption {
        flag: "eos",
        key: "eos",
        takes: Takes::Choice(names::<Eos>),
        help: "The equation of state (eq. 15, or without its background pressure)",
    },
    CaseOption {
        flag: "density",
        key: "density",
        takes: Takes::Choice(names::<DensityModel>),
        help: "How densities are found",
    },
];

/// The named case options after the optional physics'.
pub const CASE_OPTIONS_AFTER: [CaseOption; 9] = [
    CaseOption {
        flag: "kernel",
        key: "kernel",
        takes: Takes::Choice(names::<KernelKind>),
        help: "The smoothing kernel [default: cubic-spline, the paper's]",
    },
    CaseOption {
        flag: "dt",
        key: "dt",
        takes: Takes::Real,
        help: "Time step (s)",
    },
    CaseOption {
        flag: "h-ratio",
        key: "h_ratio",
        takes: Takes::Real,
        help: "h / dx of the lattice layouts and the walls (the mesh's fluid h is 2 sqrt(A / pi))",
    },
    CaseOption {
        flag: "sound-speed",
        key: "sound_speed",
        takes: Takes::Real,
        help: "Sound speed (m/s) [default: Morris's estimate, paper eq. 17]",
    },
    CaseOption {
        flag: "wall-offset",
        key: "wall.x_offset",
        takes: Takes::Real,
        help: "Wall-particle x offset against the fluid columns, in units of dx",
    },
    CaseOption {
        flag: "wall-d",
        key: "wall_d",
        takes: Takes::Real,
        help: "Repulsive-force strength D (m^2/s^2); repulsive walls only",
    },
    CaseOption {
        flag: "layout",
        key: "layout",
        takes: Takes::Choice(names::<LayoutKind>),
        help: "Initial layout [default: the reproduction's]",
    },
    CaseOption {
        flag: "seed",
        key: "seed",
        takes: Takes::Whole,
        help: "Seed of the mesh or of the jitter [default: 0]; refused where no run has a seeded layout",
    },
    CaseOption {
        flag: "jitter",
        key: "jitter",
        takes: Takes::Real,
        help: "Jitter amplitude, in units of dx (with --layout jittered) [default: 0.1]",
    },
];

/// A named case option as the command line takes it.
struct Opt {
    flag: &'static str,
    key: &'static str,
    value_name: &'static str,
    help: &'static str,
    /// The names it takes, or none for a number.
    choices: Vec<PossibleValue>,
    whole: bool,
}

/// Every named case option in its order: [`CASE_OPTIONS`], the optional physics' (their flag,
/// key, help and names from their entry in [`RunConfig::optional`]), [`CASE_OPTIONS_AFTER`].
fn every_option() -> Vec<Opt> {
    let table = |o: &CaseOption| {
        let (value_name, choices, whole) = match o.takes {
            Takes::Choice(names) => ("NAME", names(), false),
            Takes::Real => ("X", Vec::new(), false),
            Takes::Whole => ("N", Vec::new(), true),
        };
        Opt {
            flag: o.flag,
            key: o.key,
            value_name,
            help: o.help,
            choices,
            whole,
        }
    };
    let mut v: Vec<Opt> = CASE_OPTIONS.iter().map(table).collect();
    for t in RunConfig::default().optional() {
        let (flag, value_name, help) = t.flag();
        v.push(Opt {
            flag,
            key: t.field(),
            value_name,
            help,
            choices: t.choices().into_iter().map(PossibleValue::new).collect(),
            whole: false,
        });
    }
    v.extend(CASE_OPTIONS_AFTER.iter().map(table));
    v
}

/// The named case options given, as (key, value) in [`every_option`]'s order.
#[derive(Clone, Debug, Default)]
pub struct Given(pub Vec<(&'static str, Value)>);

impl Given {
    /// The value given for the option of `key`, if any.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.0.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }
}

impl Args for Given {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        every_option().into_iter().fold(cmd, |cmd, o| {
            let arg = Arg::new(o.key)
                .long(o.flag)
                .value_name(o.value_name)
                .help(o.help);
            cmd.arg(if !o.choices.is_empty() {
                arg.value_parser(PossibleValuesParser::new(o.choices))
            } else if o.whole {
                arg.value_parser(clap::value_parser!(u64))
            } else {
                arg.value_parser(clap::value_parser!(f64))
            })
        })
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl FromArgMatches for Given {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut given = Vec::new();
        for o in every_option() {
            let value = if !o.choices.is_empty() {
                m.get_one::<String>(o.key).map(|s| Value::from(s.as_str()))
            } else if o.whole {
                m.get_one::<u64>(o.key).map(|&n| Value::from(n))
            } else {
                m.get_one::<f64>(o.key).map(|&x| Value::from(x))
            };
            given.extend(value.map(|v| (o.key, v)));
        }
        Ok(Given(given))
    }
    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

fn parse_set(s: &str) -> Result<Override, String> {
    Override::parse(s).map_err(|e| e.to_string())
}

/// Which of the setup-dependent keys took effect on some run.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Applied(pub Vec<&'static str>);

impl CaseOpts {
    /// The scene given, if any.
    pub fn scene(&self) -> Option<SceneKind> {
        self.given.get("scene")?.as_str()?.parse().ok()
    }

    /// Options that only make sense together.
    pub fn check(&self) -> Result<(), SetupError> {
        if let Some(a) = self.given.get("jitter").and_then(Value::as_f64) {
            let layout = self.given.get("layout").and_then(Value::as_str);
            if layout != Some(LayoutKind::Jittered.name()) {
                return Err(SetupError {
                    field: "jitter".into(),
                    value: a.to_string(),
                    allowed: "only with --layout jittered".into(),
                });
            }
            // The configuration's own range (layout.amplitude), under the option's name.
            if !(a.is_finite() && (0.0..=0.5).contains(&a)) {
                return Err(SetupError {
                    field: "jitter".into(),
                    value: a.to_string(),
                    allowed: "0..=0.5 (in units of dx)".into(),
                });
            }
        }
        Ok(())
    }

    /// The options as overrides, in the resolver's terms (`--set` last, in the order given).
    pub fn overrides(&self) -> Vec<Override> {
        let mut v: Vec<Override> = self
            .given
            .0
            .iter()
            .map(|(key, value)| Override::new(*key, value.clone()))
            .collect();
        v.extend(self.set.iter().cloned());
        v
    }

    /// The options given, as a folder-name suffix (`morris-offset-summation`,
    /// `scheme-kgc-kernel-gaussian`, `wall-x-offset-0.5` for `--set wall.x_offset=0.5`, ...), or
    /// `None` for the literal setup.
    pub fn suffix(&self) -> Option<String> {
        let mut parts: Vec<String> = Vec::new();
        if let Some(v) = self.variant.filter(|&v| v != Variant::Literal) {
            parts.push(v.name());
        }
        for o in every_option() {
            if let Some(v) = self.given.get(o.key) {
                parts.push(format!("{}-{}", o.flag, crate::setup::resolve::label(v)));
            }
        }
        for o in &self.set {
            let value = crate::output::vtk::file_stem(&crate::setup::resolve::label(&o.value));
            parts.push(format!("{}-{value}", o.key.replace(['.', '_'], "-")));
        }
        (!parts.is_empty()).then(|| parts.join("-"))
    }

    /// The configuration of one run: the named setup on the reproduction's case, then the
    /// options; says which setup-dependent keys took effect.
    pub fn apply(&self, base: RunConfig) -> Result<(RunConfig, Applied), SetupError> {
        let named = self.variant.unwrap_or(Variant::Literal).config(base)?;
        let overrides = self.overrides();
        let r = resolve(named, &overrides)?;
        let taken = SETUP_DEPENDENT
            .iter()
            .filter(|k| overrides.iter().any(|o| o.key == **k) && !r.unused.contains(k))
            .copied()
            .collect();
        Ok((r.config, Applied(taken)))
    }

    /// Refuse a setup-dependent option that took effect on none of the runs it was given for.
    pub fn refuse_unused(&self, applied: &Applied) -> Result<(), SetupError> {
        for o in self.overrides() {
            if SETUP_DEPENDENT.contains(&o.key.as_str()) && !applied.0.iter().any(|k| *k == o.key) {
                let (field, allowed) = match o.key.as_str() {
                    "seed" => (
                        "seed",
                        "only where a run has a seeded layout (mesh or jittered); the lattice has none",
                    ),
                    _ => ("wall-d", "only with repulsive walls (--wall repulsive)"),
                };
                return Err(SetupError {
                    field: field.into(),
                    value: crate::setup::resolve::label(&o.value),
                    allowed: allowed.into(),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> CaseOpts {
        let cmd = CaseOpts::augment_args(clap::Command::new("t"));
        let m = cmd.try_get_matches_from(args).expect("valid options");
        CaseOpts::from_arg_matches(&m).expect("options")
    }

    #[test]
    fn one_declaration_gives_the_flag_the_override_and_the_folder_name() {
        let o = parse(&[
            "t", "--layout", "lattice", "--scheme", "kgc", "--dt", "5e-5",
        ]);
        // The table's order, whatever the command line's: the committed
        // `spectrum-scheme-kgc-layout-lattice` folder is named so.
        assert_eq!(
            o.suffix().as_deref(),
            Some("scheme-kgc-dt-0.00005-layout-lattice")
        );
        let keys: Vec<String> = o.overrides().into_iter().map(|o| o.key).collect();
        assert_eq!(keys, ["scheme", "dt", "layout"]);
        let c = o.apply(RunConfig::default()).unwrap().0;
        assert_eq!(c.scheme, Scheme::Kgc);
        assert_eq!(c.dt, 5e-5);
    }

    #[test]
    fn every_option_has_its_own_flag_and_a_key_the_resolver_takes() {
        let all = every_option();
        let mut flags: Vec<&str> = all.iter().map(|o| o.flag).collect();
        flags.sort_unstable();
        flags.dedup();
        assert_eq!(flags.len(), all.len());
        for o in &all {
            let value = match (o.choices.first(), o.whole) {
                (Some(c), _) => Value::from(c.get_name()),
                (None, true) => Value::from(1u64),
                (None, false) => Value::from(0.5),
            };
            let r = resolve(RunConfig::default(), &[Override::new(o.key, value)]);
            // A value may be refused for its range, never for an unknown key.
            if let Err(e) = r {
                assert!(!e.allowed.contains("a field of"), "{}: {e}", o.key);
            }
        }
    }
}
