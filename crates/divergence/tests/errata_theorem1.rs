//! Errata §2: Theorem 1's bound `ΔD ≥ B = Σ_k(|ln h_k| + (1 − h_k²)/(2h_k))`,
//! `h_k = Σi,kk/Σj,kk`. Pinned numbers from docs/ERRATA.md §2,
//! re-derived in closed form in the comments; tolerance 1e-6 (six printed
//! decimals) unless stated.

mod common;

use common::*;
use divergence::{DiagGaussian, Gaussian, kl_asymmetry, paper, theorem1_bound};
use proptest::prelude::*;

fn diag(mean: &[f64], var: &[f64]) -> DiagGaussian {
    DiagGaussian::from_mean_var(mean.to_vec(), var.to_vec()).unwrap()
}

/// Σi = 0.5, Σj = 1, Δμ = 0: the hypothesis βB > gap holds with β = 1, gap = 1,
/// yet `L(i,j) − L(j,i) = βΔD − gap < 0`: the conclusion fails.
#[test]
fn theorem1_fails_at_n1_h_one_half() {
    let (pi, pj) = (diag(&[0.0], &[0.5]), diag(&[0.0], &[1.0]));
    let delta = kl_asymmetry(&pi, &pj); // ½(0.5 − 2) + ln 2 = −0.056853
    let bound = theorem1_bound(&pi, &pj); // ln 2 + 0.75/1 = 1.443147
    assert!((delta + 0.056_853).abs() < 1e-6);
    assert!((bound - 1.443_147).abs() < 1e-6);
    let (beta, gap) = (1.0, 1.0);
    assert!(beta * bound > gap, "hypothesis holds");
    assert!(beta * delta - gap < 0.0, "conclusion fails");
    assert!((beta * delta - gap + 1.056_853).abs() < 1e-6);
    assert!(delta < bound, "the claimed ΔD ≥ B fails");
}

/// n ≥ 2: every h_k ≥ 1 is sufficient but not necessary.
#[test]
fn theorem1_bound_can_hold_with_some_h_below_one() {
    let (pi, pj) = (
        diag(&[0.0, 0.0], &[10.0, 0.9]),
        diag(&[0.0, 0.0], &[1.0, 1.0]),
    );
    assert!((kl_asymmetry(&pi, &pj) - 2.647_220).abs() < 1e-6);
    assert!((theorem1_bound(&pi, &pj) + 2.436_499).abs() < 1e-6);
    // And the only overlap with the hypothesis region B > 0 is through mean
    // shifts: h = (1.5, 0.5), Σj = I, Δμ = (3, 0): ΔD = 1.4543 ≥ B = 1.4319.
    let (pi, pj) = (
        diag(&[0.0, 0.0], &[1.5, 0.5]),
        diag(&[3.0, 0.0], &[1.0, 1.0]),
    );
    assert!((kl_asymmetry(&pi, &pj) - 1.454_3).abs() < 1e-4);
    assert!((theorem1_bound(&pi, &pj) - 1.431_9).abs() < 1e-4);
}

/// B reads only the marginal variances Σkk, so a full-covariance pair with
/// correlations gives the same hand value as its diagonal: h = (2/1, 1/4),
/// B = (ln 2 − 3/4) + (ln 4 + 15/8) = 3 ln 2 + 9/8. Killed mutant (cargo-mutants,
/// docs/TESTING.md): `Gaussian`'s `log_marginal_variance` returning −1, which
/// made every full-covariance B zero. Tolerance 1e-12: the only rounding is
/// two `ln`s of exactly stored diagonals.
#[test]
fn theorem1_bound_on_full_covariances_uses_the_marginal_variances() {
    use divergence::nalgebra::{dmatrix, dvector};
    let pi = Gaussian::new(dvector![0.0, 1.0], dmatrix![2.0, 0.5; 0.5, 1.0]).unwrap();
    let pj = Gaussian::new(dvector![3.0, 0.0], dmatrix![1.0, 0.3; 0.3, 4.0]).unwrap();
    let expected = 3.0 * 2f64.ln() + 1.125;
    assert!((theorem1_bound(&pi, &pj) - expected).abs() < 1e-12);
    let (di, dj) = (
        diag(&[0.0, 1.0], &[2.0, 1.0]),
        diag(&[3.0, 0.0], &[1.0, 4.0]),
    );
    assert!((theorem1_bound(&di, &dj) - expected).abs() < 1e-12);
}

/// The mean term of ΔD depends on Σj itself, not only on h and ‖Δμ‖; B does
/// not see Δμ at all.
#[test]
fn theorem1_bound_ignores_what_delta_depends_on() {
    let a = (diag(&[0.0], &[0.5]), diag(&[1.0], &[1.0]));
    let b = (diag(&[0.0], &[2.0]), diag(&[1.0], &[4.0])); // same h = ½, same Δμ
    assert_eq!(theorem1_bound(&a.0, &a.1), theorem1_bound(&b.0, &b.1));
    assert!((kl_asymmetry(&a.0, &a.1) - kl_asymmetry(&b.0, &b.1)).abs() > 0.1);
    let shifted = diag(&[5.0], &[1.0]);
    assert_eq!(theorem1_bound(&a.0, &a.1), theorem1_bound(&a.0, &shifted));
}

/// "Asymmetry grows with n" is not what the theorem shows: adding an action
/// dimension can lower ΔD (per-coordinate terms have either sign).
#[test]
fn asymmetry_need_not_grow_with_dimension() {
    let one = kl_asymmetry(&diag(&[0.0], &[4.0]), &diag(&[0.0], &[1.0]));
    let two = kl_asymmetry(
        &diag(&[0.0, 0.0], &[4.0, 0.25]),
        &diag(&[0.0, 0.0], &[1.0, 1.0]),
    );
    assert!(one > 0.0 && two < one && two.abs() < 1e-15);
}

/// Proof step (i): `|ln x − ln y| ≤ L|x − y|` gives `−|x−y| ≤ −(1/L)|ln x − ln y|`,
/// not `≥`; and ln is not globally Lipschitz on ℝ⁺.
#[test]
fn theorem1_proof_lipschitz_step_runs_the_wrong_way() {
    let (x, y, l) = (1.0f64, 2.0f64, 1.0);
    let (lhs, rhs) = (-(x - y).abs(), -(x.ln() - y.ln()).abs() / l);
    assert!(lhs < rhs, "the printed ≥ fails: {lhs} vs {rhs}");
    let (x, y) = (1e-3f64, 2e-3f64);
    assert!(((x.ln() - y.ln()).abs() / (x - y).abs() - 693.147).abs() < 1e-3);
}

/// Proof step (iii): `(2L − ‖Δμ‖²)/(2L) = 1` only at Δμ = 0.
#[test]
fn theorem1_proof_factor_is_not_one() {
    let factor = |dmu2: f64, l: f64| (2.0 * l - dmu2) / (2.0 * l);
    assert!((factor(1.0, 1e6) - (1.0 - 5e-7)).abs() < 1e-15);
    assert!(factor(1.0, 1e6) < 1.0);
    assert_eq!(factor(3.0, 1.0), -0.5);
    assert_eq!(factor(0.0, 1.0), 1.0);
}

/// Variance ratios as log h ∈ [−3, 3] away from 0, so that h ≠ 1 by a margin
/// that rounding cannot cross.
fn log_h() -> impl Strategy<Value = f64> {
    prop_oneof![-3.0..-1e-6f64, 1e-6..3.0f64]
}

/// A pair (i, j) with given log variance ratios, random Σj and Δμ.
fn pair_with(log_hs: Vec<f64>) -> impl Strategy<Value = (DiagGaussian, DiagGaussian)> {
    let n = log_hs.len();
    (
        prop::collection::vec(-1.5..1.5f64, n),
        prop::collection::vec(-3.0..3.0f64, n),
        prop::collection::vec(-3.0..3.0f64, n),
    )
        .prop_map(move |(log_var_j, mi, mj)| {
            let var_j: Vec<f64> = log_var_j.iter().map(|l| l.exp()).collect();
            let var_i: Vec<f64> = var_j
                .iter()
                .zip(&log_hs)
                .map(|(v, lh)| v * lh.exp())
                .collect();
            (diag(&mi, &var_i), diag(&mj, &var_j))
        })
}

proptest! {
    #![proptest_config(config())]

    /// Per coordinate `b(h) ≤ 0` for h ≥ 1 and `b(h) > 0` for h < 1.
    #[test]
    fn theorem1_bound_sign_per_coordinate(lh in log_h()) {
        let (pi, pj) = (diag(&[0.0], &[lh.exp()]), diag(&[0.0], &[1.0]));
        let b = theorem1_bound(&pi, &pj);
        prop_assert_eq!(b > 0.0, lh < 0.0);
        // c(h) = ½(h − 1/h) − ln h ≥ 0 ⟺ h ≥ 1 (the Δμ = 0 asymmetry).
        prop_assert_eq!(kl_asymmetry(&pi, &pj) >= 0.0, lh > 0.0);
    }

    /// Every h_k ≥ 1: `ΔD_true ≥ 0 ≥ B` and `ΔD_paper ≥ B`, for any Δμ.
    #[test]
    fn theorem1_holds_when_every_h_at_least_one(
        (pi, pj) in (1usize..=6).prop_flat_map(|n| prop::collection::vec(0.0..3.0f64, n)).prop_flat_map(pair_with)
    ) {
        let (delta, bound) = (kl_asymmetry(&pi, &pj), theorem1_bound(&pi, &pj));
        prop_assert!(delta >= 0.0);
        prop_assert!(bound <= 0.0);
        let printed = paper::lemma1_asymmetry(&Gaussian::from(&pi), &Gaussian::from(&pj)).unwrap();
        prop_assert!(printed >= bound - 1e-12 * (1.0 + bound.abs()), "{} < {}", printed, bound);
    }

    /// n = 1: `ΔD_true ≥ B ⟺ h ≥ 1`, whatever Δμ is.
    #[test]
    fn theorem1_n1_holds_iff_h_at_least_one((pi, pj) in log_h().prop_flat_map(|lh| pair_with(vec![lh]))) {
        let h = pi.var()[0] / pj.var()[0];
        prop_assert_eq!(kl_asymmetry(&pi, &pj) >= theorem1_bound(&pi, &pj), h >= 1.0);
    }

    /// Every h_k < 1: the bound never holds (any n, any Δμ).
    #[test]
    fn theorem1_never_holds_when_every_h_below_one(
        (pi, pj) in (1usize..=6).prop_flat_map(|n| prop::collection::vec(-3.0..-1e-6f64, n)).prop_flat_map(pair_with)
    ) {
        prop_assert!(kl_asymmetry(&pi, &pj) < theorem1_bound(&pi, &pj));
    }

    /// B > 0 ⇒ some h_k < 1 (so the theorem's hypothesis βB > gap > 0 needs it).
    #[test]
    fn theorem1_positive_bound_needs_some_h_below_one(
        (pi, pj) in (1usize..=6).prop_flat_map(|n| prop::collection::vec(log_h(), n)).prop_flat_map(pair_with)
    ) {
        if theorem1_bound(&pi, &pj) > 0.0 {
            prop_assert!(pi.var().iter().zip(pj.var()).any(|(a, b)| a < b));
        }
    }

    /// At Δμ = 0: `ΔD_true − B = Σ[h − 1/h − 2max(ln h, 0)]` and
    /// `ΔD_paper − B = Σ 2min(ln h, 0)`.
    #[test]
    fn theorem1_gaps_at_equal_means(log_hs in (1usize..=6).prop_flat_map(|n| prop::collection::vec(-3.0..3.0f64, n))) {
        let var_i: Vec<f64> = log_hs.iter().map(|l| l.exp()).collect();
        let n = log_hs.len();
        let (pi, pj) = (diag(&vec![0.0; n], &var_i), diag(&vec![0.0; n], &vec![1.0; n]));
        let bound = theorem1_bound(&pi, &pj);
        let true_gap: f64 = log_hs.iter().map(|&l| { let h = l.exp(); h - 1.0 / h - 2.0 * l.max(0.0) }).sum();
        let paper_gap: f64 = log_hs.iter().map(|&l| 2.0 * l.min(0.0)).sum();
        let printed = paper::lemma1_asymmetry(&Gaussian::from(&pi), &Gaussian::from(&pj)).unwrap();
        let scale = 1.0 + bound.abs() + true_gap.abs();
        prop_assert!(close(kl_asymmetry(&pi, &pj) - bound, true_gap, 0.0, 1e-12 * scale));
        prop_assert!(close(printed - bound, paper_gap, 0.0, 1e-11 * scale));
    }
}
