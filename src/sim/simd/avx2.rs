//! The AVX2 lanes: [`V4`], four f64 in one AVX register, and [`Avx2`], the proof that the
//! processor has AVX2 without which no `V4` can be made.
//!
//! Every `unsafe` block here calls AVX intrinsics, which are sound only on a processor with
//! AVX. The invariant that makes them sound is kept by the types: an [`Avx2`] is made only by
//! [`Avx2::detect`], after the run-time check; a `V4` or a [`V4Mask`] only from an `Avx2`
//! ([`Avx2::splat`], [`Avx2::load`]) or from other `V4`s. So where a `V4` exists, the processor
//! has AVX2.
//!
//! The functions compiled for AVX2 elsewhere (`#[target_feature(enable = "avx2")]`) follow one
//! style: a safe `fn` that takes the `Avx2` token (after `self`), called in an `unsafe` block
//! whose SAFETY comment names the token.

use super::{Four, Mask, Wide};
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitAndAssign, BitOr, Div, Mul, Neg, Not, Sub};

/// The processor has AVX2 (checked at run time by [`Avx2::detect`], the only way to make one).
#[derive(Clone, Copy, Debug)]
pub struct Avx2(());

impl Avx2 {
    /// The token, where the processor has AVX2.
    pub fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Self(()))
    }

    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(self, x: f64) -> V4 {
        // SAFETY: the token proves AVX (see the module doc).
        V4(unsafe { _mm256_set1_pd(x) })
    }

    /// The four f64 of `x`.
    #[inline(always)]
    pub fn load(self, x: &[f64; 4]) -> V4 {
        // SAFETY: the token proves AVX; `x` is 32 readable bytes.
        V4(unsafe { _mm256_loadu_pd(x.as_ptr()) })
    }
}

/// Four f64 lanes in one AVX register (see the module doc for why one exists only where the
/// processor has AVX2).
#[derive(Clone, Copy, Debug)]
pub struct V4(__m256d);

/// The comparisons of [`V4`].
#[derive(Clone, Copy, Debug)]
pub struct V4Mask(__m256d);

/// Rows `r[s]` of four values each into four lanes: lane `s` of output `c` is `r[s][c]`.
#[inline(always)]
pub fn transpose(r: [V4; 4]) -> [V4; 4] {
    let r = [r[0].0, r[1].0, r[2].0, r[3].0];
    // SAFETY: AVX, proven by the `V4`s.
    unsafe {
        let (t0, t1) = (
            _mm256_unpacklo_pd(r[0], r[1]),
            _mm256_unpackhi_pd(r[0], r[1]),
        );
        let (t2, t3) = (
            _mm256_unpacklo_pd(r[2], r[3]),
            _mm256_unpackhi_pd(r[2], r[3]),
        );
        [
            V4(_mm256_permute2f128_pd::<0x20>(t0, t2)),
            V4(_mm256_permute2f128_pd::<0x20>(t1, t3)),
            V4(_mm256_permute2f128_pd::<0x31>(t0, t2)),
            V4(_mm256_permute2f128_pd::<0x31>(t1, t3)),
        ]
    }
}

impl Wide for V4 {
    type Mask = V4Mask;
    type Token = Avx2;

    #[inline(always)]
    fn splat(t: Avx2, x: f64) -> Self {
        t.splat(x)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: AVX, proven by `self`.
        Self(unsafe { _mm256_sqrt_pd(self.0) })
    }

    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: AVX, proven by `self`.
        Self(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }

    #[inline(always)]
    fn gt(self, o: Self) -> V4Mask {
        // SAFETY: AVX, proven by `self`.
        V4Mask(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
    }

    #[inline(always)]
    fn lt(self, o: Self) -> V4Mask {
        // SAFETY: AVX, proven by `self`.
        V4Mask(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }

    #[inline(always)]
    fn le(self, o: Self) -> V4Mask {
        // SAFETY: AVX, proven by `self`.
        V4Mask(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
    }

    #[inline(always)]
    fn ge(self, o: Self) -> V4Mask {
        // SAFETY: AVX, proven by `self`.
        V4Mask(unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0) })
    }

    #[inline(always)]
    fn eq(self, o: Self) -> V4Mask {
        // SAFETY: AVX, proven by `self`.
        V4Mask(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) })
    }
}

impl Four for V4 {
    #[inline(always)]
    fn lanes(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: AVX, proven by `self`; `out` is 32 writable bytes.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
}

impl Mask<V4> for V4Mask {
    #[inline(always)]
    fn select(self, a: V4, b: V4) -> V4 {
        // SAFETY: AVX, proven by `self`.
        V4(unsafe { _mm256_blendv_pd(b.0, a.0, self.0) })
    }

    #[inline(always)]
    fn bits(self) -> u32 {
        // SAFETY: AVX, proven by `self`.
        (unsafe { _mm256_movemask_pd(self.0) }) as u32
    }
}

impl BitAnd for V4Mask {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        // SAFETY: AVX, proven by `self`.
        Self(unsafe { _mm256_and_pd(self.0, o.0) })
    }
}

impl BitOr for V4Mask {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        // SAFETY: AVX, proven by `self`.
        Self(unsafe { _mm256_or_pd(self.0, o.0) })
    }
}

impl Not for V4Mask {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        // SAFETY: AVX, proven by `self`. The xor with all ones flips every bit of the mask.
        Self(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
}

impl BitAndAssign for V4Mask {
    #[inline(always)]
    fn bitand_assign(&mut self, o: Self) {
        *self = *self & o;
    }
}

impl Neg for V4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: AVX, proven by `self`.
        Self(unsafe { _mm256_xor_pd(_mm256_set1_pd(-0.0), self.0) })
    }
}

macro_rules! lanewise {
    ($($trait:ident $method:ident $op:ident),*) => {$(
        impl $trait for V4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                // SAFETY: AVX, proven by `self`.
                Self(unsafe { $op(self.0, o.0) })
            }
        }
    )*};
}

lanewise!(Add add _mm256_add_pd, Sub sub _mm256_sub_pd, Mul mul _mm256_mul_pd, Div div _mm256_div_pd);

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of `V4` is the operation of `f64`; the test says when it cannot run.
    #[test]
    fn each_avx2_lane_is_the_scalar_operation() {
        let Some(t) = Avx2::detect() else {
            eprintln!("SKIPPED: no AVX2 on this processor, V4 cannot be made");
            return;
        };
        let (a, b) = ([1.5, -2.0, f64::NAN, 0.0], [0.5, 3.0, 1.0, -0.0]);
        let (va, vb) = (t.load(&a), t.load(&b));
        let sum = (va + vb).lanes();
        assert_eq!([sum[0], sum[1], sum[3]], [2.0, 1.0, 0.0]);
        assert!(sum[2].is_nan());
        assert_eq!(va.gt(vb).bits(), 0b0001);
        assert_eq!((!va.gt(vb)).bits(), 0b1110);
        assert_eq!(va.gt(vb).select(va, vb).lanes()[1], 3.0);
        assert_eq!((-va).lanes()[1], 2.0);
        let rows = [
            [1.0, 2.0, 3.0, 4.0],
            [5.0, 6.0, 7.0, 8.0],
            [9.0; 4],
            [0.0; 4],
        ];
        let cols = transpose(rows.map(|r| t.load(&r)));
        assert_eq!(cols[1].lanes(), [2.0, 6.0, 9.0, 0.0]);
    }
}
