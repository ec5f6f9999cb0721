//! Neighbour search: a cell list with a skin, producing a CSR (compressed sparse row) list.
//!
//! Rows are the particles whose sums the solver evaluates (the fluid, and the walls when their
//! own stress is needed); columns are all particles. A pair (i, j) is listed when
//! r_ij < kappa h_ij + skin, with h_ij = (h_i + h_j) / 2. Each row is sorted by j, so the
//! traversal order, and with it every floating-point sum, is fixed. The list stays valid while
//! no particle has moved more than skin / 2 since the build (then no pair can have closed the
//! gap of one skin); [`NeighbourList::needs_rebuild`] checks exactly that.
//!
//! [`brute_force`] is the O(N^2) oracle the tests compare against.

mod cell_list;

pub use cell_list::build_cell_list;

use crate::domain::Domain;
use crate::particles::Particles;

/// Marker for an entry whose reverse pair is not listed (its j is not a row).
pub const NO_MIRROR: u32 = u32::MAX;

/// CSR neighbour list.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Row i holds entries offsets[i]..offsets[i + 1].
    pub offsets: Vec<u32>,
    /// Neighbour index j of each entry.
    pub j: Vec<u32>,
    /// Index of the entry (j, i) in row j, or [`NO_MIRROR`].
    pub mirror: Vec<u32>,
    /// Per row: the first entry whose j is a wall particle (j >= n_fluid). Rows are sorted by j
    /// and walls come last, so a row is its fluid neighbours, then its wall neighbours.
    pub wall_start: Vec<u32>,
    /// Skin (m) the list was built with.
    pub skin: f64,
    /// Kernel support in units of h.
    pub kappa: f64,
    /// The unordered pairs, each once: (i, j, entry (i, j), entry (j, i) or [`NO_MIRROR`]).
    /// The kernel is evaluated over these in one branch-free sweep.
    pub pair_i: Vec<u32>,
    pub pair_j: Vec<u32>,
    pub pair_fwd: Vec<u32>,
    pub pair_rev: Vec<u32>,
    /// Row i's pairs (those with pair_i = i) are pair_offsets[i]..pair_offsets[i + 1].
    pub pair_offsets: Vec<u32>,
    /// Positions at the last build.
    x0: Vec<f64>,
    y0: Vec<f64>,
    /// Number of builds so far.
    pub builds: u64,
}

impl NeighbourList {
    pub fn n_rows(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn n_entries(&self) -> usize {
        self.j.len()
    }

    /// Row i's entries as a range into `j` and the per-pair arrays.
    #[inline(always)]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// Row i split into its fluid-neighbour and wall-neighbour entries.
    #[inline(always)]
    pub fn row_split(&self, i: usize) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let (a, b, c) = (
            self.offsets[i] as usize,
            self.wall_start[i] as usize,
            self.offsets[i + 1] as usize,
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
        // Only fluid particles move.
        (0..p.n_fluid).any(|i| {
            let dx = domain.wrap_dx(p.x[i] - self.x0[i]);
            let dy = p.y[i] - self.y0[i];
            let d2 = dx * dx + dy * dy;
            d2.is_nan() || d2 > lim2 // NaN counts as moved
        })
    }

    /// Fill the mirror indices and remember the build positions. `rows` must be sorted by j.
    fn finish(&mut self, p: &Particles) {
        let n_rows = self.n_rows();
        self.mirror.clear();
        self.mirror.resize(self.j.len(), NO_MIRROR);
        self.wall_start.clear();
        for i in 0..n_rows {
            let r = self.row(i);
            let first_wall = self.j[r.clone()].partition_point(|&j| (j as usize) < p.n_fluid);
            self.wall_start.push((r.start + first_wall) as u32);
        }
        for i in 0..n_rows {
            for e in self.row(i) {
                let j = self.j[e] as usize;
                if j < n_rows {
                    let r = self.row(j);
                    let pos = self.j[r.clone()]
                        .binary_search(&(i as u32))
                        .expect("neighbour relation must be symmetric");
                    self.mirror[e] = (r.start + pos) as u32;
                }
            }
        }
        self.pair_i.clear();
        self.pair_j.clear();
        self.pair_fwd.clear();
        self.pair_rev.clear();
        self.pair_offsets.clear();
        self.pair_offsets.push(0);
        for i in 0..n_rows {
            for e in self.row(i) {
                let (j, m) = (self.j[e], self.mirror[e]);
                if m == NO_MIRROR || (i as u32) < j {
                    self.pair_i.push(i as u32);
                    self.pair_j.push(j);
                    self.pair_fwd.push(e as u32);
                    self.pair_rev.push(m);
                }
            }
            self.pair_offsets.push(self.pair_i.len() as u32);
        }
        self.x0.clone_from(&p.x);
        self.y0.clone_from(&p.y);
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
