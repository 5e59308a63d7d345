//! Properties of the one-row policy functions of `divergence::diag_row`: against the checked [`DiagGaussian`]'s
//! methods on the same (μ, ln σ), against central differences for the gradient, and against closed forms.
//!
//! Inputs: n ∈ 1..=8, μ ∈ [−5, 5], ln σ ∈ [−2, 1.5] (`common::diag_params`), actions a = μ + σ·u with
//! u ∈ [−4, 4], so |z| ≤ 4 as a sampled action's is with probability 1 − 6e-5 per dimension.

mod common;

use common::*;
use divergence::batch::DiagGradOut;
use divergence::{DiagGaussian, Error, diag_row};
use proptest::prelude::*;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// ½ ln 2π to 20 digits (mpmath at 40-digit precision), which the compiler rounds to the nearest f64.
#[allow(clippy::excessive_precision, reason = "the 20-digit value")]
const HALF_LN_2PI: f64 = 0.918_938_533_204_672_741_8;

/// (action, mean, log_std) of one row, n ∈ 1..=8.
fn row() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (1usize..=8).prop_flat_map(|n| {
        (diag_params(n), prop::collection::vec(-4.0..4.0f64, n)).prop_map(|((m, l), u)| {
            let a = m
                .iter()
                .zip(&l)
                .zip(&u)
                .map(|((m, l), u)| m + l.exp() * u)
                .collect();
            (a, m, l)
        })
    })
}

/// `Σ_k |term_k|` of ln π: the scale of a summation's rounding error. Two sums of the same n ≤ 8 terms, each term
/// within a few ulp, differ by at most about (n + 4)·ε·Σ|term| ≈ 2.7e-15·Σ|term|; the tests allow 1e-14·Σ|term|.
fn log_prob_scale(a: &[f64], m: &[f64], l: &[f64]) -> f64 {
    a.iter()
        .zip(m)
        .zip(l)
        .map(|((a, m), l)| {
            let z = (a - m) / l.exp();
            0.5 * z * z + l.abs() + HALF_LN_2PI
        })
        .sum()
}

fn grad(a: &[f64], m: &[f64], l: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut gm, mut gs) = (vec![f64::NAN; m.len()], vec![f64::NAN; m.len()]);
    let out = DiagGradOut {
        mean: &mut gm,
        log_std: &mut gs,
    };
    diag_row::log_prob_grad(a, m, l, out).unwrap();
    (gm, gs)
}

proptest! {
    #![proptest_config(config())]

    /// The row form and [`DiagGaussian::log_prob`] sum the same terms in different orders: within
    /// 1e-14·Σ_k|term_k| (see [`log_prob_scale`]).
    #[test]
    fn log_prob_matches_the_checked_distribution((a, m, l) in row()) {
        let p = DiagGaussian::from_mean_log_std(m.clone(), l.clone()).unwrap();
        let (row, checked) = (diag_row::log_prob(&a, &m, &l).unwrap(), p.log_prob(&a).unwrap());
        let tol = 1e-14 * log_prob_scale(&a, &m, &l);
        prop_assert!((row - checked).abs() <= tol, "{row} vs {checked} (tol {tol})");
    }

    /// As for ln π, within 1e-14·Σ_k(|ln σ_k| + ½ ln 2π + ½).
    #[test]
    fn entropy_matches_the_checked_distribution((_, m, l) in row()) {
        let p = DiagGaussian::from_mean_log_std(m, l.clone()).unwrap();
        let scale: f64 = l.iter().map(|l| l.abs() + HALF_LN_2PI + 0.5).sum();
        let (row, checked) = (diag_row::entropy(&l), p.entropy());
        prop_assert!((row - checked).abs() <= 1e-14 * scale, "{row} vs {checked}");
    }

    /// At the mean (z = 0) and one σ away in every dimension (z_k = ±1, the action built as μ + σ so z is exact to
    /// a few ulp): ln π = −Σ ln σ_k − n·½ln 2π − n·z²/2, within 1e-14·Σ|term|.
    #[test]
    fn log_prob_closed_forms((_, m, l) in row(), sign in prop::bool::ANY) {
        let n = m.len() as f64;
        let base = -l.iter().sum::<f64>() - n * HALF_LN_2PI;
        let at_mean = diag_row::log_prob(&m, &m, &l).unwrap();
        prop_assert!((at_mean - base).abs() <= 1e-14 * log_prob_scale(&m, &m, &l));
        let s = if sign { 1.0 } else { -1.0 };
        let a: Vec<f64> = m.iter().zip(&l).map(|(m, l)| m + s * l.exp()).collect();
        let one_sigma = diag_row::log_prob(&a, &m, &l).unwrap();
        // z_k is exact to ~4 ulp of σ_k/σ_k plus the cancellation in (a − μ), at most |μ|/σ·ε ≈ 40ε: so
        // z² − 1 ≲ 1e-13 per dimension.
        let tol = 1e-14 * log_prob_scale(&a, &m, &l) + 1e-13 * n;
        prop_assert!((one_sigma - (base - 0.5 * n)).abs() <= tol, "{one_sigma} vs {}", base - 0.5 * n);
    }

    /// Each ∂ln π/∂μ_k and ∂ln π/∂ln σ_k against a central difference of [`diag_row::log_prob`], with the
    /// shared step and tolerance of `common` (`assert_grad_close`: 1e-6 relative plus 1e-9·(1 + |ln π|)).
    #[test]
    fn gradient_matches_central_differences((a, m, l) in row()) {
        let f = diag_row::log_prob(&a, &m, &l).unwrap();
        let (gm, gs) = grad(&a, &m, &l);
        for k in 0..m.len() {
            let fd_mean = central_difference(|x| {
                let mut m = m.clone();
                m[k] = x;
                diag_row::log_prob(&a, &m, &l).unwrap()
            }, m[k], FD_STEP);
            assert_grad_close(gm[k], fd_mean, f, &format!("d/dmean[{k}]"));
            let fd_log_std = central_difference(|x| {
                let mut l = l.clone();
                l[k] = x;
                diag_row::log_prob(&a, &m, &l).unwrap()
            }, l[k], FD_STEP);
            assert_grad_close(gs[k], fd_log_std, f, &format!("d/dlog_std[{k}]"));
        }
    }

    /// The gradient's closed forms (a − μ)/σ² and ((a − μ)/σ)² − 1, evaluated with division instead of e^{−ln σ}:
    /// within 1e-14 relative plus 1e-14 absolute (a few ulp of each factor, |z| ≤ 4).
    #[test]
    fn gradient_closed_forms((a, m, l) in row()) {
        let (gm, gs) = grad(&a, &m, &l);
        for k in 0..m.len() {
            let sigma = l[k].exp();
            let d = a[k] - m[k];
            prop_assert!(close(gm[k], d / (sigma * sigma), 1e-14, 1e-14), "{} vs {}", gm[k], d / (sigma * sigma));
            let z = d / sigma;
            prop_assert!(close(gs[k], z * z - 1.0, 1e-14, 1e-14), "{} vs {}", gs[k], z * z - 1.0);
        }
    }

    /// Accumulating with weight w adds w times the gradient to what the buffers held: exactly w·g + start when the
    /// products round the same way, so within 1e-15·(|start| + |w·g|); with w = 1 into zeros it is
    /// [`diag_row::log_prob_grad`] bit for bit.
    #[test]
    fn accumulate_adds_the_weighted_gradient(
        (a, m, l) in row(),
        w in -10.0..10.0f64,
        start in prop::collection::vec(-3.0..3.0f64, 16),
    ) {
        let n = m.len();
        let (gm, gs) = grad(&a, &m, &l);
        let (mut am, mut as_) = (start[..n].to_vec(), start[8..8 + n].to_vec());
        let out = DiagGradOut { mean: &mut am, log_std: &mut as_ };
        diag_row::log_prob_grad_accumulate(&a, &m, &l, w, out).unwrap();
        for k in 0..n {
            let want_m = start[k] + w * gm[k];
            let want_s = start[8 + k] + w * gs[k];
            prop_assert!(close(am[k], want_m, 0.0, 4e-15 * (start[k].abs() + (w * gm[k]).abs())));
            prop_assert!(close(as_[k], want_s, 0.0, 4e-15 * (start[8 + k].abs() + (w * gs[k]).abs())));
        }
        let (mut zm, mut zs) = (vec![0.0; n], vec![0.0; n]);
        diag_row::log_prob_grad_accumulate(&a, &m, &l, 1.0, DiagGradOut { mean: &mut zm, log_std: &mut zs }).unwrap();
        prop_assert_eq!(zm.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), gm.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        prop_assert_eq!(zs.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), gs.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    }

    /// Sampling on the row is [`DiagGaussian::sample_into`] of `from_mean_log_std` bit for bit, and leaves the
    /// RNG in the same state (its next draw agrees).
    #[test]
    fn sampling_matches_the_checked_distribution((_, m, l) in row(), seed in any::<u64>()) {
        let p = DiagGaussian::from_mean_log_std(m.clone(), l.clone()).unwrap();
        let (mut r1, mut r2) = (ChaCha8Rng::seed_from_u64(seed), ChaCha8Rng::seed_from_u64(seed));
        let (mut x1, mut x2) = (vec![0.0; m.len()], vec![0.0; m.len()]);
        diag_row::sample_into(&mut r1, &m, &l, &mut x1).unwrap();
        p.sample_into(&mut r2, &mut x2).unwrap();
        prop_assert_eq!(x1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), x2.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        prop_assert_eq!(r1.next_u64(), r2.next_u64());
    }
}

/// The sample mean and variance of 20,000 draws per dimension match μ and σ². With n = 20,000 the standard error
/// of the mean is σ/141 and of the variance σ²·√(2/n) = σ²/100; the test allows 5 standard errors (a fixed seed,
/// so it is deterministic; 5 SE fail with probability 6e-7 for a correct sampler).
#[test]
fn samples_have_the_row_moments() {
    let (m, l) = ([1.5, -3.0, 0.0], [0.0, -1.0, 0.7]);
    let draws = 20_000;
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let (mut sum, mut sum_sq) = ([0.0; 3], [0.0; 3]);
    let mut x = [0.0; 3];
    for _ in 0..draws {
        diag_row::sample_into(&mut rng, &m, &l, &mut x).unwrap();
        for k in 0..3 {
            sum[k] += x[k];
            sum_sq[k] += (x[k] - m[k]) * (x[k] - m[k]);
        }
    }
    let nf = draws as f64;
    for k in 0..3 {
        let var = (2.0 * l[k]).exp();
        let mean = sum[k] / nf;
        assert!(
            (mean - m[k]).abs() <= 5.0 * (var / nf).sqrt(),
            "mean[{k}] = {mean}"
        );
        let sample_var = sum_sq[k] / nf;
        assert!(
            (sample_var - var).abs() <= 5.0 * var * (2.0 / nf).sqrt(),
            "var[{k}] = {sample_var}"
        );
    }
}

/// One standard-normal dimension: ln π(0) = −½ ln 2π and H = ½ ln(2πe) = ½ + ½ ln 2π, to 1 ulp of the
/// 20-digit values (mpmath).
#[test]
#[allow(clippy::excessive_precision, reason = "the 20-digit values")]
fn standard_normal_values() {
    let lp = diag_row::log_prob(&[0.0], &[0.0], &[0.0]).unwrap();
    assert!((lp + 0.918_938_533_204_672_741_8).abs() <= 1.2e-16, "{lp}");
    let h = diag_row::entropy(&[0.0]);
    assert!((h - 1.418_938_533_204_672_741_8).abs() <= 2.3e-16, "{h}");
    // The zero-dimensional Gaussian: the empty sums.
    assert_eq!(diag_row::log_prob(&[], &[], &[]), Ok(0.0));
    assert_eq!(diag_row::entropy(&[]), 0.0);
}

/// Every slice whose length differs from `mean`'s is named; nothing is drawn or written then.
#[test]
fn length_mismatches_name_the_slice() {
    let mismatch = |what, found| Error::LengthMismatch {
        what,
        expected: 2,
        found,
    };
    let (m, l) = ([0.0, 0.0], [0.0, 0.0]);
    assert_eq!(
        diag_row::log_prob(&[0.0, 0.0], &m, &[0.0]),
        Err(mismatch("log_std", 1))
    );
    assert_eq!(
        diag_row::log_prob(&[0.0; 3], &m, &l),
        Err(mismatch("action", 3))
    );
    let (mut gm, mut gs) = (vec![7.0; 2], vec![7.0; 1]);
    let out = DiagGradOut {
        mean: &mut gm,
        log_std: &mut gs,
    };
    assert_eq!(
        diag_row::log_prob_grad_accumulate(&[0.0, 0.0], &m, &l, 1.0, out),
        Err(mismatch("grad.log_std", 1))
    );
    let out = DiagGradOut {
        mean: &mut gs,
        log_std: &mut gm,
    };
    assert_eq!(
        diag_row::log_prob_grad(&[0.0, 0.0], &m, &l, out),
        Err(Error::LengthMismatch {
            what: "grad.mean",
            expected: 2,
            found: 1
        })
    );
    assert_eq!((gm, gs), (vec![7.0; 2], vec![7.0; 1]));
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut out = [9.0; 3];
    assert_eq!(
        diag_row::sample_into(&mut rng, &m, &l, &mut out),
        Err(mismatch("out", 3))
    );
    assert_eq!(out, [9.0; 3]);
    assert_eq!(
        rng.next_u64(),
        ChaCha8Rng::seed_from_u64(0).next_u64(),
        "no draw on error"
    );
}
