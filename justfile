# Recipes mirror the README's quick start; `just` alone lists them.

default:
    @just --list

# Reproduce the paper's Fig. 3 (conventional SPH, regular lattice) into reports/fig3/
reproduce-fig3 *ARGS:
    cargo run --release -p sph-experiments -- reproduce fig3 {{ARGS}}

# Reproduce Fig. 6 (FPM, regular lattice) into reports/fig6/
reproduce-fig6 *ARGS:
    cargo run --release -p sph-experiments -- reproduce fig6 {{ARGS}}

# Reproduce the regular rows of Table 1 (FPM maximum velocity at 10, 20, 30 s)
reproduce-table1 *ARGS:
    cargo run --release -p sph-experiments -- reproduce table1 {{ARGS}}

# Fig. 3 with both wall treatments and both equations of state: the default (repulsive, linear)
# into reports/fig3/, the other three into reports/fig3-<wall>-<eos>/
fig3-matrix: reproduce-fig3
    cargo run --release -p sph-experiments -- reproduce fig3 --wall repulsive --eos offset --out reports/fig3-repulsive-offset
    cargo run --release -p sph-experiments -- reproduce fig3 --wall morris --eos linear --out reports/fig3-morris-linear
    cargo run --release -p sph-experiments -- reproduce fig3 --wall morris --eos offset --out reports/fig3-morris-offset

# Run the test suite (release mode: the numerics need it)
test:
    cargo test --release --workspace

# Solver speed on the fig3 case, one thread, SPH and FPM
bench:
    cargo run --release -p sph-experiments -- bench --json reports/bench.json

# Formatting, lints and tests, as CI runs them
check:
    cargo fmt --all -- --check
    cargo clippy --release --workspace --all-targets -- -D warnings
    cargo test --release --workspace
