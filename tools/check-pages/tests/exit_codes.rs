//! The `check-pages` binary's exit codes, run as a process: 3 when no browser is found (here
//! `SPHX_BROWSER` names none), 0 with `--allow-no-browser` when the static checks pass, 1 when a
//! page fails, 2 for a directory without pages. The page checks themselves are tested in the
//! workspace's integration tests (`tests/tests/integration/pages.rs`).

use std::path::Path;
use std::process::Command;

/// The binary run on `dir` with `SPHX_BROWSER` naming no program: its exit code and output.
fn run_without_browser(dir: &Path, extra: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_check-pages"))
        .arg(dir)
        .args(extra)
        .env("SPHX_BROWSER", dir.join("no-such-browser"))
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code().unwrap(), text)
}

const PAGE: &str = "<!DOCTYPE html>\n<html><head><title>t</title></head><body><section class=\"finding\"><p>x</p></section>BODY</body></html>\n";

#[test]
fn exit_codes_without_a_browser() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("good");
    std::fs::create_dir_all(&good).unwrap();
    std::fs::write(good.join("index.html"), PAGE.replace("BODY", "<p>ok</p>")).unwrap();
    let (code, text) = run_without_browser(&good, &[]);
    assert_eq!(code, 3, "{text}");
    assert!(
        text.contains("no headless Chromium found") && text.contains("is not executable"),
        "{text}"
    );
    let (code, text) = run_without_browser(&good, &["--allow-no-browser"]);
    assert_eq!(code, 0, "{text}");
    assert!(
        text.contains("1 pages under") && text.contains("1 passed, 0 failed"),
        "{text}"
    );

    let bad = tmp.path().join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(
        bad.join("index.html"),
        PAGE.replace("BODY", r#"<img src="missing.svg">"#),
    )
    .unwrap();
    let (code, text) = run_without_browser(&bad, &["--allow-no-browser"]);
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains(r#"<img src="missing.svg">: no such file"#),
        "{text}"
    );

    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (code, text) = run_without_browser(&empty, &["--allow-no-browser"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("invalid dir"), "{text}");
}
