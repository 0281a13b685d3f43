//! Two vectors of one instruction set walked as one of twice the lanes: lanes `0..W` in the
//! first, `W..2W` in the second. The kernel's shared work of a second (the table's arrivals, the
//! opposing streams' look-ahead, the signal's branches) is then done once for twice the
//! candidates, and the two halves' independent instructions overlap in the core. No `unsafe`
//! here: every operation is the half's own, so a pair is sound wherever its half is. Only
//! AVX-512's pairs are a kernel (`cpu::Kernel::Avx512x2`): pairs of AVX2 vectors, and three or
//! four AVX-512 vectors to a word, measured slower (docs/benchmarks.md).

use super::{Simd, Vectorized};

/// A pair of `S` vectors: `2 * S::WIDTH` lanes, and a pair of masks.
#[derive(Clone, Copy, Debug)]
pub struct Pair<S>(pub S);

/// `k`, walked on pairs of the vectors its `run` is given: the half's token enters its
/// instruction set and hands itself in, `Pair` of it walks.
pub struct Paired<K>(pub K);

impl<K: Vectorized> Vectorized for Paired<K> {
    type Output = K::Output;

    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> K::Output {
        self.0.run(Pair(s))
    }
}

/// The half's `op` on both halves of its arguments, written out: a closure would not take the
/// instruction set that the kernel is compiled for, and a loop over the halves measured 3.5
/// times slower.
macro_rules! halves {
    ($s:expr, $op:ident, $($arg:expr),+) => {
        [$s.$op($($arg[0]),+), $s.$op($($arg[1]),+)]
    };
}

impl<S: Simd> Simd for Pair<S> {
    const WIDTH: usize = 2 * S::WIDTH;
    type V = [S::V; 2];
    type M = [S::M; 2];
    own_wide!();

    #[inline(always)]
    fn splat(self, x: u32) -> [S::V; 2] {
        let v = self.0.splat(x);
        [v, v]
    }
    #[inline(always)]
    fn load(self, x: &[u32]) -> [S::V; 2] {
        [self.0.load(x), self.0.load(&x[S::WIDTH..])]
    }
    #[inline(always)]
    fn store(self, v: [S::V; 2], out: &mut [u32]) {
        self.0.store(v[0], out);
        self.0.store(v[1], &mut out[S::WIDTH..]);
    }
    #[inline(always)]
    fn add(self, a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, add, a, b)
    }
    #[inline(always)]
    fn sub(self, a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, sub, a, b)
    }
    #[inline(always)]
    fn min(self, a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, min, a, b)
    }
    #[inline(always)]
    fn max(self, a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, max, a, b)
    }
    #[inline(always)]
    fn and(self, a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, and, a, b)
    }
    #[inline(always)]
    fn shl_var(self, a: [S::V; 2], n: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, shl_var, a, n)
    }
    #[inline(always)]
    fn shr1(self, a: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, shr1, a)
    }
    #[inline(always)]
    fn shl31(self, a: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, shl31, a)
    }
    #[inline(always)]
    fn select(self, m: [S::M; 2], a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, select, m, a, b)
    }
    #[inline(always)]
    fn add_if(self, m: [S::M; 2], a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, add_if, m, a, b)
    }
    #[inline(always)]
    fn sub_if(self, m: [S::M; 2], a: [S::V; 2], b: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, sub_if, m, a, b)
    }
    #[inline(always)]
    fn inc_if(self, m: [S::M; 2], a: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, inc_if, m, a)
    }
    #[inline(always)]
    fn dec_if(self, m: [S::M; 2], a: [S::V; 2]) -> [S::V; 2] {
        halves!(self.0, dec_if, m, a)
    }
    #[inline(always)]
    fn eq(self, a: [S::V; 2], b: [S::V; 2]) -> [S::M; 2] {
        halves!(self.0, eq, a, b)
    }
    #[inline(always)]
    fn lt(self, a: [S::V; 2], b: [S::V; 2]) -> [S::M; 2] {
        halves!(self.0, lt, a, b)
    }
    #[inline(always)]
    fn ge(self, a: [S::V; 2], b: [S::V; 2]) -> [S::M; 2] {
        halves!(self.0, ge, a, b)
    }
    #[inline(always)]
    fn nonzero(self, a: [S::V; 2]) -> [S::M; 2] {
        halves!(self.0, nonzero, a)
    }
    #[inline(always)]
    fn mask(self, all: bool) -> [S::M; 2] {
        let m = self.0.mask(all);
        [m, m]
    }
    #[inline(always)]
    fn mand(self, a: [S::M; 2], b: [S::M; 2]) -> [S::M; 2] {
        halves!(self.0, mand, a, b)
    }
    #[inline(always)]
    fn mor(self, a: [S::M; 2], b: [S::M; 2]) -> [S::M; 2] {
        halves!(self.0, mor, a, b)
    }
    #[inline(always)]
    fn mnot(self, a: [S::M; 2]) -> [S::M; 2] {
        halves!(self.0, mnot, a)
    }
    #[inline(always)]
    fn mandnot(self, a: [S::M; 2], b: [S::M; 2]) -> [S::M; 2] {
        halves!(self.0, mandnot, a, b)
    }
    #[inline(always)]
    fn bits(self, m: [S::M; 2]) -> u32 {
        self.0.bits(m[0]) | self.0.bits(m[1]) << S::WIDTH
    }
    #[inline(always)]
    fn gather(self, base: &[u32], index: [S::V; 2], m: [S::M; 2]) -> [S::V; 2] {
        [self.0.gather(base, index[0], m[0]), self.0.gather(base, index[1], m[1])]
    }
    #[inline(always)]
    fn any(self, m: [S::M; 2]) -> bool {
        self.0.any(self.0.mor(m[0], m[1]))
    }
}
