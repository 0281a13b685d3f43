//! AVX-512BW: the 16-bit lanes, and the pairs of AVX-512F vectors that hold their wide words
//! (the safety argument of every `unsafe` block here is the parent module's).

use super::super::pair::Pair;
use super::{Avx512, Simd, Vectorized};
use std::arch::x86_64::*;

/// AVX-512BW: 32 lanes of u16 in one vector, masks in one `__mmask32`; its wide words are
/// pairs of AVX-512F vectors under the same masks (`Avx512BwWide`). Lanes are 16 bits: sums
/// wrap at 65,536 and shifts of 16 or more give 0, so a batch walks on it only where its
/// bounds keep every narrow word below that.
#[derive(Clone, Copy, Debug)]
pub struct Avx512Bw(());

/// The wide words of `Avx512Bw`: a pair of AVX-512F vectors (`pair.rs`) under one 32-bit
/// mask, split into the pair's halves for each masked operation.
#[derive(Clone, Copy, Debug)]
pub struct Avx512BwWide(Pair<Avx512>);

impl Avx512Bw {
    pub fn detect() -> Option<Avx512Bw> {
        (is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512bw")).then_some(Avx512Bw(()))
    }

    pub fn run<K: Vectorized>(self, k: K) -> K::Output {
        #[target_feature(enable = "avx512f,avx512bw")]
        fn enter<K: Vectorized>(s: Avx512Bw, k: K) -> K::Output {
            k.run(s)
        }
        // SAFETY: the token exists, so `detect` saw AVX-512F and AVX-512BW on this CPU.
        unsafe { enter(self, k) }
    }

    /// The 32 u16 lanes of `v` as two vectors of 16 u32.
    #[inline(always)]
    fn halves(self, v: __m512i) -> [__m512i; 2] {
        unsafe {
            [
                _mm512_cvtepu16_epi32(_mm512_castsi512_si256(v)),
                _mm512_cvtepu16_epi32(_mm512_extracti64x4_epi64::<1>(v)),
            ]
        }
    }
}

impl Simd for Avx512Bw {
    const WIDTH: usize = 32;
    type V = __m512i;
    type M = u32;

    type Wide = Avx512BwWide;
    #[inline(always)]
    fn wide(self) -> Avx512BwWide {
        Avx512BwWide(Pair(Avx512(())))
    }
    #[inline(always)]
    fn widen(self, v: __m512i) -> [__m512i; 2] {
        self.halves(v)
    }

    /// `x` saturated at 65,535, so that a bound such as `UNBOUNDED` still compares above every
    /// lane.
    #[inline(always)]
    fn splat(self, x: u32) -> __m512i {
        unsafe { _mm512_set1_epi16(x.min(0xffff) as u16 as i16) }
    }
    #[inline(always)]
    fn load(self, x: &[u32]) -> __m512i {
        assert!(x.len() >= 32);
        unsafe {
            let lo = _mm512_cvtepi32_epi16(_mm512_loadu_si512(x.as_ptr().cast()));
            let hi = _mm512_cvtepi32_epi16(_mm512_loadu_si512(x[16..].as_ptr().cast()));
            _mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi)
        }
    }
    #[inline(always)]
    fn store(self, v: __m512i, out: &mut [u32]) {
        assert!(out.len() >= 32);
        let [lo, hi] = self.halves(v);
        unsafe {
            _mm512_storeu_si512(out.as_mut_ptr().cast(), lo);
            _mm512_storeu_si512(out[16..].as_mut_ptr().cast(), hi);
        }
    }
    #[inline(always)]
    fn add(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_add_epi16(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_sub_epi16(a, b) }
    }
    #[inline(always)]
    fn min(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_min_epu16(a, b) }
    }
    #[inline(always)]
    fn max(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_max_epu16(a, b) }
    }
    #[inline(always)]
    fn and(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_and_si512(a, b) }
    }
    #[inline(always)]
    fn shl_var(self, a: __m512i, n: __m512i) -> __m512i {
        unsafe { _mm512_sllv_epi16(a, n) }
    }
    #[inline(always)]
    fn shr1(self, a: __m512i) -> __m512i {
        unsafe { _mm512_srli_epi16::<1>(a) }
    }
    #[inline(always)]
    fn shl31(self, _a: __m512i) -> __m512i {
        // A 16-bit lane has no bit 31 (lane L's places, which use it, are wide words).
        self.splat(0)
    }
    #[inline(always)]
    fn select(self, m: u32, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mask_blend_epi16(m, b, a) }
    }
    #[inline(always)]
    fn add_if(self, m: u32, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mask_add_epi16(a, m, a, b) }
    }
    #[inline(always)]
    fn sub_if(self, m: u32, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mask_sub_epi16(a, m, a, b) }
    }
    #[inline(always)]
    fn inc_if(self, m: u32, a: __m512i) -> __m512i {
        self.add_if(m, a, self.splat(1))
    }
    #[inline(always)]
    fn dec_if(self, m: u32, a: __m512i) -> __m512i {
        self.sub_if(m, a, self.splat(1))
    }
    #[inline(always)]
    fn eq(self, a: __m512i, b: __m512i) -> u32 {
        unsafe { _mm512_cmpeq_epu16_mask(a, b) }
    }
    #[inline(always)]
    fn lt(self, a: __m512i, b: __m512i) -> u32 {
        unsafe { _mm512_cmplt_epu16_mask(a, b) }
    }
    #[inline(always)]
    fn ge(self, a: __m512i, b: __m512i) -> u32 {
        unsafe { _mm512_cmpge_epu16_mask(a, b) }
    }
    #[inline(always)]
    fn nonzero(self, a: __m512i) -> u32 {
        unsafe { _mm512_test_epi16_mask(a, a) }
    }
    bit_masks!(u32::MAX);
    /// Through the wide words: the indices of a batch's arrivals pass 65,535.
    #[inline(always)]
    fn gather(self, base: &[u32], index: __m512i, m: u32) -> __m512i {
        let w = self.wide();
        let [lo, hi] = w.gather(base, self.widen(index), m);
        unsafe {
            _mm512_inserti64x4::<1>(
                _mm512_castsi256_si512(_mm512_cvtepi32_epi16(lo)),
                _mm512_cvtepi32_epi16(hi),
            )
        }
    }
}

impl Avx512BwWide {
    /// The pair's masks of a one-word mask: lanes 0..16 and 16..32.
    #[inline(always)]
    fn split(self, m: u32) -> [__mmask16; 2] {
        [m as __mmask16, (m >> 16) as __mmask16]
    }
}

impl Simd for Avx512BwWide {
    const WIDTH: usize = 32;
    type V = [__m512i; 2];
    type M = u32;
    own_wide!();

    #[inline(always)]
    fn splat(self, x: u32) -> [__m512i; 2] {
        self.0.splat(x)
    }
    #[inline(always)]
    fn load(self, x: &[u32]) -> [__m512i; 2] {
        self.0.load(x)
    }
    #[inline(always)]
    fn store(self, v: [__m512i; 2], out: &mut [u32]) {
        self.0.store(v, out)
    }
    #[inline(always)]
    fn add(self, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.add(a, b)
    }
    #[inline(always)]
    fn sub(self, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.sub(a, b)
    }
    #[inline(always)]
    fn min(self, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.min(a, b)
    }
    #[inline(always)]
    fn max(self, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.max(a, b)
    }
    #[inline(always)]
    fn and(self, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.and(a, b)
    }
    #[inline(always)]
    fn shl_var(self, a: [__m512i; 2], n: [__m512i; 2]) -> [__m512i; 2] {
        self.0.shl_var(a, n)
    }
    #[inline(always)]
    fn shr1(self, a: [__m512i; 2]) -> [__m512i; 2] {
        self.0.shr1(a)
    }
    #[inline(always)]
    fn shl31(self, a: [__m512i; 2]) -> [__m512i; 2] {
        self.0.shl31(a)
    }
    #[inline(always)]
    fn select(self, m: u32, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.select(self.split(m), a, b)
    }
    #[inline(always)]
    fn add_if(self, m: u32, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.add_if(self.split(m), a, b)
    }
    #[inline(always)]
    fn sub_if(self, m: u32, a: [__m512i; 2], b: [__m512i; 2]) -> [__m512i; 2] {
        self.0.sub_if(self.split(m), a, b)
    }
    #[inline(always)]
    fn inc_if(self, m: u32, a: [__m512i; 2]) -> [__m512i; 2] {
        self.0.inc_if(self.split(m), a)
    }
    #[inline(always)]
    fn dec_if(self, m: u32, a: [__m512i; 2]) -> [__m512i; 2] {
        self.0.dec_if(self.split(m), a)
    }
    #[inline(always)]
    fn eq(self, a: [__m512i; 2], b: [__m512i; 2]) -> u32 {
        self.0.bits(self.0.eq(a, b))
    }
    #[inline(always)]
    fn lt(self, a: [__m512i; 2], b: [__m512i; 2]) -> u32 {
        self.0.bits(self.0.lt(a, b))
    }
    #[inline(always)]
    fn ge(self, a: [__m512i; 2], b: [__m512i; 2]) -> u32 {
        self.0.bits(self.0.ge(a, b))
    }
    #[inline(always)]
    fn nonzero(self, a: [__m512i; 2]) -> u32 {
        self.0.bits(self.0.nonzero(a))
    }
    bit_masks!(u32::MAX);
    #[inline(always)]
    fn gather(self, base: &[u32], index: [__m512i; 2], m: u32) -> [__m512i; 2] {
        self.0.gather(base, index, self.split(m))
    }
}
