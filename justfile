# Recipes mirror the README's quick start; `just` alone lists them.

default:
    @just --list

# Reproduce the paper's Fig. 3 (conventional SPH, regular lattice) into reports/fig3/
reproduce-fig3 *ARGS:
    cargo run --release -p sph-experiments -- reproduce fig3 {{ARGS}}

# Reproduce Fig. 6 (FPM, regular lattice) into reports/fig6/
reproduce-fig6 *ARGS:
    cargo run --release -p sph-experiments -- reproduce fig6 {{ARGS}}

# Reproduce Table 1 (FPM maximum velocity at 10, 20, 30 s, lattice and mesh)
reproduce-table1 *ARGS:
    cargo run --release -p sph-experiments -- reproduce table1 {{ARGS}}

# Every figure (2-8) and Table 1 into reports/<name>/, and reports/index.html
reproduce-all *ARGS:
    cargo run --release -p sph-experiments -- reproduce all {{ARGS}}

# The paper's Fig. 3 in the search's closest setup (Morris walls, offset EOS, density summation)
reproduce-fig3-variant:
    cargo run --release -p sph-experiments -- reproduce fig3 --variant morris-offset-summation

# The search over the paper's open choices (36 runs of 30 s, about 10 minutes on 2 cores)
search *ARGS:
    cargo run --release -p sph-experiments -- search {{ARGS}}

# Linear stability of FPM from the mesh along its run
spectrum *ARGS:
    cargo run --release -p sph-experiments -- spectrum --times 0,5,10,15,16.5,17,17.2,17.4 {{ARGS}}

# Fig. 3 with both wall treatments and both equations of state: the default (repulsive, linear)
# into reports/fig3/, the other three into reports/fig3-<wall>-<eos>/
fig3-matrix: reproduce-fig3
    cargo run --release -p sph-experiments -- reproduce fig3 --wall repulsive --eos offset --out reports/fig3-repulsive-offset --slim
    cargo run --release -p sph-experiments -- reproduce fig3 --wall morris --eos linear --out reports/fig3-morris-linear --slim
    cargo run --release -p sph-experiments -- reproduce fig3 --wall morris --eos offset --out reports/fig3-morris-offset --slim
    cargo run --release -p sph-experiments -- reproduce fig3 --wall morris --eos offset --viscosity morris --out reports/fig3-morris-offset-morrisvisc --slim

# Run the test suite (release mode: the numerics need it)
test:
    cargo test --release --workspace

# Solver speed on the fig3 case, one thread, every scheme; then the refined scenes to 819 200
# particles on one thread and on all (a few minutes)
bench:
    cargo run --release -p sph-experiments -- bench --scale --json reports/bench.json

# Fig. 6 (FPM, lattice) with every other scheme, kernel and wall treatment (Morris, Adami; Adami
# with Morris's Laplacian viscosity),
# into reports/fig6-<option>-<value>/
fig6-choices:
    cargo run --release -p sph-experiments -- reproduce fig6 --scheme sph --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --scheme cspm --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --scheme kgc --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --kernel quintic-spline --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --kernel wendland-c2 --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --kernel wendland-c4 --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --kernel gaussian --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --wall adami --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --wall morris --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig6 --wall adami --viscosity morris --slim --quiet

# Formatting, lints and tests, as CI runs them
check:
    cargo fmt --all -- --check
    cargo clippy --release --workspace --all-targets -- -D warnings
    cargo test --release --workspace

# Every committed reference result in reports/, from one build (about 2 hours on 2 cores):
# the study files, the choices, the search, the variants and the Pareto study first, so that
# reproduce all's index links them; one shard of 120 of the overnight study measures its
# throughput (not kept); then every page is loaded in headless Chromium
regenerate:
    cargo build --release -p sph-experiments
    rm -rf reports/studies
    cargo run --release -p sph-experiments -- study experiments/paper-claims.toml --quiet
    cargo run --release -p sph-experiments -- study experiments/fig3-calibration.toml --quiet
    cargo run --release -p sph-experiments -- study experiments/fig3-calibration-ensemble.toml --quiet
    cargo run --release -p sph-experiments -- study experiments/fpm-mesh-survival.toml --quiet
    cargo run --release -p sph-experiments -- study experiments/overnight.toml --shard 1/120 --out reports/scratch/overnight-shard-1-of-120 --quiet
    just fig6-choices
    cargo run --release -p sph-experiments -- search --quiet
    cargo run --release -p sph-experiments -- spectrum --times 0,5,10,15,16.5,17,17.2,17.4 --quiet
    cargo run --release -p sph-experiments -- spectrum --scheme kgc --layout lattice --times 0,2,4,5,5.5,5.9 --quiet
    just fig3-matrix
    cargo run --release -p sph-experiments -- reproduce fig3 --variant morris-offset-summation --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig5 --variant morris-offset-summation --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig7 --density-diffusion 0.1 --out reports/fig7-density-diffusion --slim --quiet
    cargo run --release -p sph-experiments -- reproduce fig7 --shifting 0.1 --out reports/fig7-shifting --slim --quiet
    cargo run --release -p sph-experiments -- pareto --t-end 30 --quiet
    cargo run --release -p sph-experiments -- reproduce all --quiet
    just check-pages
    just bench

# Speed against error: every scheme at three resolutions from three layouts to 1 s, the
# convergence with dx (short runs, with 80 x 160) and FPM's error budget, into reports/pareto/
# (about 15 minutes on 2 cores; `--t-end 30`, the long version committed in reports/pareto/,
# about an hour)
pareto *ARGS:
    cargo run --release -p sph-experiments -- pareto {{ARGS}}

# Load every report page under DIR in headless Chromium (Debian package `chromium`, or
# SPHX_BROWSER): relative links and images resolve, no external request, images render, no
# script errors
check-pages DIR="reports":
    cargo build --release -p sph-experiments
    target/release/sphx check-pages {{DIR}}

# A study file from experiments/ (e.g. `just study quick`) into reports/studies/<name>/
study NAME *ARGS:
    cargo run --release -p sph-experiments -- study experiments/{{NAME}}.toml {{ARGS}}

# The smoke study the tests use (8 members, a few seconds)
study-quick:
    cargo run --release -p sph-experiments -- study experiments/quick.toml

# A study's N shards side by side on this machine with GNU parallel (`apt install parallel`),
# one thread each, then merged into reports/studies/<name>/
study-shards NAME N:
    cargo build --release -p sph-experiments
    seq 1 {{N}} | parallel -j {{N}} --line-buffer target/release/sphx study experiments/{{NAME}}.toml --shard {}/{{N}} --jobs 1 --quiet --out reports/studies/{{NAME}}-shard-{}-of-{{N}}
    target/release/sphx merge reports/studies/{{NAME}}-shard-*-of-{{N}} --out reports/studies/{{NAME}}

# FPM on the lattice to t = 300 s (3 million steps): stable, and memory that does not grow per
# step (an ignored test; 5-8 minutes)
long-horizon:
    cargo test --release -p sph-tests --test integration long::fpm_runs_300_s -- --ignored --nocapture

# One run of 10^6 fluid particles takes three steps and reports its memory per particle (an
# ignored test; seconds, and about 1 GB)
million:
    cargo test --release -p sph-tests --test integration long::a_million -- --ignored --nocapture

# Write the state hashes of this build into tests/golden/ (after a change that is meant to
# change the trajectories; the determinism test compares every later build with them)
golden:
    cargo test --release -p sph-tests --test integration determinism::print_state_hashes -- --ignored --nocapture --test-threads=1 | sed -n 's/.*\(state .*\)/\1/p' > tests/golden/state-hashes.txt
