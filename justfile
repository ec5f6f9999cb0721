# Recipes mirror the README's quick start; `just` alone lists them. Runs go to out/ (ignored);
# only `regenerate` writes the committed reference results in reports/ (SPHX_OUT=reports).

# The binary a recipe runs: built on demand by cargo, or the one named by $SPHX (`regenerate`
# runs every step with the one binary it built, so every record comes from one clean build).
sphx := env_var_or_default("SPHX", "cargo run --release -p sph-experiments --")

# List the recipes with what each does
default:
    @just --list

# Reproduce the paper's Fig. 3 (conventional SPH, lattice, 30 s) into out/fig3/
reproduce-fig3 *ARGS:
    {{sphx}} reproduce fig3 {{ARGS}}

# Run the test suite in release mode, as CI does
test:
    cargo test --release --workspace

# Reproduce Fig. 6 (FPM, lattice) into out/fig6/
reproduce-fig6 *ARGS:
    {{sphx}} reproduce fig6 {{ARGS}}

# Reproduce Table 1 (FPM's maximum velocity at 10, 20, 30 s) into out/table1/
reproduce-table1 *ARGS:
    {{sphx}} reproduce table1 {{ARGS}}

# Reproduce every figure (2-8) and Table 1 with an index page into out/
reproduce-all *ARGS:
    {{sphx}} reproduce all {{ARGS}}

# Fig. 3 in the search's closest setup (Morris walls, offset EOS, density summation)
reproduce-fig3-variant:
    {{sphx}} reproduce fig3 --variant morris-offset-summation

# Search the paper's open choices: 36 runs of 30 s (about 10 minutes on 2 cores)
search *ARGS:
    {{sphx}} search {{ARGS}}

# Linear stability of FPM from the mesh along its run (eigenvalues of the rates' Jacobian)
spectrum *ARGS:
    {{sphx}} spectrum --times 0,5,10,15,16.5,17,17.2,17.4 {{ARGS}}

# Fig. 3 with both wall treatments and both equations of state (4 runs beside fig3/)
fig3-matrix: reproduce-fig3
    {{sphx}} reproduce fig3 --wall repulsive --eos offset --out ${SPHX_OUT:-out}/fig3-repulsive-offset --slim
    {{sphx}} reproduce fig3 --wall morris --eos linear --out ${SPHX_OUT:-out}/fig3-morris-linear --slim
    {{sphx}} reproduce fig3 --wall morris --eos offset --out ${SPHX_OUT:-out}/fig3-morris-offset --slim
    {{sphx}} reproduce fig3 --wall morris --eos offset --viscosity morris --out ${SPHX_OUT:-out}/fig3-morris-offset-morrisvisc --slim

# Fig. 6 (FPM, lattice) with every other scheme, kernel and wall treatment (10 runs)
fig6-choices:
    {{sphx}} reproduce fig6 --scheme sph --slim --quiet
    {{sphx}} reproduce fig6 --scheme cspm --slim --quiet
    {{sphx}} reproduce fig6 --scheme kgc --slim --quiet
    {{sphx}} reproduce fig6 --kernel quintic-spline --slim --quiet
    {{sphx}} reproduce fig6 --kernel wendland-c2 --slim --quiet
    {{sphx}} reproduce fig6 --kernel wendland-c4 --slim --quiet
    {{sphx}} reproduce fig6 --kernel gaussian --slim --quiet
    {{sphx}} reproduce fig6 --wall adami --slim --quiet
    {{sphx}} reproduce fig6 --wall morris --slim --quiet
    {{sphx}} reproduce fig6 --wall adami --viscosity morris --slim --quiet

# Solver speed: every scheme on one thread, then refined scenes on one and all (minutes)
bench:
    {{sphx}} bench --scale --json ${SPHX_OUT:-out}/bench.json

# Speed against error for every scheme, resolution and layout (about 15 minutes to 1 s)
pareto *ARGS:
    {{sphx}} pareto {{ARGS}}

# Draw every page and figure of a results folder again from its records, running nothing
render DIR="reports":
    {{sphx}} render {{DIR}}

# Run a study file from experiments/ (e.g. `just study quick`) into out/studies/<name>/
study NAME *ARGS:
    {{sphx}} study experiments/{{NAME}}.toml {{ARGS}}

# Run the 8-member smoke study the tests use (a few seconds)
study-quick:
    {{sphx}} study experiments/quick.toml

# Run a study's N shards side by side with GNU parallel, then merge them
study-shards NAME N:
    cargo build --release -p sph-experiments
    seq 1 {{N}} | parallel -j {{N}} --line-buffer target/release/sphx study experiments/{{NAME}}.toml --shard {}/{{N}} --jobs 1 --quiet --out ${SPHX_OUT:-out}/studies/{{NAME}}-shard-{}-of-{{N}}
    target/release/sphx merge ${SPHX_OUT:-out}/studies/{{NAME}}-shard-*-of-{{N}} --out ${SPHX_OUT:-out}/studies/{{NAME}}

# Check every page under DIR, statically and in headless Chromium (links, images, the finding on the first screen, no overflow, figure text at least 10 px): the developer tool tools/check-pages
check-pages DIR="reports" *ARGS:
    cargo run --release -p check-pages -- {{DIR}} {{ARGS}}

# Formatting, lints and tests, as CI runs them
check:
    cargo fmt --all -- --check
    cargo clippy --release --workspace --all-targets -- -D warnings
    cargo test --release --workspace

# Rewrite every committed reference result in reports/ from one build (about 4 h on 2 cores, the overnight atlas 70 min of it: longer than a session, so run its lines as steps over sessions)
regenerate:
    cargo build --release -p sph-experiments
    rm -rf reports/studies
    SPHX=target/release/sphx SPHX_OUT=reports just fig6-choices fig3-matrix
    target/release/sphx reproduce fig6 --variant wendland-c4-h1 --out reports/fig6-wendland-c4-h1 --slim --quiet
    target/release/sphx reproduce fig3 --variant morris-offset-summation --out reports/fig3-morris-offset-summation --slim --quiet
    target/release/sphx reproduce fig5 --variant morris-offset-summation --out reports/fig5-morris-offset-summation --slim --quiet
    target/release/sphx reproduce fig7 --density-diffusion 0.1 --out reports/fig7-density-diffusion --slim --quiet
    target/release/sphx reproduce fig7 --shifting 0.1 --out reports/fig7-shifting --slim --quiet
    SPHX_OUT=reports target/release/sphx search --quiet
    SPHX_OUT=reports target/release/sphx spectrum --times 0,5,10,15,16.5,17,17.2,17.4 --quiet
    SPHX_OUT=reports target/release/sphx spectrum --scheme kgc --layout lattice --times 0,2,4,5,5.5,5.9 --quiet
    SPHX_OUT=reports target/release/sphx study experiments/fig3-calibration.toml --quiet
    target/release/sphx pack reports/studies/fig3-calibration --gzip && rm -r reports/studies/fig3-calibration/members
    SPHX_OUT=reports target/release/sphx study experiments/fig3-calibration-ensemble.toml --quiet
    SPHX_OUT=reports target/release/sphx study experiments/paper-claims.toml --quiet
    SPHX_OUT=reports target/release/sphx study experiments/fpm-mesh-survival.toml --quiet
    SPHX_OUT=reports target/release/sphx study experiments/walls-or-interior.toml --quiet
    SPHX_OUT=reports target/release/sphx study experiments/taylor-green.toml --quiet
    for k in 1 2 3 4; do target/release/sphx study experiments/overnight.toml --shard $k/4 --jobs 2 --resume --quiet --out reports/studies/overnight-shard-$k-of-4; done
    target/release/sphx merge reports/studies/overnight-shard-*-of-4 --out reports/studies/overnight && rm -r reports/studies/overnight-shard-*-of-4
    target/release/sphx pack reports/studies/overnight --gzip && rm -r reports/studies/overnight/members
    SPHX_OUT=reports target/release/sphx run --scene taylor-green --scheme fpm --kernel quintic-spline --h-ratio 1 --eos offset --shifting 0.1 --out reports/scenes/taylor-green --quiet
    SPHX_OUT=reports target/release/sphx run --scene couette --scheme fpm --t-end 10 --slim --out reports/scenes/couette --quiet
    SPHX_OUT=reports target/release/sphx run --scene kolmogorov --scheme fpm --slim --out reports/scenes/kolmogorov --quiet
    SPHX_OUT=reports target/release/sphx bench --scale --json reports/bench.json
    SPHX_OUT=reports target/release/sphx pareto --t-end 30 --quiet
    SPHX_OUT=reports target/release/sphx reproduce all --quiet
    target/release/sphx verify reports --quiet
    cargo run --release -p check-pages -- reports

# FPM on the lattice to t = 300 s: stable, with memory flat per step (5-8 minutes)
long-horizon:
    cargo test --release -p sph-tests --test integration long::fpm_runs_300_s -- --ignored --nocapture

# One run of 10^6 fluid particles: three steps and its memory per particle (about 1 GB)
million:
    cargo test --release -p sph-tests --test integration long::a_million -- --ignored --nocapture

# Replay every committed record's first steps and compare its state to the bit (a few minutes)
verify DIR="reports" *ARGS:
    {{sphx}} verify {{DIR}} {{ARGS}}

# Rewrite the golden state files (tests/golden/), only after a change meant to move the physics
golden:
    cargo test --release -p sph-tests --test integration determinism::print_state_hashes -- --ignored --nocapture --test-threads=1 | sed -n 's/.*\(state .*\)/\1/p' > tests/golden/state-hashes.txt
    cargo test --release -p sph-tests --test integration scenes::print_wall_free_hashes -- --ignored --nocapture --test-threads=1 | sed -n 's/.*\(wall-free .*\)/\1/p' > tests/golden/wall-free-hashes.txt
    cargo test --release -p sph-tests --test integration golden::print_path_hashes -- --ignored --nocapture --test-threads=1 | sed -n 's/.*\(path .*\)/\1/p' > tests/golden/path-hashes.txt
