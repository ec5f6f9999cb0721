//! Neighbour search: a cell list with a skin, producing the neighbour list in sliced ELLPACK
//! form with slices of four rows (SELL-4).
//!
//! Rows are the particles whose sums the solver evaluates (the fluid, and the walls when they
//! gather sums of their own); columns are all particles. A pair (i, j) is listed when
//! r_ij < kappa h_ij + skin, with h_ij = (h_i + h_j) / 2. Each row is sorted by j, fluid
//! neighbours before wall neighbours, so the traversal order, and with it every floating-point
//! sum, is fixed. The list stays valid while no particle has moved more than skin / 2 since the
//! build (then no pair can have closed the gap of one skin); [`NeighbourList::needs_rebuild`]
//! checks exactly that.
//!
//! Layout: rows 4g..4g + 4 form group g. Its entries are stored entry by entry, the k-th
//! entries of its four rows side by side: slot `group_start(g) + 4 k + (i mod 4)` holds row i's
//! k-th neighbour. A group is as long as its longest row; the shorter rows (and the missing rows
//! of a last, partial group) are padded with entries pointing at a row of the group itself,
//! which the pair pass puts beyond every kernel's support, so that they add exact zeros. The
//! passes then take a group four rows at a time, a lane per row, and each row's sums are plain
//! sums over its entries in order. [`NeighbourList::row`] iterates a row's real entries.
//!
//! [`brute_force`] is the O(N^2) oracle the tests compare against.

mod cell_list;

pub use cell_list::build_cell_list;

use crate::domain::Domain;
use crate::particles::Particles;

/// Rows per group, and lanes of the passes.
pub const LANES: usize = 4;

/// Groups of rows per task of the pair pass, serial or split across threads: a chunk is copied
/// from its mirrors only when they lie in its own task, so the split is fixed with the list.
pub const PAIR_TASK_GROUPS: usize = 256;

/// Marker of an entry without an earlier mirror.
pub const NO_MIRROR: u32 = u32::MAX;

/// The iterator over a row's slots.
pub type Slots = std::iter::StepBy<std::ops::Range<usize>>;

/// The neighbour list. Its arrays are read through accessors: the list is only ever made by
/// [`build_cell_list`] or [`brute_force`], so every index in it is a particle of the set it was
/// built for (`n_particles`), which the passes rely on.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// The real entries row by row (compressed sparse rows), as built: row i is
    /// csr_j[csr_off[i]..csr_off[i + 1]].
    pub(crate) csr_off: Vec<u32>,
    pub(crate) csr_j: Vec<u32>,
    /// Slot offset of each group, and one past the last.
    pub(crate) group_off: Vec<u32>,
    /// Neighbour index j of each slot (padding: a row of the group).
    pub(crate) j: Vec<u32>,
    /// Per row: real entries, and the index k of the first wall neighbour (the number of fluid
    /// neighbours).
    pub(crate) len: Vec<u32>,
    pub(crate) wall_k: Vec<u32>,
    /// Per group: the smallest wall_k of its rows (entries below it are fluid in every lane).
    pub(crate) group_wall_k: Vec<u32>,
    /// Real (not padding) entries in all.
    pub(crate) n_real: usize,
    /// For a slot (i, j) with j < i and j a row: the slot of (j, i) in row j; [`NO_MIRROR`]
    /// otherwise (j > i, j not a row, or padding).
    pub(crate) mirror: Vec<u32>,
    /// Per chunk (slot / LANES): do all four of its slots have a mirror?
    pub(crate) chunk_mirrored: Vec<bool>,
    /// The chunks the pair pass copies from their mirrors: mirrored, with all four mirrors
    /// in the chunk's own task of [`PAIR_TASK_GROUPS`] groups. Ascending.
    pub(crate) copied_chunks: Vec<u32>,
    /// The other chunks, which the pair pass computes, ascending; those of group g are
    /// `computed_chunks[group_computed[g]..group_computed[g + 1]]`.
    pub(crate) computed_chunks: Vec<u32>,
    pub(crate) group_computed: Vec<u32>,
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
    pub fn n_rows(&self) -> usize {
        self.len.len()
    }

    pub fn n_groups(&self) -> usize {
        self.group_off.len().saturating_sub(1)
    }

    /// Real entries (directed pairs) of the list.
    pub fn n_entries(&self) -> usize {
        self.n_real
    }

    /// Slots including the padding: the length of the per-entry arrays.
    pub fn n_slots(&self) -> usize {
        self.j.len()
    }

    /// Group g's first slot and its length in entries per row.
    #[inline(always)]
    pub fn group(&self, g: usize) -> (usize, usize) {
        let (a, b) = (self.group_off[g] as usize, self.group_off[g + 1] as usize);
        (a, (b - a) / LANES)
    }

    /// The rows of group g.
    #[inline(always)]
    pub fn group_rows(&self, g: usize) -> std::ops::Range<usize> {
        LANES * g..(LANES * g + LANES).min(self.n_rows())
    }

    /// Per group: the smallest index k at which one of its rows lists a wall particle.
    #[inline(always)]
    pub fn group_wall_k(&self) -> &[u32] {
        &self.group_wall_k
    }

    /// The slot of row i's k-th entry.
    #[inline(always)]
    pub fn slot(&self, i: usize, k: usize) -> usize {
        self.group_off[i / LANES] as usize + LANES * k + i % LANES
    }

    /// Row i's real entries, as slots into `j` and the per-entry arrays.
    #[inline(always)]
    pub fn row(&self, i: usize) -> Slots {
        let s = self.slot(i, 0);
        (s..s + LANES * self.len[i] as usize).step_by(LANES)
    }

    /// Row i's slots with its padding (as long as its group).
    #[inline(always)]
    pub fn row_padded(&self, i: usize) -> Slots {
        let s = self.slot(i, 0);
        let (_, l) = self.group(i / LANES);
        (s..s + LANES * l).step_by(LANES)
    }

    /// Row i's real entries split into its fluid-neighbour and wall-neighbour slots.
    #[inline(always)]
    pub fn row_split(&self, i: usize) -> (Slots, Slots) {
        let s = self.slot(i, 0);
        let (w, l) = (self.wall_k[i] as usize, self.len[i] as usize);
        (
            (s..s + LANES * w).step_by(LANES),
            (s + LANES * w..s + LANES * l).step_by(LANES),
        )
    }

    /// Row i's real entries: the number of neighbours, and the index of the first wall one.
    pub fn row_len(&self, i: usize) -> (usize, usize) {
        (self.len[i] as usize, self.wall_k[i] as usize)
    }

    /// Neighbours of row i (sorted ascending).
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.csr_j[self.csr_off[i] as usize..self.csr_off[i + 1] as usize]
    }

    /// Neighbour index j of every slot.
    #[inline(always)]
    pub fn j(&self) -> &[u32] {
        &self.j
    }

    /// Per slot: the slot of the same pair in an earlier row, or [`NO_MIRROR`].
    pub fn mirror(&self) -> &[u32] {
        &self.mirror
    }

    /// Per chunk of four slots (slot / LANES): do all its slots have a mirror?
    pub fn chunk_mirrored(&self) -> &[bool] {
        &self.chunk_mirrored
    }

    /// The chunks the pair pass copies from their mirrors (ascending).
    pub fn copied_chunks(&self) -> &[u32] {
        &self.copied_chunks
    }

    /// The chunks of group g that the pair pass computes (ascending; the group's other chunks
    /// are copied).
    #[inline(always)]
    pub fn computed_chunks(&self, g: usize) -> &[u32] {
        let (a, b) = (self.group_computed[g], self.group_computed[g + 1]);
        &self.computed_chunks[a as usize..b as usize]
    }

    /// The fluid rows that list at least one wall particle.
    pub fn wall_rows(&self) -> &[u32] {
        &self.wall_rows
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

    /// Heap memory of the list (bytes).
    pub fn heap_bytes(&self) -> usize {
        [
            &self.csr_off,
            &self.csr_j,
            &self.group_off,
            &self.j,
            &self.len,
            &self.wall_k,
            &self.group_wall_k,
            &self.mirror,
            &self.wall_rows,
        ]
        .iter()
        .map(|v| v.capacity() * 4)
        .sum::<usize>()
            + self.chunk_mirrored.capacity()
            + (self.copied_chunks.capacity()
                + self.computed_chunks.capacity()
                + self.group_computed.capacity())
                * 4
            + (self.x0.capacity() + self.y0.capacity()) * 8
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
        !crate::simd::all_ranges(nf, |r| {
            !any_moved(
                &p.x[r.clone()],
                &p.y[r.clone()],
                &self.x0[r.clone()],
                &self.y0[r],
                domain,
                lim2,
            )
        })
    }

    /// Lay the rows built in `csr_off` and `csr_j` (sorted by j) out in groups, with their
    /// padding, wall boundaries and mirrors, and remember the build positions.
    fn finish(&mut self, p: &Particles) {
        let n_rows = self.csr_off.len().saturating_sub(1);
        // Rows are particles: padding points at rows, so they must exist.
        assert!(n_rows <= p.len(), "more rows than particles");
        let nf = p.n_fluid;
        let csr = |i: usize| &self.csr_j[self.csr_off[i] as usize..self.csr_off[i + 1] as usize];
        self.n_real = self.csr_j.len();
        self.len.clear();
        self.wall_k.clear();
        for i in 0..n_rows {
            let row = csr(i);
            self.len.push(row.len() as u32);
            self.wall_k
                .push(row.partition_point(|&j| (j as usize) < nf) as u32);
        }
        let n_groups = n_rows.div_ceil(LANES);
        self.group_off.clear();
        self.group_wall_k.clear();
        self.j.clear();
        self.group_off.push(0);
        for g in 0..n_groups {
            let rows = LANES * g..(LANES * g + LANES).min(n_rows);
            let l = rows.clone().map(|i| self.len[i]).max().unwrap_or(0) as usize;
            self.group_wall_k
                .push(rows.clone().map(|i| self.wall_k[i]).min().unwrap_or(0));
            let base = self.j.len();
            // Padding points at a row of the group: its own row where there is one.
            self.j
                .extend((0..LANES * l).map(|s| (LANES * g + (s % LANES)).min(rows.end - 1) as u32));
            for i in rows {
                for (k, &j) in csr(i).iter().enumerate() {
                    self.j[base + LANES * k + i % LANES] = j;
                }
            }
            self.group_off.push(self.j.len() as u32);
        }
        self.wall_rows.clear();
        self.wall_rows.extend(
            (0..n_rows.min(nf))
                .filter(|&i| self.wall_k[i] < self.len[i])
                .map(|i| i as u32),
        );
        self.mirror.clear();
        self.mirror.resize(self.j.len(), NO_MIRROR);
        for i in 0..n_rows {
            for (k, &j) in csr(i).iter().enumerate() {
                let j = j as usize;
                if j < i {
                    let pos = csr(j)
                        .binary_search(&(i as u32))
                        .expect("neighbour relation must be symmetric among rows");
                    let (mine, theirs) = (self.slot(i, k), self.slot(j, pos));
                    self.mirror[mine] = theirs as u32;
                }
            }
        }
        self.chunk_mirrored.clear();
        self.chunk_mirrored.extend(
            self.mirror
                .chunks_exact(LANES)
                .map(|c| c.iter().all(|&m| m != NO_MIRROR)),
        );
        self.copied_chunks.clear();
        self.computed_chunks.clear();
        self.group_computed.clear();
        for t in (0..n_groups).step_by(PAIR_TASK_GROUPS) {
            let (lo, hi) = (
                self.group_off[t] as usize,
                self.group_off[(t + PAIR_TASK_GROUPS).min(n_groups)] as usize,
            );
            for g in t..(t + PAIR_TASK_GROUPS).min(n_groups) {
                self.group_computed.push(self.computed_chunks.len() as u32);
                let (gs, glen) = self.group(g);
                for c in gs / LANES..gs / LANES + glen {
                    let m = &self.mirror[LANES * c..LANES * c + LANES];
                    let copied = self.chunk_mirrored[c]
                        && m.iter().all(|&s| (lo..hi).contains(&(s as usize)));
                    if copied {
                        self.copied_chunks.push(c as u32);
                    } else {
                        self.computed_chunks.push(c as u32);
                    }
                }
            }
        }
        self.group_computed.push(self.computed_chunks.len() as u32);
        self.x0.clone_from(&p.x);
        self.y0.clone_from(&p.y);
        self.n_particles = p.len();
        self.builds += 1;
    }
}

crate::simd::dispatched! {
    fn any_moved<>(x: &[f64], y: &[f64], x0: &[f64], y0: &[f64], domain: &Domain, lim2: f64)
        -> bool => any_moved_for
}

/// Has any particle moved more than sqrt(lim2) from (x0, y0) (a NaN counts as moved)?
#[inline(always)]
fn any_moved_for<L: crate::simd::Lanes>(
    _: L,
    x: &[f64],
    y: &[f64],
    x0: &[f64],
    y0: &[f64],
    domain: &Domain,
    lim2: f64,
) -> bool {
    let n = x.len();
    let (y, x0, y0) = (&y[..n], &x0[..n], &y0[..n]);
    x.iter()
        .zip(y)
        .zip(x0.iter().zip(y0))
        .fold(false, |m, ((&x, &y), (&x0, &y0))| {
            let dx = domain.wrap_dx(x - x0);
            let dy = domain.wrap_dy(y - y0);
            let d2 = dx * dx + dy * dy;
            m | d2.is_nan() | (d2 > lim2)
        })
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
    let dy = domain.wrap_dy(p.y[i] - p.y[j]);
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
    list.csr_off.push(0);
    for i in 0..n_rows {
        for j in 0..p.len() {
            if j != i && within(p, domain, i, j, kappa, skin) {
                list.csr_j.push(j as u32);
            }
        }
        list.csr_off.push(list.csr_j.len() as u32);
    }
    list.finish(p);
    list
}
