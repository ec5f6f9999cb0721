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
use crate::output::reproduce::{self as page, Reproduction};
use crate::records::{read_json, RunReport};
use clap::Args;
use sph_core::ConfigError;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The results folder [default: the output root, $SPHX_OUT or out; the committed
    /// reference results are in reports].
    pub dir: Option<PathBuf>,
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
    // Every folder of a reproduction, or of a variant of one (`fig3-morris-offset-summation`),
    // drawn again by its registry entry from its record.
    let reference = Path::new(super::REFERENCE_ROOT);
    for d in folders(&root)? {
        let name = name_of(&d);
        let Some(e) = Reproduction::of_folder(&name) else {
            continue;
        };
        match page::draw_again(e, &root, &d, reference) {
            None => {}
            Some(Ok(left)) => {
                t.drawn.push(name);
                t.left.extend(left);
            }
            Some(Err(err)) => t.failed.push(format!("{name}: {err:#}")),
        }
    }
    if root.join("index.html").is_file() {
        t.attempt("index.html", page::index::write(&root));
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
