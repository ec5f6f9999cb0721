//! Table 1: FPM's maximum velocity at 10, 20 and 30 s on both distributions against the
//! paper's (Liu & Chang 2010, Sec. 4.2): `table1.md`, the table and the page.

use super::{basic_page, Reproduction};
use crate::records::{write_atomic, write_json, Table1};
use maud::{html, Markup};
use std::path::Path;

/// Table 1's files in `d`: `table1.json`, `table1.md` and its page.
pub fn write(e: &Reproduction, t: &Table1, d: &Path) -> anyhow::Result<()> {
    write_json(&d.join(e.record), t)?;
    draw(e, t, d)
}

/// Table 1's `table1.md` and page (not its JSON).
pub fn draw(e: &Reproduction, t: &Table1, d: &Path) -> anyhow::Result<()> {
    write_atomic(&d.join("table1.md"), markdown(t).as_bytes())?;
    write_atomic(
        &d.join("index.html"),
        basic_page(e, html! { (answer(t)) }, html_table(t), &[]).as_bytes(),
    )?;
    Ok(())
}

/// Table 1's answer in words: each layout's errors at 10, 20 and 30 s against the paper's
/// bound, or how its run was lost.
pub fn answer(t: &Table1) -> String {
    use crate::records::Distribution;
    let mut parts = Vec::new();
    for (layout, bound) in [
        (Distribution::Regular, 0.06),
        (Distribution::Irregular, 1.0),
    ] {
        let rows: Vec<_> = t.rows.iter().filter(|r| r.layout == layout).collect();
        if rows.is_empty() {
            continue;
        }
        let at: Vec<String> = rows
            .iter()
            .filter_map(|r| r.error_pct.map(|e| format!("{e:+.3} % at {} s", r.t)))
            .collect();
        let within = rows
            .iter()
            .all(|r| r.error_pct.is_some_and(|e| e.abs() <= bound));
        let lost = rows.iter().find_map(|r| r.missing.clone());
        let verdict = match (within, &lost) {
            (true, _) => format!("within the paper's {bound} %"),
            (false, Some(l)) => format!("{l}, so not within the paper's {bound} % to 30 s"),
            (false, None) => format!("outside the paper's {bound} %"),
        };
        parts.push(format!(
            "{layout}: v_max error {}; {verdict}",
            if at.is_empty() {
                "none".to_string()
            } else {
                at.join(", ")
            }
        ));
    }
    format!("{}.", parts.join(". "))
}

/// Table 1, the paper's values beside this reproduction's.
pub fn html_table(t: &Table1) -> Markup {
    html! {
        table {
            tr {
                th { "t (s)" } th { "layout" } th { "v" sub { "max" } " (1e-5 m/s)" }
                th { "error (%)" } th { "paper v" sub { "max" } " (1e-5 m/s)" }
                th { "paper error (%)" }
            }
            @for r in &t.rows {
                tr {
                    td { (r.t) }
                    td { (r.layout) }
                    td {
                        @match (r.vmax, &r.missing) {
                            (Some(v), _) => (format!("{:.6}", v * 1e5)),
                            (None, Some(why)) => (format!("n/a: {why}")),
                            (None, None) => "n/a",
                        }
                    }
                    td { (r.error_pct.map_or("n/a".into(), |v| format!("{v:.4}"))) }
                    td { (format!("{:.6}", r.paper_vmax * 1e5)) }
                    td { (format!("{:.4}", r.paper_error_pct)) }
                }
            }
        }
        p {
            "v0 = " (format!("{:.6e}", t.v0)) " m/s; error = (v" sub { "max" } " - v0) / v0."
        }
    }
}

fn markdown(t: &Table1) -> String {
    let mut s = String::from("| t (s) | layout | vmax (1e-5 m/s) | error (%) | paper vmax (1e-5 m/s) | paper error (%) |\n|---|---|---|---|---|---|\n");
    for r in &t.rows {
        let f = |v: Option<f64>, scale: f64, d: usize| {
            v.map_or("n/a".to_string(), |v| format!("{:.*}", d, v * scale))
        };
        s += &format!(
            "| {} | {} | {} | {} | {:.6} | {:.4} |\n",
            r.t,
            r.layout,
            match (&r.missing, r.vmax) {
                (Some(why), None) => format!("n/a: {why}"),
                _ => f(r.vmax, 1e5, 6),
            },
            f(r.error_pct, 1.0, 4),
            r.paper_vmax * 1e5,
            r.paper_error_pct
        );
    }
    s
}
