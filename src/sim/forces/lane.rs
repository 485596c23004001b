//! Four f64 lanes, each operation lane by lane, behind one trait ([`Wide`]) so that the pair law
//! is written once: [`F4`], plain IEEE arithmetic that the compiler turns into SIMD
//! instructions as wide as the target allows (two lanes per SSE2 instruction, four with AVX),
//! and, on x86-64, [`V4`], one AVX register, for the kernel compiled with AVX2. The bits are the
//! same in every case: each lane is the one correctly rounded IEEE operation.

use std::ops::{Add, BitAnd, BitAndAssign, BitOr, Div, Mul, Neg, Sub};

/// Four f64 lanes and the operations of the pair law on them.
pub(super) trait Wide:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A comparison's four lanes.
    type Mask: Mask<Self>;
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// Lanes where `self > o` (false where either is NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// Lanes where `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// Lanes where `self <= o`.
    fn le(self, o: Self) -> Self::Mask;
    /// Lanes where `self >= o`.
    fn ge(self, o: Self) -> Self::Mask;
    /// Lanes where `self == o`.
    fn eq(self, o: Self) -> Self::Mask;
    /// The four values.
    fn lanes(self) -> [f64; 4];
}

/// Four lanes of a comparison: all ones where true, zero where false (the form of SIMD
/// comparisons, so that the compiler keeps them in vector registers).
pub(super) trait Mask<W>:
    Copy + BitAnd<Output = Self> + BitAndAssign + BitOr<Output = Self>
{
    /// `a` where true, `b` where false.
    fn select(self, a: W, b: W) -> W;
    /// Bit `s` set where lane `s` is true.
    fn bits(self) -> u32;
}

/// Four f64 lanes.
#[derive(Clone, Copy, Debug)]
pub(super) struct F4(pub [f64; 4]);

/// The comparisons of [`F4`].
#[derive(Clone, Copy, Debug)]
pub(super) struct M4([u64; 4]);

impl F4 {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Self(self.0.map(f))
    }

    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Self(std::array::from_fn(|s| f(self.0[s], o.0[s])))
    }

    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> M4 {
        M4(std::array::from_fn(|s| {
            0u64.wrapping_sub(u64::from(f(self.0[s], o.0[s])))
        }))
    }
}

impl Wide for F4 {
    type Mask = M4;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; 4])
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }

    #[inline(always)]
    fn gt(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a > b)
    }

    #[inline(always)]
    fn lt(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a < b)
    }

    #[inline(always)]
    fn le(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a <= b)
    }

    #[inline(always)]
    fn ge(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a >= b)
    }

    #[inline(always)]
    fn eq(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a == b)
    }

    #[inline(always)]
    fn lanes(self) -> [f64; 4] {
        self.0
    }
}

impl Mask<F4> for M4 {
    #[inline(always)]
    fn select(self, a: F4, b: F4) -> F4 {
        F4(std::array::from_fn(|s| {
            let m = self.0[s];
            f64::from_bits((a.0[s].to_bits() & m) | (b.0[s].to_bits() & !m))
        }))
    }

    #[inline(always)]
    fn bits(self) -> u32 {
        (0..4).fold(0, |m, s| m | (((self.0[s] >> 63) as u32) << s))
    }
}

impl BitAnd for M4 {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Self(std::array::from_fn(|s| self.0[s] & o.0[s]))
    }
}

impl BitOr for M4 {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        Self(std::array::from_fn(|s| self.0[s] | o.0[s]))
    }
}

impl BitAndAssign for M4 {
    #[inline(always)]
    fn bitand_assign(&mut self, o: Self) {
        *self = *self & o;
    }
}

impl Neg for F4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

macro_rules! lanewise {
    ($($trait:ident $method:ident $op:tt),*) => {$(
        impl $trait for F4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
    )*};
}

lanewise!(Add add +, Sub sub -, Mul mul *, Div div /);

/// Four f64 lanes in one AVX register.
///
/// Its operations are AVX instructions: a `V4` is only made ([`V4::load`], [`transpose`],
/// [`Wide::splat`]) inside the pair kernel compiled with AVX2, which runs only where the
/// processor has it (`crate::sim::cpu::use_avx2`).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(super) struct V4(std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Mask, V4, Wide};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitAndAssign, BitOr, Div, Mul, Neg, Sub};

    /// The comparisons of [`V4`].
    #[derive(Clone, Copy, Debug)]
    pub(in super::super) struct V4Mask(__m256d);

    // SAFETY (every `unsafe` block of this module): the instructions are AVX, and a `V4` or a
    // `V4Mask` exists only where the processor has AVX2 (see `V4`).

    impl V4 {
        /// The four f64 at `p`.
        ///
        /// # Safety
        /// `p` must be valid for reading 32 bytes, and the processor must have AVX2.
        #[inline(always)]
        pub(in super::super) unsafe fn load(p: *const f64) -> Self {
            Self(unsafe { _mm256_loadu_pd(p) })
        }
    }

    /// Rows `r[s]` of four values each into four lanes: lane `s` of output `c` is `r[s][c]`.
    #[inline(always)]
    pub(in super::super) fn transpose(r: [V4; 4]) -> [V4; 4] {
        let r = [r[0].0, r[1].0, r[2].0, r[3].0];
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

        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self(unsafe { _mm256_set1_pd(x) })
        }

        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(unsafe { _mm256_sqrt_pd(self.0) })
        }

        #[inline(always)]
        fn abs(self) -> Self {
            Self(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }

        #[inline(always)]
        fn gt(self, o: Self) -> V4Mask {
            V4Mask(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
        }

        #[inline(always)]
        fn lt(self, o: Self) -> V4Mask {
            V4Mask(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
        }

        #[inline(always)]
        fn le(self, o: Self) -> V4Mask {
            V4Mask(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
        }

        #[inline(always)]
        fn ge(self, o: Self) -> V4Mask {
            V4Mask(unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0) })
        }

        #[inline(always)]
        fn eq(self, o: Self) -> V4Mask {
            V4Mask(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) })
        }

        #[inline(always)]
        fn lanes(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }

    impl Mask<V4> for V4Mask {
        #[inline(always)]
        fn select(self, a: V4, b: V4) -> V4 {
            V4(unsafe { _mm256_blendv_pd(b.0, a.0, self.0) })
        }

        #[inline(always)]
        fn bits(self) -> u32 {
            (unsafe { _mm256_movemask_pd(self.0) }) as u32
        }
    }

    impl BitAnd for V4Mask {
        type Output = Self;
        #[inline(always)]
        fn bitand(self, o: Self) -> Self {
            Self(unsafe { _mm256_and_pd(self.0, o.0) })
        }
    }

    impl BitOr for V4Mask {
        type Output = Self;
        #[inline(always)]
        fn bitor(self, o: Self) -> Self {
            Self(unsafe { _mm256_or_pd(self.0, o.0) })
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
            Self(unsafe { _mm256_xor_pd(_mm256_set1_pd(-0.0), self.0) })
        }
    }

    macro_rules! lanewise {
        ($($trait:ident $method:ident $op:ident),*) => {$(
            impl $trait for V4 {
                type Output = Self;
                #[inline(always)]
                fn $method(self, o: Self) -> Self {
                    Self(unsafe { $op(self.0, o.0) })
                }
            }
        )*};
    }

    lanewise!(Add add _mm256_add_pd, Sub sub _mm256_sub_pd, Mul mul _mm256_mul_pd, Div div _mm256_div_pd);
}

#[cfg(target_arch = "x86_64")]
pub(super) use avx::transpose;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lane_is_the_scalar_operation() {
        let a = F4([1.5, -2.0, f64::NAN, 0.0]);
        let b = F4([0.5, 3.0, 1.0, -0.0]);
        let sum = (a + b).0;
        assert_eq!([sum[0], sum[1], sum[3]], [2.0, 1.0, 0.0]);
        assert!(sum[2].is_nan() && sum[3].is_sign_positive());
        assert_eq!((a / b).0[0], 3.0);
        assert_eq!(a.gt(b).bits(), 0b0001);
        assert_eq!(a.lt(b).bits(), 0b0010);
        assert_eq!(a.gt(b).select(a, b).0[1], 3.0);
        assert_eq!((-a).0[1], 2.0);
        assert_eq!(F4([4.0, 9.0, 2.25, 0.0]).sqrt().0, [2.0, 3.0, 1.5, 0.0]);
    }
}
