//! `sphx render`: draw the pages and figures of a results folder again from the records in
//! it, running nothing. A page's layout changes without rerunning its physics: every record
//! keeps the build that wrote it, and a page drawn by another build says which.
//!
//! Drawn again: the reproductions (fig3, fig5, fig6, fig7 and their variant folders, such as
//! fig3-morris-offset-summation), Fig. 2 (its layouts are built again, without a time step),
//! Fig. 8's page, Table 1, the index, the Pareto page and the scenes' runs (`scenes/<name>/run.json`). Left as the run drew them: the
//! positions figures and Fig. 8's vectors (drawn from particle snapshots, which the records
//! leave out) and a slim variant's profiles (which its record leaves out). A study is
//! summarized again from its member records where they are in the folder, and otherwise its
//! page and figures are drawn again from its summary alone (which says whose verdicts they
//! are).

use crate::analysis::pareto::ParetoReport;
use crate::analysis::table1::table1;
use crate::output::reproduce::{self as page, Fig2, Fig8};
use crate::records::{read_json, RunReport};
use crate::setup::{Run, Which};
use clap::Args;
use sph_core::ConfigError;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The results folder [default: the output root, $SPHX_OUT or out; the committed
    /// reference results are in reports].
    pub dir: Option<PathBuf>,
}

/// The reproduction a results folder holds, by its name: `fig3`, or a variant `fig3-...`.
fn reproduction_of(name: &str) -> Option<Which> {
    let stem = name.split('-').next()?;
    crate::setup::paper::reproduction(stem).map(|(w, _)| w)
}

/// The folders directly under `root`, sorted by name.
fn folders(root: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    Ok(dirs)
}

fn name_of(p: &Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

/// What one call drew, what it left, and what failed.
#[derive(Default)]
struct Tally {
    drawn: Vec<String>,
    left: Vec<String>,
    failed: Vec<String>,
}

impl Tally {
    fn attempt(&mut self, what: &str, r: anyhow::Result<()>) {
        match r {
            Ok(()) => self.drawn.push(what.to_string()),
            Err(e) => self.failed.push(format!("{what}: {e:#}")),
        }
    }
}

pub fn run(a: RenderArgs) -> anyhow::Result<()> {
    let root = a.dir.unwrap_or_else(super::out_root);
    if !root.is_dir() {
        return Err(ConfigError {
            field: "dir",
            value: root.display().to_string(),
            allowed: "an existing folder of results (as sphx reproduce all writes one)",
        }
        .into());
    }
    let mut t = Tally::default();
    let record = |dir: &str, stem: &str| read_json::<RunReport>(&root.join(dir).join(stem));
    // The reproductions and their variants; the literal Fig. 3 reads its neighbours' records,
    // which drawing does not change.
    for d in folders(&root)? {
        let name = name_of(&d);
        let Some(which) = reproduction_of(&name) else {
            continue;
        };
        let file = d.join(format!("{}.json", which.name()));
        if !file.is_file() {
            continue;
        }
        // A slim run (a variant) has no positions figure.
        let positions = page::positions_file(which);
        let slim = !d.join(&positions).exists();
        let drawn = read_json::<RunReport>(&file).and_then(|r| {
            // Beside the runs of the folder being drawn, as `reproduce` writes it.
            let beside = if which == Which::Fig3 && !slim {
                page::fig3_beside_here_or(Path::new(super::REFERENCE_ROOT), &d)
            } else {
                Vec::new()
            };
            page::draw_figure(which, &r, None, &d, slim, &beside)
        });
        t.attempt(&name, drawn);
        t.left.push(if slim {
            format!(
                "{name}/{}.svg (from the profiles its slim record leaves out)",
                which.name()
            )
        } else {
            format!("{name}/{positions} (from particle snapshots)")
        });
    }
    let fig2 = root.join("fig2").join("fig2.json");
    let mut layouts: Option<Fig2> = None;
    if fig2.is_file() {
        let drawn = read_json::<Fig2>(&fig2).and_then(|f| {
            let configs: Vec<_> = f.layouts.iter().map(|l| l.config).collect();
            let again = page::fig2_layouts(&configs)?;
            page::draw_fig2(&again, &root.join("fig2"))?;
            layouts = Some(again);
            Ok(())
        });
        t.attempt("fig2", drawn);
    }
    let fig8 = root.join("fig8").join("fig8.json");
    if fig8.is_file() {
        match read_json::<Fig8>(&fig8) {
            Ok(f) if f.snapshot_t.is_some() && f.vx_max.is_none() => t.left.push(
                "fig8 (its record predates the velocities its page compares: reproduce fig8 writes them)"
                    .to_string(),
            ),
            Ok(f) => {
                let drawn = record("fig7", "fig7.json")
                    .and_then(|r| page::draw_fig8_page(&r, &f, &root.join("fig8")));
                t.attempt("fig8", drawn);
                t.left.push("fig8/fig8.svg (from a particle snapshot)".to_string());
            }
            Err(e) => t.failed.push(format!("fig8: {e:#}")),
        }
    }
    // Table 1 from its own run records, or from Fig. 6's and 7's as `reproduce all` writes it.
    let mut table = None;
    let t1 = root.join("table1");
    if t1.join("table1.json").is_file() {
        let drawn = (|| -> anyhow::Result<()> {
            let mut runs = Vec::new();
            for (run, fig) in [(Run::FpmLattice, "fig6"), (Run::FpmMesh, "fig7")] {
                let own = format!("table1-{}.json", run.name());
                if t1.join(&own).is_file() {
                    runs.push((record("table1", &own)?, own));
                } else {
                    let f = format!("{fig}.json");
                    runs.push((record(fig, &f)?, format!("../{fig}/{f}")));
                }
            }
            let refs: Vec<(&RunReport, String)> =
                runs.iter().map(|(r, f)| (r, f.clone())).collect();
            let made = table1(&refs);
            page::draw_table1(&made, &t1)?;
            table = Some(made);
            Ok(())
        })();
        t.attempt("table1", drawn);
    }
    if root.join("index.html").is_file() {
        let drawn = (|| -> anyhow::Result<()> {
            let reports: Vec<RunReport> = Run::ALL
                .iter()
                .map(|run| {
                    let fig = match run {
                        Run::SphLattice => "fig3",
                        Run::SphMesh => "fig5",
                        Run::FpmLattice => "fig6",
                        Run::FpmMesh => "fig7",
                    };
                    record(fig, &format!("{fig}.json"))
                })
                .collect::<anyhow::Result<_>>()?;
            let html = page::index_html(&reports, layouts.as_ref(), table.as_ref(), &root);
            crate::records::write_atomic(&root.join("index.html"), html.as_bytes())?;
            Ok(())
        })();
        t.attempt("index.html", drawn);
    }
    let pareto = root.join("pareto").join("pareto.json");
    if pareto.is_file() {
        let drawn = read_json::<ParetoReport>(&pareto)
            .and_then(|r| crate::output::pareto_page::draw(&r, &root.join("pareto")));
        t.attempt("pareto", drawn);
    }
    let studies = root.join("studies");
    if studies.is_dir() {
        for d in folders(&studies)? {
            let name = format!("studies/{}", name_of(&d));
            if crate::study::has_records(&d) {
                t.attempt(&name, super::study::summarize_dir(&d).map(|_| ()));
            } else if crate::records::json_form(&d.join("summary.json")).is_file() {
                // Drawn again from its summary alone: the page says whose verdicts they are.
                // A summary written without its definition takes it from study.json beside it.
                let drawn = read_json::<crate::analysis::summary::Summary>(&d.join("summary.json"))
                    .and_then(|mut s| {
                        if s.page.head.is_none() {
                            s.page.head = read_json(&d.join("study.json")).ok();
                        }
                        crate::output::summary_page::write(&d, &s)
                    });
                t.attempt(&name, drawn);
            }
        }
    }
    let scenes = root.join("scenes");
    if scenes.is_dir() {
        for d in folders(&scenes)? {
            let record = d.join(crate::output::scene_page::RECORD);
            if record.is_file() {
                let drawn = read_json::<RunReport>(&record)
                    .and_then(|r| crate::output::scene_page::draw(&r, None, &d));
                t.attempt(&format!("scenes/{}", name_of(&d)), drawn);
            }
        }
    }
    for f in &t.failed {
        eprintln!("sphx: render: {f}");
    }
    println!(
        "render: drew {} from the records in {}, running nothing: {}",
        t.drawn.len(),
        root.display(),
        t.drawn.join(", ")
    );
    if !t.left.is_empty() {
        println!("render: left as they were: {}", t.left.join("; "));
    }
    if !t.failed.is_empty() {
        anyhow::bail!(
            "{} of the pages could not be drawn (the others were)",
            t.failed.len()
        );
    }
    Ok(())
}
