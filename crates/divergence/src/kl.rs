//! Kullback–Leibler divergence between Gaussians, its asymmetry (Lemma 1,
//! corrected) and the Theorem 1 quantity.
//!
//! Standard closed form (the one the paper's appendix should have reached):
//!
//! `KL(p‖q) = ½ [tr(Σq⁻¹Σp) + (μq−μp)ᵀ Σq⁻¹ (μq−μp) − n + ln(|Σq|/|Σp|)]`.
//!
//! It is evaluated as `½ [S(p,q) + (μq−μp)ᵀΣq⁻¹(μq−μp)]` with
//! `S(p,q) = tr(A) − n − ln|A| ≥ 0`, `A = Σq⁻¹Σp`. Writing `M = Lq⁻¹Lp`
//! (lower triangular), `S = Σ_i (M_ii² − 1 − ln M_ii²) + Σ_{i>j} M_ij²`, a sum
//! of non-negative terms each computed without cancellation, so the result is
//! never negative and is exactly 0 when `p == q`.

use crate::Error;
use crate::error::check_len;
use crate::gaussian::{DiagGaussian, Gaussian};
use crate::special::{exp_m1_minus_x, sinh_minus_x};

/// The two parts of the KL asymmetry `ΔD(p, q) = KL(p‖q) − KL(q‖p) = C + M`
/// (errata notation, with `i = p`, `j = q`):
///
/// - covariance part `C = ½[tr(Σq⁻¹Σp) − tr(Σp⁻¹Σq)] + ln(|Σq|/|Σp|)`,
/// - mean part `M = ½ Δμᵀ(Σq⁻¹ − Σp⁻¹)Δμ`, `Δμ = μq − μp`.
///
/// The paper's Lemma 1 prints `−C + M`
/// ([`paper::lemma1_asymmetry`](crate::paper::lemma1_asymmetry)).
///
/// ```
/// use divergence::{DiagGaussian, kl_asymmetry, asymmetry_parts};
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let q = DiagGaussian::new(vec![1.0], vec![2.0])?;
/// let parts = asymmetry_parts(&p, &q);
/// assert!((parts.covariance + parts.mean - kl_asymmetry(&p, &q)).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsymmetryParts {
    /// `C`, the part that depends only on the covariances.
    pub covariance: f64,
    /// `M`, the part that is quadratic in the mean difference.
    pub mean: f64,
}

impl AsymmetryParts {
    /// `ΔD = C + M`.
    ///
    /// ```
    /// let parts = divergence::AsymmetryParts { covariance: 0.5, mean: -0.25 };
    /// assert_eq!(parts.total(), 0.25);
    /// ```
    pub fn total(&self) -> f64 {
        self.covariance + self.mean
    }
}

/// Gaussian families with a closed-form KL divergence; the trait behind
/// [`kl`], [`kl_asymmetry`] and their checked `try_` forms.
///
/// Implemented for [`DiagGaussian`] (O(n)) and [`Gaussian`] (O(n³)).
///
/// ```
/// use divergence::{DiagGaussian, Gaussian, KlDivergence};
/// let p = DiagGaussian::new(vec![0.0, 1.0], vec![1.0, 0.5])?;
/// let q = DiagGaussian::new(vec![0.5, 1.0], vec![2.0, 0.5])?;
/// let (pf, qf) = (Gaussian::from(&p), Gaussian::from(&q));
/// assert!((p.try_kl(&q)? - pf.try_kl(&qf)?).abs() < 1e-14);
/// # Ok::<(), divergence::Error>(())
/// ```
pub trait KlDivergence {
    /// `KL(self‖other)` in nats.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] when the dimensions differ.
    fn try_kl(&self, other: &Self) -> Result<f64, Error>;

    /// The covariance and mean parts of `KL(self‖other) − KL(other‖self)`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] when the dimensions differ.
    fn try_asymmetry_parts(&self, other: &Self) -> Result<AsymmetryParts, Error>;
}

/// Gaussians whose per-coordinate (marginal) variances `Σ_kk` are known; what
/// the Theorem 1 quantity [`theorem1_bound`] is made of.
///
/// ```
/// use divergence::{DiagGaussian, MarginalVariances};
/// let p = DiagGaussian::new(vec![0.0], vec![2.0])?;
/// assert!((p.log_marginal_variance(0) - 4f64.ln()).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
pub trait MarginalVariances {
    /// Number of dimensions `n`.
    fn dim(&self) -> usize;
    /// `ln Σ_kk` for `k < n`.
    fn log_marginal_variance(&self, k: usize) -> f64;
}

/// `KL(p‖q)`, standard closed form (see the module docs); corrects the
/// paper's appendix (final line) and Lemma 1.
///
/// Diagonal case, O(n): `Σ_k [ln(σq,k/σp,k) + (σp,k² + (μp,k − μq,k)²)/(2σq,k²) − ½]`.
///
/// # Panics
/// If the dimensions differ: that is a programming error in the caller, like
/// adding matrices of different shapes. Use [`try_kl`] to get an
/// [`Error::LengthMismatch`] instead.
///
/// ```
/// use divergence::{DiagGaussian, kl};
/// // KL(N(0,1) ‖ N(1,4)) = ln 2 + (1 + 1)/8 − ½ = 0.443147…  (errata §1)
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let q = DiagGaussian::new(vec![1.0], vec![2.0])?;
/// assert!((kl(&p, &q) - 0.443_147_180_559_945_3).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn kl<D: KlDivergence>(p: &D, q: &D) -> f64 {
    match p.try_kl(q) {
        Ok(v) => v,
        Err(e) => panic!("divergence::kl: {e}"),
    }
}

/// Checked [`kl`].
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "q"`) when the dimensions differ.
///
/// ```
/// use divergence::{DiagGaussian, try_kl};
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let q = DiagGaussian::new(vec![0.0, 0.0], vec![1.0, 1.0])?;
/// assert!(try_kl(&p, &q).is_err());
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn try_kl<D: KlDivergence>(p: &D, q: &D) -> Result<f64, Error> {
    p.try_kl(q)
}

/// The asymmetry `ΔD(p, q) = KL(p‖q) − KL(q‖p) = C + M` (Lemma 1, corrected;
/// see [`AsymmetryParts`]).
///
/// Diagonal closed form (errata §2), with `h_k = σp,k²/σq,k²`:
/// `ΔD = Σ_k [½(h_k − 1/h_k) − ln h_k + ½ (μp,k − μq,k)² (1/σq,k² − 1/σp,k²)]`.
/// It is antisymmetric, `ΔD(p,q) = −ΔD(q,p)`, exactly in floating point for
/// the diagonal type.
///
/// # Panics
/// If the dimensions differ; see [`try_kl_asymmetry`].
///
/// ```
/// use divergence::{DiagGaussian, kl_asymmetry};
/// // ΔD(N(0,1), N(0,4)) = −0.488706…  (errata §1; the paper's Lemma 1 gives +0.488706)
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let q = DiagGaussian::new(vec![0.0], vec![2.0])?;
/// assert!((kl_asymmetry(&p, &q) + 0.488_705_638_880_109_4).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn kl_asymmetry<D: KlDivergence>(p: &D, q: &D) -> f64 {
    match p.try_asymmetry_parts(q) {
        Ok(parts) => parts.total(),
        Err(e) => panic!("divergence::kl_asymmetry: {e}"),
    }
}

/// Checked [`kl_asymmetry`].
///
/// # Errors
/// [`Error::LengthMismatch`] when the dimensions differ.
///
/// ```
/// use divergence::{DiagGaussian, try_kl_asymmetry};
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// assert_eq!(try_kl_asymmetry(&p, &p)?, 0.0);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn try_kl_asymmetry<D: KlDivergence>(p: &D, q: &D) -> Result<f64, Error> {
    p.try_asymmetry_parts(q).map(|parts| parts.total())
}

/// The covariance and mean parts `C`, `M` of `ΔD(p, q)`.
///
/// # Panics
/// If the dimensions differ; use [`KlDivergence::try_asymmetry_parts`] for a
/// `Result`.
///
/// ```
/// use divergence::{DiagGaussian, asymmetry_parts};
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let q = DiagGaussian::new(vec![3.0], vec![1.0])?;
/// let parts = asymmetry_parts(&p, &q);
/// assert_eq!((parts.covariance, parts.mean), (0.0, 0.0)); // equal variances: symmetric
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn asymmetry_parts<D: KlDivergence>(p: &D, q: &D) -> AsymmetryParts {
    match p.try_asymmetry_parts(q) {
        Ok(parts) => parts,
        Err(e) => panic!("divergence::asymmetry_parts: {e}"),
    }
}

/// The right-hand side of the paper's Theorem 1 bound (Eq. eqthe1, without β),
/// as printed: `B = Σ_k (|ln h_k| + (1 − h_k²)/(2h_k))`, `h_k = Σp,kk / Σq,kk`.
///
/// Computed as `Σ_k (|v_k| − sinh v_k)`, `v_k = ln h_k`, which is the same
/// quantity. The theorem claims `ΔD(p,q) ≥ B`; that holds when every
/// `h_k ≥ 1` (then `ΔD ≥ 0 ≥ B`) and, for `n = 1`, only then (errata §2; see
/// docs/ERRATA.md). `B > 0` requires some `h_k < 1`.
///
/// # Panics
/// If the dimensions differ; see [`try_theorem1_bound`].
///
/// ```
/// use divergence::{DiagGaussian, kl_asymmetry, theorem1_bound};
/// // Errata §2 counterexample: Σi = 0.5, Σj = 1, Δμ = 0.
/// let p = DiagGaussian::from_mean_var(vec![0.0], vec![0.5])?;
/// let q = DiagGaussian::from_mean_var(vec![0.0], vec![1.0])?;
/// assert!((theorem1_bound(&p, &q) - 1.443_147).abs() < 1e-6);
/// assert!(kl_asymmetry(&p, &q) < theorem1_bound(&p, &q)); // the claimed bound fails
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn theorem1_bound<D: MarginalVariances>(p: &D, q: &D) -> f64 {
    match try_theorem1_bound(p, q) {
        Ok(v) => v,
        Err(e) => panic!("divergence::theorem1_bound: {e}"),
    }
}

/// Checked [`theorem1_bound`].
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "q"`) when the dimensions differ.
///
/// ```
/// use divergence::{DiagGaussian, try_theorem1_bound};
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// assert_eq!(try_theorem1_bound(&p, &p)?, 0.0);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn try_theorem1_bound<D: MarginalVariances>(p: &D, q: &D) -> Result<f64, Error> {
    check_len("q", p.dim(), q.dim())?;
    Ok((0..p.dim())
        .map(|k| {
            let v = p.log_marginal_variance(k) - q.log_marginal_variance(k);
            v.abs() - v.sinh()
        })
        .sum())
}

impl KlDivergence for DiagGaussian {
    fn try_kl(&self, other: &Self) -> Result<f64, Error> {
        check_len("q", self.dim(), other.dim())?;
        let mut acc = 0.0;
        for k in 0..self.dim() {
            let two_u = 2.0 * (self.log_std()[k] - other.log_std()[k]);
            let d = self.mean()[k] - other.mean()[k];
            acc += exp_m1_minus_x(two_u) + d * d / other.var()[k];
        }
        Ok(0.5 * acc)
    }

    fn try_asymmetry_parts(&self, other: &Self) -> Result<AsymmetryParts, Error> {
        check_len("q", self.dim(), other.dim())?;
        let (mut covariance, mut mean) = (0.0, 0.0);
        for k in 0..self.dim() {
            let v = 2.0 * (self.log_std()[k] - other.log_std()[k]);
            covariance += sinh_minus_x(v);
            let d = self.mean()[k] - other.mean()[k];
            mean += 0.5 * d * d * (1.0 / other.var()[k] - 1.0 / self.var()[k]);
        }
        Ok(AsymmetryParts { covariance, mean })
    }
}

impl MarginalVariances for DiagGaussian {
    fn dim(&self) -> usize {
        DiagGaussian::dim(self)
    }
    fn log_marginal_variance(&self, k: usize) -> f64 {
        2.0 * self.log_std()[k]
    }
}

/// `S(p,q) = tr(Σq⁻¹Σp) − n − ln|Σq⁻¹Σp|` (≥ 0) and `(μq−μp)ᵀΣq⁻¹(μq−μp)`.
fn full_kl_terms(p: &Gaussian, q: &Gaussian) -> (f64, f64) {
    let n = p.dim();
    let (lp, lq) = (p.cholesky_factor(), q.cholesky_factor());
    let mut col = vec![0.0; n];
    let mut s = 0.0;
    for c in 0..n {
        let two_u = 2.0 * (lp[(c, c)].ln() - lq[(c, c)].ln());
        s += exp_m1_minus_x(two_u);
        // Column c of M = Lq⁻¹ Lp; rows above c are zero, M_cc = Lp_cc / Lq_cc.
        col[c] = lp[(c, c)] / lq[(c, c)];
        for r in c + 1..n {
            let mut acc = lp[(r, c)];
            for (k, &x) in col.iter().enumerate().take(r).skip(c) {
                acc -= lq[(r, k)] * x;
            }
            col[r] = acc / lq[(r, r)];
            s += col[r] * col[r];
        }
    }
    let mut d: Vec<f64> = (0..n).map(|k| q.mean()[k] - p.mean()[k]).collect();
    q.whiten(&mut d);
    let mahalanobis = d.iter().map(|x| x * x).sum();
    (s, mahalanobis)
}

impl KlDivergence for Gaussian {
    fn try_kl(&self, other: &Self) -> Result<f64, Error> {
        check_len("q", self.dim(), other.dim())?;
        let (s, m) = full_kl_terms(self, other);
        Ok(0.5 * (s + m))
    }

    fn try_asymmetry_parts(&self, other: &Self) -> Result<AsymmetryParts, Error> {
        check_len("q", self.dim(), other.dim())?;
        // C = ½(S(p,q) − S(q,p)): the log-determinants cancel exactly.
        let (s_pq, m_q) = full_kl_terms(self, other);
        let (s_qp, m_p) = full_kl_terms(other, self);
        Ok(AsymmetryParts {
            covariance: 0.5 * (s_pq - s_qp),
            mean: 0.5 * (m_q - m_p),
        })
    }
}

impl MarginalVariances for Gaussian {
    fn dim(&self) -> usize {
        Gaussian::dim(self)
    }
    fn log_marginal_variance(&self, k: usize) -> f64 {
        self.cov()[(k, k)].ln()
    }
}

/// `KL(p‖q)` for diagonal Gaussians and its gradient with respect to the
/// means and log-standard-deviations of both arguments (Eq. eq:KLso's penalty
/// and what PPO-KL differentiates).
///
/// With `Δ_k = μp,k − μq,k` and `r_k = σp,k²/σq,k²`:
///
/// - `∂KL/∂μp,k = Δ_k/σq,k²`, `∂KL/∂μq,k = −Δ_k/σq,k²`,
/// - `∂KL/∂ln σp,k = r_k − 1`, `∂KL/∂ln σq,k = 1 − r_k − Δ_k²/σq,k²`.
///
/// ```
/// use divergence::{DiagGaussian, kl_diag_grad};
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let q = DiagGaussian::new(vec![1.0], vec![2.0])?;
/// let g = kl_diag_grad(&p, &q)?;
/// assert!((g.mean_q[0] - 0.25).abs() < 1e-15);     // −(0 − 1)/4
/// assert!((g.log_std_q[0] - 0.5).abs() < 1e-15);   // 1 − 1/4 − 1/4
/// # Ok::<(), divergence::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DiagKlGrad {
    /// `KL(p‖q)`.
    pub kl: f64,
    /// `∂KL/∂μp`.
    pub mean_p: Vec<f64>,
    /// `∂KL/∂ln σp`.
    pub log_std_p: Vec<f64>,
    /// `∂KL/∂μq`.
    pub mean_q: Vec<f64>,
    /// `∂KL/∂ln σq`.
    pub log_std_q: Vec<f64>,
}

/// `KL(p‖q)` and its gradients, see [`DiagKlGrad`]. For batches without
/// allocation use [`batch::kl_diag_batch_grad`](crate::batch::kl_diag_batch_grad).
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "q"`) when the dimensions differ.
///
/// ```
/// use divergence::{DiagGaussian, kl, kl_diag_grad};
/// let p = DiagGaussian::new(vec![0.3, -1.0], vec![0.8, 1.2])?;
/// let q = DiagGaussian::new(vec![0.0, 0.0], vec![1.0, 1.0])?;
/// let g = kl_diag_grad(&p, &q)?;
/// assert!((g.kl - kl(&p, &q)).abs() < 1e-15);
/// assert_eq!(g.mean_p[0], -g.mean_q[0]);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn kl_diag_grad(p: &DiagGaussian, q: &DiagGaussian) -> Result<DiagKlGrad, Error> {
    let n = p.dim();
    check_len("q", n, q.dim())?;
    let mut out = DiagKlGrad {
        kl: 0.0,
        mean_p: vec![0.0; n],
        log_std_p: vec![0.0; n],
        mean_q: vec![0.0; n],
        log_std_q: vec![0.0; n],
    };
    let pb = crate::batch::DiagBatch::new(n, p.mean(), p.log_std())?;
    let qb = crate::batch::DiagBatch::new(n, q.mean(), q.log_std())?;
    let mut kl_out = [0.0];
    crate::batch::kl_diag_batch_grad(
        &pb,
        &qb,
        &mut kl_out,
        crate::batch::DiagGradOut {
            mean: &mut out.mean_p,
            log_std: &mut out.log_std_p,
        },
        crate::batch::DiagGradOut {
            mean: &mut out.mean_q,
            log_std: &mut out.log_std_q,
        },
    )?;
    out.kl = kl_out[0];
    Ok(out)
}

/// A scalar function of two diagonal Gaussians and its gradients with respect to each argument's mean and log-std
/// ([`kl_asymmetry_diag_grad`], [`theorem1_bound_diag_grad`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DiagPairGrad {
    /// The function's value.
    pub value: f64,
    /// `∂/∂μp`.
    pub mean_p: Vec<f64>,
    /// `∂/∂ln σp`.
    pub log_std_p: Vec<f64>,
    /// `∂/∂μq`.
    pub mean_q: Vec<f64>,
    /// `∂/∂ln σq`.
    pub log_std_q: Vec<f64>,
}

/// `ΔD(p, q) = KL(p‖q) − KL(q‖p)` ([`kl_asymmetry`]) and its gradients: each is the difference of the two
/// [`kl_diag_grad`]s, the second with `p` and `q` swapped (`∂ΔD/∂μp = ∂KL(p‖q)/∂μp − ∂KL(q‖p)/∂μp`, ...).
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "q"`) when the dimensions differ.
///
/// ```
/// use divergence::{DiagGaussian, kl_asymmetry, kl_asymmetry_diag_grad};
/// let p = DiagGaussian::new(vec![0.3], vec![0.8])?;
/// let q = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let g = kl_asymmetry_diag_grad(&p, &q)?;
/// assert!((g.value - kl_asymmetry(&p, &q)).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn kl_asymmetry_diag_grad(p: &DiagGaussian, q: &DiagGaussian) -> Result<DiagPairGrad, Error> {
    let forward = kl_diag_grad(p, q)?;
    let backward = kl_diag_grad(q, p)?;
    let minus = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>();
    Ok(DiagPairGrad {
        value: try_kl_asymmetry(p, q)?,
        mean_p: minus(&forward.mean_p, &backward.mean_q),
        log_std_p: minus(&forward.log_std_p, &backward.log_std_q),
        mean_q: minus(&forward.mean_q, &backward.mean_p),
        log_std_q: minus(&forward.log_std_q, &backward.log_std_p),
    })
}

/// The Theorem-1 quantity `B = Σ_k (|v_k| − sinh v_k)`, `v_k = ln h_k = 2(ln σp,k − ln σq,k)`
/// ([`theorem1_bound`]), and its gradients: `∂B/∂ln σp,k = 2(sgn v_k − cosh v_k) = −∂B/∂ln σq,k`; B does not
/// depend on the means (their gradients are 0). At `v_k = 0`, where `|v|` has no derivative, `sgn 0 = 0` is used
/// (the mean of the two one-sided derivatives).
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "q"`) when the dimensions differ.
///
/// ```
/// use divergence::{DiagGaussian, theorem1_bound_diag_grad};
/// let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
/// let g = theorem1_bound_diag_grad(&p, &p)?;
/// assert_eq!((g.value, g.log_std_p[0], g.log_std_q[0]), (0.0, -2.0, 2.0));
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn theorem1_bound_diag_grad(p: &DiagGaussian, q: &DiagGaussian) -> Result<DiagPairGrad, Error> {
    let value = try_theorem1_bound(p, q)?;
    let n = p.dim();
    let log_std_p: Vec<f64> = (0..n)
        .map(|k| {
            let v = p.log_marginal_variance(k) - q.log_marginal_variance(k);
            let sign = if v == 0.0 { 0.0 } else { v.signum() };
            2.0 * (sign - v.cosh())
        })
        .collect();
    Ok(DiagPairGrad {
        value,
        mean_p: vec![0.0; n],
        log_std_q: log_std_p.iter().map(|g| -g).collect(),
        log_std_p,
        mean_q: vec![0.0; n],
    })
}
