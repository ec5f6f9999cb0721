//! `sphx check-pages`: every report page under a directory, checked statically and in a real
//! browser (headless Chromium).
//!
//! **Static checks** (here, in Rust) of every `*.html` under the root (recursively; the
//! `members/` and `vtk/` folders are skipped: they hold records and snapshots, not pages):
//! - every relative `href` / `src` (query and fragment stripped, percent-decoded) names a file
//!   or folder that exists inside the root; a fragment names an `id` (or an `<a name>`) of its
//!   page, this page for `#id`, the target page for `page.html#id`;
//! - the pages make no external request: no `http(s)://` or protocol-relative `//` URL in the
//!   `src` or `href` of any element other than `<a>` / `<area>`, in a CSS `url(...)` or an
//!   `@import` (in `<style>` or a `style` attribute), and no absolute path or other scheme
//!   (`file:`, `javascript:`) in any of them; `data:` URLs are allowed (they request nothing);
//! - external `<a href="https://...">` links are allowed: following one is the reader's
//!   navigation, not a request the page makes (a page may cite a paper by its DOI);
//! - every SVG shown with `<img>` has the same properties (its `href`s, `xlink:href`s and CSS);
//! - if the root has an `index.html`, every page is reachable from it by a chain of links (a
//!   page no reader can find is a result nobody sees).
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
//! (the text's `font-size` in the file times the width shown over the width drawn). A study
//! page's heat map must draw one cell per pair of values of its two axes (`study.json`).

use anyhow::{anyhow, Context};
use sph_core::ConfigError;
use std::collections::HashMap;
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Folders whose contents are not pages (member records, ParaView snapshots).
const SKIPPED_DIRS: [&str; 2] = ["members", "vtk"];
/// Browsers looked for on `PATH`, in order, after `SPHX_BROWSER`.
const BROWSERS: [&str; 3] = ["chromium", "chromium-browser", "google-chrome"];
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
    /// What failed, each naming the element (and its line) or the browser's finding.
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
/// chromium, chromium-browser, google-chrome on `PATH`.
pub fn find_browser() -> Option<PathBuf> {
    if let Some(b) = std::env::var_os("SPHX_BROWSER").filter(|b| !b.is_empty()) {
        return which(Path::new(&b));
    }
    BROWSERS.iter().find_map(|b| which(Path::new(b)))
}

/// A program given as a path (with a separator) if it is executable, else looked up on `PATH`.
fn which(program: &Path) -> Option<PathBuf> {
    if program.components().count() > 1 || program.is_absolute() {
        return is_executable(program).then(|| program.to_path_buf());
    }
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|dir| dir.join(program))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.metadata()
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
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
        let mut reached = std::collections::HashSet::from([index.clone()]);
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

/// One start tag: its name (lower case), attributes (names lower case, values decoded) and
/// byte offset.
struct Tag {
    name: String,
    attrs: Vec<(String, String)>,
    at: usize,
}

/// CSS text of a document: `<style>` contents and `style` attributes, with their offsets.
struct Markup {
    tags: Vec<Tag>,
    css: Vec<(usize, String)>,
}

/// A tolerant scan of HTML (or SVG) start tags: comments, declarations and end tags are skipped,
/// `<script>` and `<style>` contents are raw text (the latter kept as CSS).
fn scan(text: &str) -> Markup {
    let b = text.as_bytes();
    let lower = text.to_ascii_lowercase();
    let mut tags = Vec::new();
    let mut css = Vec::new();
    let mut i = 0;
    while let Some(rel) = text[i..].find('<') {
        let at = i + rel;
        let rest = &text[at..];
        if rest.starts_with("<!--") {
            i = rest.find("-->").map_or(b.len(), |e| at + e + 3);
            continue;
        }
        if rest.starts_with("<!") || rest.starts_with("<?") || rest.starts_with("</") {
            i = rest.find('>').map_or(b.len(), |e| at + e + 1);
            continue;
        }
        if !b.get(at + 1).is_some_and(u8::is_ascii_alphabetic) {
            i = at + 1;
            continue;
        }
        // The tag name.
        let mut j = at + 1;
        while j < b.len() && (b[j].is_ascii_alphanumeric() || b[j] == b':' || b[j] == b'-') {
            j += 1;
        }
        let name = lower[at + 1..j].to_string();
        // Attributes up to the closing '>'.
        let mut attrs = Vec::new();
        loop {
            while j < b.len() && (b[j].is_ascii_whitespace() || b[j] == b'/') {
                j += 1;
            }
            if j >= b.len() || b[j] == b'>' {
                j += 1;
                break;
            }
            let start = j;
            while j < b.len() && !b[j].is_ascii_whitespace() && !b"=>/".contains(&b[j]) {
                j += 1;
            }
            let key = lower[start..j].to_string();
            while j < b.len() && b[j].is_ascii_whitespace() {
                j += 1;
            }
            let mut value = String::new();
            if j < b.len() && b[j] == b'=' {
                j += 1;
                while j < b.len() && b[j].is_ascii_whitespace() {
                    j += 1;
                }
                if j < b.len() && (b[j] == b'"' || b[j] == b'\'') {
                    let q = b[j];
                    let end = text[j + 1..].find(q as char).map_or(b.len(), |e| j + 1 + e);
                    value = text[j + 1..end].to_string();
                    j = (end + 1).min(b.len());
                } else {
                    let start = j;
                    while j < b.len() && !b[j].is_ascii_whitespace() && b[j] != b'>' {
                        j += 1;
                    }
                    value = text[start..j].to_string();
                }
            }
            if key.is_empty() {
                // A stray character (e.g. '=' without a name): step over it.
                j += 1;
                continue;
            }
            let value = decode_entities(&value);
            if key == "style" {
                css.push((at, value.clone()));
            }
            attrs.push((key, value));
        }
        let end_of_tag = j.min(b.len());
        i = end_of_tag;
        if name == "script" || name == "style" {
            let close = format!("</{name}");
            let end = lower[end_of_tag..]
                .find(&close)
                .map_or(b.len(), |e| end_of_tag + e);
            if name == "style" {
                css.push((end_of_tag, text[end_of_tag..end].to_string()));
            }
            i = end;
        }
        tags.push(Tag { name, attrs, at });
    }
    Markup { tags, css }
}

/// `&amp;`, `&lt;`, `&gt;`, `&quot;`, `&apos;`, `&#N;` and `&#xH;` (enough for URLs).
fn decode_entities(s: &str) -> String {
    if !s.contains('&') {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(p) = rest.find('&') {
        out.push_str(&rest[..p]);
        rest = &rest[p..];
        let decoded = rest.find(';').filter(|&e| e <= 10).and_then(|e| {
            let ent = &rest[1..e];
            let c = match ent {
                "amp" => Some('&'),
                "lt" => Some('<'),
                "gt" => Some('>'),
                "quot" => Some('"'),
                "apos" => Some('\''),
                _ => ent
                    .strip_prefix("#x")
                    .or_else(|| ent.strip_prefix("#X"))
                    .map(|h| u32::from_str_radix(h, 16).ok())
                    .unwrap_or_else(|| ent.strip_prefix('#').and_then(|d| d.parse().ok()))
                    .and_then(char::from_u32),
            };
            c.map(|c| (c, e + 1))
        });
        match decoded {
            Some((c, len)) => {
                out.push(c);
                rest = &rest[len..];
            }
            None => {
                out.push('&');
                rest = &rest[1..];
            }
        }
    }
    out.push_str(rest);
    out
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

/// The `url(...)` and `@import "..."` references of CSS text, with their offsets in it.
fn css_refs(css: &str) -> Vec<(usize, &'static str, String)> {
    let lower = css.to_ascii_lowercase();
    let mut out = Vec::new();
    let unquote = |s: &str| {
        s.trim()
            .trim_matches(|c| c == '"' || c == '\'')
            .trim()
            .to_string()
    };
    let mut i = 0;
    while let Some(p) = lower[i..].find("url(") {
        let start = i + p + 4;
        let end = css[start..].find(')').map_or(css.len(), |e| start + e);
        out.push((i + p, "url()", unquote(&css[start..end])));
        i = end.max(start);
    }
    let mut i = 0;
    while let Some(p) = lower[i..].find("@import") {
        let start = i + p + 7;
        let rest = css[start..].trim_start();
        // `@import url(...)` is found above; here the string form.
        if let Some(q) = rest.chars().next().filter(|c| *c == '"' || *c == '\'') {
            let body = &rest[1..];
            let end = body.find(q).unwrap_or(body.len());
            out.push((i + p, "@import", body[..end].to_string()));
        }
        i = start;
    }
    out
}

/// Whether a reference is navigation (an `<a>` or `<area>` link) or a resource the page loads.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Use {
    Navigation,
    Resource,
}

/// Line numbers of byte offsets.
struct Lines(Vec<usize>);

impl Lines {
    fn new(text: &str) -> Lines {
        Lines(
            std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
        )
    }
    fn of(&self, at: usize) -> usize {
        self.0.partition_point(|&s| s <= at)
    }
}

/// A study page's heat map must draw one cell per pair of its two sides' entries: the cells
/// of `heatmap.svg` (its white cell outlines, on a grid) counted against the product of the
/// sides' values (for axes joined by '+', their combinations that some member has) in the
/// `study.json` beside the page. `None` where the page shows no heat map
/// of a study, or the counts agree.
fn heatmap_cells(dir: &Path, markup: &Markup) -> anyhow::Result<Option<String>> {
    let shown = markup.tags.iter().any(|t| {
        t.name == "img"
            && t.attrs
                .iter()
                .any(|(k, v)| k == "src" && v == "heatmap.svg")
    });
    let (svg, study) = (dir.join("heatmap.svg"), dir.join("study.json"));
    if !shown || !svg.is_file() || !crate::records::json_form(&study).is_file() {
        return Ok(None);
    }
    let header: crate::study::StudyHeader = crate::records::read_json(&study)?;
    let Some((xa, ya)) = &header.study.plots.heatmap else {
        return Ok(None);
    };
    let values = |a: &str| crate::analysis::summary::heat_side(&header.study, a).len();
    let (nx, ny) = (values(xa), values(ya));
    let text = std::fs::read_to_string(&svg).with_context(|| format!("{}", svg.display()))?;
    let attr = |t: &Tag, k: &str| {
        t.attrs
            .iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
    };
    let cells: Vec<(String, String)> = scan(&text)
        .tags
        .iter()
        .filter(|t| {
            t.name == "rect"
                && attr(t, "fill").as_deref() == Some("none")
                && attr(t, "stroke").is_some_and(|s| s.eq_ignore_ascii_case("#ffffff"))
        })
        .map(|t| {
            (
                attr(t, "x").unwrap_or_default(),
                attr(t, "y").unwrap_or_default(),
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
        let markup = scan(&text);
        let lines = Lines::new(&text);
        let own_ids = ids_of(&markup);
        let dir = file.parent().unwrap_or(&self.root).to_path_buf();
        let mut page = PageResult {
            path: file.to_path_buf(),
            images: 0,
            links: 0,
            failures: Vec::new(),
        };
        for tag in &markup.tags {
            for (key, value) in &tag.attrs {
                if key != "href" && key != "src" {
                    continue;
                }
                let image = tag.name == "img" && key == "src";
                if image {
                    page.images += 1;
                } else {
                    page.links += 1;
                }
                let how = if matches!(tag.name.as_str(), "a" | "area") && key == "href" {
                    Use::Navigation
                } else {
                    Use::Resource
                };
                let element = format!(
                    "<{} {key}=\"{value}\"> (line {})",
                    tag.name,
                    lines.of(tag.at)
                );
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
        for (at, css) in &markup.css {
            for (off, what, url) in css_refs(css) {
                page.links += 1;
                if let Err(why) = self.reference(&url, Use::Resource, &dir, &own_ids) {
                    // A `style` attribute's offset is its tag's; a `<style>` block's, its text's.
                    let line = lines.of(at + off.min(css.len()));
                    page.failures
                        .push(format!("CSS {what} \"{url}\" (line {line}): {why}"));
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
        let markup = scan(&text);
        let lines = Lines::new(&text);
        let own_ids = ids_of(&markup);
        let dir = file.parent().unwrap_or(&self.root).to_path_buf();
        let name = file.strip_prefix(&self.root).unwrap_or(file).display();
        let mut found = Vec::new();
        for tag in &markup.tags {
            for (key, value) in &tag.attrs {
                if key != "href" && key != "src" && !key.ends_with(":href") {
                    continue;
                }
                let how = if tag.name == "a" {
                    Use::Navigation
                } else {
                    Use::Resource
                };
                if let Err(why) = self.reference(value, how, &dir, &own_ids) {
                    found.push(format!(
                        "in {name}, <{} {key}=\"{value}\"> (line {}): {why}",
                        tag.name,
                        lines.of(tag.at)
                    ));
                }
            }
        }
        for (at, css) in &markup.css {
            for (_, what, url) in css_refs(css) {
                if let Err(why) = self.reference(&url, Use::Resource, &dir, &own_ids) {
                    found.push(format!(
                        "in {name}, CSS {what} \"{url}\" (line {}): {why}",
                        lines.of(*at)
                    ));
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
            std::fs::read_to_string(file).map_or(Vec::new(), |t| ids_of(&scan(&t)))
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

/// The targets of `#fragment` links: every `id`, and the `name` of `<a>` elements.
fn ids_of(m: &Markup) -> Vec<String> {
    m.tags
        .iter()
        .flat_map(|t| {
            t.attrs
                .iter()
                .filter(|(k, _)| k == "id" || (k == "name" && t.name == "a"))
                .map(|(_, v)| v.clone())
        })
        .collect()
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

/// The page with the probe right after `<head ...>`, else after `<!DOCTYPE ...>` (to keep the
/// page in standards mode), else at the very top.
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

/// The smallest `font-size` (px) in an SVG's text, as an attribute or in a style.
pub fn smallest_font_px(svg: &str) -> Option<f64> {
    let mut smallest: Option<f64> = None;
    for pat in ["font-size=\"", "font-size:"] {
        for (i, _) in svg.match_indices(pat) {
            let rest = svg[i + pat.len()..].trim_start();
            let end = rest
                .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                .unwrap_or(rest.len());
            if let Ok(v) = rest[..end].parse::<f64>() {
                smallest = Some(smallest.map_or(v, |m: f64| m.min(v)));
            }
        }
    }
    smallest
}

#[derive(serde::Deserialize)]
struct ProbeError {
    kind: String,
    message: String,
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
    let marker = format!("<pre id=\"{RESULT_ID}\">");
    let Some(json) = dom
        .find(&marker)
        .map(|i| &dom[i + marker.len()..])
        .and_then(|rest| rest.find("</pre>").map(|e| &rest[..e]))
    else {
        // The browser's last words (its stderr is mostly noise about D-Bus and the GPU).
        let tail: Vec<&str> = stderr.lines().rev().take(3).collect();
        return Ok(vec![format!(
            "browser: no check result in the page's DOM (the page did not finish loading within the 5 s budget, or the browser failed: {status}; {})",
            tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
        )]);
    };
    let probe: Probe = serde_json::from_str(json)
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

/// Exit codes of `sphx check-pages` other than 0 and 2: 1 a page failed, 3 no browser (and no
/// `--allow-no-browser`). `main_with` prints the message and exits with the code.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct CheckFailed {
    pub code: u8,
    pub message: String,
}

/// `sphx check-pages [DIR] [--allow-no-browser]`.
#[derive(clap::Args, Debug, Clone)]
pub struct CheckPagesArgs {
    /// The directory whose pages (`*.html`, recursively, outside members/ and vtk/) to check.
    #[arg(default_value = "reports")]
    pub dir: PathBuf,
    /// Without a headless Chromium, run the static checks alone and exit 0 if they pass
    /// (otherwise exit 3).
    #[arg(long)]
    pub allow_no_browser: bool,
}

/// Run `sphx check-pages`: print the report; exit 1 if a page failed, 2 if DIR is not a
/// directory of pages, 3 if no browser was found (unless allowed).
pub fn command(args: &CheckPagesArgs) -> anyhow::Result<()> {
    let dir = &args.dir;
    if !dir.is_dir() {
        return Err(ConfigError {
            field: "dir",
            value: dir.display().to_string(),
            allowed: "an existing directory of report pages",
        }
        .into());
    }
    let browser = find_browser();
    let report = match &browser {
        Some(b) => check_pages(dir, b)?,
        None => check_pages_static(dir)?,
    };
    if report.pages.is_empty() {
        return Err(ConfigError {
            field: "dir",
            value: dir.display().to_string(),
            allowed: "a directory with *.html pages (outside members/ and vtk/)",
        }
        .into());
    }
    println!("{report}");
    let failed = report.failed().count();
    if failed > 0 {
        return Err(CheckFailed {
            code: 1,
            message: format!("{failed} of {} pages failed", report.pages.len()),
        }
        .into());
    }
    if browser.is_none() {
        let asked = std::env::var_os("SPHX_BROWSER")
            .filter(|b| !b.is_empty())
            .map_or(String::new(), |b| {
                format!(" (SPHX_BROWSER={} is not executable)", b.to_string_lossy())
            });
        let message = format!(
            "no headless Chromium found{asked}: the static checks passed, the browser checks were skipped; install the Debian package chromium, or set SPHX_BROWSER to a Chromium or Chrome binary"
        );
        if args.allow_no_browser {
            println!("{message}");
        } else {
            return Err(CheckFailed {
                code: 3,
                message: format!("{message}, or pass --allow-no-browser"),
            }
            .into());
        }
    }
    Ok(())
}
