//! Four f64 lanes, each operation lane by lane, behind one trait ([`Wide`]) so that the pair law
//! is written once (in [`crate::sim::laws`], over any `Wide`): `f64`, one lane, for the scalar
//! law; [`F4`], plain IEEE arithmetic that the compiler turns into SIMD instructions as wide as
//! the target allows (two lanes per SSE2 instruction, four with AVX); and, on x86-64,
//! [`avx2::V4`], one AVX register, for the kernels compiled with AVX2. The bits are the same in
//! every case: each lane is the one correctly rounded IEEE operation.
//!
//! Which kernels run is a [`Kernel`] setting, resolved once into an [`avx2::Avx2`] token (or
//! none) by a run-time check of the processor: nothing here reads the environment.

#[cfg(target_arch = "x86_64")]
pub mod avx2;

use std::ops::{Add, BitAnd, BitAndAssign, BitOr, Div, Mul, Neg, Not, Sub};

/// Lanes of f64 and the operations of the pair law on them.
pub trait Wide:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A comparison's lanes.
    type Mask: Mask<Self>;
    /// What making a value from nothing takes: `()` for the portable lanes, the proof that
    /// the processor has AVX2 for [`avx2::V4`].
    type Token: Copy;
    /// `x` in every lane.
    fn splat(t: Self::Token, x: f64) -> Self;
    /// The square root, lane by lane.
    fn sqrt(self) -> Self;
    /// The absolute value, lane by lane.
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
}

/// Four lanes that can be read out.
pub trait Four: Wide {
    /// The four values.
    fn lanes(self) -> [f64; 4];
}

/// The lanes of a comparison: all ones where true, zero where false (the form of SIMD
/// comparisons, so that the compiler keeps them in vector registers).
pub trait Mask<W>:
    Copy + BitAnd<Output = Self> + BitAndAssign + BitOr<Output = Self> + Not<Output = Self>
{
    /// `a` where true, `b` where false.
    fn select(self, a: W, b: W) -> W;
    /// Bit `s` set where lane `s` is true.
    fn bits(self) -> u32;
}

/// Four f64 lanes.
#[derive(Clone, Copy, Debug)]
pub struct F4(pub [f64; 4]);

/// The comparisons of [`F4`].
#[derive(Clone, Copy, Debug)]
pub struct M4([u64; 4]);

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
    type Token = ();

    #[inline(always)]
    fn splat(_: (), x: f64) -> Self {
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
}

impl Four for F4 {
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

impl Not for M4 {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self(self.0.map(|m| !m))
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

/// One lane: the scalar law is the lanes' law on `f64`, its comparisons `bool`.
impl Wide for f64 {
    type Mask = bool;
    type Token = ();

    #[inline(always)]
    fn splat(_: (), x: f64) -> Self {
        x
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }

    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }

    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }

    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }

    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }

    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }

    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
}

impl Mask<f64> for bool {
    #[inline(always)]
    fn select(self, a: f64, b: f64) -> f64 {
        if self { a } else { b }
    }

    #[inline(always)]
    fn bits(self) -> u32 {
        u32::from(self)
    }
}

/// Which kernels the hot loops (the pair loop's lanes, the drift) take: a setting of the run,
/// chosen by the caller (the CLI reads it from `SAND_LANES`). The bits are the same either way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Kernel {
    /// AVX2 where the processor has it, the portable lanes elsewhere.
    #[default]
    Auto,
    /// The portable lanes (SSE2 on x86-64), whatever the processor has.
    Portable,
}

impl Kernel {
    /// The AVX2 token where this choice takes AVX2 and the processor has it.
    pub fn avx2(self) -> Option<Avx2> {
        match self {
            Kernel::Auto => Avx2::detect(),
            Kernel::Portable => None,
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

/// No AVX2 off x86-64: the token cannot be made.
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy, Debug)]
pub enum Avx2 {}

#[cfg(not(target_arch = "x86_64"))]
impl Avx2 {
    /// Never: there is no AVX2 here.
    pub fn detect() -> Option<Self> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lane_is_the_scalar_operation() {
        let a = F4([1.5, -2.0, f64::NAN, 0.0]);
        let b = F4([0.5, 3.0, 1.0, -0.0]);
        assert_eq!((!a.gt(b)).bits(), 0b1110);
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
