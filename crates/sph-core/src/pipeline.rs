//! The rates of one step, generic over the consistency correction `C` and the wall model `W`
//! and monomorphised per pair of them. Every stage is a gather: a row reads its neighbours and
//! writes only its own slots, in the neighbour list's fixed order, so the rows may be split
//! across threads without changing a bit.
//!
//! Stages (each a function below):
//! 1. density summation, if chosen: rho_i from the correction's value operator;
//! 2. volumes V = m / rho and the fluid's pressure from the equation of state (paper eq. 15);
//! 3. the wall takes its state from the fluid ([`WallModel::prepare`]);
//! 4. pass 1, every row: moments -> the correction's operator; velocity gradient and density rate;
//! 5. stress of every row (eq. 12-13);
//! 6. pass 2, every fluid row: div sigma / rho.
//!
//! A test may replace the fluid's pressure (before stage 3) and its stress (after stage 5) by
//! imposed fields ([`Imposed`]), to check the operators on exact linear fields along the path the
//! step runs.

use crate::correction::{Correction, Moments, Scheme};
use crate::neighbours::NeighbourList;
use crate::pairs::Pairs;
use crate::particles::Particles;
use crate::physics::eos::Eos;
use crate::physics::stress::{newtonian, Stress, VelocityGradient};
use crate::simd::{self, dispatch, Lanes};
use crate::wall::{StressFields, WallModel, WallPrep};
use rayon::prelude::*;

/// Fields a test imposes on the fluid particles in place of the ones the state implies.
#[derive(Default)]
pub struct Imposed<'a> {
    /// Pressure p(x, y) (Pa), in place of the equation of state's.
    pub pressure: Option<&'a dyn Fn(f64, f64) -> f64>,
    /// Total stress sigma(x, y) (Pa), in place of eq. 12-13's.
    pub stress: Option<&'a dyn Fn(f64, f64) -> Stress>,
}

/// The per-step buffers every scheme shares.
#[derive(Clone, Debug, Default)]
pub struct Buffers {
    /// V = m / rho of every particle (m^2).
    pub vol: Vec<f64>,
    /// Pressure of every particle (Pa).
    pub pres: Vec<f64>,
    /// sigma and sigma / rho^2 of every particle (the rows' slots are filled).
    pub stress: Vec<Stress>,
    pub s_rho2: Vec<Stress>,
    /// Per row: the velocity gradient, the density rate (fluid rows), the correction's
    /// condition number (0 for SPH) and whether the row fell back to SPH this step.
    pub grad: Vec<VelocityGradient>,
    pub drho: Vec<f64>,
    pub cond: Vec<f64>,
    pub fell_back: Vec<bool>,
    /// Per fluid row: div sigma / rho (pass 2, m/s^2).
    pub div: Vec<[f64; 2]>,
    /// Density of the wall particles as the wall model sets it.
    pub wall_rho: Vec<f64>,
    /// Scratch for density summation.
    pub rho_new: Vec<f64>,
    /// Per particle, packed for pass 1: [v_x, v_y, V, m].
    pub pack1: Vec<[f64; 4]>,
    /// Per particle, packed for pass 2: [s_xx, s_xy, s_yy, a] with s = sigma / rho^2 and a = m
    /// (eq. 14's form), or s = sigma and a = V (the corrected form).
    pub pack2: Vec<[f64; 4]>,
}

impl Buffers {
    pub fn new(n: usize, n_rows: usize, n_fluid: usize) -> Self {
        Buffers {
            vol: vec![0.0; n],
            pres: vec![0.0; n],
            stress: vec![Stress::default(); n],
            s_rho2: vec![Stress::default(); n],
            grad: vec![VelocityGradient::default(); n_rows],
            drho: vec![0.0; n_rows],
            cond: vec![0.0; n_rows],
            fell_back: vec![false; n_rows],
            div: vec![[0.0; 2]; n_fluid],
            wall_rho: vec![0.0; n - n_fluid],
            rho_new: vec![0.0; n_fluid],
            pack1: vec![[0.0; 4]; n],
            pack2: vec![[0.0; 4]; n],
        }
    }
}

/// The constants of the rates.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    pub eos: Eos,
    pub c2: f64,
    pub rho0: f64,
    /// Dynamic viscosity in the stress (0 when viscosity is a separate Laplacian term).
    pub mu: f64,
    pub cond_limit: f64,
    pub summation: bool,
    /// Split rows across threads.
    pub parallel: bool,
}

/// What the stages read.
pub struct Ctx<'a> {
    pub p: &'a mut Particles,
    pub nl: &'a NeighbourList,
    pub pairs: &'a Pairs,
    /// W(0, h_i) of every particle.
    pub w0: &'a [f64],
    pub params: Params,
    pub bufs: &'a mut Buffers,
}

/// The rates of a step, behind one object so that [`crate::System`] holds no type parameter.
pub trait Rates: Send {
    fn scheme(&self) -> Scheme;
    /// Stages 1-6 for the current positions and pair data.
    fn evaluate(&mut self, cx: Ctx, imposed: &Imposed);
    /// The wall model, for the rate terms that need what a wall shows.
    fn wall(&self) -> &dyn WallModel;
}

/// The rates for correction `C` and wall `W`.
pub struct Solver<C: Correction, W: WallModel> {
    pub wall: W,
    ops: Vec<C::Op>,
}

impl<C: Correction, W: WallModel> Solver<C, W> {
    pub fn new(wall: W, n_rows: usize) -> Self {
        Solver {
            wall,
            ops: vec![C::Op::default(); n_rows],
        }
    }
}

/// Rows per parallel task.
const ROWS_PER_TASK: usize = 1024;

/// Lengths the unchecked loads of the passes rely on: the pair data cover the padded list, and
/// every per-particle array covers every index of the list (its indices are below
/// `n_particles` by construction).
fn check_lengths(nl: &NeighbourList, pairs: &Pairs, p: &Particles, vol: &[f64]) {
    let (m, n) = (nl.n_slots(), nl.n_particles());
    assert!(
        [pairs.dx.len(), pairs.dy.len(), pairs.w.len(), pairs.f.len()] == [m; 4]
            && [p.len(), p.mass.len(), p.vx.len(), p.vy.len(), vol.len()] == [n; 5]
            && nl.offsets().last().is_none_or(|&o| o as usize == m),
        "pair data or particles out of step with the neighbour list"
    );
}

/// The pair data of the chunk of entries e..e + 4, lane l = entry e + l (a padding entry has
/// W = f = 0 and points at the row itself, so it adds exact zeros).
struct Chunk<L: Lanes> {
    j: [usize; 4],
    dx: L::V,
    dy: L::V,
    w: L::V,
    f: L::V,
}

/// Read the chunk at e, a multiple of four within a padded row.
///
/// # Safety
/// `check_lengths` passed for these `nl` and `pairs`.
#[inline(always)]
unsafe fn chunk<L: Lanes>(nl: &NeighbourList, pairs: &Pairs, e: usize) -> Chunk<L> {
    unsafe {
        let js = nl.j().as_ptr().add(e);
        Chunk {
            j: [
                *js as usize,
                *js.add(1) as usize,
                *js.add(2) as usize,
                *js.add(3) as usize,
            ],
            dx: L::load(pairs.dx.as_ptr().add(e)),
            dy: L::load(pairs.dy.as_ptr().add(e)),
            w: L::load(pairs.w.as_ptr().add(e)),
            f: L::load(pairs.f.as_ptr().add(e)),
        }
    }
}

/// Component k of the neighbours' stresses (`repr(C)`: xx, xy, yy), lane-wise.
///
/// # Safety
/// Every j < s.len().
#[inline(always)]
unsafe fn gather_stress<L: Lanes>(s: &[Stress], j: [usize; 4]) -> [L::V; 3] {
    let b = s.as_ptr() as *const f64;
    let t = [3 * j[0], 3 * j[1], 3 * j[2], 3 * j[3]];
    unsafe {
        [
            L::gather(b, t),
            L::gather(b.add(1), t),
            L::gather(b.add(2), t),
        ]
    }
}

impl<C: Correction, W: WallModel> Rates for Solver<C, W> {
    fn scheme(&self) -> Scheme {
        C::SCHEME
    }

    fn wall(&self) -> &dyn WallModel {
        &self.wall
    }

    fn evaluate(&mut self, cx: Ctx, imposed: &Imposed) {
        let Ctx {
            p,
            nl,
            pairs,
            w0,
            params,
            bufs,
        } = cx;
        let nf = p.n_fluid;
        if params.summation {
            density_summation::<C>(p, nl, pairs, w0, &params, bufs);
        }
        // Stage 2: the fluid's pressure.
        let (eos, c2, rho0) = (params.eos, params.c2, params.rho0);
        simd::wide(|| {
            for (pr, &r) in bufs.pres[..nf].iter_mut().zip(&p.rho[..nf]) {
                *pr = eos.pressure(r, c2, rho0);
            }
        });
        if let Some(f) = imposed.pressure {
            for i in 0..nf {
                bufs.pres[i] = f(p.x[i], p.y[i]);
            }
        }
        // Stage 3: the wall's state.
        {
            let mut prep = WallPrep {
                p,
                nl,
                pairs,
                wall_rho: &mut bufs.wall_rho,
                pres: &mut bufs.pres,
            };
            self.wall.prepare(&mut prep);
        }
        p.rho[nf..].copy_from_slice(&bufs.wall_rho);
        simd::wide(|| {
            let it = bufs.vol.iter_mut().zip(bufs.pack1.iter_mut());
            let src = p.mass.iter().zip(&p.rho).zip(p.vx.iter().zip(&p.vy));
            for ((v, k), ((&m, &r), (&vx, &vy))) in it.zip(src) {
                *v = m / r;
                *k = [vx, vy, *v, m];
            }
        });
        // Stage 4: pass 1.
        pass1::<C, W>(&self.wall, p, nl, pairs, w0, &params, bufs, &mut self.ops);
        // Stage 5: stress of every row (eq. 12-13), and what pass 2 reads of it.
        let n_rows = nl.n_rows();
        let mu = params.mu;
        for i in 0..n_rows {
            bufs.stress[i] = newtonian(&bufs.grad[i], bufs.pres[i], mu);
        }
        if let Some(f) = imposed.stress {
            for i in 0..nf {
                bufs.stress[i] = f(p.x[i], p.y[i]);
            }
        }
        simd::wide(|| {
            let it = bufs.s_rho2[..n_rows]
                .iter_mut()
                .zip(bufs.pack2[..n_rows].iter_mut());
            let src = bufs.stress[..n_rows]
                .iter()
                .zip(p.rho[..n_rows].iter().zip(&p.mass[..n_rows]))
                .zip(&bufs.vol[..n_rows]);
            for ((s2, k), ((s, (&r, &m)), &v)) in it.zip(src) {
                *s2 = s.scaled(1.0 / (r * r));
                let (t, a) = if C::SPH_FORMS { (*s2, m) } else { (*s, v) };
                *k = [t.xx, t.xy, t.yy, a];
            }
        });
        // Stage 6: pass 2.
        pass2::<C, W>(&self.wall, p, nl, pairs, &params, bufs, &self.ops);
    }
}

/// Stage 1: rho_i = the correction's value of the density from
/// b = (sum_j m_j W_ij with the self term, sum_j m_j grad_i W_ij), every fluid row (walls and
/// ghosts count with their mass). SPH and KGC: b_0 (Monaghan 1992, eq. 2.6); CSPM: b_0 over
/// sum_j V_j W_ij (Chen et al. 1999); FPM: eq. 22 solved for rho. V_j from the previous
/// densities; a row whose operator is unusable keeps b_0.
fn density_summation<C: Correction>(
    p: &mut Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    w0: &[f64],
    params: &Params,
    bufs: &mut Buffers,
) {
    let nf = p.n_fluid;
    let pp: &Particles = p;
    for (i, v) in bufs.vol.iter_mut().enumerate() {
        *v = pp.mass[i] / pp.rho[i];
    }
    let vol = &bufs.vol[..];
    check_lengths(nl, pairs, pp, vol);
    let lim = params.cond_limit;
    if params.parallel {
        bufs.rho_new
            .par_chunks_mut(ROWS_PER_TASK)
            .enumerate()
            .for_each(|(c, out)| {
                dispatch!(density_rows::<C>(
                    pp,
                    nl,
                    pairs,
                    vol,
                    w0,
                    lim,
                    c * ROWS_PER_TASK,
                    out
                ))
            });
    } else {
        let out = &mut bufs.rho_new[..];
        dispatch!(density_rows::<C>(pp, nl, pairs, vol, w0, lim, 0, out));
    }
    p.rho[..nf].copy_from_slice(&bufs.rho_new);
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn density_rows<L: Lanes, C: Correction>(
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    w0: &[f64],
    cond_limit: f64,
    first: usize,
    out: &mut [f64],
) {
    let corrected = C::A || C::VALUE;
    let z = L::zero();
    for (k, rho) in out.iter_mut().enumerate() {
        let i = first + k;
        let (mut b0, mut b1, mut b2) = (z, z, z);
        let (mut m00, mut m01x, mut m01y, mut m10x, mut m10y) = (z, z, z, z, z);
        let (mut axx, mut axy, mut ayy) = (z, z, z);
        for e in nl.row_padded(i).step_by(4) {
            // SAFETY: check_lengths passed (in density_summation).
            let (c, m, v) = unsafe {
                let c = chunk::<L>(nl, pairs, e);
                let m = L::gather(p.mass.as_ptr(), c.j);
                let v = L::gather(vol.as_ptr(), c.j);
                (c, m, v)
            };
            b0 = L::acc(b0, m, c.w);
            if corrected {
                let mf = L::mul(m, c.f);
                b1 = L::acc(b1, mf, c.dx);
                b2 = L::acc(b2, mf, c.dy);
                let om = L::mul(v, c.w);
                let vf = L::mul(v, c.f);
                let (gx, gy) = (L::mul(vf, c.dx), L::mul(vf, c.dy));
                m00 = L::add(m00, om);
                m01x = L::dec(m01x, om, c.dx);
                m01y = L::dec(m01y, om, c.dy);
                m10x = L::add(m10x, gx);
                m10y = L::add(m10y, gy);
                axx = L::dec(axx, gx, c.dx);
                axy = L::dec(axy, gx, c.dy);
                ayy = L::dec(ayy, gy, c.dy);
            }
        }
        let b = [p.mass[i] * w0[i] + L::sum(b0), L::sum(b1), L::sum(b2)];
        *rho = if corrected {
            let m = Moments {
                m00: w0[i] * vol[i] + L::sum(m00),
                m01: [L::sum(m01x), L::sum(m01y)],
                m10: [L::sum(m10x), L::sum(m10y)],
                a: [L::sum(axx), L::sum(axy), L::sum(ayy)],
            };
            match C::operator(&m, p.h[i], cond_limit) {
                Some((op, _)) => C::value(&op, &m, b),
                None => b[0],
            }
        } else {
            b[0]
        };
    }
}

/// Pass 1 of rows first.., one per output slot: the operator, velocity gradient and density
/// rate of each.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass1_rows<L: Lanes, C: Correction, W: WallModel>(
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    pack1: &[[f64; 4]],
    w0: &[f64],
    cond_limit: f64,
    first: usize,
    grad: &mut [VelocityGradient],
    drho: &mut [f64],
    cond: &mut [f64],
    fell_back: &mut [bool],
    ops: &mut [C::Op],
) {
    let nf = p.n_fluid;
    let z = L::zero();
    for k in 0..grad.len() {
        let i = first + k;
        let vi = if i < nf {
            (p.vx[i], p.vy[i])
        } else {
            wall.own_velocity(i)
        };
        let (vxi, vyi) = (L::splat(vi.0), L::splat(vi.1));
        let (mut sxx, mut sxy, mut syx, mut syy) = (z, z, z, z);
        let (mut tx, mut ty, mut cont) = (z, z, z);
        let (mut m00, mut m01x, mut m01y, mut m10x, mut m10y) = (z, z, z, z, z);
        let (mut axx, mut axy, mut ayy) = (z, z, z);
        let ws = nl.wall_start()[i] as usize;
        for e in nl.row_padded(i).step_by(4) {
            // SAFETY: check_lengths passed (in pass1); indices are below the particle count.
            let (c, v, m, vx, vy) = unsafe {
                let c = chunk::<L>(nl, pairs, e);
                let [vx, vy, v, m] =
                    L::transpose4(c.j.map(|j| pack1.as_ptr().add(j) as *const f64));
                // The neighbours' velocities as row i sees them (a padding lane's neighbour
                // is row i itself, whose weights are zero).
                let (vx, vy) = if e + 4 <= ws {
                    (vx, vy)
                } else {
                    let (mut ax, mut ay) = ([0.0; 4], [0.0; 4]);
                    for l in 0..4 {
                        let j = c.j[l];
                        (ax[l], ay[l]) = if j < nf || j == i {
                            (p.vx[j], p.vy[j])
                        } else {
                            wall.velocity(p, i, j, vi)
                        };
                    }
                    (L::from_array(ax), L::from_array(ay))
                };
                (c, v, m, vx, vy)
            };
            let vf = L::mul(v, c.f);
            let (gx, gy) = (L::mul(vf, c.dx), L::mul(vf, c.dy));
            let (dvx, dvy) = (L::sub(vx, vxi), L::sub(vy, vyi));
            sxx = L::acc(sxx, dvx, gx);
            sxy = L::acc(sxy, dvx, gy);
            syx = L::acc(syx, dvy, gx);
            syy = L::acc(syy, dvy, gy);
            if C::A {
                axx = L::dec(axx, gx, c.dx);
                axy = L::dec(axy, gx, c.dy);
                ayy = L::dec(ayy, gy, c.dy);
            }
            if C::VALUE {
                let om = L::mul(v, c.w);
                m00 = L::add(m00, om);
                m01x = L::dec(m01x, om, c.dx);
                m01y = L::dec(m01y, om, c.dy);
                m10x = L::add(m10x, gx);
                m10y = L::add(m10y, gy);
                tx = L::acc(tx, dvx, om);
                ty = L::acc(ty, dvy, om);
            }
            if C::SPH_FORMS {
                let dot = L::add(L::mul(dvx, c.dx), L::mul(dvy, c.dy));
                cont = L::acc(cont, L::mul(m, c.f), dot);
            }
        }
        let sx = [L::sum(sxx), L::sum(sxy)];
        let sy = [L::sum(syx), L::sum(syy)];
        let mo = Moments {
            // self term: x_ii = 0, grad W_ii = 0
            m00: if C::VALUE {
                w0[i] * vol[i] + L::sum(m00)
            } else {
                0.0
            },
            m01: [L::sum(m01x), L::sum(m01y)],
            m10: [L::sum(m10x), L::sum(m10y)],
            a: [L::sum(axx), L::sum(axy), L::sum(ayy)],
        };
        let to_grad = |gx: [f64; 2], gy: [f64; 2]| VelocityGradient {
            dvx_dx: gx[0],
            dvx_dy: gx[1],
            dvy_dx: gy[0],
            dvy_dy: gy[1],
        };
        match C::operator(&mo, p.h[i], cond_limit) {
            Some((op, c)) => {
                let g = to_grad(
                    C::gradient(&op, L::sum(tx), sx),
                    C::gradient(&op, L::sum(ty), sy),
                );
                drho[k] = if C::SPH_FORMS {
                    -L::sum(cont) // eq. 14
                } else {
                    -p.rho[i] * g.div() // eq. 11, D rho / Dt = -rho div v
                };
                (grad[k], cond[k], fell_back[k], ops[k]) = (g, c, false, op);
            }
            None => {
                // The documented fallback: conventional SPH for this row and step.
                let cont = sph_continuity(wall, p, nl, pairs, i, vi);
                grad[k] = to_grad(sx, sy);
                drho[k] = -cont;
                (cond[k], fell_back[k], ops[k]) = (f64::INFINITY, true, C::Op::default());
            }
        }
    }
}

/// sum_j m_j (v_j - v_i) . grad_i W_ij of row i (eq. 14's continuity sum, negated).
fn sph_continuity<W: WallModel>(
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    i: usize,
    vi: (f64, f64),
) -> f64 {
    let mut cont = 0.0;
    for e in nl.row(i) {
        let j = nl.j()[e] as usize;
        let vj = if j < p.n_fluid {
            (p.vx[j], p.vy[j])
        } else {
            wall.velocity(p, i, j, vi)
        };
        let (dvx, dvy) = (vj.0 - vi.0, vj.1 - vi.1);
        cont += p.mass[j] * pairs.f[e] * (dvx * pairs.dx[e] + dvy * pairs.dy[e]);
    }
    cont
}

#[allow(clippy::too_many_arguments)]
fn pass1<C: Correction, W: WallModel>(
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    w0: &[f64],
    params: &Params,
    bufs: &mut Buffers,
    ops: &mut [C::Op],
) {
    let (vol, pack1) = (&bufs.vol[..], &bufs.pack1[..]);
    check_lengths(nl, pairs, p, vol);
    assert_eq!(pack1.len(), p.len());
    let lim = params.cond_limit;
    if params.parallel {
        let t = ROWS_PER_TASK;
        bufs.grad
            .par_chunks_mut(t)
            .zip(bufs.drho.par_chunks_mut(t))
            .zip(bufs.cond.par_chunks_mut(t))
            .zip(bufs.fell_back.par_chunks_mut(t))
            .zip(ops.par_chunks_mut(t))
            .enumerate()
            .for_each(|(c, ((((g, d), co), fb), op))| {
                dispatch!(pass1_rows::<C, W>(
                    wall,
                    p,
                    nl,
                    pairs,
                    vol,
                    pack1,
                    w0,
                    lim,
                    c * t,
                    g,
                    d,
                    co,
                    fb,
                    op
                ))
            });
    } else {
        let (g, d, co, fb) = (
            &mut bufs.grad[..],
            &mut bufs.drho[..],
            &mut bufs.cond[..],
            &mut bufs.fell_back[..],
        );
        dispatch!(pass1_rows::<C, W>(
            wall, p, nl, pairs, vol, pack1, w0, lim, 0, g, d, co, fb, ops
        ));
    }
}

/// Pass 2 of fluid rows first.., one per output slot: div sigma / rho.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass2_rows<L: Lanes, C: Correction, W: WallModel>(
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    pack2: &[[f64; 4]],
    sf: &StressFields,
    ops: &[C::Op],
    fell_back: &[bool],
    first: usize,
    out: &mut [[f64; 2]],
) {
    let z = L::zero();
    for (k, o) in out.iter_mut().enumerate() {
        let i = first + k;
        let ws = nl.wall_start()[i] as usize;
        let sph = C::SPH_FORMS || fell_back[i];
        // sigma (corrected) or sigma / rho^2 (eq. 14) of the neighbours as row i sees them.
        let field = if sph { sf.s_rho2 } else { sf.stress };
        let si = field[i];
        let s_i = [L::splat(si.xx), L::splat(si.xy), L::splat(si.yy)];
        let (mut a0, mut a1, mut a2, mut a3, mut a4, mut a5) = (z, z, z, z, z, z);
        let (mut txx, mut txy, mut tyy) = (z, z, z);
        for e in nl.row_padded(i).step_by(4) {
            // SAFETY: check_lengths passed (in pass2); indices are below the particle count.
            let (c, sj, aux) = unsafe {
                let c = chunk::<L>(nl, pairs, e);
                if e + 4 <= ws && sph == C::SPH_FORMS {
                    // The packed [s, a] of fluid neighbours (the pack holds this row's form).
                    let [xx, xy, yy, a] =
                        L::transpose4(c.j.map(|j| pack2.as_ptr().add(j) as *const f64));
                    (c, [xx, xy, yy], a)
                } else {
                    let sj = if e + 4 <= ws {
                        gather_stress::<L>(field, c.j)
                    } else {
                        let mut a = [[0.0; 4]; 3];
                        for (l, &j) in c.j.iter().enumerate() {
                            let s = if j < p.n_fluid || j == i {
                                field[j]
                            } else if sph {
                                wall.s_rho2(p, i, j, sf)
                            } else {
                                wall.stress(p, i, j, sf)
                            };
                            (a[0][l], a[1][l], a[2][l]) = (s.xx, s.xy, s.yy);
                        }
                        [
                            L::from_array(a[0]),
                            L::from_array(a[1]),
                            L::from_array(a[2]),
                        ]
                    };
                    // m_j for eq. 14, V_j for the corrected form.
                    let aux = if sph {
                        L::gather(p.mass.as_ptr(), c.j)
                    } else {
                        L::gather(vol.as_ptr(), c.j)
                    };
                    (c, sj, aux)
                }
            };
            if sph {
                // Eq. 14: sum_j m_j (s_i + s_j) . grad_i W_ij with s = sigma / rho^2.
                let t = L::mul(aux, c.f);
                let (xx, xy, yy) = (
                    L::add(sj[0], s_i[0]),
                    L::add(sj[1], s_i[1]),
                    L::add(sj[2], s_i[2]),
                );
                a0 = L::acc(a0, t, L::add(L::mul(xx, c.dx), L::mul(xy, c.dy)));
                a1 = L::acc(a1, t, L::add(L::mul(xy, c.dx), L::mul(yy, c.dy)));
            } else {
                let vf = L::mul(aux, c.f);
                let (gx, gy) = (L::mul(vf, c.dx), L::mul(vf, c.dy));
                let (dxx, dxy, dyy) = (
                    L::sub(sj[0], s_i[0]),
                    L::sub(sj[1], s_i[1]),
                    L::sub(sj[2], s_i[2]),
                );
                a0 = L::acc(a0, dxx, gx);
                a1 = L::acc(a1, dxx, gy);
                a2 = L::acc(a2, dxy, gx);
                a3 = L::acc(a3, dxy, gy);
                a4 = L::acc(a4, dyy, gx);
                a5 = L::acc(a5, dyy, gy);
                if C::VALUE {
                    let om = L::mul(aux, c.w);
                    txx = L::acc(txx, dxx, om);
                    txy = L::acc(txy, dxy, om);
                    tyy = L::acc(tyy, dyy, om);
                }
            }
        }
        *o = if sph {
            [L::sum(a0), L::sum(a1)]
        } else {
            // Corrected: div sigma from the corrected gradients of sigma_xx, sigma_xy, sigma_yy.
            let op = &ops[i];
            let gxx = C::gradient(op, L::sum(txx), [L::sum(a0), L::sum(a1)]);
            let gxy = C::gradient(op, L::sum(txy), [L::sum(a2), L::sum(a3)]);
            let gyy = C::gradient(op, L::sum(tyy), [L::sum(a4), L::sum(a5)]);
            let rho = p.rho[i];
            [(gxx[0] + gxy[1]) / rho, (gxy[0] + gyy[1]) / rho]
        };
    }
}

fn pass2<C: Correction, W: WallModel>(
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    params: &Params,
    bufs: &mut Buffers,
    ops: &[C::Op],
) {
    let sf = StressFields {
        stress: &bufs.stress,
        s_rho2: &bufs.s_rho2,
        pres: &bufs.pres,
    };
    let (vol, fb, pack2) = (&bufs.vol[..], &bufs.fell_back[..], &bufs.pack2[..]);
    check_lengths(nl, pairs, p, vol);
    assert_eq!(pack2.len(), p.len());
    assert!(bufs.stress.len() == p.len() && bufs.s_rho2.len() == p.len());
    if params.parallel {
        let t = ROWS_PER_TASK;
        bufs.div.par_chunks_mut(t).enumerate().for_each(|(c, out)| {
            dispatch!(pass2_rows::<C, W>(
                wall,
                p,
                nl,
                pairs,
                vol,
                pack2,
                &sf,
                ops,
                fb,
                c * t,
                out
            ))
        });
    } else {
        let out = &mut bufs.div[..];
        dispatch!(pass2_rows::<C, W>(
            wall, p, nl, pairs, vol, pack2, &sf, ops, fb, 0, out
        ));
    }
}
