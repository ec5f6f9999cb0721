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
use crate::particles::Particles;
use crate::simd::{dispatch, Lanes};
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

/// The entries of rows o.rows into o.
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
    );
    let js = nl.j();
    for i in o.rows.clone() {
        let pi = pos[i];
        let (xi, yi, hi) = (L::splat(pi[0]), L::splat(pi[1]), L::splat(pi[2]));
        for e in nl.row_padded(i).step_by(4) {
            let c = e - base;
            let j = [
                js[e] as usize,
                js[e + 1] as usize,
                js[e + 2] as usize,
                js[e + 3] as usize,
            ];
            // SAFETY: j < pos.len() (the list's indices are below the particle count it was
            // built for, checked in `Pairs::update`); c + 4 <= o.dx.len() (rows are padded to
            // multiples of four and the slices cover o.rows, asserted above).
            unsafe {
                let [xj, yj, hj, _] = L::transpose4(j.map(|j| pos.as_ptr().add(j) as *const f64));
                let d = L::sub(xi, xj);
                // Minimum image, to the bit the value of Domain::wrap_dx: d - width, d + width
                // or d - 0.
                let t = L::select_gt(d, half, width, L::select_gt(neg_half, d, neg_width, zero));
                let pad = |l: usize| if j[l] == i { PADDING_DX } else { 0.0 };
                let dx = L::add(
                    L::sub(d, t),
                    L::from_array([pad(0), pad(1), pad(2), pad(3)]),
                );
                L::store(o.dx.as_mut_ptr().add(c), dx);
                L::store(o.dy.as_mut_ptr().add(c), L::sub(yi, yj));
                // 1/h_ij, in `w` until the kernel below.
                let inv = match uniform_inv_h {
                    Some(v) => L::splat(v),
                    None => {
                        let s = L::to_array(L::add(hi, hj));
                        L::from_array([2.0 / s[0], 2.0 / s[1], 2.0 / s[2], 2.0 / s[3]])
                    }
                };
                L::store(o.w.as_mut_ptr().add(c), inv);
            }
        }
    }
    // The kernel: contiguous, branch-free arithmetic, which the compiler vectorises.
    for (((dx, dy), w), f) in
        o.dx.iter()
            .zip(o.dy.iter())
            .zip(o.w.iter_mut())
            .zip(o.f.iter_mut())
    {
        let (wk, fk) = k.pair((dx * dx + dy * dy).sqrt(), *w);
        *w = wk;
        *f = fk;
    }
}
