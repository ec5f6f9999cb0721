//! The one page shell and stylesheet of every report page, through maud (markup checked when
//! the crate compiles, every interpolated value escaped unless marked otherwise).

use maud::{html, Markup, PreEscaped, DOCTYPE};

/// The stylesheet of every page: readable width, plain tables with right-aligned numbers,
/// figures that never overflow the page.
pub const STYLE: &str = "body{font-family:sans-serif;max-width:80em;margin:2em auto;padding:0 1em}\
table{border-collapse:collapse;margin:.5em 0}\
td,th{border:1px solid #bbb;padding:.2em .5em;text-align:right}\
th{background:#eee}\
td.l,th.l{text-align:left}\
img{max-width:100%;border:1px solid #ddd}\
figcaption{color:#333;margin:.3em 0 1.2em}\
pre{background:#f6f6f6;padding:.5em;overflow:auto}";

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
