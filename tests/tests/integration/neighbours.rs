//! The cell-list neighbour search against the O(N^2) oracle, across the periodic seam, after
//! particles move, for every wall treatment and for periods only a few cells wide; and the
//! grouped layout with its padding that the passes rely on.

use sph_core::neighbours::{brute_force, build_cell_list, NeighbourList, LANES, NO_MIRROR};
use sph_core::wall::WallKind;
use sph_core::{RunConfig, System};
use sph_tests::jittered;

/// The two lists hold the same rows with the same (sorted) neighbours.
fn assert_same(cell: &NeighbourList, oracle: &NeighbourList, what: &str) {
    assert_eq!(cell.n_rows(), oracle.n_rows(), "{what}: row count");
    for i in 0..oracle.n_rows() {
        assert_eq!(
            cell.neighbours(i),
            oracle.neighbours(i),
            "{what}: neighbours of row {i}"
        );
    }
    assert_eq!(cell.j(), oracle.j(), "{what}: slots");
    assert_eq!(cell.mirror(), oracle.mirror(), "{what}: mirrors");
    for i in 0..oracle.n_rows() {
        assert_eq!(
            cell.row_len(i),
            oracle.row_len(i),
            "{what}: row {i} lengths"
        );
    }
    assert_eq!(cell.n_entries(), oracle.n_entries(), "{what}: entry count");
}

/// Structural invariants the pair loop relies on.
fn assert_well_formed(sys: &System, what: &str) {
    let nl = &sys.nl;
    let nf = sys.p.n_fluid;
    for i in 0..nl.n_rows() {
        let row = nl.neighbours(i);
        assert!(
            row.windows(2).all(|w| w[0] < w[1]),
            "{what}: row {i} not strictly sorted"
        );
        assert!(!row.contains(&(i as u32)), "{what}: row {i} lists itself");
        let (fluid, walls) = nl.row_split(i);
        let (fluid, walls): (Vec<usize>, Vec<usize>) = (fluid.collect(), walls.collect());
        assert!(
            fluid.iter().all(|&e| (nl.j()[e] as usize) < nf),
            "{what}: row {i}: wall particle before wall_start"
        );
        assert!(
            walls.iter().all(|&e| (nl.j()[e] as usize) >= nf),
            "{what}: row {i}: fluid particle after wall_start"
        );
        // The relation is symmetric among rows.
        for &j in row {
            let j = j as usize;
            if j < nl.n_rows() {
                assert!(
                    nl.neighbours(j).contains(&(i as u32)),
                    "{what}: ({i}, {j}) listed but not ({j}, {i})"
                );
            }
        }
        // The grouped layout: row i's k-th entry at its group's start + LANES k + i mod LANES,
        // in the order of the row; then padding pointing at row i, up to the group's length.
        let slots: Vec<usize> = nl.row(i).collect();
        let listed: Vec<u32> = slots.iter().map(|&e| nl.j()[e]).collect();
        assert_eq!(listed, row, "{what}: row {i} slots out of order");
        let (start, len) = nl.group(i / LANES);
        for (k, e) in nl.row_padded(i).enumerate() {
            assert_eq!(e, start + LANES * k + i % LANES, "{what}: row {i} slot {k}");
            if k >= row.len() {
                assert_eq!(nl.j()[e] as usize, i, "{what}: row {i}: padding not (i, i)");
            }
        }
        assert!(len >= row.len(), "{what}: group of row {i} shorter than it");
        assert_eq!(
            nl.row_len(i),
            (row.len(), fluid.len()),
            "{what}: row {i} lengths"
        );
        // Mirrors: the slot of (j, i) in row j for j < i, nothing otherwise.
        for (k, &e) in slots.iter().enumerate() {
            let j = row[k] as usize;
            let m = nl.mirror()[e];
            if j < i {
                assert_eq!(
                    nl.j()[m as usize] as usize,
                    i,
                    "{what}: mirror of ({i}, {j})"
                );
                assert!(
                    nl.row(j).any(|s| s == m as usize),
                    "{what}: mirror outside row {j}"
                );
            } else {
                assert_eq!(m, NO_MIRROR, "{what}: ({i}, {j}) has a mirror");
            }
        }
    }
    let real: usize = (0..nl.n_rows()).map(|i| nl.row(i).len()).sum();
    assert_eq!(
        real,
        nl.n_entries(),
        "{what}: n_entries counts the real entries"
    );
    assert!(
        nl.n_slots() >= real && nl.n_slots().is_multiple_of(LANES),
        "{what}: slots"
    );
}

/// Listed pairs whose raw x separation exceeds half the period: they are neighbours only
/// through the periodic image, i.e. across the seam x = 0 / x = width.
fn seam_pairs(sys: &System) -> usize {
    let nl = &sys.nl;
    (0..nl.n_rows())
        .map(|i| {
            nl.neighbours(i)
                .iter()
                .filter(|&&j| (sys.p.x[i] - sys.p.x[j as usize]).abs() > 0.5 * sys.domain.width)
                .count()
        })
        .sum()
}

fn oracle(sys: &System) -> NeighbourList {
    brute_force(
        &sys.p,
        &sys.domain,
        sys.n_rows(),
        sys.kappa(),
        sys.nl.skin(),
    )
}

fn configs() -> Vec<(String, RunConfig)> {
    let mut out = Vec::new();
    for kind in WallKind::ALL.iter().copied() {
        for (amp, seed) in [(0.0, 0), (0.2, 7), (0.5, 11)] {
            let mut cfg = jittered(amp, seed);
            cfg.wall = cfg.wall.with_kind(kind);
            out.push((format!("{kind}, jitter {amp} seed {seed}"), cfg));
        }
        // A large h: the period is only three cells wide (every column is a neighbour column).
        let mut cfg = jittered(0.3, 5);
        cfg.wall = cfg.wall.with_kind(kind);
        cfg.h_ratio = 3.0;
        out.push((format!("{kind}, h = 3 dx"), cfg));
        // Narrow periods of 2 and 1 cells: the search must not visit a column twice.
        for nx in [5, 4] {
            let mut cfg = jittered(0.3, 9);
            cfg.wall = cfg.wall.with_kind(kind);
            cfg.scene.nx = nx;
            cfg.scene.width = nx as f64 * cfg.scene.dx();
            out.push((format!("{kind}, nx = {nx}"), cfg));
        }
    }
    out
}

#[test]
fn cell_list_matches_brute_force_including_the_seam() {
    for (what, cfg) in configs() {
        let sys = System::new(cfg).unwrap();
        let expected_rows = if cfg.wall.treatment.kind() == WallKind::Morris {
            sys.p.n_fluid
        } else {
            sys.p.len()
        };
        assert_eq!(
            sys.n_rows(),
            expected_rows,
            "{what}: rows (repulsive and Adami walls are rows, Morris walls are not)"
        );
        assert!(sys.nl.skin() > 0.0, "{what}: skin");
        assert_same(&sys.nl, &oracle(&sys), &what);
        assert_well_formed(&sys, &what);
        assert!(
            seam_pairs(&sys) > 0,
            "{what}: no pair straddles the periodic seam, the test would not cover it"
        );
        // Every row of the lattice interior has its 4 nearest neighbours at dx: a list that
        // lost pairs wholesale (but identically in both searches) would show here.
        let min_row = (0..sys.p.n_fluid)
            .map(|i| sys.nl.neighbours(i).len())
            .min()
            .unwrap();
        assert!(
            min_row >= 8,
            "{what}: a fluid row has only {min_row} neighbours"
        );
    }
}

#[test]
fn cell_list_matches_brute_force_after_moves_across_the_seam() {
    for (what, cfg) in configs() {
        let mut sys = System::new(cfg).unwrap();
        let (w, dx) = (sys.domain.width, cfg.scene.dx());
        let nf = sys.p.n_fluid;
        let before = seam_pairs(&sys);
        // Carry the particles nearest each side of the seam across it by hand (x in [0, w)),
        // and shake every fluid particle by up to 0.45 dx, far more than the skin.
        let mut moved = 0;
        for i in 0..nf {
            let x = sys.p.x[i];
            let shake = 0.45 * dx * (((i * 7919) % 101) as f64 / 50.0 - 1.0);
            let nx = if x < 0.6 * dx {
                moved += 1;
                x - 0.8 * dx + w
            } else if x > w - 0.6 * dx {
                moved += 1;
                x + 0.8 * dx - w
            } else {
                (x + shake).rem_euclid(w)
            };
            sys.p.x[i] = nx;
            sys.p.y[i] = (sys.p.y[i] - shake).clamp(0.1 * dx, cfg.scene.gap - 0.1 * dx);
        }
        assert!(moved > 0, "{what}: nothing was moved across the seam");
        assert!(
            sys.nl.needs_rebuild(&sys.p, &sys.domain),
            "{what}: moves beyond skin / 2 must ask for a rebuild"
        );
        let (n_rows, kappa, skin) = (sys.n_rows(), sys.kappa(), sys.nl.skin());
        build_cell_list(&mut sys.nl, &sys.p, &sys.domain, n_rows, kappa, skin);
        assert!(
            !sys.nl.needs_rebuild(&sys.p, &sys.domain),
            "{what}: a fresh list must not ask for a rebuild"
        );
        assert_same(&sys.nl, &oracle(&sys), &format!("{what}, after moves"));
        assert_well_formed(&sys, &format!("{what}, after moves"));
        let after = seam_pairs(&sys);
        assert!(
            after > 0,
            "{what}: no seam pairs after the moves ({before} before)"
        );
    }
}

#[test]
fn rebuild_is_requested_exactly_beyond_half_the_skin() {
    let mut sys = System::new(jittered(0.2, 3)).unwrap();
    let half = 0.5 * sys.nl.skin();
    let x0 = sys.p.x[17];
    // A move of just under skin / 2 keeps the list; just over it asks for a rebuild.
    sys.p.x[17] = sys.domain.wrap_x(x0 + 0.99 * half);
    assert!(
        !sys.nl.needs_rebuild(&sys.p, &sys.domain),
        "a move of 0.99 skin/2 needs no rebuild"
    );
    sys.p.x[17] = sys.domain.wrap_x(x0 + 1.01 * half);
    assert!(
        sys.nl.needs_rebuild(&sys.p, &sys.domain),
        "a move of 1.01 skin/2 needs a rebuild"
    );
    // Across the seam: a particle just right of x = 0 that steps left by less than skin / 2
    // lands just below x = width; it has moved little, not a whole period.
    let mut sys = System::new(RunConfig::default()).unwrap();
    let i = 0;
    sys.p.x[i] = 0.1 * half;
    let (n_rows, kappa, skin) = (sys.n_rows(), sys.kappa(), sys.nl.skin());
    build_cell_list(&mut sys.nl, &sys.p, &sys.domain, n_rows, kappa, skin);
    assert!(!sys.nl.needs_rebuild(&sys.p, &sys.domain));
    sys.p.x[i] = sys.domain.wrap_x(0.1 * half - 0.5 * half);
    assert!(
        sys.p.x[i] > 0.5 * sys.domain.width,
        "the move should wrap across the seam"
    );
    assert!(
        !sys.nl.needs_rebuild(&sys.p, &sys.domain),
        "a small move across the seam needs no rebuild"
    );
    sys.p.y[i] = f64::NAN;
    assert!(
        sys.nl.needs_rebuild(&sys.p, &sys.domain),
        "a NaN position counts as moved"
    );
}

#[test]
fn list_stays_complete_while_particles_stream_across_the_seam() {
    // Give the fluid a uniform 2e-3 m/s along x (half the sound speed, CFL U dt / h ~ 7e-3):
    // in 300 steps it moves 2.4 dx, so the ~2 columns nearest x = width (~80 particles, fewer
    // where the walls brake them) cross the seam. Check on the way that
    // positions stay wrapped in [0, width), that the list is rebuilt, and that every pair
    // within the kernel support at the current positions is listed (the skin guarantee).
    let cfg = RunConfig {
        scheme: sph_core::Scheme::Fpm,
        ..jittered(0.2, 12)
    };
    let mut sys = System::new(cfg).unwrap();
    let u = 2e-3;
    let nf = sys.p.n_fluid;
    for v in &mut sys.p.vx[..nf] {
        *v = u;
    }
    let w = sys.domain.width;
    let mut wraps = 0;
    let mut prev = sys.p.x[..nf].to_vec();
    let builds0 = sys.nl.builds();
    for round in 0..6 {
        for _ in 0..50 {
            sys.advance();
        }
        assert_eq!(sys.health, sph_core::system::Health::Ok, "round {round}");
        for (i, px) in prev.iter_mut().enumerate() {
            let x = sys.p.x[i];
            assert!(
                (0.0..w).contains(&x),
                "round {round}: particle {i} at x = {x} outside [0, width)"
            );
            if x < *px - 0.5 * w {
                wraps += 1;
            }
            *px = x;
        }
        let exact = brute_force(&sys.p, &sys.domain, sys.n_rows(), sys.kappa(), 0.0);
        for i in 0..sys.n_rows() {
            let listed = sys.nl.neighbours(i);
            for j in exact.neighbours(i) {
                assert!(
                    listed.binary_search(j).is_ok(),
                    "round {round}: pair ({i}, {j}) within the support is not listed"
                );
            }
        }
    }
    assert!(wraps >= nf / 20, "only {wraps} seam crossings");
    assert!(
        sys.nl.builds() > builds0 + 5,
        "the list was rebuilt only {} times",
        sys.nl.builds() - builds0
    );
}
