//! `check-pages`: every report page under a directory, checked statically and in a real browser
//! (headless Chromium). A developer tool: it reads the pages `sphx` writes and builds none of
//! them; it is no part of the `sphx` binary.
//!
//! **Static checks** of every `*.html` under the root (recursively; the `members/` and `vtk/`
//! folders are skipped: they hold records and snapshots, not pages), each page and each SVG it
//! shows parsed by html5ever (through `scraper`), as a browser parses them, and their CSS (the
//! `<style>` elements and `style` attributes) tokenised by `cssparser`:
//! - every relative `href` / `src` (query and fragment stripped, percent-decoded) names a file
//!   or folder that exists inside the root; a fragment names an `id` (or an `<a name>`) of its
//!   page, this page for `#id`, the target page for `page.html#id`;
//! - the pages make no external request: no `http(s)://` or protocol-relative `//` URL in the
//!   `src` or `href` of any element other than `<a>` / `<area>`, in a CSS `url(...)` or an
//!   `@import`, and no absolute path or other scheme (`file:`, `javascript:`) in any of them;
//!   `data:` URLs are allowed (they request nothing);
//! - external `<a href="https://...">` links are allowed: following one is the reader's
//!   navigation, not a request the page makes (a page may cite a paper by its DOI);
//! - every SVG shown with `<img>` has the same properties (its `href`s, `xlink:href`s and CSS);
//! - if the root has an `index.html`, every page is reachable from it by a chain of links (a
//!   page no reader can find is a result nobody sees);
//! - a study page's heat map draws one cell per pair of values of its two axes (`study.json`).
//!
//! **Browser checks**: an instrumented copy of the page is written next to it (so that its
//! relative paths resolve the same) under a hidden name, `.check-<pid>-<n>-<name>`, and deleted
//! afterwards, on error too. The copy has a script right after `<head>` that records uncaught
//! errors, unhandled promise rejections, `console.error` calls and resources that failed to
//! load (a capture-phase `error` listener on `window`); on `load` (and 200 ms more) it writes
//! every `<img>`'s `src`, `complete` and `naturalWidth`, the errors, any resource fetched
//! over the network, the finding's box and the page's width into `<pre id="__sphx_check">` as
//! JSON. The browser runs as
//!
//! ```text
//! chromium --headless --no-sandbox --disable-gpu --allow-file-access-from-files
//!     --virtual-time-budget=5000 --user-data-dir=<temp dir> --no-first-run
//!     --no-default-browser-check --disable-background-networking --window-size=1400,900
//!     --host-resolver-rules="MAP * ~NOTFOUND" --dump-dom file:///.../.check-<pid>-<n>-<name>
//! ```
//!
//! (a fresh profile per page, in a 1400 x 900 window; no host name resolves, so nothing reaches
//! the network even if a check missed a URL), killed after 60 s. A page fails if an image has
//! `naturalWidth` 0, an error was recorded, a network resource was fetched, the result is
//! missing from the dumped DOM (the page never finished loading, or the browser failed), the
//! page has no `<section class="finding">` or it does not end within the first 900 px (a
//! reader's first screen), the page is wider than the window (horizontal overflow), or an SVG
//! figure is shown so much smaller than it was drawn that its smallest text reads under 10 px
//! (the text's `font-size` in the file times the width shown over the width drawn).
//!
//! Exit codes ([`main_with`]): 0 every page passed, 1 a page failed (or a file could not be
//! read), 2 invalid input (DIR is not a directory of pages, or a bad argument), 3 no browser
//! was found (unless `--allow-no-browser`).

use anyhow::{anyhow, Context};
use clap::Parser as _;
use cssparser::{Parser, Token};
use scraper::{ElementRef, Html, Selector};
use std::collections::{HashMap, HashSet};
use std::ffi::OsString;
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Folders whose contents are not pages (member records, ParaView snapshots).
const SKIPPED_DIRS: [&str; 2] = ["members", "vtk"];
/// Browsers looked for on `PATH`, in order, after `SPHX_BROWSER`: the headless shells first
/// (Chromium's browser without its windows, made for this and some 2.5 times as fast over the
/// reference pages), Debian's `chromium-headless-shell` (the package of that name) and Chrome
/// for Testing's `chrome-headless-shell`; then the full browser, Debian's `chromium`, other
/// distributions' `chromium-browser`, and Google Chrome.
pub const BROWSERS: [&str; 5] = [
    "chromium-headless-shell",
    "chrome-headless-shell",
    "chromium",
    "chromium-browser",
    "google-chrome",
];
/// The browser is killed after this long on one page.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(60);
/// The browser window (px): a reader's first screen, as wide as the page must fit.
const WINDOW: (u32, u32) = (1400, 900);
/// The smallest text (px) a figure may show: its smallest `font-size` times its display scale.
pub const MIN_TEXT_PX: f64 = 10.0;
/// The id of the element the instrumentation writes its result into.
const RESULT_ID: &str = "__sphx_check";

/// What the check found, page by page.
#[derive(Clone, Debug)]
pub struct PageReport {
    /// The checked directory, as given.
    pub root: PathBuf,
    /// The browser the pages were loaded in; `None`: the browser checks were skipped.
    pub browser: Option<PathBuf>,
    /// Every page, in path order.
    pub pages: Vec<PageResult>,
}

/// One page's checks.
#[derive(Clone, Debug)]
pub struct PageResult {
    /// The page, relative to the root.
    pub path: PathBuf,
    /// `<img>` elements (each resolved statically and, with a browser, rendered).
    pub images: usize,
    /// Other references checked (`href`, `src`, CSS `url()` and `@import`).
    pub links: usize,
    /// What failed, each naming the element or the browser's finding.
    pub failures: Vec<String>,
}

impl PageReport {
    /// No page has a failure.
    pub fn passed(&self) -> bool {
        self.pages.iter().all(|p| p.failures.is_empty())
    }

    /// The pages with failures.
    pub fn failed(&self) -> impl Iterator<Item = &PageResult> {
        self.pages.iter().filter(|p| !p.failures.is_empty())
    }

    /// The result of one page, by its path relative to the root.
    pub fn page(&self, rel: impl AsRef<Path>) -> Option<&PageResult> {
        self.pages.iter().find(|p| p.path == rel.as_ref())
    }
}

impl fmt::Display for PageReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in &self.pages {
            let verdict = match p.failures.len() {
                0 => "ok".to_string(),
                1 => "1 failure".to_string(),
                n => format!("{n} failures"),
            };
            writeln!(
                f,
                "{}: {} images, {} links: {verdict}",
                self.root.join(&p.path).display(),
                p.images,
                p.links
            )?;
            for failure in &p.failures {
                writeln!(f, "  {failure}")?;
            }
        }
        let failed = self.failed().count();
        let how = match &self.browser {
            Some(b) => format!("static checks and headless {}", b.display()),
            None => "static checks only; browser checks skipped".to_string(),
        };
        write!(
            f,
            "{} pages under {} ({how}): {} passed, {failed} failed",
            self.pages.len(),
            self.root.display(),
            self.pages.len() - failed
        )
    }
}

/// A headless Chromium: `SPHX_BROWSER` (a path, or a name on `PATH`) if set, else the first of
/// [`BROWSERS`] on `PATH`.
pub fn find_browser() -> Option<PathBuf> {
    if let Some(b) = std::env::var_os("SPHX_BROWSER").filter(|b| !b.is_empty()) {
        return which::which(b).ok();
    }
    BROWSERS.iter().find_map(|b| which::which(b).ok())
}

/// Check every page under `root`, statically and in `browser` (headless).
pub fn check_pages(root: &Path, browser: &Path) -> anyhow::Result<PageReport> {
    check(root, Some(browser))
}

/// The static checks alone, for a machine without a browser.
pub fn check_pages_static(root: &Path) -> anyhow::Result<PageReport> {
    check(root, None)
}

fn check(root: &Path, browser: Option<&Path>) -> anyhow::Result<PageReport> {
    let canon = root
        .canonicalize()
        .with_context(|| format!("{}: not a directory", root.display()))?;
    anyhow::ensure!(canon.is_dir(), "{}: not a directory", root.display());
    let mut files = Vec::new();
    find_pages(&canon, &mut files)?;
    files.sort();
    let mut checker = Static {
        root: canon.clone(),
        ids: HashMap::new(),
        svgs: HashMap::new(),
        links: HashMap::new(),
    };
    let mut pages = Vec::new();
    for file in &files {
        let mut page = checker.page(file)?;
        if let Some(b) = browser {
            page.failures.extend(in_browser(file, b)?);
        }
        pages.push(page);
    }
    // Every page reachable from the root's index by links, if the root has one.
    let index = canon.join("index.html");
    if index.is_file() {
        let mut reached = HashSet::from([index.clone()]);
        let mut queue = vec![index];
        while let Some(p) = queue.pop() {
            for t in checker.links.get(&p).into_iter().flatten() {
                if reached.insert(t.clone()) {
                    queue.push(t.clone());
                }
            }
        }
        for page in &mut pages {
            if !reached.contains(&page.path) {
                page.failures.push(
                    "not reachable: no chain of links from the root's index.html leads to this page"
                        .to_string(),
                );
            }
        }
    }
    for page in &mut pages {
        page.path = page
            .path
            .strip_prefix(&canon)
            .unwrap_or(&page.path)
            .to_path_buf();
    }
    Ok(PageReport {
        root: root.to_path_buf(),
        browser: browser.map(Path::to_path_buf),
        pages,
    })
}

/// Every `*.html` under `dir`, outside the skipped folders and hidden files (another check's
/// instrumented copies are hidden).
fn find_pages(dir: &Path, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    for entry in std::fs::read_dir(dir).with_context(|| format!("{}", dir.display()))? {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') {
            continue;
        }
        let path = entry.path();
        if path.is_dir() {
            if !SKIPPED_DIRS.contains(&name.as_ref()) {
                find_pages(&path, out)?;
            }
        } else if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("html"))
        {
            out.push(path);
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Static checks

/// A parsed page or SVG: its elements in document order, and its CSS (the text of each
/// `<style>` element and each `style` attribute).
struct Markup {
    doc: Html,
}

impl Markup {
    fn parse(text: &str) -> Markup {
        Markup {
            doc: Html::parse_document(text),
        }
    }

    /// Every element, in document order.
    fn elements(&self) -> impl Iterator<Item = ElementRef<'_>> {
        self.doc
            .root_element()
            .descendants()
            .filter_map(ElementRef::wrap)
    }

    /// The CSS of the document: `<style>` contents, then `style` attributes, in document order.
    fn css(&self) -> Vec<String> {
        self.elements()
            .filter_map(|e| {
                if e.value().name() == "style" {
                    Some(e.text().collect())
                } else {
                    e.value().attr("style").map(str::to_string)
                }
            })
            .collect()
    }

    /// The targets of `#fragment` links: every `id`, and the `name` of `<a>` elements.
    fn ids(&self) -> Vec<String> {
        self.elements()
            .flat_map(|e| {
                let v = e.value();
                let name = (v.name() == "a").then(|| v.attr("name")).flatten();
                v.id().into_iter().chain(name).map(str::to_string)
            })
            .collect()
    }
}

/// What the CSS tokeniser finds in a style sheet: a reference and its form (`url()` or
/// `@import`), or a `font-size` given in px or as a plain number.
#[derive(Clone, Debug, PartialEq)]
enum Css {
    Ref(&'static str, String),
    FontSize(f64),
}

/// The references and font sizes of CSS text, in order.
fn css_items(css: &str) -> Vec<Css> {
    let mut parser = Parser::new(css);
    let mut out = Vec::new();
    css_walk(&mut parser, &mut out);
    out
}

/// [`css_items`] of one block, descending into nested blocks and functions.
fn css_walk(p: &mut Parser<'_>, out: &mut Vec<Css>) {
    // What the previous tokens ask of the next one.
    enum Want {
        Nothing,
        Import,
        FontSizeColon,
        FontSize,
    }
    let mut want = Want::Nothing;
    while let Ok(token) = p.next().cloned() {
        let wanted = std::mem::replace(&mut want, Want::Nothing);
        match token {
            Token::UnquotedUrl(u) => out.push(Css::Ref("url()", u.to_string())),
            Token::Function(name) if name.eq_ignore_ascii_case("url") => {
                let _ = p.parse_nested_block(|p| {
                    if let Ok(s) = p.expect_string() {
                        out.push(Css::Ref("url()", s.to_string()));
                    }
                    Ok::<(), cssparser::ParseError<()>>(())
                });
            }
            Token::QuotedString(s) if matches!(wanted, Want::Import) => {
                out.push(Css::Ref("@import", s.to_string()))
            }
            Token::AtKeyword(k) if k.eq_ignore_ascii_case("import") => want = Want::Import,
            Token::Ident(n) if n.eq_ignore_ascii_case("font-size") => want = Want::FontSizeColon,
            Token::Colon if matches!(wanted, Want::FontSizeColon) => want = Want::FontSize,
            Token::Number { value, .. } if matches!(wanted, Want::FontSize) => {
                out.push(Css::FontSize(value as f64))
            }
            Token::Dimension { value, unit, .. }
                if matches!(wanted, Want::FontSize) && unit.eq_ignore_ascii_case("px") =>
            {
                out.push(Css::FontSize(value as f64))
            }
            Token::Function(_)
            | Token::ParenthesisBlock
            | Token::SquareBracketBlock
            | Token::CurlyBracketBlock => {
                let _ = p.parse_nested_block(|p| {
                    css_walk(p, out);
                    Ok::<(), cssparser::ParseError<()>>(())
                });
            }
            _ => {}
        }
    }
}

/// `%XX` escapes of a URL path, as UTF-8.
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Whether a reference is navigation (an `<a>` or `<area>` link) or a resource the page loads.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Use {
    Navigation,
    Resource,
}

/// A study page's heat map must draw one cell per pair of its two sides' entries: the cells
/// of `heatmap.svg` (its white cell outlines, on a grid) counted against the product of the
/// sides' values (for axes joined by '+', their combinations that some member has) in the
/// `study.json` beside the page. `None` where the page shows no heat map of a study, or the
/// counts agree.
fn heatmap_cells(dir: &Path, markup: &Markup) -> anyhow::Result<Option<String>> {
    let shown = markup
        .elements()
        .any(|e| e.value().name() == "img" && e.value().attr("src") == Some("heatmap.svg"));
    let (svg, study) = (dir.join("heatmap.svg"), dir.join("study.json"));
    if !shown || !svg.is_file() || !sph_experiments::records::json_form(&study).is_file() {
        return Ok(None);
    }
    let header: sph_experiments::study::StudyHeader = sph_experiments::records::read_json(&study)?;
    let Some((xa, ya)) = &header.study.plots.heatmap else {
        return Ok(None);
    };
    let values = |a: &str| sph_experiments::analysis::summary::heat_side(&header.study, a).len();
    let (nx, ny) = (values(xa), values(ya));
    let text = std::fs::read_to_string(&svg).with_context(|| format!("{}", svg.display()))?;
    let drawn = Markup::parse(&text);
    let cells: Vec<(String, String)> = drawn
        .elements()
        .map(|e| e.value())
        .filter(|e| {
            e.name() == "rect"
                && e.attr("fill") == Some("none")
                && e.attr("stroke")
                    .is_some_and(|s| s.eq_ignore_ascii_case("#ffffff"))
        })
        .map(|e| {
            (
                e.attr("x").unwrap_or_default().to_string(),
                e.attr("y").unwrap_or_default().to_string(),
            )
        })
        .collect();
    let distinct = |f: fn(&(String, String)) -> &String| {
        let mut v: Vec<&String> = cells.iter().map(f).collect();
        v.sort();
        v.dedup();
        v.len()
    };
    let (cx, cy) = (distinct(|c| &c.0), distinct(|c| &c.1));
    if cells.len() == nx * ny && cx == nx && cy == ny {
        return Ok(None);
    }
    Ok(Some(format!(
        "<img src=\"heatmap.svg\">: it draws {} cells ({cx} columns, {cy} rows); the study's heat map over {xa} ({nx} values) and {ya} ({ny} values) has {}",
        cells.len(),
        nx * ny
    )))
}

/// The static checker, with what it has read of other files (ids of pages, findings of SVGs).
struct Static {
    root: PathBuf,
    ids: HashMap<PathBuf, Vec<String>>,
    svgs: HashMap<PathBuf, Vec<String>>,
    /// The pages each page links to (absolute paths; a folder as its `index.html`).
    links: HashMap<PathBuf, Vec<PathBuf>>,
}

impl Static {
    /// Every reference of the page at `file` (an absolute path inside the root).
    fn page(&mut self, file: &Path) -> anyhow::Result<PageResult> {
        let text = std::fs::read_to_string(file).with_context(|| format!("{}", file.display()))?;
        let markup = Markup::parse(&text);
        let own_ids = markup.ids();
        let dir = file.parent().unwrap_or(&self.root).to_path_buf();
        let mut page = PageResult {
            path: file.to_path_buf(),
            images: 0,
            links: 0,
            failures: Vec::new(),
        };
        for el in markup.elements() {
            let tag = el.value().name();
            for (key, value) in el.value().attrs() {
                if key != "href" && key != "src" {
                    continue;
                }
                let image = tag == "img" && key == "src";
                if image {
                    page.images += 1;
                } else {
                    page.links += 1;
                }
                let how = if matches!(tag, "a" | "area") && key == "href" {
                    Use::Navigation
                } else {
                    Use::Resource
                };
                let element = format!("<{tag} {key}=\"{value}\">");
                match self.reference(value, how, &dir, &own_ids) {
                    Err(why) => page.failures.push(format!("{element}: {why}")),
                    Ok(Some(target)) if how == Use::Navigation => {
                        let target = if target.is_dir() {
                            target.join("index.html")
                        } else {
                            target
                        };
                        if is_html(&target) {
                            self.links
                                .entry(file.to_path_buf())
                                .or_default()
                                .push(target);
                        }
                    }
                    Ok(Some(target)) if image && is_svg(&target) => {
                        for why in self.svg(&target)? {
                            page.failures.push(format!("{element}: {why}"));
                        }
                    }
                    Ok(_) => {}
                }
            }
        }
        if let Some(why) = heatmap_cells(&dir, &markup)? {
            page.failures.push(why);
        }
        for css in markup.css() {
            for item in css_items(&css) {
                let Css::Ref(what, url) = item else {
                    continue;
                };
                page.links += 1;
                if let Err(why) = self.reference(&url, Use::Resource, &dir, &own_ids) {
                    page.failures.push(format!("CSS {what} \"{url}\": {why}"));
                }
            }
        }
        Ok(page)
    }

    /// The findings of an SVG file shown as an image: external or broken references in it.
    fn svg(&mut self, file: &Path) -> anyhow::Result<Vec<String>> {
        if let Some(found) = self.svgs.get(file) {
            return Ok(found.clone());
        }
        let text = std::fs::read_to_string(file).with_context(|| format!("{}", file.display()))?;
        let markup = Markup::parse(&text);
        let own_ids = markup.ids();
        let dir = file.parent().unwrap_or(&self.root).to_path_buf();
        let name = file.strip_prefix(&self.root).unwrap_or(file).display();
        let mut found = Vec::new();
        for el in markup.elements() {
            let tag = el.value().name();
            // `xlink:href` is an `href` in the XLink namespace: its local name is `href`.
            for (key, value) in el.value().attrs() {
                if key != "href" && key != "src" {
                    continue;
                }
                let how = if tag == "a" {
                    Use::Navigation
                } else {
                    Use::Resource
                };
                if let Err(why) = self.reference(value, how, &dir, &own_ids) {
                    found.push(format!("in {name}, <{tag} {key}=\"{value}\">: {why}"));
                }
            }
        }
        for css in markup.css() {
            for item in css_items(&css) {
                let Css::Ref(what, url) = item else {
                    continue;
                };
                if let Err(why) = self.reference(&url, Use::Resource, &dir, &own_ids) {
                    found.push(format!("in {name}, CSS {what} \"{url}\": {why}"));
                }
            }
        }
        self.svgs.insert(file.to_path_buf(), found.clone());
        Ok(found)
    }

    /// Judge one reference made from a file in `dir` whose ids are `own_ids`: `Ok(Some(file))`
    /// for a local file that exists, `Ok(None)` for an allowed reference that names no local
    /// file, `Err(why)` otherwise.
    fn reference(
        &mut self,
        raw: &str,
        how: Use,
        dir: &Path,
        own_ids: &[String],
    ) -> Result<Option<PathBuf>, String> {
        let v = raw.trim();
        if v.is_empty() {
            return match how {
                Use::Navigation => Ok(None),
                Use::Resource => Err("empty URL".into()),
            };
        }
        if let Some(frag) = v.strip_prefix('#') {
            let frag = percent_decode(frag);
            return if frag.is_empty() || frag == "top" || own_ids.contains(&frag) {
                Ok(None)
            } else {
                Err(format!("no element with id \"{frag}\" in the page"))
            };
        }
        if v.starts_with("//") {
            return Err(
                "protocol-relative URL: an external request (or a broken file:// path)".into(),
            );
        }
        if let Some(scheme) = scheme_of(v) {
            return match (scheme.as_str(), how) {
                ("data", _) => Ok(None),
                ("http" | "https" | "mailto", Use::Navigation) => Ok(None),
                ("http" | "https", Use::Resource) => {
                    Err("external resource: the pages must make no network request".into())
                }
                _ => Err(format!("{scheme}: URL not allowed in a report page")),
            };
        }
        if v.starts_with('/') || v.starts_with('\\') {
            return Err("absolute path: not portable; use a path relative to the page".into());
        }
        let (path, frag) = match v.split_once('#') {
            Some((p, f)) => (p, Some(percent_decode(f))),
            None => (v, None),
        };
        let path = path.split_once('?').map_or(path, |(p, _)| p);
        let rel = percent_decode(path);
        let target = dir.join(&rel);
        let canon = target
            .canonicalize()
            .map_err(|_| format!("no such file: {rel}"))?;
        if !canon.starts_with(&self.root) {
            return Err(format!("{rel}: outside the checked directory"));
        }
        if let Some(frag) = frag.filter(|f| !f.is_empty() && f != "top") {
            if canon.is_file() && is_html(&canon) && !self.ids_in(&canon).contains(&frag) {
                return Err(format!("no element with id \"{frag}\" in {rel}"));
            }
        }
        Ok(Some(canon))
    }

    /// The ids of another page (read once).
    fn ids_in(&mut self, file: &Path) -> &[String] {
        self.ids.entry(file.to_path_buf()).or_insert_with(|| {
            std::fs::read_to_string(file).map_or(Vec::new(), |t| Markup::parse(&t).ids())
        })
    }
}

/// A URL's scheme (lower case), if it has one: letters, digits, `+-.` before the first ':'.
fn scheme_of(v: &str) -> Option<String> {
    let (scheme, _) = v.split_once(':')?;
    let mut chars = scheme.chars();
    let valid = chars.next()?.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
    match (valid, scheme.len()) {
        (false, _) => None,
        // A one-letter "scheme" is a Windows drive (C:\...): an absolute path.
        (true, 1) => Some("file".into()),
        (true, _) => Some(scheme.to_ascii_lowercase()),
    }
}

fn is_svg(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg"))
}

fn is_html(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("html") || e.eq_ignore_ascii_case("htm"))
}

// ---------------------------------------------------------------------------------------------
// Browser checks

/// The instrumentation: records errors from the start, writes the result after `load`. The JSON
/// has `<`, `>`, `&` and no-break spaces escaped, so that the DOM dump carries it verbatim. Every
/// line ends a statement or a block, so that it can be joined into one line.
const PROBE: &str = r#"<script>(function(){
var errors=[];
function add(kind,message){errors.push({kind:kind,message:String(message)});}
window.addEventListener('error',function(e){
  var t=e.target;
  if(t&&t!==window&&t.tagName){add('resource','<'+t.tagName.toLowerCase()+'> '+(t.getAttribute('src')||t.getAttribute('href')||''));}
  else{add('error',(e.message||'error')+(e.filename?' ('+e.filename.split('/').pop()+':'+e.lineno+')':''));}
},true);
window.addEventListener('unhandledrejection',function(e){var r=e.reason;add('unhandled rejection',r&&r.stack?r.stack:r);});
var ce=console.error;
console.error=function(){
  add('console.error',Array.prototype.map.call(arguments,function(a){try{return typeof a==='string'?a:(a&&a.stack)||JSON.stringify(a);}catch(x){return String(a);}}).join(' '));
  return ce.apply(console,arguments);
};
function report(){
  var images=Array.prototype.map.call(document.images,function(i){return {src:i.getAttribute('src'),complete:i.complete,naturalWidth:i.naturalWidth,displayWidth:i.getBoundingClientRect().width};});
  var network=performance.getEntriesByType('resource').map(function(r){return r.name;}).filter(function(n){return !/^(file|data|blob|about):/i.test(n);});
  var f=document.querySelector('section.finding');
  var finding=f?{top:f.getBoundingClientRect().top+window.scrollY,bottom:f.getBoundingClientRect().bottom+window.scrollY}:null;
  var de=document.documentElement;
  var json=JSON.stringify({images:images,errors:errors,network:network,finding:finding,scrollWidth:de.scrollWidth,clientWidth:de.clientWidth}).replace(/[<>&\u00a0]/g,function(c){return '\\u'+('000'+c.charCodeAt(0).toString(16)).slice(-4);});
  var pre=document.createElement('pre');pre.id='__sphx_check';pre.textContent=json;
  (document.body||document.documentElement).appendChild(pre);
}
window.addEventListener('load',function(){setTimeout(report,200);});
})();</script>"#;

/// The page with the probe right after its `<head ...>` start tag, else after `<!DOCTYPE ...>`
/// (to keep the page in standards mode), else at the very top. A text insertion, not a parse:
/// the page's own bytes (and so the line numbers of its errors) stay as they are.
fn instrument(html: &str) -> String {
    let lower = html.to_ascii_lowercase();
    let head = lower.match_indices("<head").find(|(i, _)| {
        lower[i + 5..]
            .chars()
            .next()
            .is_some_and(|c| c == '>' || c.is_ascii_whitespace())
    });
    let at = match head {
        Some((i, _)) => lower[i..].find('>').map_or(0, |e| i + e + 1),
        None if lower.trim_start().starts_with("<!doctype") => lower.find('>').map_or(0, |e| e + 1),
        None => 0,
    };
    // On one line, so that the page's own line numbers (in its error messages) stay right.
    let probe = PROBE.replace('\n', "");
    format!("{}{probe}{}", &html[..at], &html[at..])
}

/// Deletes a file or a directory when dropped (the instrumented copy, the browser profile).
struct Cleanup(PathBuf);

impl Drop for Cleanup {
    fn drop(&mut self) {
        if self.0.is_dir() {
            let _ = std::fs::remove_dir_all(&self.0);
        } else {
            let _ = std::fs::remove_file(&self.0);
        }
    }
}

/// A `file://` URL of an absolute path, every byte outside the unreserved set and `/` escaped.
fn file_url(p: &Path) -> String {
    let mut url = String::from("file://");
    for &c in p.to_string_lossy().as_bytes() {
        if c.is_ascii_alphanumeric() || b"/-._~".contains(&c) {
            url.push(c as char);
        } else {
            url.push_str(&format!("%{c:02X}"));
        }
    }
    url
}

/// What the probe wrote.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase")]
struct Probe {
    images: Vec<ProbeImage>,
    errors: Vec<ProbeError>,
    network: Vec<String>,
    /// The page's `<section class="finding">`, its top and bottom in page pixels.
    finding: Option<ProbeBox>,
    scroll_width: f64,
    client_width: f64,
}

#[derive(serde::Deserialize)]
struct ProbeBox {
    top: f64,
    bottom: f64,
}

#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase")]
struct ProbeImage {
    src: Option<String>,
    complete: bool,
    natural_width: f64,
    /// The width the page shows it at (px).
    display_width: f64,
}

#[derive(serde::Deserialize)]
struct ProbeError {
    kind: String,
    message: String,
}

/// The smallest `font-size` (px) in an SVG's text: a `font-size` attribute, or a `font-size`
/// declaration in a `style` attribute or a `<style>` element.
pub fn smallest_font_px(svg: &str) -> Option<f64> {
    let markup = Markup::parse(svg);
    let attributes = markup
        .elements()
        .filter_map(|e| e.value().attr("font-size"))
        .filter_map(|v| {
            let v = v.trim();
            v.strip_suffix("px").unwrap_or(v).trim().parse::<f64>().ok()
        });
    let declared = markup
        .css()
        .into_iter()
        .flat_map(|css| css_items(&css))
        .filter_map(|item| match item {
            Css::FontSize(v) => Some(v),
            Css::Ref(..) => None,
        });
    attributes.chain(declared).reduce(f64::min)
}

/// The JSON the probe wrote into the dumped DOM, read through the parser.
fn probe_json(dom: &str) -> Option<String> {
    let selector = Selector::parse(&format!("pre#{RESULT_ID}")).expect("a valid selector");
    Html::parse_document(dom)
        .select(&selector)
        .next()
        .map(|pre| pre.text().collect())
}

/// Load the page's instrumented copy in the browser; the failures found.
fn in_browser(file: &Path, browser: &Path) -> anyhow::Result<Vec<String>> {
    static N: AtomicU64 = AtomicU64::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let pid = std::process::id();
    let name = file
        .file_name()
        .map_or("page.html".into(), |s| s.to_string_lossy().into_owned());
    let copy_name = format!(".check-{pid}-{n}-{name}");
    let copy = file.with_file_name(&copy_name);
    let html = std::fs::read_to_string(file).with_context(|| format!("{}", file.display()))?;
    std::fs::write(&copy, instrument(&html))
        .with_context(|| format!("writing the instrumented copy {}", copy.display()))?;
    let _copy = Cleanup(copy.clone());
    let profile = std::env::temp_dir().join(format!("sphx-check-pages-{pid}-{n}"));
    let _profile = Cleanup(profile.clone());
    let mut cmd = Command::new(browser);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--allow-file-access-from-files",
        "--virtual-time-budget=5000",
        "--no-first-run",
        "--no-default-browser-check",
        "--disable-background-networking",
        "--host-resolver-rules=MAP * ~NOTFOUND",
    ])
    .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
    .arg(format!("--user-data-dir={}", profile.display()))
    .arg("--dump-dom")
    .arg(file_url(&copy))
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    // Its own process group, so that a timeout ends the browser's helper processes too.
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
    let mut child = cmd
        .spawn()
        .with_context(|| format!("starting {}", browser.display()))?;
    let mut stdout = child.stdout.take().ok_or_else(|| anyhow!("no stdout"))?;
    let mut stderr = child.stderr.take().ok_or_else(|| anyhow!("no stderr"))?;
    // Read both pipes while waiting, so that a full pipe never stalls the browser.
    let out = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = stdout.read_to_end(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = stderr.read_to_end(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait()? {
            break Some(s);
        }
        if start.elapsed() > BROWSER_TIMEOUT {
            #[cfg(unix)]
            let _ = Command::new("kill")
                .args(["-KILL", "--", &format!("-{}", child.id())])
                .status();
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let dom = String::from_utf8_lossy(&out.join().unwrap_or_default()).into_owned();
    let stderr = String::from_utf8_lossy(&err.join().unwrap_or_default()).into_owned();
    let Some(status) = status else {
        return Ok(vec![format!(
            "browser: no result within {} s (killed)",
            BROWSER_TIMEOUT.as_secs()
        )]);
    };
    let Some(json) = probe_json(&dom) else {
        // The browser's last words (its stderr is mostly noise about D-Bus and the GPU).
        let tail: Vec<&str> = stderr.lines().rev().take(3).collect();
        return Ok(vec![format!(
            "browser: no check result in the page's DOM (the page did not finish loading within the 5 s budget, or the browser failed: {status}; {})",
            tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
        )]);
    };
    let probe: Probe = serde_json::from_str(&json)
        .with_context(|| format!("the check result of {}: {json}", file.display()))?;
    let mut failures = Vec::new();
    for img in &probe.images {
        if img.natural_width == 0.0 {
            failures.push(format!(
                "<img src=\"{}\">: not rendered in the browser (naturalWidth 0, complete {})",
                img.src.as_deref().unwrap_or(""),
                img.complete
            ));
        }
    }
    // Each SVG figure's smallest text at the size the page shows it.
    for img in probe.images.iter().filter(|i| i.natural_width > 0.0) {
        let Some(src) = img.src.as_deref() else {
            continue;
        };
        let path = src.split(['#', '?']).next().unwrap_or(src);
        if !path.ends_with(".svg") || scheme_of(path).is_some() {
            continue;
        }
        let Some(font) = file
            .parent()
            .and_then(|d| std::fs::read_to_string(d.join(percent_decode(path))).ok())
            .as_deref()
            .and_then(smallest_font_px)
        else {
            continue;
        };
        let scale = img.display_width / img.natural_width;
        if font * scale < MIN_TEXT_PX {
            failures.push(format!(
                "<img src=\"{src}\">: its smallest text, {font:.1} px, is shown at {:.0} % and reads at {:.2} px, under {MIN_TEXT_PX} px (draw it at the {:.0} px the page shows it at, or with larger text)",
                100.0 * scale,
                font * scale,
                img.display_width
            ));
        }
    }
    match &probe.finding {
        None => failures.push(
            "no finding: the page has no <section class=\"finding\"> stating what was asked and found"
                .to_string(),
        ),
        Some(b) if b.bottom > WINDOW.1 as f64 => failures.push(format!(
            "finding not on the first screen: its section spans {:.0}-{:.0} px, the first screen at {} x {} ends at {} px",
            b.top, b.bottom, WINDOW.0, WINDOW.1, WINDOW.1
        )),
        Some(_) => {}
    }
    if probe.scroll_width > probe.client_width + 0.5 {
        failures.push(format!(
            "horizontal overflow: the page is {:.0} px wide in a {:.0} px window",
            probe.scroll_width, probe.client_width
        ));
    }
    for e in &probe.errors {
        // An image that failed to load is reported above, with its state.
        if e.kind == "resource" && e.message.starts_with("<img>") {
            continue;
        }
        let message = e.message.replace(&copy_name, &name);
        let what = if e.kind == "resource" {
            "failed to load"
        } else {
            &e.kind
        };
        failures.push(format!("browser: {what}: {message}"));
    }
    for url in &probe.network {
        // A request that failed (no host resolves) is reported above already.
        if !probe
            .errors
            .iter()
            .any(|e| e.message.ends_with(url.as_str()))
        {
            failures.push(format!("browser: network request: {url}"));
        }
    }
    Ok(failures)
}

// ---------------------------------------------------------------------------------------------
// The command line

/// `check-pages [DIR] [--allow-no-browser]`.
#[derive(clap::Parser, Debug, Clone)]
#[command(
    name = "check-pages",
    about = "Check the report pages under DIR: every relative link and image resolves, no external request, and each page loads in headless Chromium with every image rendered, no script error, its finding on the first screen, no horizontal overflow and no figure text under 10 px. Exit 1 if a page fails, 2 for invalid input, 3 if no browser is found."
)]
pub struct Args {
    /// The directory whose pages (`*.html`, recursively, outside members/ and vtk/) to check.
    #[arg(default_value = "reports")]
    pub dir: PathBuf,
    /// Without a headless Chromium, run the static checks alone and exit 0 if they pass
    /// (otherwise exit 3).
    #[arg(long)]
    pub allow_no_browser: bool,
}

/// Why the check stopped: its exit code and the message for standard error.
#[derive(Debug)]
pub struct Failure {
    /// 1: a page failed, or a file could not be read; 2: invalid input; 3: no browser.
    pub code: u8,
    pub message: String,
}

/// Parse `args` (the program's name first) and run: print the report; `Err` with the exit code
/// 1 if a page failed, 2 if DIR is not a directory of pages, 3 if no browser was found (unless
/// allowed). Help is printed here.
pub fn try_main_with(args: impl IntoIterator<Item = OsString>) -> Result<(), Failure> {
    let args = match Args::try_parse_from(args) {
        Ok(a) => a,
        Err(e) if e.use_stderr() => {
            return Err(Failure {
                code: 2,
                message: e.render().to_string().trim_end().to_string(),
            })
        }
        Err(e) => {
            let _ = e.print();
            return Ok(());
        }
    };
    let refused = |allowed: &str| Failure {
        code: 2,
        message: format!(
            "check-pages: error: invalid dir = {}: allowed {allowed}",
            args.dir.display()
        ),
    };
    let dir = &args.dir;
    if !dir.is_dir() {
        return Err(refused("an existing directory of report pages"));
    }
    let browser = find_browser();
    let report = match &browser {
        Some(b) => check_pages(dir, b),
        None => check_pages_static(dir),
    }
    .map_err(|e| Failure {
        code: 1,
        message: format!("check-pages: error: {e:#}"),
    })?;
    if report.pages.is_empty() {
        return Err(refused(
            "a directory with *.html pages (outside members/ and vtk/)",
        ));
    }
    println!("{report}");
    let failed = report.failed().count();
    if failed > 0 {
        return Err(Failure {
            code: 1,
            message: format!(
                "check-pages: {failed} of {} pages failed",
                report.pages.len()
            ),
        });
    }
    if browser.is_none() {
        let asked = std::env::var_os("SPHX_BROWSER")
            .filter(|b| !b.is_empty())
            .map_or(String::new(), |b| {
                format!(" (SPHX_BROWSER={} is not executable)", b.to_string_lossy())
            });
        let message = format!(
            "no headless Chromium found{asked}: the static checks passed, the browser checks were skipped; install the Debian package chromium-headless-shell (or chromium), or set SPHX_BROWSER to a Chromium or Chrome binary"
        );
        if args.allow_no_browser {
            println!("{message}");
        } else {
            return Err(Failure {
                code: 3,
                message: format!("check-pages: {message}, or pass --allow-no-browser"),
            });
        }
    }
    Ok(())
}

/// [`try_main_with`], its failure printed on standard error and turned into the exit code.
pub fn main_with(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    match try_main_with(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{}", f.message);
            ExitCode::from(f.code)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn css_references_and_font_sizes_are_found_as_the_tokeniser_reads_them() {
        let css = r#"@import "a.css"; @import url(b.css);
            /* url(in-a-comment.png) is no reference */
            body { background: url("c.svg") , URL( d.png ); content: "url(e.png)" }
            @media print { p { background-image: url(f.png) } }
            text { font-size: 12px } .small { font-size:9 } .em { font-size: 2em }"#;
        assert_eq!(
            css_items(css),
            vec![
                Css::Ref("@import", "a.css".into()),
                Css::Ref("url()", "b.css".into()),
                Css::Ref("url()", "c.svg".into()),
                Css::Ref("url()", "d.png".into()),
                Css::Ref("url()", "f.png".into()),
                Css::FontSize(12.0),
                Css::FontSize(9.0),
            ]
        );
    }

    #[test]
    fn the_smallest_font_is_read_from_attributes_styles_and_style_sheets() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg"><style>.t { font-size: 11px }</style>
            <text font-size="14">a</text><text style="font-size: 13px">b</text></svg>"#;
        assert_eq!(smallest_font_px(svg), Some(11.0));
        let svg = r#"<svg><text font-size="8.5">a</text><text font-size="20">b</text></svg>"#;
        assert_eq!(smallest_font_px(svg), Some(8.5));
        assert_eq!(smallest_font_px("<svg><rect/></svg>"), None);
    }

    #[test]
    fn an_svg_link_in_the_xlink_namespace_is_an_href() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"><image xlink:href="https://example.com/x.png"/></svg>"#;
        let m = Markup::parse(svg);
        let hrefs: Vec<(String, String)> = m
            .elements()
            .flat_map(|e| {
                e.value()
                    .attrs()
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect::<Vec<_>>()
            })
            .filter(|(k, _)| k == "href")
            .collect();
        assert_eq!(
            hrefs,
            vec![("href".to_string(), "https://example.com/x.png".to_string())]
        );
    }
}
