//! Per-entry kernel data of the neighbour list, refreshed once per step by one pass over every
//! entry (i, j) of every row:
//!
//! - (dx, dy) = x_i - x_j, the minimum image in x (m);
//! - w = W(r_ij, h_ij) and f = (1/r) dW/dr at r_ij, with h_ij = (h_i + h_j) / 2, so that
//!   grad_i W_ij = (dx, dy) f.
//!
//! Each entry is computed on its own (the pair (j, i) of row j again, to the same bits: the
//! separation is exactly antisymmetric and h_ij symmetric), so the pass has no reduction and no
//! scatter: it runs on four lanes ([`crate::simd`]) and splits across threads by rows with
//! identical results. A padding entry (i, i) gets a separation beyond every kernel's support,
//! so its W and f are exact zeros.

use crate::domain::Domain;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::neighbours::NO_MIRROR;
use crate::particles::Particles;
use crate::simd::{dispatch, Lane, Lanes, Real};
use rayon::prelude::*;

/// Kernel data per neighbour-list entry (structure of arrays), padding included.
#[derive(Clone, Debug, Default)]
pub struct Pairs {
    pub dx: Vec<f64>,
    pub dy: Vec<f64>,
    /// W_ij (1/m^2).
    pub w: Vec<f64>,
    /// (1/r) dW/dr at r_ij (1/m^4): grad_i W_ij = (dx, dy) f.
    pub f: Vec<f64>,
    /// [x, y, h, 0] of every particle, packed for the pass.
    pos: Vec<[f64; 4]>,
}

/// The separation given to padding entries (m): beyond any support, so W = f = 0, and small
/// enough that its square is finite.
pub const PADDING_DX: f64 = 1e30;

/// Rows per parallel task.
const ROWS_PER_TASK: usize = 1024;

/// One task's rows and their slice of the outputs.
struct Out<'a> {
    rows: std::ops::Range<usize>,
    dx: &'a mut [f64],
    dy: &'a mut [f64],
    w: &'a mut [f64],
    f: &'a mut [f64],
}

impl Pairs {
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
        for v in [&mut self.dx, &mut self.dy, &mut self.w, &mut self.f] {
            v.resize(m, 0.0);
        }
        self.pos.clear();
        self.pos
            .extend((0..p.len()).map(|i| [p.x[i], p.y[i], p.h[i], 0.0]));
        let uniform = p.uniform_inv_h();
        let (pos, offs) = (&self.pos[..], nl.offsets());
        let n_rows = nl.n_rows();
        let tasks = if parallel {
            n_rows.div_ceil(ROWS_PER_TASK)
        } else {
            1
        };
        let per = n_rows.div_ceil(tasks.max(1)).max(1);
        // Split the outputs at row boundaries, one piece per task.
        let mut outs = Vec::with_capacity(tasks);
        let (mut dx, mut dy, mut w, mut f) = (
            &mut self.dx[..],
            &mut self.dy[..],
            &mut self.w[..],
            &mut self.f[..],
        );
        let mut r = 0;
        while r < n_rows {
            let end = (r + per).min(n_rows);
            let len = (offs[end] - offs[r]) as usize;
            let (a, b) = std::mem::take(&mut dx).split_at_mut(len);
            let (c, d) = std::mem::take(&mut dy).split_at_mut(len);
            let (e, g) = std::mem::take(&mut w).split_at_mut(len);
            let (h, k) = std::mem::take(&mut f).split_at_mut(len);
            outs.push(Out {
                rows: r..end,
                dx: a,
                dy: c,
                w: e,
                f: h,
            });
            (dx, dy, w, f) = (b, d, g, k);
            r = end;
        }
        let run = |o: Out| dispatch!(rows::<K>(nl, pos, domain, uniform, o));
        if parallel {
            outs.into_par_iter().for_each(run);
        } else {
            outs.into_iter().for_each(run);
        }
    }
}

/// The entries of rows o.rows into o. A chunk of four entries whose mirrors (j, i) all lie in
/// earlier rows of this task takes their values (dx and dy negated: the same bits as computing
/// them); the others are computed, the kernel on four lanes.
#[inline(always)]
fn rows<L: Lanes, K: Kernel>(
    nl: &NeighbourList,
    pos: &[[f64; 4]],
    domain: &Domain,
    uniform_inv_h: Option<f64>,
    o: Out,
) {
    let k = K::default();
    let (width, half) = (L::splat(domain.width), L::splat(0.5 * domain.width));
    let (zero, neg_width, neg_half) = (
        L::zero(),
        L::splat(-domain.width),
        L::splat(-0.5 * domain.width),
    );
    let base = nl.offsets()[o.rows.start] as usize;
    assert!(
        o.dx.len() == nl.offsets()[o.rows.end] as usize - base
            && [o.dy.len(), o.w.len(), o.f.len()] == [o.dx.len(); 3]
            && nl.mirror().len() == nl.n_slots()
    );
    let (js, mirror) = (nl.j(), nl.mirror());
    let inv_u = Lane::<L>(L::splat(uniform_inv_h.unwrap_or(0.0)));
    for i in o.rows.clone() {
        let pi = pos[i];
        let (xi, yi, hi) = (L::splat(pi[0]), L::splat(pi[1]), L::splat(pi[2]));
        let r = nl.row_padded(i);
        let pad_start = nl.row(i).end;
        for e in r.clone().step_by(4) {
            let c = e - base;
            // SAFETY: e + 4 <= r.end (rows are padded to multiples of four); j < pos.len()
            // (the list's indices are below the particle count it was built for, checked in
            // `Pairs::update`); c + 4 <= o.dx.len() (the slices cover o.rows, asserted above);
            // a mirror m >= base is an earlier slot of this task's slices.
            unsafe {
                let mp = mirror.as_ptr().add(e);
                let m = [*mp, *mp.add(1), *mp.add(2), *mp.add(3)];
                if m.iter().all(|&m| m != NO_MIRROR && m as usize >= base) {
                    let mc = m.map(|m| m as usize - base);
                    let g = |a: &[f64]| L::gather(a.as_ptr(), mc);
                    L::store(o.dx.as_mut_ptr().add(c), L::sub(zero, g(o.dx)));
                    L::store(o.dy.as_mut_ptr().add(c), L::sub(zero, g(o.dy)));
                    L::store(o.w.as_mut_ptr().add(c), g(o.w));
                    L::store(o.f.as_mut_ptr().add(c), g(o.f));
                    continue;
                }
                let jp = js.as_ptr().add(e);
                let j = [
                    *jp as usize,
                    *jp.add(1) as usize,
                    *jp.add(2) as usize,
                    *jp.add(3) as usize,
                ];
                let [xj, yj, hj, _] = L::transpose4(j.map(|j| pos.as_ptr().add(j) as *const f64));
                let d = L::sub(xi, xj);
                // Minimum image, to the bit the value of Domain::wrap_dx: d - width, d + width
                // or d - 0.
                let t = L::select_gt(d, half, width, L::select_gt(neg_half, d, neg_width, zero));
                let mut dx = L::sub(d, t);
                if e + 4 > pad_start {
                    // Padding entries (i, i) lie beyond every kernel's support: W = f = 0.
                    let mut a = L::to_array(dx);
                    for (l, v) in a.iter_mut().enumerate() {
                        if e + l >= pad_start {
                            *v = PADDING_DX;
                        }
                    }
                    dx = L::from_array(a);
                }
                let dy = L::sub(yi, yj);
                let inv = match uniform_inv_h {
                    Some(_) => inv_u,
                    None => {
                        let s = L::to_array(L::add(hi, hj));
                        Lane(L::from_array([
                            2.0 / s[0],
                            2.0 / s[1],
                            2.0 / s[2],
                            2.0 / s[3],
                        ]))
                    }
                };
                let r2 = L::add(L::mul(dx, dx), L::mul(dy, dy));
                let (w, f) = k.pair_r(Lane::<L>(r2).sqrt(), inv);
                L::store(o.dx.as_mut_ptr().add(c), dx);
                L::store(o.dy.as_mut_ptr().add(c), dy);
                L::store(o.w.as_mut_ptr().add(c), w.0);
                L::store(o.f.as_mut_ptr().add(c), f.0);
            }
        }
    }
}
