//! The page checker (`tools/check-pages`): a small report tree whose good page passes and whose
//! broken pages each fail naming the element (a missing image, a missing link target, a missing
//! fragment, an external resource; in the browser, an image that does not render and a script
//! that throws), the exit codes, and a page a quick study writes. The browser parts need a
//! headless Chromium (Debian package `chromium-headless-shell` or `chromium`, which `.ci/run`
//! installs, or `SPHX_BROWSER`); without one they fail, unless `SPHX_SKIP_BROWSER_TESTS=1` says
//! to skip them.

use crate::cli::s;
use check_pages::{check_pages, check_pages_static, find_browser, PageReport};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The variable that lets the browser tests pass without a browser, and its one value.
const SKIP: (&str, &str) = ("SPHX_SKIP_BROWSER_TESTS", "1");

/// The browser the browser tests load pages in. Without one the test fails, naming what to
/// install, unless `SPHX_SKIP_BROWSER_TESTS=1`: then `None`, with a line saying the test was
/// skipped and why.
fn browser_or_skip() -> Option<PathBuf> {
    if let Some(b) = find_browser() {
        return Some(b);
    }
    let (var, value) = SKIP;
    if std::env::var_os(var).is_some_and(|v| v == value) {
        println!("skipped: no headless Chromium, and {var}={value} says to skip the browser tests");
        return None;
    }
    panic!(
        "no headless Chromium found (looked for SPHX_BROWSER, then {:?} on PATH): install the Debian package chromium-headless-shell (as .ci/run does) or chromium, or set SPHX_BROWSER; {var}={value} skips the browser tests",
        check_pages::BROWSERS
    );
}

/// `check-pages ARGS` in process: its exit code.
fn check(args: &[&str]) -> ExitCode {
    check_pages::main_with(
        std::iter::once("check-pages")
            .chain(args.iter().copied())
            .map(OsString::from),
    )
}

/// A 10 x 10 red square: an image with an intrinsic size.
const SVG: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><rect width="10" height="10" fill="red"/></svg>"#;

/// A 600 px wide figure whose text is 12 px.
const TEXT_SVG: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" width="600" height="100"><text x="10" y="50" font-size="12">label</text></svg>"#;

/// The finding every page leads with.
const FINDING: &str = r#"<section class="finding"><p>Asked: x?</p><p>Found: y.</p></section>"#;

/// A page with its finding, then `body`, in a standard head.
fn page(body: &str) -> String {
    // On the body's line, so that the page's own line numbers stay those of `bare_page`.
    bare_page(&format!("{FINDING}{body}"))
}

/// A page with `body` alone (no finding) in a standard head.
fn bare_page(body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>t</title></head><body>\n{body}\n</body></html>\n"
    )
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// A report tree: `good.html` (an image, links to a JSON file, to an id, to a page's id, to a
/// paper), and one page per fault, each fault on its own page. Members and snapshot folders
/// hold a broken page that must not be checked.
fn tree(root: &Path) {
    write(&root.join("fig/plot.svg"), SVG);
    write(&root.join("fig/data.json"), "{\"x\": 1}");
    write(
        &root.join("sub/other.html"),
        &page(r#"<h2 id="there">there</h2><a href="../good.html#top">back</a>"#),
    );
    write(
        &root.join("good.html"),
        &page(concat!(
            r#"<style>body{background:url("fig/plot.svg")}</style>"#,
            r#"<h1 id="here">ok</h1><img src="fig/plot.svg" alt="plot">"#,
            r#"<p><a href="fig/data.json">data</a> <a href="fig/plot.svg?v=1">svg</a> "#,
            r##"<a href="#here">here</a> <a href="sub/other.html#there">there</a> "##,
            r#"<a href="https://doi.org/10.1007/s00466-010-0527-8">the paper</a></p>"#,
            r#"<script>document.title = "still ok";</script>"#,
        )),
    );
    write(
        &root.join("broken-image.html"),
        &page(r#"<img src="fig/missing.svg" alt="missing">"#),
    );
    write(
        &root.join("missing-link.html"),
        &page(r#"<a href="fig/missing.json">gone</a>"#),
    );
    write(
        &root.join("missing-fragment.html"),
        &page(r##"<a href="#nowhere">nowhere</a>"##),
    );
    write(
        &root.join("external.html"),
        &page(
            r#"<link rel="stylesheet" href="https://example.com/a.css"><p style="background:url(//example.com/b.png)">x</p>"#,
        ),
    );
    // Only the browser sees these two: the files they name exist.
    write(&root.join("fig/not-an-image.svg"), "this is not SVG");
    write(
        &root.join("unrendered.html"),
        &page(r#"<img src="fig/not-an-image.svg" alt="junk">"#),
    );
    write(
        &root.join("throws.html"),
        &page(r#"<p>x</p><script>throw new Error("boom from the page");</script>"#),
    );
    // And these three: a page without its finding, one whose finding is below the first
    // screen, one wider than the window.
    write(&root.join("no-finding.html"), &bare_page("<p>x</p>"));
    write(
        &root.join("late-finding.html"),
        &bare_page(&format!(r#"<div style="height:1200px"></div>{FINDING}"#)),
    );
    write(
        &root.join("too-wide.html"),
        &page(r#"<div style="width:2400px">a wide table</div>"#),
    );
    // A figure with 12 px text drawn 600 px wide: readable at its size, not shown at half.
    write(&root.join("fig/text.svg"), TEXT_SVG);
    write(
        &root.join("small-text.html"),
        &page(r#"<img src="fig/text.svg" style="width:300px" alt="small">"#),
    );
    write(
        &root.join("text-ok.html"),
        &page(r#"<img src="fig/text.svg" alt="at its size">"#),
    );
    for skipped in ["members", "vtk"] {
        write(
            &root.join(skipped).join("bad.html"),
            &page(r#"<img src="nothing.svg">"#),
        );
    }
}

/// The failures of one page, all of them in one string (for the assertion messages too).
fn failures(r: &PageReport, page: &str) -> String {
    let p = r
        .page(page)
        .unwrap_or_else(|| panic!("{page} not checked:\n{r}"));
    p.failures.join("\n")
}

/// The pages of the tree the static checks must pass (the browser-only faults among them).
fn statically_good(r: &PageReport) {
    for ok in [
        "good.html",
        "sub/other.html",
        "unrendered.html",
        "throws.html",
        "no-finding.html",
        "late-finding.html",
        "too-wide.html",
        "small-text.html",
        "text-ok.html",
    ] {
        assert_eq!(failures(r, ok), "", "{ok} should pass:\n{r}");
    }
}

/// Every fault the static checks find, each named with its element.
fn static_faults(r: &PageReport) {
    let f = failures(r, "broken-image.html");
    assert!(
        f.contains(r#"<img src="fig/missing.svg">"#) && f.contains("no such file"),
        "{f}"
    );
    let f = failures(r, "missing-link.html");
    assert!(
        f.contains(r#"<a href="fig/missing.json">"#) && f.contains("no such file"),
        "{f}"
    );
    let f = failures(r, "missing-fragment.html");
    assert!(
        f.contains(r##"<a href="#nowhere">"##) && f.contains("no element with id"),
        "{f}"
    );
    let f = failures(r, "external.html");
    assert!(
        f.contains(r#"<link href="https://example.com/a.css">"#) && f.contains("external resource"),
        "{f}"
    );
    assert!(
        f.contains("//example.com/b.png") && f.contains("protocol-relative"),
        "{f}"
    );
}

#[test]
fn static_checks_pass_the_good_page_and_name_each_broken_reference() {
    let tmp = tempfile::tempdir().unwrap();
    tree(tmp.path());
    let r = check_pages_static(tmp.path()).unwrap();
    assert!(r.browser.is_none());
    let checked: Vec<PathBuf> = r.pages.iter().map(|p| p.path.clone()).collect();
    assert_eq!(checked.len(), 13, "{checked:?}");
    assert!(
        !checked
            .iter()
            .any(|p| p.starts_with("members") || p.starts_with("vtk")),
        "{checked:?}"
    );
    statically_good(&r);
    static_faults(&r);
    let good = r.page("good.html").unwrap();
    assert_eq!(good.images, 1);
    // Five links and the CSS url().
    assert_eq!(good.links, 6, "{r}");
    assert!(!r.passed());
    assert!(r.to_string().contains("13 pages under"), "{r}");
}

#[test]
fn headless_chromium_renders_the_good_page_and_catches_an_unrendered_image_and_a_script_error() {
    let Some(browser) = browser_or_skip() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    tree(tmp.path());
    let start = std::time::Instant::now();
    let r = check_pages(tmp.path(), &browser).unwrap();
    println!("{r}\n({:.1} s)", start.elapsed().as_secs_f64());
    assert_eq!(r.browser.as_deref(), Some(browser.as_path()));
    assert_eq!(failures(&r, "good.html"), "", "{r}");
    assert_eq!(failures(&r, "sub/other.html"), "", "{r}");
    static_faults(&r);
    // The missing image fails in the browser too.
    assert!(
        failures(&r, "broken-image.html").contains("naturalWidth 0"),
        "{r}"
    );
    let f = failures(&r, "unrendered.html");
    assert!(
        f.contains(r#"<img src="fig/not-an-image.svg">"#) && f.contains("naturalWidth 0"),
        "{f}"
    );
    let f = failures(&r, "no-finding.html");
    assert!(f.contains("no finding"), "{f}");
    let f = failures(&r, "late-finding.html");
    assert!(
        // Below the 1200 px spacer (and the body's margin).
        f.contains("finding not on the first screen: its section spans 12"),
        "{f}"
    );
    let f = failures(&r, "too-wide.html");
    // 2400 px of content and the body's margins.
    assert!(f.contains("horizontal overflow: the page is 24"), "{f}");
    let f = failures(&r, "small-text.html");
    assert!(
        f.contains(r#"<img src="fig/text.svg">: its smallest text, 12.0 px, is shown at 50 % and reads at 6.00 px"#),
        "{f}"
    );
    assert_eq!(failures(&r, "text-ok.html"), "", "{r}");
    let f = failures(&r, "throws.html");
    assert!(
        // The page's own line: the probe is inserted on the line of <head>.
        f.contains("boom from the page") && f.contains("throws.html:3)"),
        "{f}"
    );
    // The instrumented copies are gone.
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".check-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn every_page_must_be_reachable_from_the_index() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    write(
        &root.join("index.html"),
        &page(r#"<a href="a.html">a</a> <a href="sub/">sub</a>"#),
    );
    write(
        &root.join("a.html"),
        &page(r#"<a href="deep/b.html#x">b</a>"#),
    );
    write(&root.join("deep/b.html"), &page(r#"<p id="x">b</p>"#));
    write(&root.join("sub/index.html"), &page("<p>sub</p>"));
    // Linked from nowhere, and linked only from an unreachable page.
    write(
        &root.join("orphan.html"),
        &page(r#"<a href="lost.html">l</a>"#),
    );
    write(&root.join("lost.html"), &page("<p>lost</p>"));
    let r = check_pages_static(root).unwrap();
    for ok in ["index.html", "a.html", "deep/b.html", "sub/index.html"] {
        assert_eq!(failures(&r, ok), "", "{ok}:\n{r}");
    }
    for lost in ["orphan.html", "lost.html"] {
        assert!(failures(&r, lost).contains("not reachable"), "{lost}:\n{r}");
    }
}

#[test]
fn check_pages_exit_codes() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("missing");
    assert_eq!(check(&[s(&missing)]), ExitCode::from(2));
    // A directory without pages is bad input as well.
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_eq!(check(&[s(&empty)]), ExitCode::from(2));
    // So is an unknown option.
    assert_eq!(check(&[s(&empty), "--no-such-option"]), ExitCode::from(2));
    // A broken page fails with or without a browser.
    let bad = tmp.path().join("bad");
    write(
        &bad.join("index.html"),
        &page(r#"<a href="nothing.json">x</a>"#),
    );
    assert_eq!(check(&[s(&bad), "--allow-no-browser"]), ExitCode::from(1));
    // A good page passes: in the browser if there is one, statically if allowed.
    let good = tmp.path().join("good");
    write(&good.join("plot.svg"), SVG);
    write(&good.join("index.html"), &page(r#"<img src="plot.svg">"#));
    assert_eq!(check(&[s(&good), "--allow-no-browser"]), ExitCode::SUCCESS);
    let strict = if find_browser().is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    };
    assert_eq!(check(&[s(&good)]), strict);
}

#[test]
fn a_quick_study_page_passes() {
    let out = crate::study::quick_study();
    let r = check_pages_static(out).unwrap();
    assert!(r.passed(), "{r}");
    assert!(r.page("index.html").is_some(), "{r}");
    let Some(browser) = browser_or_skip() else {
        return;
    };
    let r = check_pages(out, &browser).unwrap();
    assert!(r.passed(), "{r}");
}

/// A study page whose heat map lost a cell (or drew one too many) fails the static check,
/// naming the counts; the quick study's own (2 schemes x 2 time steps) passes.
#[test]
fn a_heat_map_must_draw_a_cell_per_pair_of_axis_values() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("quick");
    copy_dir(crate::study::quick_study(), &dir);
    let svg = std::fs::read_to_string(dir.join("heatmap.svg")).unwrap();
    let outline = first_outline(&svg);
    std::fs::write(dir.join("heatmap.svg"), svg.replacen(&outline, "", 1)).unwrap();
    let r = check_pages_static(&dir).unwrap();
    let f = failures(&r, "index.html");
    assert!(
        f.contains("draws 3 cells") && f.contains("has 4"),
        "a heat map without a cell passed: {f}"
    );
}

/// The first cell outline (`<rect ... fill="none" stroke="#FFFFFF"/>`) of a heat map.
fn first_outline(svg: &str) -> String {
    svg.split('<')
        .find(|t| t.starts_with("rect ") && t.contains("fill=\"none\" stroke=\"#FFFFFF\""))
        .map(|t| format!("<{t}"))
        .expect("the quick study's heat map draws cell outlines")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}
