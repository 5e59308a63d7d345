//! The released code's CIM penalty terms, as written there (not as the paper defines them), for reproducing it.
//!
//! The released code applies each term element-wise to the policy outputs with `x = δ²/2` and no σ inside `x`:
//!
//! | [`ReleasedKind`] | variant | term at `x` |
//! |---|---|---|
//! | [`Exact`](ReleasedKind::Exact) | "CIM" | `κ₀·exp(−x/σ²)` |
//! | [`First`](ReleasedKind::First) | CIM-1 | `x` |
//! | [`Second`](ReleasedKind::Second) | CIM-2 | `κ₀·(x − x²/2)` |
//!
//! with `κ₀ = 1/(√(2π)σ)`. The "CIM" term is the kernel value itself, which *decreases* as the policies move apart,
//! so a penalty `α·term` rewards moving away; the CIM-1 and CIM-2 terms lack the `1/σ²` of the Taylor forms
//! ([`TaylorGaussian`](crate::TaylorGaussian) has the correct ones).

use crate::kernel::check_positive;
use crate::special::INV_SQRT_2PI;
use crate::{Error, Kernel};

/// Which released-code term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReleasedKind {
    /// "CIM": `κ₀·exp(−x/σ²)` (inverted: rewards moving away).
    Exact,
    /// CIM-1: `x` (no kernel constant).
    First,
    /// CIM-2: `κ₀·(x − x²/2)`.
    Second,
}

/// A released-code term as a [`Kernel`] whose [`Kernel::cim_squared_at`]`(d)` is the term at `x = d/2`, so that
/// every CIM function of this crate evaluates it where it would evaluate a CIM²; `κ(0) = κ₀` and
/// `κ(d) = κ₀ − term`. Not a positive-definite kernel.
///
/// ```
/// use divergence::{Kernel, released::{ReleasedKind, ReleasedTerm}};
/// let first = ReleasedTerm::new(ReleasedKind::First, 1.0)?;
/// assert_eq!(first.cim_squared_at(1.0), 0.5); // x = δ²/2
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReleasedTerm {
    kind: ReleasedKind,
    sigma: f64,
    kappa0: f64,
}

impl ReleasedTerm {
    /// The term of `kind` with kernel width `sigma`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`name = "sigma"`) unless `sigma` is finite and > 0.
    ///
    /// ```
    /// use divergence::{Error, released::{ReleasedKind, ReleasedTerm}};
    /// let e = ReleasedTerm::new(ReleasedKind::Second, 0.0).unwrap_err();
    /// assert_eq!(e, Error::InvalidParameter { name: "sigma", value: 0.0 });
    /// ```
    pub fn new(kind: ReleasedKind, sigma: f64) -> Result<Self, Error> {
        let sigma = check_positive("sigma", sigma)?;
        Ok(Self {
            kind,
            sigma,
            kappa0: INV_SQRT_2PI / sigma,
        })
    }

    /// Which term.
    pub fn kind(&self) -> ReleasedKind {
        self.kind
    }

    /// The term at squared distance `d` (`x = d/2`).
    fn term(&self, d: f64) -> f64 {
        let x = 0.5 * d;
        match self.kind {
            ReleasedKind::Exact => self.kappa0 * (-x / (self.sigma * self.sigma)).exp(),
            ReleasedKind::First => x,
            ReleasedKind::Second => self.kappa0 * (x - 0.5 * x * x),
        }
    }

    /// The term's derivative with respect to `d`.
    fn term_derivative(&self, d: f64) -> f64 {
        let x = 0.5 * d;
        let s2 = self.sigma * self.sigma;
        match self.kind {
            ReleasedKind::Exact => -self.kappa0 * (-x / s2).exp() * 0.5 / s2,
            ReleasedKind::First => 0.5,
            ReleasedKind::Second => self.kappa0 * 0.5 * (1.0 - x),
        }
    }
}

impl Kernel for ReleasedTerm {
    fn value(&self, d: f64) -> f64 {
        self.kappa0 - self.term(d)
    }
    fn derivative(&self, d: f64) -> f64 {
        -self.term_derivative(d)
    }
    fn value_at_zero(&self) -> f64 {
        self.kappa0
    }
    fn cim_squared_at(&self, d: f64) -> f64 {
        self.term(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Values by hand from the released code's formulas (docs/PROTOCOLS.md §2.1) at σ = 1, δ = 1: x = 0.5, κ₀ = 1/√(2π).
    // Tolerance 1e-15: one or two roundings of numbers below 1.
    #[test]
    fn terms_at_one() {
        let k0 = INV_SQRT_2PI;
        let e = ReleasedTerm::new(ReleasedKind::Exact, 1.0).unwrap();
        let f = ReleasedTerm::new(ReleasedKind::First, 1.0).unwrap();
        let s = ReleasedTerm::new(ReleasedKind::Second, 1.0).unwrap();
        assert!((e.cim_squared_at(1.0) - k0 * (-0.5f64).exp()).abs() < 1e-15);
        assert_eq!(f.cim_squared_at(1.0), 0.5);
        assert!((s.cim_squared_at(1.0) - k0 * 0.375).abs() < 1e-15);
        // The inverted term decreases with distance: it rewards moving away.
        assert!(e.cim_squared_at(4.0) < e.cim_squared_at(1.0));
        assert_eq!(e.kind(), ReleasedKind::Exact);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        // Central differences with h = 1e-6 on smooth scalar functions: error O(h²) ≈ 1e-12, rounding ≈ 1e-10.
        for kind in [
            ReleasedKind::Exact,
            ReleasedKind::First,
            ReleasedKind::Second,
        ] {
            let t = ReleasedTerm::new(kind, 0.7).unwrap();
            for d in [0.1, 1.0, 3.0] {
                let h = 1e-6;
                let fd = (t.cim_squared_at(d + h) - t.cim_squared_at(d - h)) / (2.0 * h);
                assert!((fd + t.derivative(d)).abs() < 1e-8, "{kind:?} at {d}");
                assert!((t.value(d) + t.cim_squared_at(d) - t.value_at_zero()).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn rejects_a_width_that_is_not_positive() {
        for sigma in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                ReleasedTerm::new(ReleasedKind::Exact, sigma).is_err(),
                "{sigma}"
            );
        }
    }
}
