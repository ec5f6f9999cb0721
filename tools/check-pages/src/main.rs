//! `check-pages [DIR] [--allow-no-browser]`: the report pages under DIR checked statically and
//! in headless Chromium (the crate's documentation says what); exit 0 if every page passed, 1 if
//! one failed, 2 for invalid input, 3 if no browser was found.

fn main() -> std::process::ExitCode {
    check_pages::main_with(std::env::args_os())
}
