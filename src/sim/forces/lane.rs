//! Four f64 lanes, each operation lane by lane: plain IEEE arithmetic that the compiler turns
//! into SIMD instructions as wide as the target allows (two lanes per SSE2 instruction, four
//! with AVX), with the same bits either way.

use std::ops::{Add, BitAnd, BitAndAssign, Div, Mul, Neg, Sub};

/// Four f64 lanes.
#[derive(Clone, Copy, Debug)]
pub(super) struct F4(pub [f64; 4]);

/// Four lanes of a comparison: all ones where true, zero where false (the form of SIMD
/// comparisons, so that the compiler keeps them in vector registers).
#[derive(Clone, Copy, Debug)]
pub(super) struct M4([u64; 4]);

impl F4 {
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        Self([x; 4])
    }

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

    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// Lanes where `self > o` (false where either is NaN).
    #[inline(always)]
    pub fn gt(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a > b)
    }

    /// Lanes where `self < o`.
    #[inline(always)]
    pub fn lt(self, o: Self) -> M4 {
        self.cmp(o, |a, b| a < b)
    }
}

impl M4 {
    /// `a` where true, `b` where false.
    #[inline(always)]
    pub fn select(self, a: F4, b: F4) -> F4 {
        F4(std::array::from_fn(|s| {
            let m = self.0[s];
            f64::from_bits((a.0[s].to_bits() & m) | (b.0[s].to_bits() & !m))
        }))
    }

    /// Bit `s` set where lane `s` is true.
    #[inline(always)]
    pub fn bits(self) -> u32 {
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
