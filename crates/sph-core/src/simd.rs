//! Four f64 lanes for the passes: a lane per row of a group of the neighbour list, so that
//! each row's sums are plain sums over its entries in order, with no reduction across lanes.
//! The arithmetic is written once, over the crate's `Lanes` trait, and runs on one of three
//! backends with the same bits: AVX-512 (AVX2's four lanes with 32 registers, and eight lanes
//! for the pair pass's kernel, which works slot by slot and so may take two chunks at once),
//! AVX2 intrinsics, and plain arrays; the widest the CPU has is chosen at run time. None fuses
//! a multiply with an add or approximates a division or a square root, so the rounding is the
//! same in all. [`Real`] lets a formula (a kernel) be written once for one value, four lanes or
//! eight.
//!
//! Sound by construction: a backend is a value, a zero-sized token, and every operation takes
//! it. The tokens of the intrinsic backends ([`Avx2`], [`Avx512`]) have private fields and one
//! constructor each, which returns one only where the CPU has the instruction set, so no safe
//! code can run an AVX2 or AVX-512 instruction on a CPU without it: holding the token is the
//! proof. The lane values built from a token ([`Lane`], and `Eight`, the eight lanes of
//! AVX-512) carry it. `dispatched!` takes the token of the backend in force ([`Backend`]) and
//! hands it to an entry point compiled for its instruction set (`#[target_feature]`, called in
//! an `unsafe` block whose one obligation, the features, the token discharges).

/// A backend of four f64 lanes, its operations taking the backend's token (`self`).
/// Crate-private.
pub(crate) trait Lanes: Copy + 'static {
    type V: Copy;
    fn zero(self) -> Self::V;
    fn splat(self, x: f64) -> Self::V;
    /// Lanes p[0..4].
    ///
    /// # Safety
    /// p points at four readable f64.
    unsafe fn load(self, p: *const f64) -> Self::V;
    /// Lanes base[idx[l]].
    ///
    /// # Safety
    /// Every base + idx[l] is readable.
    unsafe fn gather(self, base: *const f64, idx: [usize; 4]) -> Self::V;
    /// Lanes from an array.
    fn of_array(self, a: [f64; 4]) -> Self::V;
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    fn to_array(self, a: Self::V) -> [f64; 4];
    /// Four records of four f64, transposed: lane l of output k is p[l][k].
    ///
    /// # Safety
    /// Every p[l] points at four readable f64.
    unsafe fn transpose4(self, p: [*const f64; 4]) -> [Self::V; 4];
    /// Lane-wise: x where a > b, else y (false where either is NaN).
    fn select_gt(self, a: Self::V, b: Self::V, x: Self::V, y: Self::V) -> Self::V;
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    fn sqrt(self, a: Self::V) -> Self::V;
    /// Store the lanes at p[0..4].
    ///
    /// # Safety
    /// p points at four writable f64.
    unsafe fn store(self, p: *mut f64, a: Self::V);
    /// Two chunks side by side, for a formula evaluated on both at once (the pair pass's
    /// kernel): one register of eight lanes where the backend has it, else the two chunks in
    /// turn. Lane for lane the same IEEE operations, so the same bits.
    type Pair: Real;
    fn join(self, a: Self::V, b: Self::V) -> Self::Pair;
    fn split(self, p: Self::Pair) -> (Self::V, Self::V);
    /// a + x y (a multiply, then an add: not fused).
    #[inline(always)]
    fn acc(self, a: Self::V, x: Self::V, y: Self::V) -> Self::V {
        self.add(a, self.mul(x, y))
    }
    /// a - x y.
    #[inline(always)]
    fn dec(self, a: Self::V, x: Self::V, y: Self::V) -> Self::V {
        self.sub(a, self.mul(x, y))
    }
    /// The lanes as a [`Real`].
    #[inline(always)]
    fn lane(self, v: Self::V) -> Lane<Self> {
        Lane { l: self, v }
    }
}

/// Plain arrays: any CPU.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Portable;

impl Lanes for Portable {
    type V = [f64; 4];
    type Pair = Two<Portable>;
    #[inline(always)]
    fn join(self, a: [f64; 4], b: [f64; 4]) -> Two<Portable> {
        Two(self.lane(a), self.lane(b))
    }
    #[inline(always)]
    fn split(self, p: Two<Portable>) -> ([f64; 4], [f64; 4]) {
        (p.0.v, p.1.v)
    }
    #[inline(always)]
    fn zero(self) -> [f64; 4] {
        [0.0; 4]
    }
    #[inline(always)]
    fn splat(self, x: f64) -> [f64; 4] {
        [x; 4]
    }
    #[inline(always)]
    unsafe fn load(self, p: *const f64) -> [f64; 4] {
        unsafe { std::ptr::read_unaligned(p as *const [f64; 4]) }
    }
    #[inline(always)]
    unsafe fn gather(self, b: *const f64, i: [usize; 4]) -> [f64; 4] {
        unsafe { [*b.add(i[0]), *b.add(i[1]), *b.add(i[2]), *b.add(i[3])] }
    }
    #[inline(always)]
    fn of_array(self, a: [f64; 4]) -> [f64; 4] {
        a
    }
    #[inline(always)]
    fn add(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
    }
    #[inline(always)]
    fn sub(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
    }
    #[inline(always)]
    fn mul(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]]
    }
    #[inline(always)]
    fn to_array(self, a: [f64; 4]) -> [f64; 4] {
        a
    }
    #[inline(always)]
    unsafe fn transpose4(self, p: [*const f64; 4]) -> [[f64; 4]; 4] {
        let r = unsafe { p.map(|q| std::ptr::read_unaligned(q as *const [f64; 4])) };
        [
            [r[0][0], r[1][0], r[2][0], r[3][0]],
            [r[0][1], r[1][1], r[2][1], r[3][1]],
            [r[0][2], r[1][2], r[2][2], r[3][2]],
            [r[0][3], r[1][3], r[2][3], r[3][3]],
        ]
    }
    #[inline(always)]
    fn select_gt(self, a: [f64; 4], b: [f64; 4], x: [f64; 4], y: [f64; 4]) -> [f64; 4] {
        let s = |l: usize| if a[l] > b[l] { x[l] } else { y[l] };
        [s(0), s(1), s(2), s(3)]
    }
    #[inline(always)]
    unsafe fn store(self, p: *mut f64, a: [f64; 4]) {
        unsafe { std::ptr::write_unaligned(p as *mut [f64; 4], a) }
    }
    #[inline(always)]
    fn div(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [a[0] / b[0], a[1] / b[1], a[2] / b[2], a[3] / b[3]]
    }
    #[inline(always)]
    fn sqrt(self, a: [f64; 4]) -> [f64; 4] {
        a.map(f64::sqrt)
    }
}

/// AVX2 intrinsics: the token that this CPU has AVX2. Made only by [`Avx2::new`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// The token, if this CPU has AVX2 (std's cached feature test).
    #[inline]
    pub(crate) fn new() -> Option<Avx2> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Avx2, Lanes};
    use std::arch::x86_64::*;

    // SAFETY (every intrinsic below): `self` is an `Avx2`, which exists only where the CPU
    // has AVX2 (`Avx2::new`), the one requirement of these intrinsics besides their pointers'.
    impl Lanes for Avx2 {
        type V = __m256d;
        type Pair = super::Two<Avx2>;
        #[inline(always)]
        fn join(self, a: __m256d, b: __m256d) -> super::Two<Avx2> {
            super::Two(self.lane(a), self.lane(b))
        }
        #[inline(always)]
        fn split(self, p: super::Two<Avx2>) -> (__m256d, __m256d) {
            (p.0.v, p.1.v)
        }
        #[inline(always)]
        fn zero(self) -> __m256d {
            unsafe { _mm256_setzero_pd() }
        }
        #[inline(always)]
        fn splat(self, x: f64) -> __m256d {
            unsafe { _mm256_set1_pd(x) }
        }
        #[inline(always)]
        unsafe fn load(self, p: *const f64) -> __m256d {
            unsafe { _mm256_loadu_pd(p) }
        }
        #[inline(always)]
        unsafe fn gather(self, b: *const f64, i: [usize; 4]) -> __m256d {
            unsafe { _mm256_set_pd(*b.add(i[3]), *b.add(i[2]), *b.add(i[1]), *b.add(i[0])) }
        }
        #[inline(always)]
        fn of_array(self, a: [f64; 4]) -> __m256d {
            unsafe { _mm256_loadu_pd(a.as_ptr()) }
        }
        #[inline(always)]
        fn add(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_add_pd(a, b) }
        }
        #[inline(always)]
        fn sub(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_sub_pd(a, b) }
        }
        #[inline(always)]
        fn mul(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_mul_pd(a, b) }
        }
        #[inline(always)]
        fn to_array(self, a: __m256d) -> [f64; 4] {
            let mut out = [0.0; 4];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), a) };
            out
        }
        #[inline(always)]
        unsafe fn transpose4(self, p: [*const f64; 4]) -> [__m256d; 4] {
            unsafe {
                let (r0, r1) = (_mm256_loadu_pd(p[0]), _mm256_loadu_pd(p[1]));
                let (r2, r3) = (_mm256_loadu_pd(p[2]), _mm256_loadu_pd(p[3]));
                let (t0, t1) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
                let (t2, t3) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
                [
                    _mm256_permute2f128_pd::<0x20>(t0, t2),
                    _mm256_permute2f128_pd::<0x20>(t1, t3),
                    _mm256_permute2f128_pd::<0x31>(t0, t2),
                    _mm256_permute2f128_pd::<0x31>(t1, t3),
                ]
            }
        }
        #[inline(always)]
        fn select_gt(self, a: __m256d, b: __m256d, x: __m256d, y: __m256d) -> __m256d {
            unsafe { _mm256_blendv_pd(y, x, _mm256_cmp_pd::<_CMP_GT_OQ>(a, b)) }
        }
        #[inline(always)]
        unsafe fn store(self, p: *mut f64, a: __m256d) {
            unsafe { _mm256_storeu_pd(p, a) }
        }
        #[inline(always)]
        fn div(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_div_pd(a, b) }
        }
        #[inline(always)]
        fn sqrt(self, a: __m256d) -> __m256d {
            unsafe { _mm256_sqrt_pd(a) }
        }
    }
}

/// AVX2's four lanes, plus eight lanes of AVX-512 for [`Lanes::Pair`]: the token that this CPU
/// has AVX-512F, AVX-512VL and AVX2. Made only by [`Avx512::new`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx512(Avx2);

#[cfg(target_arch = "x86_64")]
impl Avx512 {
    /// The token, if this CPU has AVX-512F, AVX-512VL and AVX2.
    #[inline]
    pub(crate) fn new() -> Option<Avx512> {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
        {
            Avx2::new().map(Avx512)
        } else {
            None
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{Avx512, Lanes, Real};
    use std::arch::x86_64::*;

    // The four-lane operations are AVX2's (through the AVX2 token this one holds), compiled
    // here with AVX-512's registers.
    impl Lanes for Avx512 {
        type V = __m256d;
        type Pair = Eight;
        #[inline(always)]
        fn join(self, a: __m256d, b: __m256d) -> Eight {
            // SAFETY (here and below): `self` is an `Avx512`, which exists only where the CPU
            // has AVX-512F and VL (`Avx512::new`).
            unsafe { Eight(self, _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(a), b)) }
        }
        #[inline(always)]
        fn split(self, p: Eight) -> (__m256d, __m256d) {
            unsafe {
                (
                    _mm512_castpd512_pd256(p.1),
                    _mm512_extractf64x4_pd::<1>(p.1),
                )
            }
        }
        #[inline(always)]
        fn zero(self) -> __m256d {
            self.0.zero()
        }
        #[inline(always)]
        fn splat(self, x: f64) -> __m256d {
            self.0.splat(x)
        }
        #[inline(always)]
        unsafe fn load(self, p: *const f64) -> __m256d {
            unsafe { self.0.load(p) }
        }
        #[inline(always)]
        unsafe fn gather(self, b: *const f64, i: [usize; 4]) -> __m256d {
            unsafe { self.0.gather(b, i) }
        }
        #[inline(always)]
        fn of_array(self, a: [f64; 4]) -> __m256d {
            self.0.of_array(a)
        }
        #[inline(always)]
        fn add(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.add(a, b)
        }
        #[inline(always)]
        fn sub(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.sub(a, b)
        }
        #[inline(always)]
        fn mul(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.mul(a, b)
        }
        #[inline(always)]
        fn to_array(self, a: __m256d) -> [f64; 4] {
            self.0.to_array(a)
        }
        #[inline(always)]
        unsafe fn transpose4(self, p: [*const f64; 4]) -> [__m256d; 4] {
            unsafe { self.0.transpose4(p) }
        }
        #[inline(always)]
        fn select_gt(self, a: __m256d, b: __m256d, x: __m256d, y: __m256d) -> __m256d {
            self.0.select_gt(a, b, x, y)
        }
        #[inline(always)]
        unsafe fn store(self, p: *mut f64, a: __m256d) {
            unsafe { self.0.store(p, a) }
        }
        #[inline(always)]
        fn div(self, a: __m256d, b: __m256d) -> __m256d {
            self.0.div(a, b)
        }
        #[inline(always)]
        fn sqrt(self, a: __m256d) -> __m256d {
            self.0.sqrt(a)
        }
    }

    /// Eight f64 lanes of one AVX-512 register, as a [`Real`], with the token that made them:
    /// IEEE operations lane for lane, so the same bits as four lanes twice.
    #[derive(Clone, Copy)]
    pub(crate) struct Eight(Avx512, __m512d);

    // SAFETY (every intrinsic below): an `Eight` holds an `Avx512`, which exists only where
    // the CPU has AVX-512F and VL (`Avx512::new`).
    impl std::ops::Add for Eight {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            unsafe { Eight(self.0, _mm512_add_pd(self.1, o.1)) }
        }
    }

    impl std::ops::Sub for Eight {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            unsafe { Eight(self.0, _mm512_sub_pd(self.1, o.1)) }
        }
    }

    impl std::ops::Mul for Eight {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            unsafe { Eight(self.0, _mm512_mul_pd(self.1, o.1)) }
        }
    }

    impl std::ops::Div for Eight {
        type Output = Self;
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            unsafe { Eight(self.0, _mm512_div_pd(self.1, o.1)) }
        }
    }

    impl Real for Eight {
        #[inline(always)]
        fn c(self, x: f64) -> Self {
            unsafe { Eight(self.0, _mm512_set1_pd(x)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { Eight(self.0, _mm512_sqrt_pd(self.1)) }
        }
        #[inline(always)]
        fn max0(self) -> Self {
            // self where self > 0 (ordered: false for NaN), else 0.
            unsafe {
                let z = _mm512_setzero_pd();
                Eight(
                    self.0,
                    _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.1, z), z, self.1),
                )
            }
        }
        #[inline(always)]
        fn select_lt(a: Self, b: Self, x: Self, y: Self) -> Self {
            // x where a < b (ordered), else y.
            unsafe {
                Eight(
                    a.0,
                    _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(a.1, b.1), y.1, x.1),
                )
            }
        }
        #[inline(always)]
        fn exp(self) -> Self {
            let mut a = [0.0; 8];
            unsafe {
                _mm512_storeu_pd(a.as_mut_ptr(), self.1);
                Eight(self.0, _mm512_loadu_pd(a.map(f64::exp).as_ptr()))
            }
        }
    }
}

/// Real arithmetic on one value (f64) or on four lanes ([`Lane`]), so that a formula such as a
/// kernel is written once and gives the same bits either way: IEEE operations, and selects in
/// place of branches.
pub trait Real:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
{
    /// The constant x in every lane of `self`'s kind (lanes are made from lanes: a constant of
    /// a formula over `r` is `r.c(x)`).
    fn c(self, x: f64) -> Self;
    fn sqrt(self) -> Self;
    /// self where self > 0, else 0 (0 for NaN).
    fn max0(self) -> Self;
    /// x where a < b, else y (y where either is NaN).
    fn select_lt(a: Self, b: Self, x: Self, y: Self) -> Self;
    fn exp(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn c(self, x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max0(self) -> f64 {
        if self > 0.0 {
            self
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn select_lt(a: f64, b: f64, x: f64, y: f64) -> f64 {
        if a < b {
            x
        } else {
            y
        }
    }
    #[inline(always)]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
}

/// Four lanes of a backend as a [`Real`], with the backend's token.
#[derive(Clone, Copy)]
pub(crate) struct Lane<L: Lanes> {
    pub l: L,
    pub v: L::V,
}

impl<L: Lanes> std::ops::Add for Lane<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.l.lane(self.l.add(self.v, o.v))
    }
}

impl<L: Lanes> std::ops::Sub for Lane<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.l.lane(self.l.sub(self.v, o.v))
    }
}

impl<L: Lanes> std::ops::Mul for Lane<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.l.lane(self.l.mul(self.v, o.v))
    }
}

impl<L: Lanes> std::ops::Div for Lane<L> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self.l.lane(self.l.div(self.v, o.v))
    }
}

impl<L: Lanes> Real for Lane<L> {
    #[inline(always)]
    fn c(self, x: f64) -> Self {
        self.l.lane(self.l.splat(x))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.l.lane(self.l.sqrt(self.v))
    }
    #[inline(always)]
    fn max0(self) -> Self {
        let z = self.l.zero();
        self.l.lane(self.l.select_gt(self.v, z, self.v, z))
    }
    #[inline(always)]
    fn select_lt(a: Self, b: Self, x: Self, y: Self) -> Self {
        a.l.lane(a.l.select_gt(b.v, a.v, x.v, y.v))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let l = self.l;
        l.lane(l.of_array(l.to_array(self.v).map(f64::exp)))
    }
}

/// Two chunks of four lanes as one [`Real`], computed in turn: [`Lanes::Pair`] of the
/// backends without eight lanes.
#[derive(Clone, Copy)]
pub(crate) struct Two<L: Lanes>(pub Lane<L>, pub Lane<L>);

impl<L: Lanes> std::ops::Add for Two<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Two(self.0 + o.0, self.1 + o.1)
    }
}

impl<L: Lanes> std::ops::Sub for Two<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Two(self.0 - o.0, self.1 - o.1)
    }
}

impl<L: Lanes> std::ops::Mul for Two<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Two(self.0 * o.0, self.1 * o.1)
    }
}

impl<L: Lanes> std::ops::Div for Two<L> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Two(self.0 / o.0, self.1 / o.1)
    }
}

impl<L: Lanes> Real for Two<L> {
    #[inline(always)]
    fn c(self, x: f64) -> Self {
        Two(self.0.c(x), self.1.c(x))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Two(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn max0(self) -> Self {
        Two(self.0.max0(), self.1.max0())
    }
    #[inline(always)]
    fn select_lt(a: Self, b: Self, x: Self, y: Self) -> Self {
        Two(
            Lane::select_lt(a.0, b.0, x.0, y.0),
            Lane::select_lt(a.1, b.1, x.1, y.1),
        )
    }
    #[inline(always)]
    fn exp(self) -> Self {
        Two(self.0.exp(), self.1.exp())
    }
}

/// The widest instruction set this CPU offers the passes (a cached feature test).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// AVX2's lanes with AVX-512's 32 registers, and eight lanes for the pair pass's kernel.
    Avx512,
    Avx2,
    Portable,
}

impl Isa {
    /// The backend in force: the widest the CPU has, or a narrower one named by the environment
    /// variable `SPH_SIMD` (`best`, `avx2` or `portable`; read once; any other value, or a
    /// backend the CPU lacks, means the widest), for tests and timing.
    #[inline]
    pub fn detect() -> Isa {
        static CHOSEN: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            let best = Isa::best();
            match std::env::var("SPH_SIMD").as_deref() {
                Ok("portable") => Isa::Portable,
                Ok("avx2") if best != Isa::Portable => Isa::Avx2,
                _ => best,
            }
        })
    }

    /// The widest backend this CPU has.
    pub fn best() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if Avx512::new().is_some() {
                return Isa::Avx512;
            }
            if Avx2::new().is_some() {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }

    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Portable => "portable",
        }
    }
}

/// The backend in force ([`Isa::detect`]) as its token, for `dispatched!`.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Backend {
    #[cfg(target_arch = "x86_64")]
    Avx512(Avx512),
    #[cfg(target_arch = "x86_64")]
    Avx2(Avx2),
    Portable(Portable),
}

impl Backend {
    /// The token of [`Isa::detect`]'s backend, made by its constructor (so by the feature test).
    #[inline]
    pub(crate) fn detect() -> Backend {
        static CHOSEN: std::sync::OnceLock<Backend> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            let portable = Backend::Portable(Portable);
            match Isa::detect() {
                #[cfg(target_arch = "x86_64")]
                Isa::Avx512 => Avx512::new().map_or(portable, Backend::Avx512),
                #[cfg(target_arch = "x86_64")]
                Isa::Avx2 => Avx2::new().map_or(portable, Backend::Avx2),
                _ => portable,
            }
        })
    }
}

/// Declare `fn name<G...>(args) -> R` that runs the `#[inline(always)]` function
/// `body::<L, G...>(token, args)`, generic over `L: Lanes` first and taking its token, with the
/// backend in force ([`Backend::detect`]). Each backend gets an entry point compiled for its
/// instruction set (`#[target_feature]`) that calls the body directly, so the body and the
/// intrinsics in it are inlined there (a closure handed to such an entry point would be
/// compiled apart from it). The same arithmetic in each, so the same bits. Per-particle loops
/// are such bodies as well as the passes.
macro_rules! dispatched {
    (
        $(#[$meta:meta])*
        $vis:vis fn $name:ident < $($g:ident : $b:path),* > ( $($a:ident : $t:ty),* $(,)? ) $(-> $r:ty)?
            => $body:ident
    ) => {
        $(#[$meta])*
        #[allow(clippy::too_many_arguments)]
        $vis fn $name<$($g: $b),*>($($a: $t),*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512vl,avx2")]
                #[allow(clippy::too_many_arguments)]
                fn wide<$($g: $b),*>(token: $crate::simd::Avx512, $($a: $t),*) $(-> $r)? {
                    $body::<$crate::simd::Avx512, $($g),*>(token, $($a),*)
                }
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                fn avx2<$($g: $b),*>(token: $crate::simd::Avx2, $($a: $t),*) $(-> $r)? {
                    $body::<$crate::simd::Avx2, $($g),*>(token, $($a),*)
                }
                match $crate::simd::Backend::detect() {
                    // SAFETY: the entry point needs the CPU features it is compiled for, and
                    // the token proves them: it is made only where the CPU has them.
                    $crate::simd::Backend::Avx512(token) => unsafe { wide::<$($g),*>(token, $($a),*) },
                    // SAFETY: as above, for AVX2.
                    $crate::simd::Backend::Avx2(token) => unsafe { avx2::<$($g),*>(token, $($a),*) },
                    $crate::simd::Backend::Portable(token) => {
                        $body::<$crate::simd::Portable, $($g),*>(token, $($a),*)
                    }
                }
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                $body::<$crate::simd::Portable, $($g),*>($crate::simd::Portable, $($a),*)
            }
        }
    };
}
pub(crate) use dispatched;

/// Four f64 on a 32-byte boundary: one chunk of four lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct Quad(pub [f64; 4]);

/// A vector of f64 whose start, and so every chunk of four at an index divisible by four, lies
/// on a 32-byte boundary, so that no load of four lanes straddles two cache lines. The
/// allocator alone gives 16 bytes (glibc's large blocks start 16 bytes past a page), which
/// splits every other chunk's load across two lines; the speed of a step then depended on
/// where its buffers happened to land.
#[derive(Clone, Debug, Default)]
pub struct AlignedVec {
    quads: Vec<Quad>,
    len: usize,
}

impl AlignedVec {
    /// Set the length to `n`, new elements `value`.
    pub fn resize(&mut self, n: usize, value: f64) {
        let old = self.len;
        self.quads.resize(n.div_ceil(4), Quad([value; 4]));
        self.len = n;
        if n > old {
            self[old..].fill(value);
        }
    }

    /// Heap capacity in elements.
    pub fn capacity(&self) -> usize {
        4 * self.quads.capacity()
    }
}

impl std::ops::Deref for AlignedVec {
    type Target = [f64];
    #[inline(always)]
    fn deref(&self) -> &[f64] {
        // SAFETY: `quads` holds at least `len` f64, contiguous (Quad is repr(C) of [f64; 4]).
        unsafe { std::slice::from_raw_parts(self.quads.as_ptr() as *const f64, self.len) }
    }
}

impl std::ops::DerefMut for AlignedVec {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f64] {
        // SAFETY: as in `deref`, and the borrow is unique.
        unsafe { std::slice::from_raw_parts_mut(self.quads.as_mut_ptr() as *mut f64, self.len) }
    }
}

/// Elements from which a per-particle loop splits across threads (when the pool has more than
/// one). Such a loop costs a few nanoseconds per element and a fork and join of the threads
/// some 10-20 us on a virtual machine, whose idle threads wake slowly; a large run's passes are
/// split from far fewer rows, but its per-particle loops would otherwise stay on one thread,
/// about a sixth of a step at 204 800 particles.
pub const PARALLEL_MIN_ELEMENTS: usize = 65_536;

/// Elements per task of a split per-particle loop.
const ELEMENT_CHUNK: usize = 8_192;

/// Is a per-particle loop over `n` elements split across threads?
pub fn split_elements(n: usize) -> bool {
    n >= PARALLEL_MIN_ELEMENTS && rayon::current_num_threads() > 1
}

/// `ok` over 0..n in ranges, all true? In parallel for a large `n` ([`split_elements`]). A
/// conjunction of booleans: the same answer however it is split. `ok`'s loop belongs in a
/// `dispatched!` body, to be compiled for the CPU's widest instruction set.
pub fn all_ranges(n: usize, ok: impl Fn(std::ops::Range<usize>) -> bool + Sync) -> bool {
    use rayon::prelude::*;
    if split_elements(n) {
        (0..n.div_ceil(ELEMENT_CHUNK)).into_par_iter().all(|c| {
            let r = c * ELEMENT_CHUNK..((c + 1) * ELEMENT_CHUNK).min(n);
            ok(r)
        })
    } else {
        ok(0..n)
    }
}

/// Split `n` elements into the chunks a parallel per-particle loop takes (their length).
pub fn element_chunk() -> usize {
    ELEMENT_CHUNK
}

/// `f(start, chunk)` over `a` in chunks (one chunk, the whole, unless [`split_elements`]). For
/// element-wise loops, the same bits however it is split; the loop belongs in a `dispatched!`
/// body.
pub fn for_chunks<A: Send>(a: &mut [A], f: impl Fn(usize, &mut [A]) + Sync) {
    use rayon::prelude::*;
    if split_elements(a.len()) {
        a.par_chunks_mut(ELEMENT_CHUNK)
            .enumerate()
            .for_each(|(c, x)| f(c * ELEMENT_CHUNK, x));
    } else {
        f(0, a);
    }
}

/// [`for_chunks`] over two slices of one length, cut alike.
pub fn for_chunks2<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    f: impl Fn(usize, &mut [A], &mut [B]) + Sync,
) {
    use rayon::prelude::*;
    assert_eq!(a.len(), b.len());
    if split_elements(a.len()) {
        a.par_chunks_mut(ELEMENT_CHUNK)
            .zip(b.par_chunks_mut(ELEMENT_CHUNK))
            .enumerate()
            .for_each(|(c, (x, y))| f(c * ELEMENT_CHUNK, x, y));
    } else {
        f(0, a, b);
    }
}
