//! The portable vectors: plain arrays of u32 and bit masks, for any CPU. Every operation is
//! the lane-by-lane meaning the SIMD instruction sets give it (wrapping adds, unsigned
//! compares), written out, so the lockstep kernel on these is the kernel on AVX-512 or AVX2.

use super::{Simd, Vectorized};

/// Lanes of a portable vector.
const N: usize = 8;
/// Every lane's bit.
const ALL: u32 = (1 << N) - 1;

/// Plain arrays, masks with bit j for lane j; no instruction set needed.
#[derive(Clone, Copy, Debug, Default)]
pub struct Portable;

impl Portable {
    pub fn run<K: Vectorized>(self, k: K) -> K::Output {
        k.run(self)
    }
}

fn lanes(f: impl Fn(usize) -> u32) -> [u32; N] {
    std::array::from_fn(f)
}

fn bits(f: impl Fn(usize) -> bool) -> u32 {
    (0..N).fold(0, |m, j| m | ((f(j) as u32) << j))
}

fn set(m: u32, j: usize) -> bool {
    m >> j & 1 == 1
}

impl Simd for Portable {
    const WIDTH: usize = N;
    type V = [u32; N];
    type M = u32;
    own_wide!();

    #[inline(always)]
    fn splat(self, x: u32) -> [u32; N] {
        [x; N]
    }
    #[inline(always)]
    fn load(self, x: &[u32]) -> [u32; N] {
        x[..N].try_into().expect("N words")
    }
    #[inline(always)]
    fn store(self, v: [u32; N], out: &mut [u32]) {
        out[..N].copy_from_slice(&v);
    }
    #[inline(always)]
    fn add(self, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| a[j].wrapping_add(b[j]))
    }
    #[inline(always)]
    fn sub(self, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| a[j].wrapping_sub(b[j]))
    }
    #[inline(always)]
    fn min(self, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| a[j].min(b[j]))
    }
    #[inline(always)]
    fn max(self, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| a[j].max(b[j]))
    }
    #[inline(always)]
    fn and(self, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| a[j] & b[j])
    }
    #[inline(always)]
    fn shl_var(self, a: [u32; N], n: [u32; N]) -> [u32; N] {
        lanes(|j| a[j].checked_shl(n[j]).unwrap_or(0))
    }
    #[inline(always)]
    fn shr1(self, a: [u32; N]) -> [u32; N] {
        lanes(|j| a[j] >> 1)
    }
    #[inline(always)]
    fn shl31(self, a: [u32; N]) -> [u32; N] {
        lanes(|j| a[j] << 31)
    }
    #[inline(always)]
    fn select(self, m: u32, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| if set(m, j) { a[j] } else { b[j] })
    }
    #[inline(always)]
    fn add_if(self, m: u32, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| if set(m, j) { a[j].wrapping_add(b[j]) } else { a[j] })
    }
    #[inline(always)]
    fn sub_if(self, m: u32, a: [u32; N], b: [u32; N]) -> [u32; N] {
        lanes(|j| if set(m, j) { a[j].wrapping_sub(b[j]) } else { a[j] })
    }
    #[inline(always)]
    fn inc_if(self, m: u32, a: [u32; N]) -> [u32; N] {
        self.add_if(m, a, self.splat(1))
    }
    #[inline(always)]
    fn dec_if(self, m: u32, a: [u32; N]) -> [u32; N] {
        self.sub_if(m, a, self.splat(1))
    }
    #[inline(always)]
    fn eq(self, a: [u32; N], b: [u32; N]) -> u32 {
        bits(|j| a[j] == b[j])
    }
    #[inline(always)]
    fn lt(self, a: [u32; N], b: [u32; N]) -> u32 {
        bits(|j| a[j] < b[j])
    }
    #[inline(always)]
    fn ge(self, a: [u32; N], b: [u32; N]) -> u32 {
        bits(|j| a[j] >= b[j])
    }
    #[inline(always)]
    fn nonzero(self, a: [u32; N]) -> u32 {
        bits(|j| a[j] != 0)
    }
    bit_masks!(ALL);
    #[inline(always)]
    fn gather(self, base: &[u32], index: [u32; N], m: u32) -> [u32; N] {
        lanes(|j| if set(m, j) { base[index[j] as usize] } else { 0 })
    }
}
