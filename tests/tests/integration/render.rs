//! `sphx render`: a results folder drawn again from its records gives, from the same build, the
//! pages and figures its runs drew, byte for byte, and leaves every record as it was.

use crate::cli::{assert_no_output, s, sphx};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;

/// Every file under `dir`, by path relative to it.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

#[test]
fn render_draws_again_what_the_runs_drew() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("all");
    // A slim variant first, so that the index (which lists the variants beside it) is
    // written with it. To 1 s: Fig. 3's first snapshot time, so its positions caption names a
    // time the render has to find again without the snapshot.
    let variant = out.join("fig6-scheme-sph");
    assert_eq!(
        sphx(&[
            "reproduce",
            "fig6",
            "--scheme",
            "sph",
            "--t-end",
            "1",
            "--slim",
            "--quiet",
            "--out",
            s(&variant)
        ]),
        ExitCode::SUCCESS
    );
    let all = [
        "reproduce",
        "all",
        "--t-end",
        "1",
        "--quiet",
        "--out",
        s(&out),
    ];
    assert_eq!(sphx(&all), ExitCode::SUCCESS);
    let drawn = files(&out);
    assert!(drawn.contains_key("fig3/fig4.svg") && drawn.contains_key("fig8/index.html"));
    // Fig. 5 (SPH from the mesh) is lost in its first steps, before its planned snapshots: its
    // positions figure shows the state it was lost in, and the render finds that time again.
    let text = |f: &str| String::from_utf8_lossy(&drawn[f]).into_owned();
    assert!(
        text("fig5/fig5-positions.svg").contains(" s: lost"),
        "no panel of the lost state"
    );
    assert!(text("fig5/index.html").contains("is the state the run was lost in"));
    // Drawing over a page that differs must restore it, not leave it.
    std::fs::write(out.join("fig6/index.html"), "stale").unwrap();
    std::fs::write(variant.join("error.svg"), "stale").unwrap();
    assert_eq!(sphx(&["render", s(&out)]), ExitCode::SUCCESS);
    let again = files(&out);
    let differ: Vec<&String> = drawn
        .iter()
        .filter(|(f, bytes)| again.get(*f) != Some(*bytes))
        .map(|(f, _)| f)
        .collect();
    assert!(differ.is_empty(), "render drew differently: {differ:?}");
    let added: Vec<&String> = again.keys().filter(|f| !drawn.contains_key(*f)).collect();
    assert!(added.is_empty(), "render added {added:?}");
}

#[test]
fn render_refuses_a_folder_that_is_not_there() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("missing");
    assert_eq!(sphx(&["render", s(&missing)]), ExitCode::from(2));
    assert_no_output(&missing, "render of a missing folder");
}

/// A copy of the committed results drawn from anywhere, under any name, links the literal
/// Fig. 3 to the runs beside it, as the committed page does.
#[test]
fn render_links_the_runs_beside_fig3_wherever_the_folder_is() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reports");
    let tmp = tempfile::tempdir().unwrap();
    let copy = tmp.path().join("a copy elsewhere");
    let dirs: Vec<&str> = std::iter::once("fig3")
        .chain(
            sph_experiments::output::reproduce::FIG3_BESIDE
                .iter()
                .map(|b| b.0),
        )
        .collect();
    for d in &dirs {
        let to = copy.join(d);
        std::fs::create_dir_all(&to).unwrap();
        for e in std::fs::read_dir(root.join(d)).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
            }
        }
    }
    let committed = std::fs::read_to_string(root.join("fig3/index.html")).unwrap();
    assert_eq!(sphx(&["render", s(&copy)]), ExitCode::SUCCESS);
    let drawn = std::fs::read_to_string(copy.join("fig3/index.html")).unwrap();
    for d in &dirs[1..] {
        let link = format!("../{d}/index.html");
        assert!(committed.contains(&link), "the committed page lacks {link}");
        assert!(drawn.contains(&link), "the copy's page lacks {link}");
    }
}
