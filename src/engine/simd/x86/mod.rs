//! AVX-512F, AVX2 and AVX-512BW: the only `unsafe` code of the SIMD vectors. The intrinsics of
//! `std::arch` are `unsafe` to call outside a function compiled for their instruction set, and
//! entering such a function is `unsafe` because it is undefined behaviour on a CPU without that
//! instruction set. Both are sound by construction here: a token (`Avx512`, `Avx2`,
//! `Avx512Bw`) is made only by `detect` (or, for `Avx512BwWide`, from an `Avx512Bw`), after `is_x86_feature_detected!` has said the CPU has the instruction set,
//! and every vector operation is a method of the token; `run` enters a function compiled for
//! the token's instruction set, into which the kernel (all `#[inline(always)]`) and every
//! operation here are inlined.

use super::{Simd, Vectorized};
use std::arch::x86_64::*;

mod avx512bw;
pub use avx512bw::{Avx512Bw, Avx512BwWide};

/// AVX-512F: 16 lanes, masks in k registers.
#[derive(Clone, Copy, Debug)]
pub struct Avx512(());

/// AVX2: 8 lanes, masks as the bits of a u32 (all-ones lanes only where an instruction takes
/// one: a kernel's many masks then stay in general registers instead of vectors spilled to the
/// stack, 2.6 times faster on the bench batch, docs/benchmarks.md).
#[derive(Clone, Copy, Debug)]
pub struct Avx2(());

impl Avx512 {
    pub fn detect() -> Option<Avx512> {
        is_x86_feature_detected!("avx512f").then_some(Avx512(()))
    }

    pub fn run<K: Vectorized>(self, k: K) -> K::Output {
        #[target_feature(enable = "avx512f")]
        fn enter<K: Vectorized>(s: Avx512, k: K) -> K::Output {
            k.run(s)
        }
        // SAFETY: the token exists, so `detect` saw AVX-512F on this CPU.
        unsafe { enter(self, k) }
    }
}

impl Avx2 {
    pub fn detect() -> Option<Avx2> {
        is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }

    pub fn run<K: Vectorized>(self, k: K) -> K::Output {
        #[target_feature(enable = "avx2")]
        fn enter<K: Vectorized>(s: Avx2, k: K) -> K::Output {
            k.run(s)
        }
        // SAFETY: the token exists, so `detect` saw AVX2 on this CPU.
        unsafe { enter(self, k) }
    }
}

// SAFETY (every `unsafe` block from here on, and in `avx512bw.rs`): the intrinsic's
// instruction set is the token's, which the CPU has (see `detect`); loads and stores are
// unaligned and bounded by the slice-length checks just before them; the gathers read only
// indices that were just checked to be within `base`.

impl Simd for Avx512 {
    const WIDTH: usize = 16;
    type V = __m512i;
    type M = __mmask16;
    own_wide!();

    #[inline(always)]
    fn splat(self, x: u32) -> __m512i {
        unsafe { _mm512_set1_epi32(x as i32) }
    }
    #[inline(always)]
    fn load(self, x: &[u32]) -> __m512i {
        assert!(x.len() >= 16);
        unsafe { _mm512_loadu_si512(x.as_ptr().cast()) }
    }
    #[inline(always)]
    fn store(self, v: __m512i, out: &mut [u32]) {
        assert!(out.len() >= 16);
        unsafe { _mm512_storeu_si512(out.as_mut_ptr().cast(), v) }
    }
    #[inline(always)]
    fn add(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_add_epi32(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_sub_epi32(a, b) }
    }
    #[inline(always)]
    fn min(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_min_epu32(a, b) }
    }
    #[inline(always)]
    fn max(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_max_epu32(a, b) }
    }
    #[inline(always)]
    fn and(self, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_and_si512(a, b) }
    }
    #[inline(always)]
    fn shl_var(self, a: __m512i, n: __m512i) -> __m512i {
        unsafe { _mm512_sllv_epi32(a, n) }
    }
    #[inline(always)]
    fn shr1(self, a: __m512i) -> __m512i {
        unsafe { _mm512_srli_epi32::<1>(a) }
    }
    #[inline(always)]
    fn shl31(self, a: __m512i) -> __m512i {
        unsafe { _mm512_slli_epi32::<31>(a) }
    }
    #[inline(always)]
    fn select(self, m: __mmask16, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mask_blend_epi32(m, b, a) }
    }
    #[inline(always)]
    fn add_if(self, m: __mmask16, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mask_add_epi32(a, m, a, b) }
    }
    #[inline(always)]
    fn sub_if(self, m: __mmask16, a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mask_sub_epi32(a, m, a, b) }
    }
    #[inline(always)]
    fn inc_if(self, m: __mmask16, a: __m512i) -> __m512i {
        self.add_if(m, a, self.splat(1))
    }
    #[inline(always)]
    fn dec_if(self, m: __mmask16, a: __m512i) -> __m512i {
        self.sub_if(m, a, self.splat(1))
    }
    #[inline(always)]
    fn eq(self, a: __m512i, b: __m512i) -> __mmask16 {
        unsafe { _mm512_cmpeq_epu32_mask(a, b) }
    }
    #[inline(always)]
    fn lt(self, a: __m512i, b: __m512i) -> __mmask16 {
        unsafe { _mm512_cmplt_epu32_mask(a, b) }
    }
    #[inline(always)]
    fn ge(self, a: __m512i, b: __m512i) -> __mmask16 {
        unsafe { _mm512_cmpge_epu32_mask(a, b) }
    }
    #[inline(always)]
    fn nonzero(self, a: __m512i) -> __mmask16 {
        unsafe { _mm512_test_epi32_mask(a, a) }
    }
    #[inline(always)]
    fn mask(self, all: bool) -> __mmask16 {
        if all {
            0xffff
        } else {
            0
        }
    }
    #[inline(always)]
    fn mand(self, a: __mmask16, b: __mmask16) -> __mmask16 {
        a & b
    }
    #[inline(always)]
    fn mor(self, a: __mmask16, b: __mmask16) -> __mmask16 {
        a | b
    }
    #[inline(always)]
    fn mnot(self, a: __mmask16) -> __mmask16 {
        !a
    }
    #[inline(always)]
    fn mandnot(self, a: __mmask16, b: __mmask16) -> __mmask16 {
        a & !b
    }
    #[inline(always)]
    fn bits(self, m: __mmask16) -> u32 {
        m as u32
    }
    #[inline(always)]
    fn gather(self, base: &[u32], index: __m512i, m: __mmask16) -> __m512i {
        let out_of_bounds = self.mandnot(m, self.lt(index, self.splat(base.len() as u32)));
        assert!(out_of_bounds == 0 && base.len() <= i32::MAX as usize, "gather index out of bounds");
        unsafe { _mm512_mask_i32gather_epi32::<4>(self.splat(0), m, index, base.as_ptr().cast()) }
    }
}

impl Avx2 {
    /// The all-ones lanes of bit mask `m`.
    #[inline(always)]
    fn lanes(self, m: u32) -> __m256i {
        let bit = unsafe { _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128) };
        unsafe { _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(m as i32), bit), bit) }
    }
    /// The bit mask of all-ones lanes `v`.
    #[inline(always)]
    fn of(self, v: __m256i) -> u32 {
        unsafe { _mm256_movemask_ps(_mm256_castsi256_ps(v)) as u32 }
    }
}

impl Simd for Avx2 {
    const WIDTH: usize = 8;
    type V = __m256i;
    type M = u32;
    own_wide!();

    #[inline(always)]
    fn splat(self, x: u32) -> __m256i {
        unsafe { _mm256_set1_epi32(x as i32) }
    }
    #[inline(always)]
    fn load(self, x: &[u32]) -> __m256i {
        assert!(x.len() >= 8);
        unsafe { _mm256_loadu_si256(x.as_ptr().cast()) }
    }
    #[inline(always)]
    fn store(self, v: __m256i, out: &mut [u32]) {
        assert!(out.len() >= 8);
        unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), v) }
    }
    #[inline(always)]
    fn add(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_add_epi32(a, b) }
    }
    #[inline(always)]
    fn sub(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_sub_epi32(a, b) }
    }
    #[inline(always)]
    fn min(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_min_epu32(a, b) }
    }
    #[inline(always)]
    fn max(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_max_epu32(a, b) }
    }
    #[inline(always)]
    fn and(self, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_and_si256(a, b) }
    }
    #[inline(always)]
    fn shl_var(self, a: __m256i, n: __m256i) -> __m256i {
        unsafe { _mm256_sllv_epi32(a, n) }
    }
    #[inline(always)]
    fn shr1(self, a: __m256i) -> __m256i {
        unsafe { _mm256_srli_epi32::<1>(a) }
    }
    #[inline(always)]
    fn shl31(self, a: __m256i) -> __m256i {
        unsafe { _mm256_slli_epi32::<31>(a) }
    }
    #[inline(always)]
    fn select(self, m: u32, a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_blendv_epi8(b, a, self.lanes(m)) }
    }
    #[inline(always)]
    fn add_if(self, m: u32, a: __m256i, b: __m256i) -> __m256i {
        self.add(a, self.and(self.lanes(m), b))
    }
    #[inline(always)]
    fn sub_if(self, m: u32, a: __m256i, b: __m256i) -> __m256i {
        self.sub(a, self.and(self.lanes(m), b))
    }
    /// A set lane is -1, so subtracting its lanes adds one.
    #[inline(always)]
    fn inc_if(self, m: u32, a: __m256i) -> __m256i {
        self.sub(a, self.lanes(m))
    }
    #[inline(always)]
    fn dec_if(self, m: u32, a: __m256i) -> __m256i {
        self.add(a, self.lanes(m))
    }
    #[inline(always)]
    fn eq(self, a: __m256i, b: __m256i) -> u32 {
        self.of(unsafe { _mm256_cmpeq_epi32(a, b) })
    }
    /// AVX2 compares signed only: a >= b (unsigned) exactly when max(a, b) == a.
    #[inline(always)]
    fn ge(self, a: __m256i, b: __m256i) -> u32 {
        self.eq(self.max(a, b), a)
    }
    #[inline(always)]
    fn lt(self, a: __m256i, b: __m256i) -> u32 {
        self.mnot(self.ge(a, b))
    }
    #[inline(always)]
    fn nonzero(self, a: __m256i) -> u32 {
        self.mnot(self.eq(a, self.splat(0)))
    }
    bit_masks!(0xff);
    #[inline(always)]
    fn gather(self, base: &[u32], index: __m256i, m: u32) -> __m256i {
        let out_of_bounds = self.mandnot(m, self.lt(index, self.splat(base.len() as u32)));
        assert!(
            self.bits(out_of_bounds) == 0 && base.len() <= i32::MAX as usize,
            "gather index out of bounds"
        );
        unsafe { _mm256_mask_i32gather_epi32::<4>(self.splat(0), base.as_ptr().cast(), index, self.lanes(m)) }
    }
}
