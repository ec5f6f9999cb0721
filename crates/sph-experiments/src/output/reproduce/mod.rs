//! The reproductions drawn: each entry of the registry [`REPRODUCTIONS`] (`setup::paper`)
//! written from its runs (its record, figures and `index.html`) or drawn again from its record
//! as written, by its [`Kind`], so that `sphx render` draws what `sphx reproduce` drew. One
//! module per kind: [`run`] (a run's page as Fig. 3, 5, 6 or 7), [`fig2`], [`fig8`], [`table1`];
//! and [`index`], the page over all of them.

pub mod fig2;
pub mod fig8;
pub mod index;
pub mod run;
pub mod table1;

pub use crate::setup::paper::{Kind, Reproduction, REPRODUCTIONS};
pub use run::{fig3_beside, fig3_beside_here_or, Beside, FIG3_BESIDE, SLIM_RECORD_INTERVAL_S};

use crate::analysis::table1::table1;
use crate::records::{read_json, write_json, Fig2, Fig8, Provenance, RunReport};
use crate::setup::paper::{Run, Which};
use anyhow::Context;
use maud::{html, Markup};
use sph_core::RunConfig;
use std::path::{Path, PathBuf};

/// What `sphx reproduce` hands an entry to write: its runs' reports and where the results go.
pub struct Written<'a> {
    /// The results folder: the entry's own, or with `all` the root of every entry's.
    pub out: &'a Path,
    /// Whether every entry is written into `out` (`all`): each into its folder, and Table 1
    /// from its runs' figures' records rather than records of its own.
    pub all: bool,
    /// The reports of the runs, by run.
    pub reports: &'a [(Run, RunReport)],
    /// Fig. 2's layouts (its configurations, as the options adjusted them).
    pub layouts: &'a [RunConfig],
    /// Records cut to a sample a second without per-particle data (a variant's).
    pub slim: bool,
    /// Where the committed results are, for the runs shown beside the literal Fig. 3.
    pub reference: &'a Path,
}

impl Written<'_> {
    fn report(&self, run: Run) -> Option<&RunReport> {
        self.reports.iter().find(|(r, _)| *r == run).map(|(_, r)| r)
    }

    /// The folder entry `e` writes into, made if it is missing.
    fn dir(&self, e: &Reproduction) -> anyhow::Result<PathBuf> {
        let d = if self.all {
            self.out.join(e.name)
        } else {
            self.out.to_path_buf()
        };
        std::fs::create_dir_all(&d)
            .with_context(|| format!("creating output directory {}", d.display()))?;
        Ok(d)
    }
}

/// Write entry `e`'s record, figures and page from the runs it needs; an entry whose run is
/// missing writes nothing.
pub fn write(e: &Reproduction, w: &Written) -> anyhow::Result<()> {
    match e.kind {
        Kind::Layouts => fig2::write(e, w.layouts, &w.dir(e)?),
        Kind::Profiles(run) => {
            let Some(r) = w.report(run) else {
                return Ok(());
            };
            let d = w.dir(e)?;
            // The literal Fig. 3 is shown beside the runs that explain it: those of the folder
            // it is written into, else the committed ones.
            let beside = if e.which == Which::Fig3 && !w.slim {
                fig3_beside_here_or(w.reference, &d)
            } else {
                Vec::new()
            };
            run::write_figure(e, r, &d, w.slim, &beside)
        }
        Kind::Vectors(run) => match w.report(run) {
            Some(r) => fig8::write(e, r, &w.dir(e)?),
            None => Ok(()),
        },
        Kind::Table => {
            let d = w.dir(e)?;
            let mut files = Vec::new();
            for &run in e.runs {
                let Some(r) = w.report(run) else {
                    continue;
                };
                let file = if w.all {
                    let fig = run.figure();
                    format!("../{}/{}", fig.name, fig.record)
                } else {
                    let f = table1_record(run);
                    write_json(&d.join(&f), r)?;
                    f
                };
                files.push((r, file));
            }
            table1::write(e, &table1(&files), &d)
        }
    }
}

/// The record of one of Table 1's runs written with `table1` alone.
pub fn table1_record(run: Run) -> String {
    format!("table1-{}.json", run.name())
}

/// What drawing an entry again left as it was (drawn from data its record leaves out).
pub type Left = Vec<String>;

/// Draw entry `e`'s figures and page again into `dir` from its record there, running nothing;
/// `root` is the results folder `dir` is in (Fig. 8 and Table 1 read the runs' records beside
/// them). Returns what was left as the run drew it, or `None` where `dir` holds no record of
/// this entry.
pub fn draw_again(
    e: &Reproduction,
    root: &Path,
    dir: &Path,
    reference: &Path,
) -> Option<anyhow::Result<Left>> {
    let record = dir.join(e.record);
    if !record.is_file() {
        return None;
    }
    let name = dir
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    Some(match e.kind {
        Kind::Layouts => read_json::<Fig2>(&record).and_then(|f| {
            let configs: Vec<_> = f.layouts.iter().map(|l| l.config).collect();
            fig2::draw(e, &crate::analysis::figures::fig2_layouts(&configs)?, dir)?;
            Ok(Vec::new())
        }),
        Kind::Profiles(_) => {
            // A slim run (a variant) has no positions figure.
            let positions = e.positions_file();
            let slim = !dir.join(&positions).exists();
            read_json::<RunReport>(&record).and_then(|r| {
                // Beside the runs of the folder being drawn, as `reproduce` writes it.
                let beside = if e.which == Which::Fig3 && !slim {
                    fig3_beside_here_or(reference, dir)
                } else {
                    Vec::new()
                };
                run::draw_figure(e, &r, None, dir, slim, &beside)?;
                Ok(vec![if slim {
                    format!(
                        "{name}/{}.svg (from the profiles its slim record leaves out)",
                        e.name
                    )
                } else {
                    format!("{name}/{positions} (from particle snapshots)")
                }])
            })
        }
        Kind::Vectors(run) => read_json::<Fig8>(&record).and_then(|f| {
            if f.snapshot_t.is_some() && f.vx_max.is_none() {
                return Ok(vec![format!(
                    "{name} (its record predates the velocities its page compares: reproduce {name} writes them)"
                )]);
            }
            let fig = run.figure();
            let r = read_json::<RunReport>(&root.join(fig.name).join(fig.record))?;
            fig8::draw_page(e, &r, &f, dir)?;
            Ok(vec![format!("{name}/fig8.svg (from a particle snapshot)")])
        }),
        Kind::Table => (|| {
            // From its own run records, or from the runs' figures' as `reproduce all` writes it.
            let mut runs = Vec::new();
            for &run in e.runs {
                let own = table1_record(run);
                if dir.join(&own).is_file() {
                    runs.push((read_json::<RunReport>(&dir.join(&own))?, own));
                } else {
                    let fig = run.figure();
                    let r = read_json::<RunReport>(&root.join(fig.name).join(fig.record))?;
                    runs.push((r, format!("../{}/{}", fig.name, fig.record)));
                }
            }
            let refs: Vec<(&RunReport, String)> =
                runs.iter().map(|(r, f)| (r, f.clone())).collect();
            table1::draw(e, &table1(&refs), dir)?;
            Ok(Vec::new())
        })(),
    })
}

fn label(r: &RunReport) -> String {
    format!("{} {}", r.name, crate::setup::describe(&r.case.config))
}

/// A figure that links to itself, with its caption.
fn figure(src: &str, caption: &str) -> Markup {
    html! {
        figure {
            a href=(src) { img src=(src) alt=(src); }
            figcaption { (caption) }
        }
    }
}

/// The link back to the index of all reproductions.
fn back() -> Markup {
    html! { p { a href="../index.html" { "all reproductions" } } }
}

/// A reproduction's page without a run of its own (Fig. 2, Fig. 8, Table 1): what the paper
/// shows, the body, the figures with captions, the commit and the machine.
fn basic_page(
    e: &Reproduction,
    found: Markup,
    body: Markup,
    figures: &[(String, String)],
) -> String {
    let p = Provenance::current();
    let m = crate::analysis::bench::Machine::current();
    let json = e.record;
    let page = html! {
        (back())
        h1 { (e.name) }
        (super::page::finding(e.asks, found))
        p { "Liu & Chang (2010), " (e.paper_says) }
        (body)
        @for (f, caption) in figures { (figure(f, caption)) }
        p {
            "sphx " (p.crate_version) " at commit " code { (p.git_commit) } ", on "
            (m.cpu_model) " (" (m.cores) " logical CPUs). Every number: "
            a href=(json) { (json) } "."
        }
    };
    super::page::shell(e.name, page)
}
