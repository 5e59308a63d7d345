//! Multivariate normal distributions: diagonal ([`DiagGaussian`]) and full
//! covariance ([`Gaussian`]).
//!
//! These are the policy distributions of the paper (Section 2.2,
//! `π_θ(a|s) ~ N(f^μ_θ(s), f^Σ_θ(s))`), one per state.

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::Error;
use crate::error::check_len;
pub(crate) use crate::special::LN_2PI;

/// Relative tolerance of the symmetry check in [`Gaussian::new`].
const SYMMETRY_RTOL: f64 = 1e-10;

/// A normal distribution with diagonal covariance, `N(μ, diag(σ²))`, in `n ≥ 1`
/// dimensions.
///
/// Fields are private and validated once at construction: every mean is
/// finite, every standard deviation finite and `> 0`. `ln σ` and `σ²` are cached
/// because KL and its gradient use them.
///
/// ```
/// use divergence::DiagGaussian;
/// let p = DiagGaussian::new(vec![0.0, 1.0], vec![1.0, 2.0])?;
/// assert_eq!(p.dim(), 2);
/// assert_eq!(p.var(), &[1.0, 4.0]);
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DiagGaussian {
    mean: Vec<f64>,
    std: Vec<f64>,
    log_std: Vec<f64>,
    var: Vec<f64>,
}

impl DiagGaussian {
    /// `N(mean, diag(std²))`.
    ///
    /// Domain: `mean` and `std` non-empty, of equal length, all entries finite,
    /// every `std[k] > 0`.
    ///
    /// # Errors
    /// [`Error::Empty`], [`Error::LengthMismatch`] (`what = "std"`),
    /// [`Error::NonFinite`] (`what = "mean"` or `"std"`), [`Error::NonPositiveStd`].
    ///
    /// ```
    /// use divergence::{DiagGaussian, Error};
    /// assert!(DiagGaussian::new(vec![0.0], vec![0.5]).is_ok());
    /// assert_eq!(
    ///     DiagGaussian::new(vec![0.0, 0.0], vec![1.0]).unwrap_err(),
    ///     Error::LengthMismatch { what: "std", expected: 2, found: 1 }
    /// );
    /// ```
    pub fn new(mean: Vec<f64>, std: Vec<f64>) -> Result<Self, Error> {
        check_mean(&mean)?;
        check_len("std", mean.len(), std.len())?;
        check_finite("std", &std)?;
        if let Some((index, &value)) = std.iter().enumerate().find(|&(_, &s)| s <= 0.0) {
            return Err(Error::NonPositiveStd { index, value });
        }
        let log_std = std.iter().map(|s| s.ln()).collect();
        let var = std.iter().map(|s| s * s).collect();
        Ok(Self {
            mean,
            std,
            log_std,
            var,
        })
    }

    /// `N(mean, diag(var))`, from variances.
    ///
    /// Domain: as [`DiagGaussian::new`], with every `var[k]` finite and `> 0`.
    ///
    /// # Errors
    /// As [`DiagGaussian::new`], with [`Error::NonPositiveVariance`] in place of
    /// [`Error::NonPositiveStd`] and `what = "var"`.
    ///
    /// ```
    /// use divergence::DiagGaussian;
    /// let p = DiagGaussian::from_mean_var(vec![0.0], vec![4.0])?;
    /// assert_eq!(p.std(), &[2.0]);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn from_mean_var(mean: Vec<f64>, var: Vec<f64>) -> Result<Self, Error> {
        check_mean(&mean)?;
        check_len("var", mean.len(), var.len())?;
        check_finite("var", &var)?;
        if let Some((index, &value)) = var.iter().enumerate().find(|&(_, &v)| v <= 0.0) {
            return Err(Error::NonPositiveVariance { index, value });
        }
        let std = var.iter().map(|v| v.sqrt()).collect();
        let log_std = var.iter().map(|v| 0.5 * v.ln()).collect();
        Ok(Self {
            mean,
            std,
            log_std,
            var,
        })
    }

    /// `N(mean, diag(exp(2·log_std)))`: the parameterisation of Gaussian policy
    /// heads, whose network outputs `ln σ`.
    ///
    /// Domain: `mean`, `log_std` non-empty, equal length, finite, and
    /// `exp(log_std)` neither 0 nor ∞ (|log_std| ≲ 354 so that σ² is finite).
    ///
    /// # Errors
    /// As [`DiagGaussian::new`], with `what = "log_std"`; an `exp(log_std)` that
    /// under- or overflows σ² gives [`Error::NonPositiveStd`] or
    /// [`Error::NonFinite`] (`what = "std"`).
    ///
    /// ```
    /// use divergence::DiagGaussian;
    /// let p = DiagGaussian::from_mean_log_std(vec![0.0], vec![0.0])?;
    /// assert_eq!(p.std(), &[1.0]);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn from_mean_log_std(mean: Vec<f64>, log_std: Vec<f64>) -> Result<Self, Error> {
        check_mean(&mean)?;
        check_len("log_std", mean.len(), log_std.len())?;
        check_finite("log_std", &log_std)?;
        let std: Vec<f64> = log_std.iter().map(|l| l.exp()).collect();
        let var: Vec<f64> = std.iter().map(|s| s * s).collect();
        if let Some((index, &value)) = var.iter().enumerate().find(|&(_, &v)| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: "std",
                index,
                value: value.sqrt(),
            });
        }
        if let Some((index, _)) = var.iter().enumerate().find(|&(_, &v)| v <= 0.0) {
            return Err(Error::NonPositiveStd {
                index,
                value: std[index],
            });
        }
        Ok(Self {
            mean,
            std,
            log_std,
            var,
        })
    }

    /// Number of dimensions `n`.
    ///
    /// ```
    /// use divergence::DiagGaussian;
    /// let p = DiagGaussian::new(vec![1.0, 2.0], vec![0.5, 2.0])?;
    /// assert_eq!(p.dim(), 2);
    /// assert_eq!(p.mean(), &[1.0, 2.0]);
    /// assert_eq!(p.std(), &[0.5, 2.0]);
    /// assert_eq!(p.var(), &[0.25, 4.0]);
    /// assert_eq!(p.log_std()[1], 2f64.ln());
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// The mean `μ`.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The standard deviations `σ`.
    pub fn std(&self) -> &[f64] {
        &self.std
    }

    /// `ln σ`.
    pub fn log_std(&self) -> &[f64] {
        &self.log_std
    }

    /// The variances `σ²` (the diagonal of Σ).
    pub fn var(&self) -> &[f64] {
        &self.var
    }

    /// Log density `ln p(x) = −½ Σ_k [ln 2π + 2 ln σ_k + (x_k − μ_k)²/σ_k²]`.
    ///
    /// Domain: `x.len() == self.dim()`; any real entries. [`crate::diag_row::log_prob`] is the same density on
    /// slices, summed in the agents' order (it may differ in the last bits).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] (`what = "x"`).
    ///
    /// ```
    /// use divergence::DiagGaussian;
    /// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
    /// assert!((p.log_prob(&[0.0])? + 0.918_938_533_204_672_7).abs() < 1e-15);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn log_prob(&self, x: &[f64]) -> Result<f64, Error> {
        check_len("x", self.dim(), x.len())?;
        let acc: f64 = x
            .iter()
            .zip(&self.mean)
            .zip(self.std.iter().zip(&self.log_std))
            .map(|((xk, mk), (sk, lk))| {
                let z = (xk - mk) / sk;
                LN_2PI + 2.0 * lk + z * z
            })
            .sum();
        Ok(-0.5 * acc)
    }

    /// Differential entropy `H = ½ Σ_k (1 + ln 2π) + Σ_k ln σ_k` (nats). [`crate::diag_row::entropy`] is the same
    /// on a slice of `ln σ`, summed in the agents' order (it may differ in the last bits).
    ///
    /// ```
    /// use divergence::DiagGaussian;
    /// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
    /// assert!((p.entropy() - 1.418_938_533_204_672_7).abs() < 1e-15);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn entropy(&self) -> f64 {
        let n = self.dim() as f64;
        0.5 * n * (1.0 + LN_2PI) + self.log_std.iter().sum::<f64>()
    }

    /// Draws one sample into `out` (`out[k] = μ_k + σ_k z_k`, `z_k ~ N(0, 1)`),
    /// without allocating.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] (`what = "out"`).
    ///
    /// ```
    /// use divergence::DiagGaussian;
    /// use rand::SeedableRng;
    /// let p = DiagGaussian::new(vec![5.0, -5.0], vec![1e-9, 1e-9])?;
    /// let mut rng = rand::rngs::StdRng::seed_from_u64(0);
    /// let mut a = [0.0; 2];
    /// p.sample_into(&mut rng, &mut a)?;
    /// assert!((a[0] - 5.0).abs() < 1e-6 && (a[1] + 5.0).abs() < 1e-6);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn sample_into<R: Rng + ?Sized>(&self, rng: &mut R, out: &mut [f64]) -> Result<(), Error> {
        check_len("out", self.dim(), out.len())?;
        draw_into(rng, &self.mean, self.std.iter().copied(), out);
        Ok(())
    }
}

/// `out[k] = mean[k] + std_k·z_k` with `z_k ~ N(0, 1)` drawn from `rng` for `k = 0, 1, …` in order: the one
/// sampling loop of [`DiagGaussian`] and [`crate::diag_row::sample_into`]. The caller has checked that `mean` and
/// `out` have the same length and that `std` yields at least as many values.
pub(crate) fn draw_into<R: Rng + ?Sized>(
    rng: &mut R,
    mean: &[f64],
    std: impl Iterator<Item = f64>,
    out: &mut [f64],
) {
    for ((o, &m), s) in out.iter_mut().zip(mean).zip(std) {
        let z: f64 = StandardNormal.sample(rng);
        *o = m + s * z;
    }
}

/// Samples are `Vec<f64>` of length `n`; see [`DiagGaussian::sample_into`] for
/// the allocation-free form.
///
/// ```
/// use divergence::DiagGaussian;
/// use rand::{Rng, SeedableRng};
/// let p = DiagGaussian::new(vec![0.0; 3], vec![1.0; 3])?;
/// let mut rng = rand::rngs::StdRng::seed_from_u64(1);
/// let a: Vec<f64> = rng.sample(&p);
/// assert_eq!(a.len(), 3);
/// # Ok::<(), divergence::Error>(())
/// ```
impl Distribution<Vec<f64>> for DiagGaussian {
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Vec<f64> {
        let mut out = vec![0.0; self.dim()];
        draw_into(rng, &self.mean, self.std.iter().copied(), &mut out);
        out
    }
}

/// A normal distribution with full covariance, `N(μ, Σ)`, in `n ≥ 1`
/// dimensions.
///
/// The Cholesky factor `Σ = L Lᵀ` is computed once at construction; every
/// later operation uses triangular solves with `L` (no explicit inverse).
///
/// ```
/// use divergence::Gaussian;
/// use nalgebra::{dmatrix, dvector};
/// let p = Gaussian::new(dvector![0.0, 0.0], dmatrix![2.0, 0.5; 0.5, 1.0])?;
/// assert!((p.log_det_cov() - 1.75f64.ln()).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    mean: DVector<f64>,
    cov: DMatrix<f64>,
    /// Lower-triangular Cholesky factor (upper part zero).
    chol: DMatrix<f64>,
    log_det: f64,
}

impl Gaussian {
    /// `N(mean, cov)`.
    ///
    /// Domain: `mean` non-empty, finite; `cov` square `n × n`, finite,
    /// symmetric (each pair within a relative 1e-10 of each other; the lower
    /// triangle is used) and positive definite.
    ///
    /// # Errors
    /// [`Error::Empty`], [`Error::NonFinite`] (`what = "mean"`),
    /// [`Error::NotSquare`], [`Error::LengthMismatch`] (`what = "cov"`, its
    /// side), [`Error::NonFiniteMatrix`], [`Error::NotSymmetric`],
    /// [`Error::NotPositiveDefinite`] (naming the failing Cholesky pivot).
    ///
    /// ```
    /// use divergence::{Error, Gaussian};
    /// use nalgebra::{dmatrix, dvector};
    /// let err = Gaussian::new(dvector![0.0, 0.0], dmatrix![1.0, 2.0; 2.0, 1.0]).unwrap_err();
    /// assert_eq!(err, Error::NotPositiveDefinite { index: 1, pivot: -3.0 });
    /// ```
    pub fn new(mean: DVector<f64>, cov: DMatrix<f64>) -> Result<Self, Error> {
        check_mean(mean.as_slice())?;
        let n = mean.len();
        if cov.nrows() != cov.ncols() {
            return Err(Error::NotSquare {
                rows: cov.nrows(),
                cols: cov.ncols(),
            });
        }
        check_len("cov", n, cov.nrows())?;
        for col in 0..n {
            for row in 0..n {
                let value = cov[(row, col)];
                if !value.is_finite() {
                    return Err(Error::NonFiniteMatrix {
                        what: "cov",
                        row,
                        col,
                        value,
                    });
                }
            }
        }
        for row in 0..n {
            for col in 0..row {
                let (value, transposed) = (cov[(row, col)], cov[(col, row)]);
                let scale = value
                    .abs()
                    .max(transposed.abs())
                    .max((cov[(row, row)] * cov[(col, col)]).abs().sqrt());
                if (value - transposed).abs() > SYMMETRY_RTOL * scale {
                    return Err(Error::NotSymmetric {
                        row,
                        col,
                        value,
                        transposed,
                    });
                }
            }
        }
        let chol = cholesky_lower(&cov)?;
        let log_det = 2.0 * (0..n).map(|k| chol[(k, k)].ln()).sum::<f64>();
        Ok(Self {
            mean,
            cov,
            chol,
            log_det,
        })
    }

    /// Number of dimensions `n`.
    ///
    /// ```
    /// use divergence::Gaussian;
    /// use nalgebra::{dmatrix, dvector};
    /// let p = Gaussian::new(dvector![1.0, 2.0], dmatrix![4.0, 0.0; 0.0, 9.0])?;
    /// assert_eq!(p.dim(), 2);
    /// assert_eq!(p.mean()[1], 2.0);
    /// assert_eq!(p.cov()[(1, 1)], 9.0);
    /// assert_eq!(p.cholesky_factor()[(1, 1)], 3.0);
    /// assert!((p.log_det_cov() - 36f64.ln()).abs() < 1e-14);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// The mean `μ`.
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// The covariance `Σ` as given.
    pub fn cov(&self) -> &DMatrix<f64> {
        &self.cov
    }

    /// The lower-triangular Cholesky factor `L` with `Σ = L Lᵀ`.
    pub fn cholesky_factor(&self) -> &DMatrix<f64> {
        &self.chol
    }

    /// `ln |Σ| = 2 Σ_k ln L_kk`.
    pub fn log_det_cov(&self) -> f64 {
        self.log_det
    }

    /// Log density `ln p(x) = −½ [n ln 2π + ln|Σ| + (x−μ)ᵀ Σ⁻¹ (x−μ)]`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] (`what = "x"`).
    ///
    /// ```
    /// use divergence::Gaussian;
    /// use nalgebra::{dmatrix, dvector};
    /// let p = Gaussian::new(dvector![0.0], dmatrix![1.0])?;
    /// assert!((p.log_prob(&dvector![0.0])? + 0.918_938_533_204_672_7).abs() < 1e-15);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn log_prob(&self, x: &DVector<f64>) -> Result<f64, Error> {
        check_len("x", self.dim(), x.len())?;
        let mut z = x - &self.mean;
        forward_substitute(&self.chol, z.as_mut_slice());
        let n = self.dim() as f64;
        Ok(-0.5 * (n * LN_2PI + self.log_det + z.norm_squared()))
    }

    /// Differential entropy `H = ½ [n (1 + ln 2π) + ln|Σ|]` (nats).
    ///
    /// ```
    /// use divergence::Gaussian;
    /// use nalgebra::{dmatrix, dvector};
    /// let p = Gaussian::new(dvector![0.0], dmatrix![1.0])?;
    /// assert!((p.entropy() - 1.418_938_533_204_672_7).abs() < 1e-15);
    /// # Ok::<(), divergence::Error>(())
    /// ```
    pub fn entropy(&self) -> f64 {
        let n = self.dim() as f64;
        0.5 * (n * (1.0 + LN_2PI) + self.log_det)
    }

    /// `L⁻¹ v` for a vector `v` of length `n`, in place.
    pub(crate) fn whiten(&self, v: &mut [f64]) {
        forward_substitute(&self.chol, v);
    }
}

/// Samples `μ + L z`, `z ~ N(0, I)`.
///
/// ```
/// use divergence::Gaussian;
/// use nalgebra::{dmatrix, dvector, DVector};
/// use rand::{Rng, SeedableRng};
/// let p = Gaussian::new(dvector![1.0, 2.0], dmatrix![1.0, 0.3; 0.3, 2.0])?;
/// let mut rng = rand::rngs::StdRng::seed_from_u64(2);
/// let a: DVector<f64> = rng.sample(&p);
/// assert_eq!(a.len(), 2);
/// # Ok::<(), divergence::Error>(())
/// ```
impl Distribution<DVector<f64>> for Gaussian {
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> DVector<f64> {
        let z = DVector::from_fn(self.dim(), |_, _| StandardNormal.sample(rng));
        &self.mean + &self.chol * z
    }
}

/// A diagonal Gaussian viewed as a full-covariance one (always valid).
///
/// ```
/// use divergence::{DiagGaussian, Gaussian};
/// let d = DiagGaussian::new(vec![0.0, 1.0], vec![1.0, 2.0])?;
/// let g = Gaussian::from(&d);
/// assert_eq!(g.cov()[(1, 1)], 4.0);
/// # Ok::<(), divergence::Error>(())
/// ```
impl From<&DiagGaussian> for Gaussian {
    fn from(d: &DiagGaussian) -> Self {
        let n = d.dim();
        let cov = DMatrix::from_diagonal(&DVector::from_column_slice(d.var()));
        let chol = DMatrix::from_diagonal(&DVector::from_column_slice(d.std()));
        Self {
            mean: DVector::from_column_slice(d.mean()),
            cov,
            chol,
            log_det: 2.0 * (0..n).map(|k| d.log_std()[k]).sum::<f64>(),
        }
    }
}

/// Cholesky–Banachiewicz on the lower triangle, reporting the first
/// non-positive pivot (nalgebra's `Cholesky::new` only says "failed").
fn cholesky_lower(a: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let n = a.nrows();
    let mut l = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        for j in 0..=i {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            if i == j {
                if !(s > 0.0 && s.is_finite()) {
                    return Err(Error::NotPositiveDefinite { index: i, pivot: s });
                }
                l[(i, i)] = s.sqrt();
            } else {
                l[(i, j)] = s / l[(j, j)];
            }
        }
    }
    Ok(l)
}

/// Solves `L x = b` in place for lower-triangular `L` with positive diagonal.
pub(crate) fn forward_substitute(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = b.len();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

fn check_mean(mean: &[f64]) -> Result<(), Error> {
    if mean.is_empty() {
        return Err(Error::Empty { what: "mean" });
    }
    check_finite("mean", mean)
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), Error> {
    match v.iter().enumerate().find(|&(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(Error::NonFinite { what, index, value }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn constructor_errors_name_the_offending_entry() {
        // NaN != NaN, so match on the fields rather than compare errors.
        assert!(matches!(
            DiagGaussian::new(vec![0.0, f64::NAN], vec![1.0, 1.0]),
            Err(Error::NonFinite {
                what: "mean",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            DiagGaussian::new(vec![0.0, 1.0], vec![1.0, f64::INFINITY]),
            Err(Error::NonFinite {
                what: "std",
                index: 1,
                ..
            })
        ));
        assert_eq!(
            DiagGaussian::new(vec![], vec![]).unwrap_err(),
            Error::Empty { what: "mean" }
        );
        assert_eq!(
            DiagGaussian::from_mean_var(vec![0.0], vec![0.0]).unwrap_err(),
            Error::NonPositiveVariance {
                index: 0,
                value: 0.0
            }
        );
        assert_eq!(
            Gaussian::new(dvector![0.0, 0.0], dmatrix![1.0, 0.2; 0.3, 1.0]).unwrap_err(),
            Error::NotSymmetric {
                row: 1,
                col: 0,
                value: 0.3,
                transposed: 0.2
            }
        );
        assert_eq!(
            Gaussian::new(dvector![0.0], dmatrix![1.0, 0.0]).unwrap_err(),
            Error::NotSquare { rows: 1, cols: 2 }
        );
        assert_eq!(
            Gaussian::new(dvector![0.0, 0.0], dmatrix![1.0]).unwrap_err(),
            Error::LengthMismatch {
                what: "cov",
                expected: 2,
                found: 1
            }
        );
    }

    #[test]
    fn cholesky_reproduces_the_covariance() {
        let cov = dmatrix![4.0, 2.0, 0.4; 2.0, 3.0, 0.1; 0.4, 0.1, 1.5];
        let g = Gaussian::new(dvector![0.0, 0.0, 0.0], cov.clone()).unwrap();
        let l = g.cholesky_factor();
        assert!((l * l.transpose() - cov.clone()).abs().max() < 1e-14);
        assert!((g.log_det_cov() - cov.determinant().ln()).abs() < 1e-13);
    }
}
