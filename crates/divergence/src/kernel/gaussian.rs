//! The Gaussian kernel, with the standard and the paper's normalisation.

use super::{Kernel, check_positive};
use crate::Error;
use crate::special::INV_SQRT_2PI;

/// `Gaussian` and `PaperGaussian` differ only in the constant κ(0) that their [`Shape`] carries, so both forward the
/// [`Kernel`] methods to it.
macro_rules! delegate_kernel_to_shape {
    ($kernel:ty) => {
        impl Kernel for $kernel {
            fn value(&self, d: f64) -> f64 {
                self.0.value(d)
            }
            fn derivative(&self, d: f64) -> f64 {
                self.0.derivative(d)
            }
            fn value_at_zero(&self) -> f64 {
                self.0.kappa0
            }
            fn cim_squared_at(&self, d: f64) -> f64 {
                self.0.cim_squared_at(d)
            }
        }
    };
}

/// Shared Gaussian shape `κ₀ exp(−d/(2σ²))`; the two public types differ only
/// in `κ₀`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Shape {
    sigma: f64,
    kappa0: f64,
    inv_two_sigma_sq: f64,
}

impl Shape {
    fn new(sigma: f64, kappa0: impl Fn(f64) -> f64) -> Result<Self, Error> {
        let sigma = check_positive("sigma", sigma)?;
        Ok(Self {
            sigma,
            kappa0: kappa0(sigma),
            inv_two_sigma_sq: 0.5 / (sigma * sigma),
        })
    }
    fn value(&self, d: f64) -> f64 {
        self.kappa0 * (-d * self.inv_two_sigma_sq).exp()
    }
    fn derivative(&self, d: f64) -> f64 {
        -self.inv_two_sigma_sq * self.value(d)
    }
    fn cim_squared_at(&self, d: f64) -> f64 {
        -self.kappa0 * (-d * self.inv_two_sigma_sq).exp_m1()
    }
}

/// The Gaussian kernel with the standard normalisation:
/// `κ(d) = exp(−d/(2σ²)) / (√(2π) σ)`, `d = ‖x − y‖²`.
///
/// This is Eq. gkernel with the normalisation corrected (the paper prints
/// `1/√(2πσ)`, see [`PaperGaussian`]); in one dimension it integrates to 1.
/// CIM² is then `κ(0)(1 − e^{−‖Δ‖²/(2σ²)})` (Eq. cim2 with the prefactor
/// corrected from `1/(2πσ)` to `κ(0)`).
///
/// Domain: `σ` finite, `> 0`.
///
/// ```
/// use divergence::{Kernel, kernel::Gaussian};
/// let k = Gaussian::new(1.0)?;
/// assert!((k.value_at_zero() - 0.398_942_280_401_432_7).abs() < 1e-16);
/// assert!((k.cim_squared_at(9.0) - 0.398_942_280_401_432_7 * (1.0 - (-4.5f64).exp())).abs() < 1e-16);
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian(Shape);

impl Gaussian {
    /// Kernel width `σ`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`name = "sigma"`) unless `σ` is finite and `> 0`.
    ///
    /// ```
    /// use divergence::kernel::Gaussian;
    /// assert!(Gaussian::new(0.0).is_err());
    /// ```
    pub fn new(sigma: f64) -> Result<Self, Error> {
        Shape::new(sigma, |s| INV_SQRT_2PI / s).map(Self)
    }

    /// The width `σ`.
    pub fn sigma(&self) -> f64 {
        self.0.sigma
    }
}

delegate_kernel_to_shape!(Gaussian);

/// The Gaussian kernel exactly as printed in Eq. gkernel:
/// `κ(d) = exp(−d/(2σ²)) / √(2πσ)`.
///
/// The printed normalisation integrates to `√σ` rather than 1 (errata §3); it
/// coincides with [`Gaussian`] at `σ = 1` and otherwise only rescales the
/// penalty coefficient α by `√σ`. Offered so the paper's form can be run
/// explicitly.
///
/// Domain: `σ` finite, `> 0`.
///
/// ```
/// use divergence::{Kernel, kernel::{Gaussian, PaperGaussian}};
/// let (paper, standard) = (PaperGaussian::new(4.0)?, Gaussian::new(4.0)?);
/// assert!((paper.value_at_zero() / standard.value_at_zero() - 2.0).abs() < 1e-15); // √σ
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperGaussian(Shape);

impl PaperGaussian {
    /// Kernel width `σ`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`name = "sigma"`) unless `σ` is finite and `> 0`.
    ///
    /// ```
    /// use divergence::kernel::PaperGaussian;
    /// assert!(PaperGaussian::new(f64::NAN).is_err());
    /// ```
    pub fn new(sigma: f64) -> Result<Self, Error> {
        Shape::new(sigma, |s| INV_SQRT_2PI / s.sqrt()).map(Self)
    }

    /// The width `σ`.
    pub fn sigma(&self) -> f64 {
        self.0.sigma
    }
}

delegate_kernel_to_shape!(PaperGaussian);
