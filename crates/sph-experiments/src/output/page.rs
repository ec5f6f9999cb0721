//! The one page shell and stylesheet of every report page, through maud (markup checked when
//! the crate compiles, every interpolated value escaped unless marked otherwise).

use maud::{html, Markup, PreEscaped, DOCTYPE};

/// The stylesheet of every page: readable width, plain tables with right-aligned numbers
/// (a table wider than the page scrolls within itself), figures that never overflow the page.
pub const STYLE: &str = "body{font-family:sans-serif;max-width:80em;margin:2em auto;padding:0 1em}\
table{border-collapse:collapse;margin:.5em 0;display:block;overflow-x:auto;max-width:100%}\
td,th{border:1px solid #bbb;padding:.2em .5em;text-align:right}\
th{background:#eee}\
td.l,th.l{text-align:left}\
img{max-width:100%;border:1px solid #ddd}\
figcaption{color:#333;margin:.3em 0 1.2em}\
pre{background:#f6f6f6;padding:.5em;overflow:auto}\
section.finding{border-left:4px solid #2b6cb0;background:#f2f6fb;padding:.1em 1em;margin:1em 0;font-size:1.05em}\
section.finding p,section.finding div.found{margin:.5em 0}\
section.finding ul{margin:.3em 0;padding-left:1.5em}";

/// The page's finding, first on every page (`<section class="finding">`, which `sphx
/// check-pages` looks for on the first screen): what was asked, and the answer with its numbers.
pub fn finding(asked: &str, found: Markup) -> Markup {
    finding_as("Asked", asked, found)
}

/// [`finding`] with another word for the question ("Studied" where the page states what was
/// run rather than a question).
pub fn finding_as(label: &str, asked: &str, found: Markup) -> Markup {
    html! {
        section.finding {
            p { strong { (label) ": " } (asked) }
            div.found { strong { "Found: " } (found) }
        }
    }
}

/// A whole page: the shell (doctype, language, charset, title, the stylesheet) around `body`.
pub fn shell(title: &str, body: Markup) -> String {
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                title { (title) }
                style { (PreEscaped(STYLE)) }
            }
            body { (body) }
        }
    }
    .into_string()
}
