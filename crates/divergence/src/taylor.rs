//! Taylor approximations of the Gaussian CIM² (Eqs. CIM1, CIM2 and beyond).

use crate::kernel::check_positive;
use crate::special::INV_SQRT_2PI;
use crate::{Error, Kernel};

/// The order-`k` Taylor approximation of the Gaussian-kernel CIM², usable
/// wherever a [`Kernel`] is.
///
/// With `t = ‖x − y‖²/(2σ²)` and `κ₀ = 1/(√(2π)σ)`, the exact Gaussian CIM² is
/// `κ₀(1 − e^{−t}) = κ₀ Σ_{m≥1} (−1)^{m+1} t^m/m!`, and this type's CIM² is
/// the partial sum
///
/// `S_k = κ₀ Σ_{m=1..k} (−1)^{m+1} t^m / m!`.
///
/// `k = 1` is PPO-CIM-1 (Eq. CIM1: `κ₀ t`), `k = 2` is PPO-CIM-2 (Eq. CIM2:
/// `κ₀ (t − t²/2)`), with the paper's prefactor `1/(2πσ)` replaced by `κ₀` and
/// with the alternating signs and `σ^{2m}` that the paper's printed series
/// omits (errata §3).
///
/// **Trait subtlety.** The trait describes a kernel by `κ(d)`, and `cim_squared`
/// computes `κ(0) − κ(d)`. So this type reports `κ(0) = κ₀` and
/// `κ(d) = κ₀(1 − S_k/κ₀)`, which makes `κ(0) − κ(d)` equal the Taylor CIM²;
/// [`Kernel::cim_squared_at`] returns `S_k` directly, without that
/// subtraction. It is *not* a positive-definite kernel and its "CIM" is not a
/// metric.
///
/// **Sign.** Odd orders over-estimate and even orders under-estimate the exact
/// value (`S_2 ≤ CIM² ≤ S_1`; errata §3). The second-order form
/// `κ₀ t(1 − t/2)` is maximal at `t = 1` (`‖Δ‖ = √2σ`) and negative for
/// `t > 2` (`‖Δ‖ > 2σ`). As a penalty `−α CIM-2²`, beyond `√2σ` its gradient
/// pushes θ *away* from θ_old, and beyond `2σ` it becomes an unbounded bonus
/// growing like `‖Δ‖⁴`: nothing then keeps the update in a trust region. Use
/// σ well above the typical ‖θ − θ_old‖, or odd orders.
///
/// Domain: `σ` finite `> 0`; `1 ≤ order ≤ MAX_ORDER` (170, beyond which `m!`
/// overflows f64).
///
/// ```
/// use divergence::{cim_squared, kernel::Gaussian, TaylorGaussian};
/// let (x, y) = ([3.0], [0.0]); // ‖Δ‖ = 3, σ = 1: t = 4.5
/// let k0 = 1.0 / (2.0 * std::f64::consts::PI).sqrt();
/// let cim1 = cim_squared(&TaylorGaussian::new(1.0, 1)?, &x, &y)?;
/// let cim2 = cim_squared(&TaylorGaussian::new(1.0, 2)?, &x, &y)?;
/// let exact = cim_squared(&Gaussian::new(1.0)?, &x, &y)?;
/// assert!((cim1 / k0 - 4.5).abs() < 1e-14);
/// assert!((cim2 / k0 + 5.625).abs() < 1e-14);
/// assert!((exact / k0 - 0.988_891).abs() < 1e-6);
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorGaussian {
    sigma: f64,
    order: usize,
    kappa0: f64,
    inv_two_sigma_sq: f64,
}

impl TaylorGaussian {
    /// The largest supported order.
    pub const MAX_ORDER: usize = 170;

    /// Order-`order` approximation with kernel width `sigma`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`name = "sigma"`), [`Error::InvalidOrder`].
    ///
    /// ```
    /// use divergence::{Error, TaylorGaussian};
    /// assert_eq!(TaylorGaussian::new(1.0, 0).unwrap_err(), Error::InvalidOrder { order: 0, max: 170 });
    /// ```
    pub fn new(sigma: f64, order: usize) -> Result<Self, Error> {
        let sigma = check_positive("sigma", sigma)?;
        if !(1..=Self::MAX_ORDER).contains(&order) {
            return Err(Error::InvalidOrder {
                order,
                max: Self::MAX_ORDER,
            });
        }
        Ok(Self {
            sigma,
            order,
            kappa0: INV_SQRT_2PI / sigma,
            inv_two_sigma_sq: 0.5 / (sigma * sigma),
        })
    }

    /// The width `σ`.
    ///
    /// ```
    /// let k = divergence::TaylorGaussian::new(2.0, 3)?;
    /// assert_eq!((k.sigma(), k.order()), (2.0, 3));
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The order `k`.
    pub fn order(&self) -> usize {
        self.order
    }

    /// `Σ_{m=1..k} (−1)^{m+1} t^m/m!` and its derivative
    /// `Σ_{m=0..k−1} (−t)^m/m!` with respect to `t`.
    fn series(&self, t: f64) -> (f64, f64) {
        // term_m = (−1)^{m+1} t^m/m!, built by term_m = term_{m−1}·(−t)/m.
        let (mut sum, mut dsum) = (0.0, 0.0);
        let mut prev = -1.0; // (−1)^{1} t^0/0!, so that term_1 = t.
        for m in 1..=self.order {
            dsum -= prev;
            prev *= -t / m as f64;
            sum += prev;
        }
        (sum, dsum)
    }

    /// Bound on the approximation error at squared distance `d`:
    /// `|κ₀(1 − e^{−t}) − S_k| ≤ κ₀ t^{k+1}/(k+1)!` for every `t ≥ 0`
    /// (Lagrange remainder, `|d^{k+1}/dt^{k+1}(1 − e^{−t})| = e^{−ξ} ≤ 1`; this
    /// is the first omitted term of the alternating series).
    ///
    /// ```
    /// use divergence::{Kernel, kernel::Gaussian, TaylorGaussian};
    /// let (taylor, exact) = (TaylorGaussian::new(1.0, 3)?, Gaussian::new(1.0)?);
    /// let d = 0.7;
    /// let err = (taylor.cim_squared_at(d) - exact.cim_squared_at(d)).abs();
    /// assert!(err <= taylor.error_bound(d));
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn error_bound(&self, squared_distance: f64) -> f64 {
        let t = squared_distance * self.inv_two_sigma_sq;
        let mut term = 1.0;
        for m in 1..=self.order + 1 {
            term *= t / m as f64;
        }
        self.kappa0 * term
    }
}

impl Kernel for TaylorGaussian {
    fn value(&self, d: f64) -> f64 {
        self.kappa0 - self.cim_squared_at(d)
    }
    fn derivative(&self, d: f64) -> f64 {
        let (_, dsum) = self.series(d * self.inv_two_sigma_sq);
        -self.kappa0 * self.inv_two_sigma_sq * dsum
    }
    fn value_at_zero(&self) -> f64 {
        self.kappa0
    }
    fn cim_squared_at(&self, d: f64) -> f64 {
        self.kappa0 * self.series(d * self.inv_two_sigma_sq).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_matches_explicit_low_orders() {
        let t = 0.37;
        let k1 = TaylorGaussian::new(1.0, 1).unwrap();
        let k3 = TaylorGaussian::new(1.0, 3).unwrap();
        assert_eq!(k1.series(t), (t, 1.0));
        let (s, ds) = k3.series(t);
        assert!((s - (t - t * t / 2.0 + t * t * t / 6.0)).abs() < 1e-16);
        assert!((ds - (1.0 - t + t * t / 2.0)).abs() < 1e-16);
    }
}
