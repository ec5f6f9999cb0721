//! `sphx`: the experiments binary. All logic lives in the library's `cli` module.
fn main() -> std::process::ExitCode {
    sph_experiments::cli::main_with(std::env::args_os())
}
