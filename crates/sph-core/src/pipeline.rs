//! The rates of one step, generic over the consistency correction `C` and the wall model `W`
//! and monomorphised per pair of them. Every stage is a gather: a row reads its neighbours and
//! writes only its own slots, in the neighbour list's fixed order, so the rows may be split
//! across threads without changing a bit.
//!
//! Stages (each a function below):
//! 1. density summation, if chosen: rho_i from the correction's value operator;
//! 2. the fluid's pressure from the equation of state (paper eq. 15);
//! 3. the wall takes its state from the fluid ([`WallModel::prepare`]); then the volumes
//!    V = m / rho of every particle;
//! 4. pass 1, every row: moments -> the correction's operator; velocity gradient and density rate;
//! 5. stress of every row (eq. 12-13);
//! 6. pass 2, every fluid row: div sigma / rho.
//!
//! A test may replace the fluid's pressure (before stage 3) and its stress (after stage 5) by
//! imposed fields ([`Imposed`]), to check the operators on exact linear fields along the path the
//! step runs.

use crate::correction::{Correction, Moments, Moments4, Scheme};
use crate::neighbours::{NeighbourList, LANES};
use crate::pairs::Pairs;
use crate::particles::Particles;
use crate::physics::eos::Eos;
use crate::physics::stress::{newtonian, Stress, VelocityGradient};
use crate::simd::{self, dispatched, Lanes, Quad};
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
    pub pack1: Vec<Quad>,
    /// Per particle, packed for pass 2: [s_xx, s_xy, s_yy, a] with s = sigma / rho^2 and a = m
    /// (eq. 14's form), or s = sigma and a = V (the corrected form).
    pub pack2: Vec<Quad>,
}

impl Buffers {
    /// Heap memory of the buffers (bytes).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        [
            &self.vol,
            &self.pres,
            &self.drho,
            &self.cond,
            &self.wall_rho,
            &self.rho_new,
        ]
        .iter()
        .map(|v| v.capacity() * 8)
        .sum::<usize>()
            + (self.stress.capacity() + self.s_rho2.capacity()) * size_of::<Stress>()
            + self.grad.capacity() * size_of::<VelocityGradient>()
            + self.fell_back.capacity()
            + self.div.capacity() * 16
            + (self.pack1.capacity() + self.pack2.capacity()) * 32
    }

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
            pack1: vec![Quad::default(); n],
            pack2: vec![Quad::default(); n],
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
    /// The corrected schemes' pressure gradient in the conservative form of SPH
    /// ([`crate::terms::pressure_gradient`]).
    pub conservative_pressure: bool,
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

/// The rates of a step, behind one object so that the system holds no type parameter.
pub trait Rates: Send {
    fn scheme(&self) -> Scheme;
    /// Stages 1-6 for the current positions and pair data.
    fn evaluate(&mut self, cx: Ctx, imposed: &Imposed);
    /// The wall model, for the rate terms that need what a wall shows.
    fn wall(&self) -> &dyn WallModel;
    /// Heap memory of the per-row operators (bytes).
    fn heap_bytes(&self) -> usize;
    /// Do the stages read W (the value row, or the wall's `prepare`), beyond density
    /// summation's?
    fn reads_kernel_values(&self) -> bool;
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

/// Lengths the unchecked loads of the passes rely on: the pair data cover the list's slots,
/// and every per-particle array covers every index of the list (its indices are below
/// `n_particles` by construction).
fn check_lengths(nl: &NeighbourList, pairs: &Pairs, p: &Particles, vol: &[f64]) {
    let (m, n) = (nl.n_slots(), nl.n_particles());
    assert!(
        [pairs.dx.len(), pairs.dy.len(), pairs.w.len(), pairs.f.len()] == [m; 4]
            && [p.len(), p.mass.len(), p.vx.len(), p.vy.len(), vol.len()] == [n; 5],
        "pair data or particles out of step with the neighbour list"
    );
}

/// The pair data of the chunk at slot e: the k-th entries of a group's four rows, lane l =
/// row 4 g + l (a padding entry has W = f = 0, so it adds exact zeros).
struct Chunk<L: Lanes> {
    j: [usize; 4],
    dx: L::V,
    dy: L::V,
    w: L::V,
    f: L::V,
}

/// Read the chunk at slot e.
///
/// # Safety
/// `check_lengths` passed for these `nl` and `pairs`, and e is a chunk of a group.
#[inline(always)]
unsafe fn chunk<L: Lanes>(l: L, nl: &NeighbourList, pairs: &Pairs, e: usize) -> Chunk<L> {
    unsafe {
        let js = nl.j().as_ptr().add(e);
        Chunk {
            j: [
                *js as usize,
                *js.add(1) as usize,
                *js.add(2) as usize,
                *js.add(3) as usize,
            ],
            dx: l.load(pairs.dx.as_ptr().add(e)),
            dy: l.load(pairs.dy.as_ptr().add(e)),
            w: l.load(pairs.w.as_ptr().add(e)),
            f: l.load(pairs.f.as_ptr().add(e)),
        }
    }
}

/// `f(start, a_chunk, b_chunk)` over `a` and `b` cut alike: across threads in chunks when
/// `parallel`, else the whole at once. For element-wise loops (a `dispatched!` body, compiled
/// for the CPU's widest instruction set), so the split changes nothing.
fn for_each2<A: Send, B: Send>(
    parallel: bool,
    a: &mut [A],
    b: &mut [B],
    f: impl Fn(usize, &mut [A], &mut [B]) + Sync,
) {
    const CHUNK: usize = 4096;
    if parallel {
        a.par_chunks_mut(CHUNK)
            .zip(b.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (a, b))| f(c * CHUNK, a, b));
    } else {
        f(0, a, b);
    }
}

dispatched! {
    fn pressures<>(pres: &mut [f64], rho: &[f64], eos: Eos, c2: f64, rho0: f64) => pressures_for
}

/// The equation of state at every density (eq. 15).
#[inline(always)]
fn pressures_for<L: Lanes>(_: L, pres: &mut [f64], rho: &[f64], eos: Eos, c2: f64, rho0: f64) {
    let rho = &rho[..pres.len()];
    match eos {
        Eos::Linear => {
            for (pr, &r) in pres.iter_mut().zip(rho) {
                *pr = Eos::Linear.pressure(r, c2, rho0);
            }
        }
        Eos::Offset => {
            for (pr, &r) in pres.iter_mut().zip(rho) {
                *pr = Eos::Offset.pressure(r, c2, rho0);
            }
        }
    }
}

dispatched! {
    fn volumes<>(
        vol: &mut [f64],
        pack1: &mut [Quad],
        mass: &[f64],
        rho: &[f64],
        vx: &[f64],
        vy: &[f64],
    ) => volumes_for
}

/// V = m / rho, and pass 1's record [v_x, v_y, V, m].
#[inline(always)]
fn volumes_for<L: Lanes>(
    _: L,
    vol: &mut [f64],
    pack1: &mut [Quad],
    mass: &[f64],
    rho: &[f64],
    vx: &[f64],
    vy: &[f64],
) {
    let n = vol.len();
    let (pack1, mass, rho, vx, vy) = (&mut pack1[..n], &mass[..n], &rho[..n], &vx[..n], &vy[..n]);
    for ((v, k), ((&m, &r), (&vx, &vy))) in vol
        .iter_mut()
        .zip(pack1.iter_mut())
        .zip(mass.iter().zip(rho).zip(vx.iter().zip(vy)))
    {
        *v = m / r;
        *k = Quad([vx, vy, *v, m]);
    }
}

dispatched! {
    fn stresses<>(stress: &mut [Stress], grad: &[VelocityGradient], pres: &[f64], mu: f64)
        => stresses_for
}

/// Eq. 12-13 at every row.
#[inline(always)]
fn stresses_for<L: Lanes>(
    _: L,
    stress: &mut [Stress],
    grad: &[VelocityGradient],
    pres: &[f64],
    mu: f64,
) {
    let n = stress.len();
    let (grad, pres) = (&grad[..n], &pres[..n]);
    for ((s, g), &p) in stress.iter_mut().zip(grad).zip(pres) {
        *s = newtonian(g, p, mu);
    }
}

dispatched! {
    fn pack_stress<>(
        s_rho2: &mut [Stress],
        pack2: &mut [Quad],
        stress: &[Stress],
        rho: &[f64],
        mass: &[f64],
        vol: &[f64],
        sph_forms: bool,
    ) => pack_stress_for
}

/// sigma / rho^2, and pass 2's record: [sigma / rho^2, m] for eq. 14's form, [sigma, V] for
/// the corrected one.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pack_stress_for<L: Lanes>(
    _: L,
    s_rho2: &mut [Stress],
    pack2: &mut [Quad],
    stress: &[Stress],
    rho: &[f64],
    mass: &[f64],
    vol: &[f64],
    sph_forms: bool,
) {
    let n = s_rho2.len();
    let (pack2, stress, rho, mass, vol) = (
        &mut pack2[..n],
        &stress[..n],
        &rho[..n],
        &mass[..n],
        &vol[..n],
    );
    let items = s_rho2
        .iter_mut()
        .zip(pack2.iter_mut())
        .zip(stress.iter().zip(rho));
    if sph_forms {
        for (((s2, k), (st, &r)), &m) in items.zip(mass) {
            *s2 = st.scaled(1.0 / (r * r));
            *k = Quad([s2.xx, s2.xy, s2.yy, m]);
        }
    } else {
        for (((s2, k), (st, &r)), &v) in items.zip(vol) {
            *s2 = st.scaled(1.0 / (r * r));
            *k = Quad([st.xx, st.xy, st.yy, v]);
        }
    }
}

/// Groups of rows per parallel task.
const GROUPS_PER_TASK: usize = 256;

/// Run `f(first_group, rows_of_outputs...)` over the groups, split across threads when
/// `parallel`: the outputs are per-row slices, cut at group boundaries.
macro_rules! over_groups {
    ($parallel:expr, ($($out:expr),+), |$g0:ident, ($($o:ident),+)| $body:expr) => {{
        let t = GROUPS_PER_TASK * LANES;
        if $parallel {
            over_groups!(@zip t, $($out),+)
                .enumerate()
                .for_each(|(c, over_groups!(@pat $($o),+))| {
                    let $g0 = c * GROUPS_PER_TASK;
                    $body
                });
        } else {
            let $g0 = 0;
            #[allow(unused_parens)]
            let ($($o),+) = ($(&mut $out[..]),+);
            $body
        }
    }};
    (@zip $t:ident, $a:expr) => { $a.par_chunks_mut($t) };
    (@zip $t:ident, $a:expr, $($rest:expr),+) => { $a.par_chunks_mut($t).zip(over_groups!(@zip $t, $($rest),+)) };
    (@pat $a:ident) => { $a };
    (@pat $a:ident, $($rest:ident),+) => { ($a, over_groups!(@pat $($rest),+)) };
}

impl<C: Correction, W: WallModel> Rates for Solver<C, W> {
    fn scheme(&self) -> Scheme {
        C::SCHEME
    }

    fn wall(&self) -> &dyn WallModel {
        &self.wall
    }

    fn heap_bytes(&self) -> usize {
        self.ops.capacity() * std::mem::size_of::<C::Op>()
    }

    fn reads_kernel_values(&self) -> bool {
        C::VALUE || self.wall.reads_kernel_values()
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
        let rho = &p.rho[..nf];
        simd::for_chunks(&mut bufs.pres[..nf], |s, pres| {
            pressures(pres, &rho[s..], eos, c2, rho0)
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
        {
            let pp: &Particles = p;
            for_each2(
                params.parallel,
                &mut bufs.vol,
                &mut bufs.pack1,
                |s, v, k| {
                    let r = s..s + v.len();
                    volumes(
                        v,
                        k,
                        &pp.mass[r.clone()],
                        &pp.rho[r.clone()],
                        &pp.vx[r.clone()],
                        &pp.vy[r],
                    )
                },
            );
        }
        // Stage 4: pass 1.
        pass1::<C, W>(&self.wall, p, nl, pairs, w0, &params, bufs, &mut self.ops);
        // Stage 5: stress of every row (eq. 12-13), and what pass 2 reads of it.
        let n_rows = nl.n_rows();
        let mu = params.mu;
        {
            let pres = &bufs.pres;
            for_each2(
                params.parallel,
                &mut bufs.stress[..n_rows],
                &mut bufs.grad[..n_rows],
                |s, st, g| stresses(st, g, &pres[s..s + st.len()], mu),
            );
        }
        if let Some(f) = imposed.stress {
            for i in 0..nf {
                bufs.stress[i] = f(p.x[i], p.y[i]);
            }
        }
        {
            let (stress, vol, pp) = (&bufs.stress, &bufs.vol, &*p);
            let (s2, k2) = (&mut bufs.s_rho2[..n_rows], &mut bufs.pack2[..n_rows]);
            for_each2(params.parallel, s2, k2, |s, s2, k| {
                let r = s..s + s2.len();
                pack_stress(
                    s2,
                    k,
                    &stress[r.clone()],
                    &pp.rho[r.clone()],
                    &pp.mass[r.clone()],
                    &vol[r],
                    C::SPH_FORMS,
                )
            });
        }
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
    over_groups!(
        params.parallel,
        (bufs.rho_new),
        |g0, (out)| density_any::<C>(pp, nl, pairs, vol, w0, lim, g0, out)
    );
    p.rho[..nf].copy_from_slice(&bufs.rho_new);
}

dispatched! {
    fn density_any<C: Correction>(
        p: &Particles,
        nl: &NeighbourList,
        pairs: &Pairs,
        vol: &[f64],
        w0: &[f64],
        cond_limit: f64,
        g0: usize,
        out: &mut [f64],
    ) => density_groups
}

dispatched! {
    fn pass1_any<C: Correction, W: WallModel>(
        wall: &W,
        p: &Particles,
        nl: &NeighbourList,
        pairs: &Pairs,
        vol: &[f64],
        pack1: &[Quad],
        w0: &[f64],
        cond_limit: f64,
        g0: usize,
        grad: &mut [VelocityGradient],
        drho: &mut [f64],
        cond: &mut [f64],
        fell_back: &mut [bool],
        ops: &mut [C::Op],
    ) => pass1_groups
}

dispatched! {
    fn pass2_any<C: Correction, W: WallModel>(
        wall: &W,
        p: &Particles,
        nl: &NeighbourList,
        pairs: &Pairs,
        vol: &[f64],
        pack2: &[Quad],
        sf: &StressFields,
        ops: &[C::Op],
        fell_back: &[bool],
        g0: usize,
        out: &mut [[f64; 2]],
    ) => pass2_groups
}

/// The rows of a group as lanes: their indices (a missing row of a last group takes the
/// group's last row) and how many there are.
#[inline(always)]
fn lanes_of(nl: &NeighbourList, g: usize) -> ([usize; 4], usize) {
    let rows = nl.group_rows(g);
    (
        [0, 1, 2, 3].map(|l| (rows.start + l).min(rows.end - 1)),
        rows.len(),
    )
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn density_groups<L: Lanes, C: Correction>(
    l: L,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    w0: &[f64],
    cond_limit: f64,
    g0: usize,
    out: &mut [f64],
) {
    let corrected = C::VALUE_CORRECTED;
    let z = l.zero();
    let first_row = LANES * g0;
    let n_groups = out.len().div_ceil(LANES);
    for g in g0..g0 + n_groups {
        let (r, nr) = lanes_of(nl, g);
        let nr = nr.min(out.len() + first_row - LANES * g);
        let (gs, glen) = nl.group(g);
        let (mut b0, mut b1, mut b2) = (z, z, z);
        let (mut m00, mut m01x, mut m01y, mut m10x, mut m10y) = (z, z, z, z, z);
        let (mut axx, mut axy, mut ayy) = (z, z, z);
        for k in 0..glen {
            // SAFETY: check_lengths passed (in density_summation).
            let (c, m, v) = unsafe {
                let c = chunk(l, nl, pairs, gs + LANES * k);
                let m = l.gather(p.mass.as_ptr(), c.j);
                let v = l.gather(vol.as_ptr(), c.j);
                (c, m, v)
            };
            b0 = l.acc(b0, m, c.w);
            if corrected {
                let mf = l.mul(m, c.f);
                b1 = l.acc(b1, mf, c.dx);
                b2 = l.acc(b2, mf, c.dy);
                let om = l.mul(v, c.w);
                let vf = l.mul(v, c.f);
                let (gx, gy) = (l.mul(vf, c.dx), l.mul(vf, c.dy));
                m00 = l.add(m00, om);
                m01x = l.dec(m01x, om, c.dx);
                m01y = l.dec(m01y, om, c.dy);
                m10x = l.add(m10x, gx);
                m10y = l.add(m10y, gy);
                axx = l.dec(axx, gx, c.dx);
                axy = l.dec(axy, gx, c.dy);
                ayy = l.dec(ayy, gy, c.dy);
            }
        }
        let a = |v: L::V| l.to_array(v);
        let (b0, b1, b2) = (a(b0), a(b1), a(b2));
        let (m00, m01x, m01y, m10x, m10y) = (a(m00), a(m01x), a(m01y), a(m10x), a(m10y));
        let (axx, axy, ayy) = (a(axx), a(axy), a(ayy));
        for l in 0..nr {
            let i = r[l];
            let b = [p.mass[i] * w0[i] + b0[l], b1[l], b2[l]];
            out[i - first_row] = if corrected {
                let m = Moments {
                    m00: w0[i] * vol[i] + m00[l],
                    m01: [m01x[l], m01y[l]],
                    m10: [m10x[l], m10y[l]],
                    a: [axx[l], axy[l], ayy[l]],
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
}

/// How many of group g's glen chunks lead with neighbours that are all fluid, or walls read
/// as the fluid is (all of them when `walls_as_fluid`): the passes take those without a
/// per-lane test, in a loop of their own.
#[inline(always)]
fn fluid_chunks<W: WallModel>(
    nl: &NeighbourList,
    g: usize,
    glen: usize,
    walls_as_fluid: bool,
) -> usize {
    if !W::present() || walls_as_fluid {
        glen
    } else {
        (nl.group_wall_k()[g] as usize).min(glen)
    }
}

/// Pass 1 of the groups from g0 on, one output slot per row: the operator, velocity gradient
/// and density rate of each row, a lane per row.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass1_groups<L: Lanes, C: Correction, W: WallModel>(
    l: L,
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    pack1: &[Quad],
    w0: &[f64],
    cond_limit: f64,
    g0: usize,
    grad: &mut [VelocityGradient],
    drho: &mut [f64],
    cond: &mut [f64],
    fell_back: &mut [bool],
    ops: &mut [C::Op],
) {
    let nf = p.n_fluid;
    let z = l.zero();
    let first_row = LANES * g0;
    let n_groups = grad.len().div_ceil(LANES);
    // Walls that show their own velocities are read as the fluid is.
    let own_velocity = W::present() && wall.shows_own_velocity();
    for g in g0..g0 + n_groups {
        let (r, nr) = lanes_of(nl, g);
        let (gs, glen) = nl.group(g);
        let vi = r.map(|i| {
            if i < nf {
                (p.vx[i], p.vy[i])
            } else {
                wall.own_velocity(i)
            }
        });
        let vxi = l.of_array(vi.map(|v| v.0));
        let vyi = l.of_array(vi.map(|v| v.1));
        let (mut sxx, mut sxy, mut syx, mut syy) = (z, z, z, z);
        let (mut tx, mut ty, mut cont) = (z, z, z);
        let (mut m00, mut m01x, mut m01y, mut m10x, mut m10y) = (z, z, z, z, z);
        let (mut axx, mut axy, mut ayy) = (z, z, z);
        let fluid_k = fluid_chunks::<W>(nl, g, glen, own_velocity);
        macro_rules! chunk_body {
            ($k:ident, $walls_as_fluid:expr) => {{
                let k = $k;
                const WALLS_AS_FLUID: bool = $walls_as_fluid;
                let e = gs + LANES * k;
                // SAFETY: check_lengths passed (in pass1); indices are below the particle count.
                let (c, v, m, vx, vy) = unsafe {
                    let c = chunk(l, nl, pairs, e);
                    let [vx, vy, v, m] =
                        l.transpose4(c.j.map(|j| pack1.as_ptr().add(j) as *const f64));
                    // The neighbours' velocities as each row sees them (a padding entry points at
                    // a row of the group and has zero weights).
                    let (vx, vy) = if WALLS_AS_FLUID {
                        (vx, vy)
                    } else {
                        let (mut ax, mut ay) = (l.to_array(vx), l.to_array(vy));
                        for l in 0..nr {
                            let j = c.j[l];
                            if j >= nf && k < nl.row_len(r[l]).0 {
                                (ax[l], ay[l]) = wall.velocity(p, r[l], j, vi[l]);
                            }
                        }
                        (l.of_array(ax), l.of_array(ay))
                    };
                    (c, v, m, vx, vy)
                };
                let vf = l.mul(v, c.f);
                let (gx, gy) = (l.mul(vf, c.dx), l.mul(vf, c.dy));
                let (dvx, dvy) = (l.sub(vx, vxi), l.sub(vy, vyi));
                sxx = l.acc(sxx, dvx, gx);
                sxy = l.acc(sxy, dvx, gy);
                syx = l.acc(syx, dvy, gx);
                syy = l.acc(syy, dvy, gy);
                if C::A {
                    axx = l.dec(axx, gx, c.dx);
                    if C::A_XY {
                        axy = l.dec(axy, gx, c.dy);
                    }
                    ayy = l.dec(ayy, gy, c.dy);
                }
                if C::VALUE {
                    let om = l.mul(v, c.w);
                    m00 = l.add(m00, om);
                    m01x = l.dec(m01x, om, c.dx);
                    m01y = l.dec(m01y, om, c.dy);
                    m10x = l.add(m10x, gx);
                    m10y = l.add(m10y, gy);
                    tx = l.acc(tx, dvx, om);
                    ty = l.acc(ty, dvy, om);
                }
                if C::SPH_FORMS {
                    let dot = l.add(l.mul(dvx, c.dx), l.mul(dvy, c.dy));
                    cont = l.acc(cont, l.mul(m, c.f), dot);
                }
            }};
        }
        for k in 0..fluid_k {
            chunk_body!(k, true);
        }
        for k in fluid_k..glen {
            chunk_body!(k, false);
        }
        let a = |v: L::V| l.to_array(v);
        let (sxx, sxy, syx, syy) = (a(sxx), a(sxy), a(syx), a(syy));
        let (tx, ty, cont) = (a(tx), a(ty), a(cont));
        let (m00, m01x, m01y, m10x, m10y) = (a(m00), a(m01x), a(m01y), a(m10x), a(m10y));
        let (axx, axy, ayy) = (a(axx), a(axy), a(ayy));
        let mo = Moments4 {
            // self term: x_ii = 0, grad W_ii = 0
            m00: if C::VALUE {
                let s = |l: usize| w0[r[l]] * vol[r[l]] + m00[l];
                [s(0), s(1), s(2), s(3)]
            } else {
                [0.0; 4]
            },
            m01: [m01x, m01y],
            m10: [m10x, m10y],
            a: [axx, axy, ayy],
        };
        let operators = C::operators4(&mo, r.map(|i| p.h[i]), cond_limit);
        for l in 0..nr {
            let i = r[l];
            let k = i - first_row;
            let sx = [sxx[l], sxy[l]];
            let sy = [syx[l], syy[l]];
            let to_grad = |gx: [f64; 2], gy: [f64; 2]| VelocityGradient {
                dvx_dx: gx[0],
                dvx_dy: gx[1],
                dvy_dx: gy[0],
                dvy_dy: gy[1],
            };
            match operators[l] {
                Some((op, c)) => {
                    let gr = to_grad(C::gradient(&op, tx[l], sx), C::gradient(&op, ty[l], sy));
                    drho[k] = if C::SPH_FORMS {
                        -cont[l] // eq. 14
                    } else {
                        -p.rho[i] * gr.div() // eq. 11, D rho / Dt = -rho div v
                    };
                    (grad[k], cond[k], fell_back[k], ops[k]) = (gr, c, false, op);
                }
                None => {
                    // The documented fallback: conventional SPH for this row and step.
                    let cont = sph_continuity(wall, p, nl, pairs, i, vi[l]);
                    grad[k] = to_grad(sx, sy);
                    drho[k] = -cont;
                    (cond[k], fell_back[k], ops[k]) = (f64::INFINITY, true, C::Op::default());
                }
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
        let vj = if !W::present() || j < p.n_fluid {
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
    over_groups!(
        params.parallel,
        (bufs.grad, bufs.drho, bufs.cond, bufs.fell_back, ops),
        |g0, (gr, dr, co, fb, op)| {
            pass1_any::<C, W>(
                wall, p, nl, pairs, vol, pack1, w0, lim, g0, gr, dr, co, fb, op,
            )
        }
    );
}

/// The corrected form's sums of one row, entry by entry: for each stress component c
/// (xx, xy, yy) and its difference d_c = sigma_j - sigma_i, s_c = sum_j d_c V_j grad_i W_ij and
/// t_c = sum_j d_c V_j W_ij (the latter read by the schemes with a value row, FPM).
#[derive(Default)]
struct CorrectedSums {
    s: [[f64; 2]; 3],
    t: [f64; 3],
}

impl CorrectedSums {
    /// Add entry j: the differences d, V_j grad_i W_ij = (gx, gy) and V_j W_ij = om.
    #[inline(always)]
    fn add(&mut self, d: [f64; 3], gx: f64, gy: f64, om: f64) {
        for (c, d) in d.into_iter().enumerate() {
            self.s[c][0] += d * gx;
            self.s[c][1] += d * gy;
            self.t[c] += d * om;
        }
    }

    /// div sigma / rho from the corrected gradients of the three components.
    #[inline(always)]
    fn div<C: Correction>(&self, op: &C::Op, rho: f64) -> [f64; 2] {
        corrected_div::<C>(op, self.t, self.s, rho)
    }
}

/// div sigma / rho from the sums of the three stress components (xx, xy, yy): each one's
/// corrected gradient from its value sum t (ignored by schemes without a value row) and its
/// gradient sum s.
#[inline(always)]
fn corrected_div<C: Correction>(op: &C::Op, t: [f64; 3], s: [[f64; 2]; 3], rho: f64) -> [f64; 2] {
    let tv = |c: usize| if C::VALUE { t[c] } else { 0.0 };
    let gxx = C::gradient(op, tv(0), s[0]);
    let gxy = C::gradient(op, tv(1), s[1]);
    let gyy = C::gradient(op, tv(2), s[2]);
    [(gxx[0] + gxy[1]) / rho, (gxy[0] + gyy[1]) / rho]
}

/// Pass 2 of one fluid row, entry by entry: eq. 14's form when `sph`, the corrected one
/// otherwise (a group with a row that fell back).
#[allow(clippy::too_many_arguments)]
fn pass2_row<C: Correction, W: WallModel>(
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    sf: &StressFields,
    op: &C::Op,
    sph: bool,
    i: usize,
) -> [f64; 2] {
    let field = if sph { sf.s_rho2 } else { sf.stress };
    let si = field[i];
    let mut sums = CorrectedSums::default();
    let (mut ax, mut ay) = (0.0, 0.0);
    for e in nl.row(i) {
        let j = nl.j()[e] as usize;
        let sj = if !W::present() || j < p.n_fluid {
            field[j]
        } else if sph {
            wall.s_rho2(p, i, j, sf)
        } else {
            wall.stress(p, i, j, sf)
        };
        let (dx, dy, f) = (pairs.dx[e], pairs.dy[e], pairs.f[e]);
        if sph {
            let tt = p.mass[j] * f;
            let (xx, xy, yy) = (sj.xx + si.xx, sj.xy + si.xy, sj.yy + si.yy);
            ax += tt * (xx * dx + xy * dy);
            ay += tt * (xy * dx + yy * dy);
        } else {
            let vf = vol[j] * f;
            let (gx, gy) = (vf * dx, vf * dy);
            let om = vol[j] * pairs.w[e];
            sums.add([sj.xx - si.xx, sj.xy - si.xy, sj.yy - si.yy], gx, gy, om);
        }
    }
    if sph {
        return [ax, ay];
    }
    sums.div::<C>(op, p.rho[i])
}

/// Pass 2 of the fluid groups from g0 on, one output slot per row: div sigma / rho, a lane per
/// row.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass2_groups<L: Lanes, C: Correction, W: WallModel>(
    l: L,
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    pack2: &[Quad],
    sf: &StressFields,
    ops: &[C::Op],
    fell_back: &[bool],
    g0: usize,
    out: &mut [[f64; 2]],
) {
    let z = l.zero();
    let first_row = LANES * g0;
    let n_groups = out.len().div_ceil(LANES);
    let nf = p.n_fluid;
    // Walls that are rows showing their own stress are read as the fluid is.
    let own_stress = W::present() && wall.shows_own_stress() && nl.n_rows() == p.len();
    for g in g0..g0 + n_groups {
        let (r, nr) = lanes_of(nl, g);
        // Only fluid rows take pass 2 (the output holds n_fluid rows).
        let nr = nr.min(first_row + out.len() - LANES * g);
        if !C::SPH_FORMS && r[..nr].iter().any(|&i| fell_back[i]) {
            for &i in &r[..nr] {
                out[i - first_row] =
                    pass2_row::<C, W>(wall, p, nl, pairs, vol, sf, &ops[i], fell_back[i], i);
            }
            continue;
        }
        let (gs, glen) = nl.group(g);
        let field = if C::SPH_FORMS { sf.s_rho2 } else { sf.stress };
        let si = r.map(|i| field[i]);
        let s_i = [
            l.of_array(si.map(|s| s.xx)),
            l.of_array(si.map(|s| s.xy)),
            l.of_array(si.map(|s| s.yy)),
        ];
        let (mut a0, mut a1, mut a2, mut a3, mut a4, mut a5) = (z, z, z, z, z, z);
        let (mut txx, mut txy, mut tyy) = (z, z, z);
        let fluid_k = fluid_chunks::<W>(nl, g, glen, own_stress);
        macro_rules! chunk_body {
            ($k:ident, $walls_as_fluid:expr) => {{
                let k = $k;
                const WALLS_AS_FLUID: bool = $walls_as_fluid;
                let e = gs + LANES * k;
                // SAFETY: check_lengths passed (in pass2); indices are below the particle count.
                let (c, sj, aux) = unsafe {
                    let c = chunk(l, nl, pairs, e);
                    // The packed [s, a] of the neighbours, where a = m (eq. 14) or V (corrected).
                    let [xx, xy, yy, a] =
                        l.transpose4(c.j.map(|j| pack2.as_ptr().add(j) as *const f64));
                    if WALLS_AS_FLUID {
                        (c, [xx, xy, yy], a)
                    } else {
                        // Walls show the stress of their treatment, with their own mass or volume
                        // (a wall that is no row has no packed slot); padding entries have zero
                        // weights.
                        let mut q = [
                            l.to_array(xx),
                            l.to_array(xy),
                            l.to_array(yy),
                            l.to_array(a),
                        ];
                        for l in 0..nr {
                            let (i, j) = (r[l], c.j[l]);
                            if j >= nf && k < nl.row_len(i).0 {
                                let (s, aux) = if C::SPH_FORMS {
                                    (wall.s_rho2(p, i, j, sf), p.mass[j])
                                } else {
                                    (wall.stress(p, i, j, sf), vol[j])
                                };
                                (q[0][l], q[1][l], q[2][l], q[3][l]) = (s.xx, s.xy, s.yy, aux);
                            }
                        }
                        let v = q.map(|x| l.of_array(x));
                        (c, [v[0], v[1], v[2]], v[3])
                    }
                };
                if C::SPH_FORMS {
                    // Eq. 14: sum_j m_j (s_i + s_j) . grad_i W_ij with s = sigma / rho^2.
                    let t = l.mul(aux, c.f);
                    let (xx, xy, yy) = (
                        l.add(sj[0], s_i[0]),
                        l.add(sj[1], s_i[1]),
                        l.add(sj[2], s_i[2]),
                    );
                    a0 = l.acc(a0, t, l.add(l.mul(xx, c.dx), l.mul(xy, c.dy)));
                    a1 = l.acc(a1, t, l.add(l.mul(xy, c.dx), l.mul(yy, c.dy)));
                } else {
                    let vf = l.mul(aux, c.f);
                    let (gx, gy) = (l.mul(vf, c.dx), l.mul(vf, c.dy));
                    let (dxx, dxy, dyy) = (
                        l.sub(sj[0], s_i[0]),
                        l.sub(sj[1], s_i[1]),
                        l.sub(sj[2], s_i[2]),
                    );
                    a0 = l.acc(a0, dxx, gx);
                    a1 = l.acc(a1, dxx, gy);
                    a2 = l.acc(a2, dxy, gx);
                    a3 = l.acc(a3, dxy, gy);
                    a4 = l.acc(a4, dyy, gx);
                    a5 = l.acc(a5, dyy, gy);
                    if C::VALUE {
                        let om = l.mul(aux, c.w);
                        txx = l.acc(txx, dxx, om);
                        txy = l.acc(txy, dxy, om);
                        tyy = l.acc(tyy, dyy, om);
                    }
                }
            }};
        }
        for k in 0..fluid_k {
            chunk_body!(k, true);
        }
        for k in fluid_k..glen {
            chunk_body!(k, false);
        }
        let a = |v: L::V| l.to_array(v);
        let (a0, a1, a2, a3, a4, a5) = (a(a0), a(a1), a(a2), a(a3), a(a4), a(a5));
        let (txx, txy, tyy) = (a(txx), a(txy), a(tyy));
        for l in 0..nr {
            let i = r[l];
            out[i - first_row] = if C::SPH_FORMS {
                [a0[l], a1[l]]
            } else {
                // Corrected: div sigma from the corrected gradients of sigma_xx, sigma_xy,
                // sigma_yy.
                corrected_div::<C>(
                    &ops[i],
                    [txx[l], txy[l], tyy[l]],
                    [[a0[l], a1[l]], [a2[l], a3[l]], [a4[l], a5[l]]],
                    p.rho[i],
                )
            };
        }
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
    assert!(pack2.len() == p.len() && sf.stress.len() == p.len() && sf.s_rho2.len() == p.len());
    if params.conservative_pressure && !C::SPH_FORMS {
        over_groups!(params.parallel, (bufs.div), |g0, (out)| {
            let first_row = LANES * g0;
            for (k, o) in out.iter_mut().enumerate() {
                let i = first_row + k;
                *o = if fb[i] {
                    pass2_row::<C, W>(wall, p, nl, pairs, vol, &sf, &ops[i], true, i)
                } else {
                    pass2_row_conservative::<C, W>(wall, p, nl, pairs, vol, &sf, &ops[i], i)
                };
            }
        });
        return;
    }
    over_groups!(params.parallel, (bufs.div), |g0, (out)| {
        pass2_any::<C, W>(wall, p, nl, pairs, vol, pack2, &sf, ops, fb, g0, out)
    });
}

/// Pass 2 of one fluid row with the pressure in the conservative form
/// ([`crate::terms::pressure_gradient`]): -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij
/// (Monaghan 1992, eq. 3.3), plus div tau / rho from the corrected gradients of the viscous
/// stress tau = sigma + p I (eq. 12-13). Entry by entry, in the row's order.
#[allow(clippy::too_many_arguments)]
fn pass2_row_conservative<C: Correction, W: WallModel>(
    wall: &W,
    p: &Particles,
    nl: &NeighbourList,
    pairs: &Pairs,
    vol: &[f64],
    sf: &StressFields,
    op: &C::Op,
    i: usize,
) -> [f64; 2] {
    let viscous = |s: Stress, pr: f64| [s.xx + pr, s.xy, s.yy + pr];
    let rho_i = p.rho[i];
    let pi = sf.pres[i] / (rho_i * rho_i);
    let ti = viscous(sf.stress[i], sf.pres[i]);
    let mut sums = CorrectedSums::default();
    let (mut px, mut py) = (0.0, 0.0);
    for e in nl.row(i) {
        let j = nl.j()[e] as usize;
        let (sj, pj, rho_j) = if !W::present() || j < p.n_fluid {
            (sf.stress[j], sf.pres[j], p.rho[j])
        } else {
            let (pj, rho_j) = wall.pressure(p, i, j, sf);
            (wall.stress(p, i, j, sf), pj, rho_j)
        };
        let (dx, dy, f) = (pairs.dx[e], pairs.dy[e], pairs.f[e]);
        let tp = p.mass[j] * f * (pi + pj / (rho_j * rho_j));
        px += tp * dx;
        py += tp * dy;
        let tj = viscous(sj, pj);
        let vf = vol[j] * f;
        let (gx, gy) = (vf * dx, vf * dy);
        let om = vol[j] * pairs.w[e];
        sums.add([tj[0] - ti[0], tj[1] - ti[1], tj[2] - ti[2]], gx, gy, om);
    }
    let [ax, ay] = sums.div::<C>(op, rho_i);
    [ax - px, ay - py]
}
