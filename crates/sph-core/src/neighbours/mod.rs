//! Neighbour search: a cell list with a skin, producing a CSR (compressed sparse row) list.
//!
//! Rows are the particles whose sums the solver evaluates (the fluid, and the walls when their
//! own stress is needed); columns are all particles. A pair (i, j) is listed when
//! r_ij < kappa h_ij + skin, with h_ij = (h_i + h_j) / 2. Each row is sorted by j, so the
//! traversal order, and with it every floating-point sum, is fixed. The list stays valid while
//! no particle has moved more than skin / 2 since the build (then no pair can have closed the
//! gap of one skin); [`NeighbourList::needs_rebuild`] checks exactly that.
//!
//! Each row is padded to a multiple of [`LANES`] entries with entries (i, i) after its real
//! ones, so that the passes take a row four entries at a time without a remainder; the pair
//! pass gives a padding entry zero weight and zero gradient, so it adds exact zeros.
//! [`NeighbourList::row`] is the real entries; [`NeighbourList::row_padded`] the whole row.
//!
//! [`brute_force`] is the O(N^2) oracle the tests compare against.

mod cell_list;

pub use cell_list::build_cell_list;

use crate::domain::Domain;
use crate::particles::Particles;

/// Entries per chunk of the passes: every row's length is a multiple of it.
pub const LANES: usize = 4;

/// Marker of an entry without an earlier mirror.
pub const NO_MIRROR: u32 = u32::MAX;

/// CSR neighbour list. Its arrays are read through accessors: the list is only ever made by
/// [`build_cell_list`] or [`brute_force`], so every index in it is a particle of the set it was
/// built for (`n_particles`), which the pair pass relies on.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Row i holds entries offsets[i]..offsets[i + 1].
    pub(crate) offsets: Vec<u32>,
    /// Neighbour index j of each entry.
    pub(crate) j: Vec<u32>,
    /// The row of each entry (entry e belongs to row row_of[e]): the pair pass runs over all
    /// entries as one flat loop.
    pub(crate) row_of: Vec<u32>,
    /// Per row: the first entry whose j is a wall particle (j >= n_fluid). Rows are sorted by j
    /// and walls come last, so a row is its fluid neighbours, then its wall neighbours.
    pub(crate) wall_start: Vec<u32>,
    /// Per row: the first padding entry (the end of the real entries).
    pub(crate) pad_start: Vec<u32>,
    /// Real (not padding) entries in all.
    pub(crate) n_real: usize,
    /// For an entry (i, j) with j < i and j a row: the slot of (j, i) in row j, an earlier
    /// row; [`NO_MIRROR`] otherwise (j > i, j not a row, or padding).
    pub(crate) mirror: Vec<u32>,
    /// The fluid rows that list a wall particle.
    pub(crate) wall_rows: Vec<u32>,
    /// Skin (m) the list was built with.
    pub(crate) skin: f64,
    /// Kernel support in units of h.
    pub(crate) kappa: f64,
    /// Particles of the set the list was built for.
    pub(crate) n_particles: usize,
    /// Positions at the last build.
    x0: Vec<f64>,
    y0: Vec<f64>,
    /// Number of builds so far.
    pub(crate) builds: u64,
}

impl NeighbourList {
    /// Neighbour index j of every entry.
    #[inline(always)]
    pub fn j(&self) -> &[u32] {
        &self.j
    }

    /// Row offsets: row i holds entries offsets[i]..offsets[i + 1].
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// The fluid rows that list at least one wall particle.
    pub fn wall_rows(&self) -> &[u32] {
        &self.wall_rows
    }

    /// Per slot: the slot of the same pair in an earlier row, or [`NO_MIRROR`].
    pub fn mirror(&self) -> &[u32] {
        &self.mirror
    }

    /// The row of every entry.
    pub fn row_of(&self) -> &[u32] {
        &self.row_of
    }

    /// Per row, the first entry whose neighbour is a wall particle.
    pub fn wall_start(&self) -> &[u32] {
        &self.wall_start
    }

    /// The skin (m) the list was built with.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Kernel support in units of h the list was built for.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// Particles of the set the list was built for.
    pub fn n_particles(&self) -> usize {
        self.n_particles
    }

    /// Builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    pub fn n_rows(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Real entries (directed pairs) of the list.
    pub fn n_entries(&self) -> usize {
        self.n_real
    }

    /// Entries including the padding: the length of the per-entry arrays.
    pub fn n_slots(&self) -> usize {
        self.j.len()
    }

    /// Row i's real entries as a range into `j` and the per-pair arrays.
    #[inline(always)]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.pad_start[i] as usize
    }

    /// Row i's entries with its padding: a multiple of [`LANES`] long.
    #[inline(always)]
    pub fn row_padded(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// Row i split into its fluid-neighbour and wall-neighbour entries.
    #[inline(always)]
    pub fn row_split(&self, i: usize) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let (a, b, c) = (
            self.offsets[i] as usize,
            self.wall_start[i] as usize,
            self.pad_start[i] as usize,
        );
        (a..b, b..c)
    }

    /// Neighbours of row i (sorted ascending).
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.j[self.row(i)]
    }

    /// Has any particle moved more than skin / 2 since the last build?
    pub fn needs_rebuild(&self, p: &Particles, domain: &Domain) -> bool {
        if self.x0.len() != p.len() {
            return true;
        }
        let lim2 = 0.25 * self.skin * self.skin;
        // Only fluid particles move. No early exit, so that the loop vectorises; a NaN
        // counts as moved.
        let nf = p.n_fluid;
        let moved = p.x[..nf]
            .iter()
            .zip(&p.y[..nf])
            .zip(self.x0[..nf].iter().zip(&self.y0[..nf]))
            .fold(false, |m, ((&x, &y), (&x0, &y0))| {
                let dx = domain.wrap_dx(x - x0);
                let dy = y - y0;
                let d2 = dx * dx + dy * dy;
                m | !(d2 <= lim2)
            });
        moved
    }

    /// Pad the rows, record where each row's wall neighbours and padding start, the row of each
    /// entry, and the build positions. `offsets` and `j` hold the real entries, rows sorted by j.
    fn finish(&mut self, p: &Particles) {
        let n_rows = self.n_rows();
        let real = std::mem::take(&mut self.j);
        let offsets = std::mem::take(&mut self.offsets);
        self.n_real = real.len();
        self.wall_start.clear();
        self.pad_start.clear();
        self.row_of.clear();
        self.j.reserve(real.len() + LANES * n_rows);
        self.offsets.push(0);
        for i in 0..n_rows {
            let row = &real[offsets[i] as usize..offsets[i + 1] as usize];
            let start = self.j.len();
            let first_wall = row.partition_point(|&j| (j as usize) < p.n_fluid);
            self.wall_start.push((start + first_wall) as u32);
            self.j.extend_from_slice(row);
            self.pad_start.push(self.j.len() as u32);
            let padded = row.len().div_ceil(LANES) * LANES;
            self.j
                .extend(std::iter::repeat_n(i as u32, padded - row.len()));
            self.offsets.push(self.j.len() as u32);
            self.row_of.extend(std::iter::repeat_n(i as u32, padded));
        }
        self.wall_rows.clear();
        self.wall_rows.extend(
            (0..n_rows.min(p.n_fluid))
                .filter(|&i| self.wall_start[i] < self.pad_start[i])
                .map(|i| i as u32),
        );
        self.mirror.clear();
        self.mirror.resize(self.j.len(), NO_MIRROR);
        for i in 0..n_rows {
            for e in self.row(i) {
                let j = self.j[e] as usize;
                if j < i {
                    let r = self.row(j);
                    let pos = self.j[r.clone()]
                        .binary_search(&(i as u32))
                        .expect("neighbour relation must be symmetric among rows");
                    self.mirror[e] = (r.start + pos) as u32;
                }
            }
        }
        self.x0.clone_from(&p.x);
        self.y0.clone_from(&p.y);
        self.n_particles = p.len();
        self.builds += 1;
    }
}

/// Is the pair (i, j) within the listing radius?
#[inline(always)]
pub(crate) fn within(
    p: &Particles,
    domain: &Domain,
    i: usize,
    j: usize,
    kappa: f64,
    skin: f64,
) -> bool {
    let dx = domain.wrap_dx(p.x[i] - p.x[j]);
    let dy = p.y[i] - p.y[j];
    let rc = kappa * 0.5 * (p.h[i] + p.h[j]) + skin;
    dx * dx + dy * dy < rc * rc
}

/// O(N^2) search, the oracle for tests: same rows, same criterion, same order.
pub fn brute_force(
    p: &Particles,
    domain: &Domain,
    n_rows: usize,
    kappa: f64,
    skin: f64,
) -> NeighbourList {
    let mut list = NeighbourList {
        skin,
        kappa,
        ..Default::default()
    };
    list.offsets.push(0);
    for i in 0..n_rows {
        for j in 0..p.len() {
            if j != i && within(p, domain, i, j, kappa, skin) {
                list.j.push(j as u32);
            }
        }
        list.offsets.push(list.j.len() as u32);
    }
    list.finish(p);
    list
}
