//! Per-entry kernel data of the neighbour list, refreshed once per step by one pass over every
//! entry (i, j) of every row:
//!
//! - (dx, dy) = x_i - x_j, the minimum image in x (and in y where the domain is periodic in y)
//!   (m);
//! - w = W(r_ij, h_ij) and f = (1/r) dW/dr at r_ij, with h_ij = (h_i + h_j) / 2, so that
//!   grad_i W_ij = (dx, dy) f.
//!
//! Each entry is computed on its own (the pair (j, i) of row j again, to the same bits: the
//! separation is exactly antisymmetric and h_ij symmetric), so the pass has no reduction and no
//! scatter: it runs on four lanes, its kernel on eight where the CPU has AVX-512
//! ([`crate::simd`]), and splits across threads by rows with identical results. A padding
//! entry (i, i) gets a separation beyond every kernel's support, so its W and f are exact zeros.
//!
//! A run that reads no W (conventional SPH and the schemes without a value row, with the
//! continuity equation, without Adami's walls or XSPH) skips it: `w` then holds NaN, so that a
//! reader that should have asked for it makes the run non-finite at once instead of reading
//! stale values.

use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::neighbours::{NeighbourList, LANES, PAIR_TASK_GROUPS};
use crate::particles::Particles;
use crate::simd::{dispatched, AlignedVec, Lane, Lanes, Quad, Real};
use rayon::prelude::*;

/// Kernel data per neighbour-list entry (structure of arrays), padding included.
#[derive(Clone, Debug)]
pub struct Pairs {
    pub dx: AlignedVec,
    pub dy: AlignedVec,
    /// W_ij (1/m^2).
    pub w: AlignedVec,
    /// (1/r) dW/dr at r_ij (1/m^4): grad_i W_ij = (dx, dy) f.
    pub f: AlignedVec,
    /// [x, y, h, 0] of every particle, packed for the pass.
    pos: Vec<Quad>,
    /// Compute W (else `w` holds NaN).
    values: bool,
}

/// The separation given to padding entries (m): beyond any support, so W = f = 0, and small
/// enough that its square is finite.
pub const PADDING_DX: f64 = 1e30;

/// One task's groups and their slice of the outputs.
struct Out<'a> {
    groups: std::ops::Range<usize>,
    dx: &'a mut [f64],
    dy: &'a mut [f64],
    w: &'a mut [f64],
    f: &'a mut [f64],
}

impl Default for Pairs {
    /// Empty pair data that computes W.
    fn default() -> Self {
        Pairs::new(true)
    }
}

impl Pairs {
    /// Empty pair data; W is computed when `values`.
    pub fn new(values: bool) -> Self {
        Pairs {
            dx: AlignedVec::default(),
            dy: AlignedVec::default(),
            w: AlignedVec::default(),
            f: AlignedVec::default(),
            pos: Vec::new(),
            values,
        }
    }

    /// Is W computed?
    pub fn has_values(&self) -> bool {
        self.values
    }

    /// Heap memory of the pair data (bytes).
    pub fn heap_bytes(&self) -> usize {
        (self.dx.capacity() + self.dy.capacity() + self.w.capacity() + self.f.capacity()) * 8
            + self.pos.capacity() * 32
    }

    /// Evaluate `K` at every entry of `nl` for the current positions; in parallel when
    /// `parallel` (the results are the same).
    pub fn update<K: Kernel>(
        &mut self,
        nl: &NeighbourList,
        p: &Particles,
        domain: &Domain,
        parallel: bool,
    ) {
        let m = nl.n_slots();
        assert!(
            nl.n_particles() == p.len() && p.y.len() == p.len() && p.h.len() == p.len(),
            "neighbour list built for another particle set"
        );
        for v in [&mut self.dx, &mut self.dy, &mut self.f] {
            v.resize(m, 0.0);
        }
        self.w.resize(m, if self.values { 0.0 } else { f64::NAN });
        self.pos.resize(p.len(), Quad::default());
        crate::simd::for_chunks(&mut self.pos, |s, pos| {
            let r = s..s + pos.len();
            pack_positions(pos, &p.x[r.clone()], &p.y[r.clone()], &p.h[r]);
        });
        let uniform = p.uniform_inv_h();
        let pos = &self.pos[..];
        let n_groups = nl.n_groups();
        // Split the outputs at the tasks' group boundaries (the same serial or in parallel:
        // they decide which chunks are copied).
        let per = PAIR_TASK_GROUPS;
        let mut outs = Vec::with_capacity(n_groups.div_ceil(per));
        let (mut dx, mut dy, mut w, mut f) = (
            &mut self.dx[..],
            &mut self.dy[..],
            &mut self.w[..],
            &mut self.f[..],
        );
        let mut g = 0;
        while g < n_groups {
            let end = (g + per).min(n_groups);
            let len = nl.group(end - 1).0 + LANES * nl.group(end - 1).1 - nl.group(g).0;
            let (a, b) = std::mem::take(&mut dx).split_at_mut(len);
            let (c, d) = std::mem::take(&mut dy).split_at_mut(len);
            let (e, q) = std::mem::take(&mut w).split_at_mut(len);
            let (h, k) = std::mem::take(&mut f).split_at_mut(len);
            outs.push(Out {
                groups: g..end,
                dx: a,
                dy: c,
                w: e,
                f: h,
            });
            (dx, dy, w, f) = (b, d, q, k);
            g = end;
        }
        let values = self.values;
        let run = |o: Out| groups_any::<K>(nl, pos, domain, uniform, values, o);
        if parallel {
            outs.into_par_iter().for_each(run);
        } else {
            outs.into_iter().for_each(run);
        }
    }
}

dispatched! {
    fn pack_positions<>(pos: &mut [Quad], x: &[f64], y: &[f64], h: &[f64]) => pack_positions_for
}

/// pos[i] = [x_i, y_i, h_i, 0].
#[inline(always)]
fn pack_positions_for<L: Lanes>(_: L, pos: &mut [Quad], x: &[f64], y: &[f64], h: &[f64]) {
    let n = pos.len();
    let (x, y, h) = (&x[..n], &y[..n], &h[..n]);
    for (q, ((&x, &y), &h)) in pos.iter_mut().zip(x.iter().zip(y).zip(h)) {
        *q = Quad([x, y, h, 0.0]);
    }
}

dispatched! {
    fn groups_any<K: Kernel>(
        nl: &NeighbourList,
        pos: &[Quad],
        domain: &Domain,
        uniform_inv_h: Option<f64>,
        values: bool,
        o: Out,
    ) => groups
}

/// [`groups_with`], with W or without.
#[inline(always)]
fn groups<L: Lanes, K: Kernel>(
    l: L,
    nl: &NeighbourList,
    pos: &[Quad],
    domain: &Domain,
    uniform_inv_h: Option<f64>,
    values: bool,
    o: Out,
) {
    if values {
        groups_with::<L, K, true>(l, nl, pos, domain, uniform_inv_h, o)
    } else {
        groups_with::<L, K, false>(l, nl, pos, domain, uniform_inv_h, o)
    }
}

/// The entries of groups o.groups into o, a lane per row. A chunk (the k-th entries of a
/// group's rows) whose mirrors (j, i) all lie in this task takes their values (dx and dy
/// negated: the same bits as computing them); those mirrors are upper entries (i > j), whose
/// chunks are computed. So the computed chunks of each group go first, two at a time (two
/// independent chains of square root, kernel and division in flight), then the copies. W is
/// computed and stored when `V`.
#[inline(always)]
fn groups_with<L: Lanes, K: Kernel, const V: bool>(
    l: L,
    nl: &NeighbourList,
    pos: &[Quad],
    domain: &Domain,
    uniform_inv_h: Option<f64>,
    mut o: Out,
) {
    let base = nl.group(o.groups.start).0;
    let end = base + o.dx.len();
    assert!(
        [o.dy.len(), o.w.len(), o.f.len()] == [o.dx.len(); 3]
            && end <= nl.n_slots()
            && nl.mirror().len() == nl.n_slots()
            && nl.chunk_mirrored().len() * LANES == nl.n_slots()
            && pos.len() == nl.n_particles()
            && nl.n_rows() <= pos.len()
    );
    let mirror = nl.mirror();
    let copied_chunks = nl.copied_chunks();
    // This task's copied chunks (each with its four mirrors in base..end, as the list was
    // built for this split).
    let first = copied_chunks.partition_point(|&c| (c as usize) < base / LANES);
    let last = copied_chunks.partition_point(|&c| (c as usize) < end / LANES);
    let c = Computing::<L, K>::new(l, nl, pos, domain, uniform_inv_h);
    for g in o.groups.clone() {
        let (gs, glen) = nl.group(g);
        let rows = nl.group_rows(g);
        let last = rows.end - 1;
        let r = [
            rows.start,
            (rows.start + 1).min(last),
            (rows.start + 2).min(last),
            (rows.start + 3).min(last),
        ];
        let len = |l: usize| {
            if rows.start + l < rows.end {
                nl.row_len(rows.start + l).0
            } else {
                0
            }
        };
        let lens = [len(0), len(1), len(2), len(3)];
        let min_len = lens[0].min(lens[1]).min(lens[2]).min(lens[3]);
        // SAFETY: r[l] < n_rows <= pos.len() (asserted above).
        let row = unsafe {
            let [xi, yi, hi, _] = l.transpose4([
                pos.as_ptr().add(r[0]) as *const f64,
                pos.as_ptr().add(r[1]) as *const f64,
                pos.as_ptr().add(r[2]) as *const f64,
                pos.as_ptr().add(r[3]) as *const f64,
            ]);
            RowVectors {
                xi,
                yi,
                hi,
                lens,
                min_len,
            }
        };
        // The group's computed chunks, listed with the neighbour list: no test per chunk.
        let computed = nl.computed_chunks(g);
        let first_chunk = gs / LANES;
        let mut pairs = computed.chunks_exact(2);
        for two in &mut pairs {
            let (ka, kb) = (two[0] as usize - first_chunk, two[1] as usize - first_chunk);
            debug_assert!(ka < kb && kb < glen);
            // SAFETY: both chunks lie in this group (listed so), so in this task's slots.
            unsafe { c.two::<V>(&row, gs, ka, kb, base, &mut o) };
        }
        if let [k] = pairs.remainder() {
            let k = *k as usize - first_chunk;
            // SAFETY: as above.
            unsafe { c.two::<V>(&row, gs, k, k, base, &mut o) };
        }
    }
    let zero = l.zero();
    for &ch in &copied_chunks[first..last] {
        let e = LANES * ch as usize;
        // SAFETY: the chunk and its mirrors lie in base..end (as the list's copied chunks were
        // chosen). Each mirror is an upper entry (i > j) with no mirror of its own, so its
        // chunk was computed in the loop above (possibly in a later chunk of the same group).
        unsafe {
            let mp = mirror.as_ptr().add(e);
            let mc = [
                *mp as usize - base,
                *mp.add(1) as usize - base,
                *mp.add(2) as usize - base,
                *mp.add(3) as usize - base,
            ];
            let c = e - base;
            let dx = l.sub(zero, l.gather(o.dx.as_ptr(), mc));
            let dy = l.sub(zero, l.gather(o.dy.as_ptr(), mc));
            let f = l.gather(o.f.as_ptr(), mc);
            l.store(o.dx.as_mut_ptr().add(c), dx);
            l.store(o.dy.as_mut_ptr().add(c), dy);
            if V {
                l.store(o.w.as_mut_ptr().add(c), l.gather(o.w.as_ptr(), mc));
            }
            l.store(o.f.as_mut_ptr().add(c), f);
        }
    }
}

/// A group's rows as lanes: positions, smoothing lengths and real lengths.
struct RowVectors<L: Lanes> {
    xi: L::V,
    yi: L::V,
    hi: L::V,
    lens: [usize; 4],
    min_len: usize,
}

/// What computing a chunk needs.
struct Computing<'a, L: Lanes, K: Kernel> {
    l: L,
    nl: &'a NeighbourList,
    pos: &'a [Quad],
    uniform_inv_h: Option<f64>,
    width: L::V,
    half: L::V,
    neg_width: L::V,
    neg_half: L::V,
    /// The y period as lanes, when the domain is periodic in y.
    y_period: Option<[L::V; 4]>,
    k: K,
}

impl<'a, L: Lanes, K: Kernel> Computing<'a, L, K> {
    #[inline(always)]
    fn new(
        l: L,
        nl: &'a NeighbourList,
        pos: &'a [Quad],
        domain: &Domain,
        uniform_inv_h: Option<f64>,
    ) -> Self {
        Computing {
            l,
            nl,
            pos,
            uniform_inv_h,
            width: l.splat(domain.width),
            half: l.splat(0.5 * domain.width),
            neg_width: l.splat(-domain.width),
            neg_half: l.splat(-0.5 * domain.width),
            y_period: domain.periodic_y.then(|| {
                [
                    l.splat(domain.gap),
                    l.splat(0.5 * domain.gap),
                    l.splat(-domain.gap),
                    l.splat(-0.5 * domain.gap),
                ]
            }),
            k: K::default(),
        }
    }

    /// The separation and 1/h_ij of chunk k of a group starting at slot gs, padding lanes
    /// beyond every support.
    ///
    /// # Safety
    /// gs is a group's first slot and k < its length.
    #[inline(always)]
    unsafe fn geometry(&self, row: &RowVectors<L>, gs: usize, k: usize) -> (L::V, L::V, Lane<L>) {
        let (l, nl, pos) = (self.l, self.nl, self.pos);
        // SAFETY: the list's indices are below pos.len() (checked in `groups`).
        unsafe {
            let jp = nl.j().as_ptr().add(gs + LANES * k);
            let pj = |l: usize| pos.as_ptr().add(*jp.add(l) as usize) as *const f64;
            let [xj, yj, hj, _] = l.transpose4([pj(0), pj(1), pj(2), pj(3)]);
            let d = l.sub(row.xi, xj);
            // Minimum image, to the bit the value of Domain::wrap_dx: d - width, d + width or
            // d - 0.
            let zero = l.zero();
            let t = l.select_gt(
                d,
                self.half,
                self.width,
                l.select_gt(self.neg_half, d, self.neg_width, zero),
            );
            let mut dx = l.sub(d, t);
            if k >= row.min_len {
                // Padding entries lie beyond every kernel's support: W = f = 0.
                let mut a = l.to_array(dx);
                for (v, &n) in a.iter_mut().zip(&row.lens) {
                    if k >= n {
                        *v = PADDING_DX;
                    }
                }
                dx = l.of_array(a);
            }
            let inv = match self.uniform_inv_h {
                Some(v) => l.lane(l.splat(v)),
                None => {
                    let s = l.to_array(l.add(row.hi, hj));
                    l.lane(l.of_array([2.0 / s[0], 2.0 / s[1], 2.0 / s[2], 2.0 / s[3]]))
                }
            };
            let mut dy = l.sub(row.yi, yj);
            if let Some([period, half, neg_period, neg_half]) = self.y_period {
                // The same image in y, to the bit the value of Domain::wrap_dy.
                let t = l.select_gt(
                    dy,
                    half,
                    period,
                    l.select_gt(neg_half, dy, neg_period, zero),
                );
                dy = l.sub(dy, t);
            }
            (dx, dy, inv)
        }
    }

    /// Compute chunks ka and kb (possibly the same) of the group starting at slot gs into o
    /// (W only when `V`).
    ///
    /// # Safety
    /// The group lies in the task whose slots start at `base` and whose outputs are `o`.
    #[inline(always)]
    unsafe fn two<const V: bool>(
        &self,
        row: &RowVectors<L>,
        gs: usize,
        ka: usize,
        kb: usize,
        base: usize,
        o: &mut Out,
    ) {
        let l = self.l;
        unsafe {
            let (dxa, dya, inva) = self.geometry(row, gs, ka);
            let (dxb, dyb, invb) = self.geometry(row, gs, kb);
            // Both chunks side by side (eight lanes where the backend has them).
            let (dx, dy) = (l.join(dxa, dxb), l.join(dya, dyb));
            let r = (dx * dx + dy * dy).sqrt();
            let (w, f) = self.k.pair_r(r, l.join(inva.v, invb.v));
            let (fa, fb) = l.split(f);
            let (ca, cb) = (gs + LANES * ka - base, gs + LANES * kb - base);
            l.store(o.dx.as_mut_ptr().add(ca), dxa);
            l.store(o.dy.as_mut_ptr().add(ca), dya);
            l.store(o.f.as_mut_ptr().add(ca), fa);
            l.store(o.dx.as_mut_ptr().add(cb), dxb);
            l.store(o.dy.as_mut_ptr().add(cb), dyb);
            l.store(o.f.as_mut_ptr().add(cb), fb);
            if V {
                let (wa, wb) = l.split(w);
                l.store(o.w.as_mut_ptr().add(ca), wa);
                l.store(o.w.as_mut_ptr().add(cb), wb);
            }
        }
    }
}
