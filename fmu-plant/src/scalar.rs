//! The number type of the right-hand side: `f64` for simulation, `Complex64` so that
//! [`crate::linearize`] differentiates the very same code by the complex step.

use num_complex::Complex64;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic eqs. (1)–(4) need, over `f64` and `Complex64`. Every operation is analytic,
/// so the complex step f(x + i ε)/ε gives exact first derivatives.
pub trait Scalar:
    Copy
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// The real part: branches (atmosphere layers) are chosen on it.
    fn re(self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    /// self^e for a real exponent.
    fn powf(self, e: f64) -> Self;
}

impl Scalar for f64 {
    fn re(self) -> f64 {
        self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn powf(self, e: f64) -> Self {
        f64::powf(self, e)
    }
}

impl Scalar for Complex64 {
    fn re(self) -> f64 {
        self.re
    }
    fn sin(self) -> Self {
        Complex64::sin(self)
    }
    fn cos(self) -> Self {
        Complex64::cos(self)
    }
    fn sqrt(self) -> Self {
        Complex64::sqrt(self)
    }
    fn exp(self) -> Self {
        Complex64::exp(self)
    }
    fn powf(self, e: f64) -> Self {
        Complex64::powf(self, e)
    }
}
