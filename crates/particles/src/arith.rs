//! The arithmetic a particle step is computed with: plain f32 (what lavapipe does), fused
//! multiply-add, flushed subnormals (what an NVIDIA H100 does), and f64.
//!
//! Every effect is written once, generic over [`Arith`]; a variant changes only how each
//! operation rounds. WGSL lets an implementation fuse `a * b + c` into one rounding and flush
//! subnormals, so a correct GPU may produce any of these variants' results, and the comparison
//! policy accepts all of them.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A float type the simulation can run in: f32 (the GPU's) or f64 (the trade-off reference).
pub trait Real:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.0
    const ZERO: Self;
    /// 1.0
    const ONE: Self;
    /// Converts an f32 parameter (dt, an effect's constant) exactly.
    fn from_f32(x: f32) -> Self;
    /// `a * b + c` with one rounding.
    fn fma(a: Self, b: Self, c: Self) -> Self;
    /// Square root, correctly rounded.
    fn sqrt(self) -> Self;
    /// ±0 with the sign of a subnormal, anything else unchanged.
    fn flush(self) -> Self;
    /// WGSL `clamp(x, lo, hi)` = `min(max(x, lo), hi)`.
    fn clamp_to(self, lo: Self, hi: Self) -> Self;
}

macro_rules! real {
    ($t:ty, $exponent:expr, $sign:expr) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline(always)]
            fn from_f32(x: f32) -> Self {
                x as $t
            }
            #[inline(always)]
            fn fma(a: Self, b: Self, c: Self) -> Self {
                a.mul_add(b, c)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn flush(self) -> Self {
                // Zero exponent bits: zero or subnormal; keep the sign bit only. (Bit masks
                // rather than `is_subnormal`: several times faster in the debug-built tests.)
                let bits = self.to_bits();
                if bits & $exponent == 0 {
                    <$t>::from_bits(bits & $sign)
                } else {
                    self
                }
            }
            #[inline(always)]
            fn clamp_to(self, lo: Self, hi: Self) -> Self {
                // Not `f32::clamp`, which asserts on its bounds: the WGSL definition,
                // written with the same comparisons as the bounce's test.
                let x = if self < lo { lo } else { self };
                if x > hi {
                    hi
                } else {
                    x
                }
            }
        }
    };
}
real!(f32, 0x7f80_0000, 0x8000_0000);
real!(f64, 0x7ff0_0000_0000_0000, 0x8000_0000_0000_0000);

/// How each operation of a step rounds. The effects call these instead of the operators, so
/// one generic body gives every variant.
pub trait Arith<F: Real> {
    /// `a + b`.
    fn add(a: F, b: F) -> F;
    /// `a - b`.
    fn sub(a: F, b: F) -> F;
    /// `a * b`.
    fn mul(a: F, b: F) -> F;
    /// `a / b`.
    fn div(a: F, b: F) -> F;
    /// `sqrt(a)`.
    fn sqrt(a: F) -> F;
    /// `-a`.
    fn neg(a: F) -> F;
    /// `a * b + c`, where the WGSL source writes exactly that shape (`c + a * b`, `c - x * y`
    /// with `a = -x`): the one place a compiler may fuse.
    fn mul_add(a: F, b: F, c: F) -> F;
    /// A value as loaded from memory or a uniform (flushed by an FTZ device).
    fn load(a: F) -> F;
}

/// Every operation rounded on its own, subnormals kept: IEEE f32 as the CPU computes
/// `a + b * c`. Lavapipe's results are bit-identical to this variant.
#[derive(Debug, Clone, Copy, Default)]
pub struct Unfused;

/// `a * b + c` fused into one rounding wherever the WGSL has that shape; the NVIDIA H100's
/// results for `p + v * dt` are bit-identical to this variant.
#[derive(Debug, Clone, Copy, Default)]
pub struct Fused;

/// Another variant with every operation's inputs and result flushed to ±0 when subnormal, as
/// a GPU in flush-to-zero mode does (the H100 does).
#[derive(Debug, Clone, Copy, Default)]
pub struct FlushSubnormals<A>(A);

impl<F: Real> Arith<F> for Unfused {
    #[inline(always)]
    fn add(a: F, b: F) -> F {
        a + b
    }
    #[inline(always)]
    fn sub(a: F, b: F) -> F {
        a - b
    }
    #[inline(always)]
    fn mul(a: F, b: F) -> F {
        a * b
    }
    #[inline(always)]
    fn div(a: F, b: F) -> F {
        a / b
    }
    #[inline(always)]
    fn sqrt(a: F) -> F {
        a.sqrt()
    }
    #[inline(always)]
    fn neg(a: F) -> F {
        -a
    }
    #[inline(always)]
    fn mul_add(a: F, b: F, c: F) -> F {
        a * b + c
    }
    #[inline(always)]
    fn load(a: F) -> F {
        a
    }
}

impl<F: Real> Arith<F> for Fused {
    #[inline(always)]
    fn add(a: F, b: F) -> F {
        a + b
    }
    #[inline(always)]
    fn sub(a: F, b: F) -> F {
        a - b
    }
    #[inline(always)]
    fn mul(a: F, b: F) -> F {
        a * b
    }
    #[inline(always)]
    fn div(a: F, b: F) -> F {
        a / b
    }
    #[inline(always)]
    fn sqrt(a: F) -> F {
        a.sqrt()
    }
    #[inline(always)]
    fn neg(a: F) -> F {
        -a
    }
    #[inline(always)]
    fn mul_add(a: F, b: F, c: F) -> F {
        F::fma(a, b, c)
    }
    #[inline(always)]
    fn load(a: F) -> F {
        a
    }
}

impl<F: Real, A: Arith<F>> Arith<F> for FlushSubnormals<A> {
    #[inline(always)]
    fn add(a: F, b: F) -> F {
        A::add(a.flush(), b.flush()).flush()
    }
    #[inline(always)]
    fn sub(a: F, b: F) -> F {
        A::sub(a.flush(), b.flush()).flush()
    }
    #[inline(always)]
    fn mul(a: F, b: F) -> F {
        A::mul(a.flush(), b.flush()).flush()
    }
    #[inline(always)]
    fn div(a: F, b: F) -> F {
        A::div(a.flush(), b.flush()).flush()
    }
    #[inline(always)]
    fn sqrt(a: F) -> F {
        A::sqrt(a.flush()).flush()
    }
    #[inline(always)]
    fn neg(a: F) -> F {
        A::neg(a.flush()).flush()
    }
    #[inline(always)]
    fn mul_add(a: F, b: F, c: F) -> F {
        A::mul_add(a.flush(), b.flush(), c.flush()).flush()
    }
    #[inline(always)]
    fn load(a: F) -> F {
        a.flush()
    }
}

/// The f32 arithmetic variants a correct GPU may use; the policy accepts each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// [`Unfused`]: lavapipe.
    Unfused,
    /// [`Fused`].
    Fused,
    /// [`FlushSubnormals`] over [`Unfused`].
    FlushSubnormals,
    /// [`FlushSubnormals`] over [`Fused`]: the H100.
    FusedFlushSubnormals,
}

impl Variant {
    /// All four, the reference (Unfused) first.
    pub const ALL: [Variant; 4] = [
        Variant::Unfused,
        Variant::Fused,
        Variant::FlushSubnormals,
        Variant::FusedFlushSubnormals,
    ];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Unfused => "unfused",
            Variant::Fused => "fused",
            Variant::FlushSubnormals => "ftz",
            Variant::FusedFlushSubnormals => "fused+ftz",
        }
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fused_rounds_once_and_unfused_twice() {
        // 1 + e and 1 - e: the exact product is 1 - e^2, which rounds to 1 in two steps and
        // stays just below 1 when fused.
        let e = f32::EPSILON;
        let (a, b, c) = (1.0 + e, 1.0 - e, -1.0f32);
        assert_eq!(<Unfused as Arith<f32>>::mul_add(a, b, c), 0.0);
        assert_eq!(<Fused as Arith<f32>>::mul_add(a, b, c), -e * e);
    }

    #[test]
    fn flushing_turns_subnormal_inputs_and_results_into_signed_zero() {
        type Ftz = FlushSubnormals<Unfused>;
        let tiny = 1e-40f32;
        assert!(tiny.is_subnormal());
        assert_eq!(<Ftz as Arith<f32>>::add(tiny, 0.0), 0.0);
        assert!(<Ftz as Arith<f32>>::mul(-tiny, 1.0).is_sign_negative());
        // A normal product of normal inputs whose result underflows.
        assert_eq!(<Ftz as Arith<f32>>::mul(1e-20, 1e-20), 0.0);
        assert_eq!(<Unfused as Arith<f32>>::mul(1e-20, 1e-20), 1e-40);
        assert_eq!(<Ftz as Arith<f32>>::load(-1e-45), 0.0);
    }

    #[test]
    fn clamp_is_the_wgsl_one() {
        assert_eq!(2.0f32.clamp_to(-1.0, 1.0), 1.0);
        assert_eq!((-7.0f32).clamp_to(-1.0, 1.0), -1.0);
        assert!(f32::NAN.clamp_to(-1.0, 1.0).is_nan());
    }
}
