//! Shared strategies and helpers for the property tests.
#![allow(dead_code)] // each test file uses a different subset

use divergence::kernel::{
    Cauchy, Gaussian as GaussianKernel, InverseMultiquadric, Laplacian, PaperGaussian,
};
use divergence::released::{ReleasedKind, ReleasedTerm};
use divergence::{DiagGaussian, Gaussian, Kernel, TaylorGaussian};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// At least the brief's 1,000 cases per property. Each case is microseconds,
/// so the whole crate's suite stays well under a minute in release.
pub fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 1000,
        ..ProptestConfig::default()
    }
}

/// Means in [−5, 5] and log-std in [−2, 1.5] (σ ∈ [0.14, 4.5]): the range of
/// Gaussian policy heads, wide enough that variance ratios reach e^±7.
pub fn diag_params(n: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-5.0..5.0f64, n),
        prop::collection::vec(-2.0..1.5f64, n),
    )
}

pub fn diag_gaussian(n: usize) -> impl Strategy<Value = DiagGaussian> {
    diag_params(n).prop_map(|(m, l)| DiagGaussian::from_mean_log_std(m, l).expect("valid"))
}

/// Two diagonal Gaussians of the same dimension n ∈ 1..=8.
pub fn diag_pair() -> impl Strategy<Value = (DiagGaussian, DiagGaussian)> {
    (1usize..=8).prop_flat_map(|n| (diag_gaussian(n), diag_gaussian(n)))
}

/// A full-covariance Gaussian: Σ = A Aᵀ + 0.1 I with A's entries in [−1.5, 1.5]
/// (condition numbers up to a few hundred), means in [−3, 3].
pub fn full_gaussian(n: usize) -> impl Strategy<Value = Gaussian> {
    (
        prop::collection::vec(-3.0..3.0f64, n),
        prop::collection::vec(-1.5..1.5f64, n * n),
    )
        .prop_map(move |(m, a)| {
            let a = DMatrix::from_vec(n, n, a);
            let cov = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
            // A Aᵀ is symmetric up to rounding; symmetrise exactly.
            let cov = (&cov + cov.transpose()) * 0.5;
            Gaussian::new(DVector::from_vec(m), cov).expect("SPD by construction")
        })
}

pub fn full_pair() -> impl Strategy<Value = (Gaussian, Gaussian)> {
    (1usize..=5).prop_flat_map(|n| (full_gaussian(n), full_gaussian(n)))
}

/// Central difference `(f(x + h) − f(x − h)) / 2h`.
pub fn central_difference(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

/// FD step: 1e-5 (inputs are O(1)). Truncation error h²f'''/6 is below 1e-9
/// relative for the functions tested; rounding error is about ε|f|/h ≈ 2e-11|f|.
pub const FD_STEP: f64 = 1e-5;

/// `|analytic − fd| ≤ 1e-6 |analytic| + 1e-9 (1 + |f|)`: relative 1e-6 as
/// the brief asks, plus an absolute floor 50× the FD rounding error, which
/// matters only for gradient entries near zero.
pub fn assert_grad_close(analytic: f64, fd: f64, f: f64, what: &str) {
    let tol = 1e-6 * analytic.abs() + 1e-9 * (1.0 + f.abs());
    assert!(
        (analytic - fd).abs() <= tol,
        "{what}: analytic {analytic} vs central difference {fd} (tol {tol}, f = {f})"
    );
}

/// `|a − b| ≤ rtol · max(|a|, |b|) + atol`.
pub fn close(a: f64, b: f64, rtol: f64, atol: f64) -> bool {
    (a - b).abs() <= rtol * a.abs().max(b.abs()) + atol
}

/// Composite Simpson's rule on [a, b] with `n` (even) intervals.
pub fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += w * f(a + i as f64 * h);
    }
    s * h / 3.0
}

/// Kernels by index, for properties that range over them: the positive-definite kernels (0..5), Taylor orders
/// 1..=4 (5..9) and the released code's three terms (9..12: "CIM", CIM-1, CIM-2).
pub fn kernel(which: usize, width: f64) -> Box<dyn Kernel> {
    match which {
        0 => Box::new(GaussianKernel::new(width).unwrap()),
        1 => Box::new(PaperGaussian::new(width).unwrap()),
        2 => Box::new(Laplacian::new(width).unwrap()),
        3 => Box::new(Cauchy::new(width).unwrap()),
        4 => Box::new(InverseMultiquadric::new(width).unwrap()),
        5..=8 => Box::new(TaylorGaussian::new(width, which - 4).unwrap()),
        9 => Box::new(ReleasedTerm::new(ReleasedKind::Exact, width).unwrap()),
        10 => Box::new(ReleasedTerm::new(ReleasedKind::First, width).unwrap()),
        _ => Box::new(ReleasedTerm::new(ReleasedKind::Second, width).unwrap()),
    }
}
