//! The paper's formulas **exactly as printed**, kept so that a reader can put
//! them next to the correct ones and see where they differ.
//!
//! Nothing in this module is meant for training. Each function names the
//! equation it transcribes, and the correct counterpart elsewhere in the
//! crate. Where the printed formula and the truth differ, the project's tests
//! pin a counterexample (docs/ERRATA.md lists them).
//!
//! Notation: `pi`, `pj` are the paper's `π_{θ_i}`, `π_{θ_j}` (or `π1`, `π2`
//! in the appendix), `Δ = μj − μi`.

use nalgebra::{DMatrix, DVector};

use crate::Error;
use crate::error::check_len;
use crate::gaussian::{Gaussian, LN_2PI, forward_substitute};

/// `Σ⁻¹ = L⁻ᵀ L⁻¹` from the stored Cholesky factor (the printed formulas use
/// explicit inverses, so these transcriptions do too).
fn inverse_cov(g: &Gaussian) -> DMatrix<f64> {
    let n = g.dim();
    let mut w = DMatrix::<f64>::identity(n, n);
    for c in 0..n {
        let mut col: Vec<f64> = w.column(c).iter().copied().collect();
        forward_substitute(g.cholesky_factor(), &mut col);
        w.set_column(c, &DVector::from_vec(col));
    }
    w.transpose() * w
}

fn check_dims(pi: &Gaussian, pj: &Gaussian) -> Result<(), Error> {
    check_len("pj", pi.dim(), pj.dim())
}

/// Lemma 1 as printed:
///
/// `ΔD_paper = ln(|Σi|/|Σj|) + ½[tr(Σi⁻¹Σj + Σj⁻¹ΔΔᵀ) − tr(Σj⁻¹Σi + Σi⁻¹ΔΔᵀ)]`.
///
/// It equals `−C + M` in the notation of
/// [`AsymmetryParts`](crate::AsymmetryParts); the true asymmetry
/// ([`kl_asymmetry`](crate::kl_asymmetry)) is `C + M`. At `Δ = 0` the printed
/// value is exactly `−ΔD`.
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "pj"`).
///
/// ```
/// use divergence::{paper, Gaussian};
/// use nalgebra::{dmatrix, dvector};
/// let pi = Gaussian::new(dvector![0.0], dmatrix![1.0])?;
/// let pj = Gaussian::new(dvector![0.0], dmatrix![4.0])?;
/// // Errata §1: true ΔD = −0.488706, printed +0.488706.
/// assert!((paper::lemma1_asymmetry(&pi, &pj)? - 0.488_706).abs() < 1e-6);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn lemma1_asymmetry(pi: &Gaussian, pj: &Gaussian) -> Result<f64, Error> {
    check_dims(pi, pj)?;
    let (si, sj) = (pi.cov(), pj.cov());
    let (si_inv, sj_inv) = (inverse_cov(pi), inverse_cov(pj));
    let delta = pj.mean() - pi.mean();
    let outer = &delta * delta.transpose();
    let first = (&si_inv * sj + &sj_inv * &outer).trace();
    // (μi − μj)(μi − μj)ᵀ is the same outer product.
    let second = (&sj_inv * si + &si_inv * &outer).trace();
    Ok(pi.log_det_cov() - pj.log_det_cov() + 0.5 * (first - second))
}

/// The appendix's final line, as printed:
///
/// `KL_paper(π1‖π2) = ½[tr(Σ1⁻¹Σ2 + Σ2⁻¹ΔΔᵀ)] − n/2 + ½ ln(|Σ1|/|Σ2|)`.
///
/// The trace and log-determinant terms have 1 and 2 swapped; the identity
/// `KL_paper(1‖2) = KL(2‖1) + ½Δᵀ(Σ2⁻¹ − Σ1⁻¹)Δ` holds. Correct form:
/// [`kl`](crate::kl).
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "pj"`).
///
/// ```
/// use divergence::{paper, Gaussian};
/// use nalgebra::{dmatrix, dvector};
/// let p1 = Gaussian::new(dvector![0.0], dmatrix![1.0])?;
/// let p2 = Gaussian::new(dvector![1.0], dmatrix![4.0])?;
/// // Errata §1: true KL(N(0,1)‖N(1,4)) = 0.443147, printed 0.931853.
/// assert!((paper::appendix_kl(&p1, &p2)? - 0.931_853).abs() < 1e-6);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn appendix_kl(p1: &Gaussian, p2: &Gaussian) -> Result<f64, Error> {
    check_dims(p1, p2)?;
    let n = p1.dim() as f64;
    let (s1_inv, s2_inv) = (inverse_cov(p1), inverse_cov(p2));
    let delta = p2.mean() - p1.mean();
    let outer = &delta * delta.transpose();
    let tr = (&s1_inv * p2.cov() + &s2_inv * &outer).trace();
    Ok(0.5 * tr - 0.5 * n + 0.5 * (p1.log_det_cov() - p2.log_det_cov()))
}

/// Appendix step (d) as printed, the cross term `E_{π1}[log π2]`:
///
/// `+½[ΔᵀΣ2⁻¹Δ + tr(Σ2⁻¹Σ1)] − (n/2) ln 2π − ½ ln|Σ2|`.
///
/// The bracket should carry a minus sign; the true value is
/// `−½[ΔᵀΣ2⁻¹Δ + tr(Σ2⁻¹Σ1)] − (n/2) ln 2π − ½ ln|Σ2|`
/// ([`cross_entropy_term`]).
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "pj"`).
///
/// ```
/// use divergence::{paper, Gaussian};
/// use nalgebra::{dmatrix, dvector};
/// let p = Gaussian::new(dvector![0.0], dmatrix![1.0])?;
/// let printed = paper::appendix_cross_term(&p, &p)?;
/// let truth = paper::cross_entropy_term(&p, &p)?;
/// assert!((printed - truth - 1.0).abs() < 1e-15); // differs by tr(I) = n here
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn appendix_cross_term(p1: &Gaussian, p2: &Gaussian) -> Result<f64, Error> {
    let (bracket, rest) = cross_parts(p1, p2)?;
    Ok(0.5 * bracket + rest)
}

/// The correct `E_{π1}[log π2] = −½[ΔᵀΣ2⁻¹Δ + tr(Σ2⁻¹Σ1)] − (n/2) ln 2π − ½ ln|Σ2|`,
/// for comparison with [`appendix_cross_term`].
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "pj"`).
///
/// ```
/// use divergence::{paper, Gaussian};
/// use nalgebra::{dmatrix, dvector};
/// let p = Gaussian::new(dvector![0.0], dmatrix![1.0])?;
/// // E[log N(a; 0, 1)] = −½(1 + ln 2π), minus the entropy.
/// assert!((paper::cross_entropy_term(&p, &p)? + p.entropy()).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cross_entropy_term(p1: &Gaussian, p2: &Gaussian) -> Result<f64, Error> {
    let (bracket, rest) = cross_parts(p1, p2)?;
    Ok(-0.5 * bracket + rest)
}

fn cross_parts(p1: &Gaussian, p2: &Gaussian) -> Result<(f64, f64), Error> {
    check_dims(p1, p2)?;
    let n = p1.dim() as f64;
    let s2_inv = inverse_cov(p2);
    let delta = p2.mean() - p1.mean();
    let bracket = (delta.transpose() * &s2_inv * &delta)[(0, 0)] + (&s2_inv * p1.cov()).trace();
    Ok((bracket, -0.5 * n * LN_2PI - 0.5 * p2.log_det_cov()))
}

/// Appendix step (b) as printed: the "density"
/// `(2π)^{−n/2} |Σ|^{+1/2} exp(−½(a−μ)ᵀΣ⁻¹(a−μ))`, whose exponent on `|Σ|`
/// should be `−1/2`. It integrates to `|Σ|`, not 1.
///
/// # Errors
/// [`Error::LengthMismatch`] (`what = "a"`).
///
/// ```
/// use divergence::{paper, Gaussian};
/// use nalgebra::{dmatrix, dvector};
/// let p = Gaussian::new(dvector![0.0], dmatrix![4.0])?;
/// let printed = paper::appendix_density(&p, &dvector![0.0])?;
/// assert!((printed - 4.0 * p.log_prob(&dvector![0.0])?.exp()).abs() < 1e-15); // |Σ|× too large
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn appendix_density(p: &Gaussian, a: &DVector<f64>) -> Result<f64, Error> {
    check_len("a", p.dim(), a.len())?;
    Ok((p.log_prob(a)? + p.log_det_cov()).exp())
}

/// The printed Gaussian-kernel normaliser of Eq. gkernel, `1/√(2πσ)` (the
/// standard one is `1/(√(2π)σ)`); see
/// [`kernel::PaperGaussian`](crate::kernel::PaperGaussian).
///
/// ```
/// assert!((divergence::paper::gkernel_normaliser(1.0) - 0.398_942_280_401_432_7).abs() < 1e-16);
/// ```
pub fn gkernel_normaliser(sigma: f64) -> f64 {
    1.0 / (2.0 * std::f64::consts::PI * sigma).sqrt()
}

/// The prefactor printed in Eqs. cim2, CIM1 and CIM2, `1/(2πσ)`: the square
/// of the printed κ(0), where CIM² needs κ(0) itself (0.159 vs 0.399 at σ = 1).
///
/// ```
/// assert!((divergence::paper::cim2_prefactor(1.0) - 0.159_154_943_091_895_3).abs() < 1e-16);
/// ```
pub fn cim2_prefactor(sigma: f64) -> f64 {
    1.0 / (2.0 * std::f64::consts::PI * sigma)
}

/// Eq. cim2 as printed: `1/(2πσ) · (1 − exp(−‖Δθ‖²/(2σ²)))`, given the
/// squared distance `d = ‖Δθ‖²`.
///
/// ```
/// let v = divergence::paper::cim2(1.0, 9.0);
/// assert!((v / divergence::paper::cim2_prefactor(1.0) - 0.988_891).abs() < 1e-6);
/// ```
pub fn cim2(sigma: f64, squared_distance: f64) -> f64 {
    cim2_prefactor(sigma) * -(-squared_distance / (2.0 * sigma * sigma)).exp_m1()
}

/// The bracket of the series printed after Eq. cim2,
/// `Σ_{n=1..terms} ‖Δθ‖^{2n}/(2ⁿ n!)`, given `d = ‖Δθ‖²` (no alternating
/// sign, no `σ^{2n}`). Its limit is `e^{d/2} − 1`
/// ([`printed_series_limit`]); the true series of `1 − e^{−d/(2σ²)}` is
/// alternating.
///
/// ```
/// let s = divergence::paper::printed_series(9.0, 60);
/// assert!((s - 89.017).abs() < 1e-3); // errata §3, at ‖Δθ‖ = 3
/// ```
pub fn printed_series(squared_distance: f64, terms: usize) -> f64 {
    let (mut term, mut sum) = (1.0, 0.0);
    for n in 1..=terms {
        term *= squared_distance / (2.0 * n as f64);
        sum += term;
    }
    sum
}

/// `e^{d/2} − 1`, the sum of [`printed_series`] to infinity.
///
/// ```
/// assert!((divergence::paper::printed_series_limit(1.0) - 0.648_721).abs() < 1e-6);
/// ```
pub fn printed_series_limit(squared_distance: f64) -> f64 {
    (0.5 * squared_distance).exp_m1()
}

/// The bracket of Eq. CIM1, `‖Δθ‖²/(2σ²)`.
///
/// ```
/// assert_eq!(divergence::paper::cim1_bracket(1.0, 9.0), 4.5);
/// ```
pub fn cim1_bracket(sigma: f64, squared_distance: f64) -> f64 {
    squared_distance / (2.0 * sigma * sigma)
}

/// The bracket of Eq. CIM2, `‖Δθ‖²/(2σ²) − ‖Δθ‖⁴/(8σ⁴)`. It matches the true
/// (alternating) series, not the printed one; negative for `‖Δθ‖ > 2σ`.
///
/// ```
/// assert_eq!(divergence::paper::cim2_bracket(1.0, 9.0), -5.625);
/// ```
pub fn cim2_bracket(sigma: f64, squared_distance: f64) -> f64 {
    let t = squared_distance / (2.0 * sigma * sigma);
    t - 0.5 * t * t
}

/// The right-hand side of condition 2 (before Theorem 2),
/// `|A| · x_iᵀ log x_j` with `|A| = x_i.len()`, for `x_i, x_j ∈ [0,1]^{|A|}`.
///
/// It is ≤ 0 on that domain, while every positive-definite kernel has
/// `κ(x, x) = κ(0) > 0`; so condition 2 fails at `x_i = x_j` for every such
/// kernel and Theorem 2 is vacuous (errata §4).
///
/// # Errors
/// [`Error::Empty`] (`what = "x_i"`), [`Error::LengthMismatch`] (`what = "x_j"`).
///
/// ```
/// let half = [0.5, 0.5];
/// let rhs = divergence::paper::condition2_rhs(&half, &half)?;
/// assert!((rhs + 2.0 * 2f64.ln()).abs() < 1e-15); // −(|A|²/2) ln 2 = −1.386
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn condition2_rhs(x_i: &[f64], x_j: &[f64]) -> Result<f64, Error> {
    if x_i.is_empty() {
        return Err(Error::Empty { what: "x_i" });
    }
    check_len("x_j", x_i.len(), x_j.len())?;
    let dot: f64 = x_i.iter().zip(x_j).map(|(a, b)| a * b.ln()).sum();
    Ok(x_i.len() as f64 * dot)
}

/// One row of Table 1 (envtab) as printed.
///
/// ```
/// assert_eq!(divergence::paper::TABLE1[0].task, "Swimmer");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Table1Row {
    /// Task name.
    pub task: &'static str,
    /// The "Number of actions" column.
    pub actions: usize,
    /// The "Number of states" column.
    pub states: usize,
}

/// Table 1 as printed. For Hopper, Walker2d, Ant and Humanoid the two columns
/// are swapped (the true Gym v2 action counts are 3, 6, 8, 17); the caption
/// says "four tasks" but six are listed.
///
/// ```
/// let humanoid = divergence::paper::TABLE1.iter().find(|r| r.task == "Humanoid").unwrap();
/// assert_eq!((humanoid.actions, humanoid.states), (376, 17)); // swapped
/// ```
pub const TABLE1: [Table1Row; 6] = [
    Table1Row {
        task: "Swimmer",
        actions: 2,
        states: 8,
    },
    Table1Row {
        task: "Reacher",
        actions: 2,
        states: 11,
    },
    Table1Row {
        task: "Hopper",
        actions: 11,
        states: 3,
    },
    Table1Row {
        task: "Walker2d",
        actions: 17,
        states: 6,
    },
    Table1Row {
        task: "Ant",
        actions: 111,
        states: 8,
    },
    Table1Row {
        task: "Humanoid",
        actions: 376,
        states: 17,
    },
];
