//! The one page shell and stylesheet of every report page, through maud (markup checked when
//! the crate compiles, every interpolated value escaped unless marked otherwise).

use crate::records::report::Provenance;
use maud::{html, Markup, PreEscaped, DOCTYPE};

/// The stylesheet of every page: readable width, plain tables with right-aligned numbers
/// (a table wider than the page scrolls within itself), figures that never overflow the page.
pub const STYLE: &str = "body{font-family:sans-serif;max-width:80em;margin:2em auto;padding:0 1em}\
table{border-collapse:collapse;margin:.5em 0;display:block;overflow-x:auto;max-width:100%}\
td,th{border:1px solid #bbb;padding:.2em .5em;text-align:right}\
th{background:#eee}\
td.l,th.l{text-align:left}\
img{max-width:100%;border:1px solid #ddd}\
div.atlas{display:flex;gap:1em}div.atlas a{flex:1 1 0;min-width:0}div.atlas img{width:100%}\
figcaption{color:#333;margin:.3em 0 1.2em}\
pre{background:#f6f6f6;padding:.5em;overflow:auto}\
section.finding{border-left:4px solid #2b6cb0;background:#f2f6fb;padding:.1em 1em;margin:1em 0;font-size:1.05em}\
section.finding p,section.finding div.found{margin:.5em 0}\
section.finding ul{margin:.3em 0;padding-left:1.5em}";

/// The page's finding, first on every page (`<section class="finding">`, which the page checker,
/// `tools/check-pages`, looks for on the first screen): what was asked, and the answer with its
/// numbers.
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

/// Sorting for `table.sortable`: a click on a column's header orders the rows by it (numbers
/// by value, leading "> " or "~ " ignored; text alphabetically), a second click reverses.
pub const SORT_SCRIPT: &str = "document.querySelectorAll('table.sortable').forEach(function(t){\
var head=t.querySelector('tr');if(!head)return;\
head.querySelectorAll('th').forEach(function(th,i){\
th.style.cursor='pointer';th.title='Sort by this column';\
th.addEventListener('click',function(){\
var asc=th.getAttribute('data-asc')!=='1';th.setAttribute('data-asc',asc?'1':'0');\
var key=function(r){var c=r.children[i];var s=c?c.textContent.trim():'';\
var n=parseFloat(s.replace(/^[>~ ]+/,''));return isNaN(n)?s.toLowerCase():n;};\
var rows=Array.prototype.slice.call(t.querySelectorAll('tr')).filter(function(r){return r!==head;});\
rows.sort(function(a,b){var x=key(a),y=key(b);\
if(typeof x!==typeof y)return typeof x==='number'?-1:1;\
return (x<y?-1:x>y?1:0)*(asc?1:-1);});\
rows.forEach(function(r){r.parentNode.appendChild(r);});});});});";

/// A whole page: the shell (doctype, language, charset, title, the stylesheet) around `body`,
/// with [`SORT_SCRIPT`] where the page has a sortable table.
pub fn shell(title: &str, body: Markup) -> String {
    let sortable = body.0.contains("<table class=\"sortable\"");
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                title { (title) }
                style { (PreEscaped(STYLE)) }
            }
            body {
                (body)
                @if sortable { script { (PreEscaped(SORT_SCRIPT)) } }
            }
        }
    }
    .into_string()
}

/// "This page was drawn by commit X. ", when the build drawing a page is not the one that
/// wrote the record it shows (`sphx render`); nothing otherwise.
pub fn drawn_by(record: &Provenance, from: &str) -> Markup {
    let now = Provenance::current();
    html! {
        @if now.git_commit != record.git_commit {
            "This page was drawn from " (from) " by sphx " (now.crate_version) " at commit "
            code { (now.git_commit) } ". "
        }
    }
}
