//! Errata §1: Lemma 1 and the appendix KL. Pinned numbers come from
//! docs/ERRATA.md §1 (quadrature / Monte Carlo there) and are
//! re-derived in closed form in each test's comment.

mod common;

use common::*;
use divergence::{
    AsymmetryParts, DiagGaussian, Gaussian, asymmetry_parts, kl, kl_asymmetry, paper,
};
use nalgebra::{DMatrix, DVector, dmatrix, dvector};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn g1(mean: f64, var: f64) -> Gaussian {
    Gaussian::new(dvector![mean], dmatrix![var]).unwrap()
}

/// Tolerance 1e-6: the errata prints six decimals.
#[test]
fn appendix_kl_fails_at_n01_vs_n14() {
    let (p, q) = (g1(0.0, 1.0), g1(1.0, 4.0));
    // True: ½[1/4 + 1/4 − 1 + ln 4] = 0.443147; printed: ½[4 + 1/4 − 1 + ln(1/4)] = 0.931853.
    assert!((kl(&p, &q) - 0.443_147).abs() < 1e-6);
    let printed = paper::appendix_kl(&p, &q).unwrap();
    assert!((printed - 0.931_853).abs() < 1e-6);
    assert!((printed - kl(&p, &q)).abs() > 0.4);
}

#[test]
fn lemma1_fails_at_n01_vs_n04() {
    let (p, q) = (g1(0.0, 1.0), g1(0.0, 4.0));
    // True: ½(1/4 − 4) − ln(1/4) = −0.488706; printed: the negative.
    assert!((kl_asymmetry(&p, &q) + 0.488_706).abs() < 1e-6);
    assert!((paper::lemma1_asymmetry(&p, &q).unwrap() - 0.488_706).abs() < 1e-6);
}

/// Printed and true ΔD differ by 2C, so they agree exactly where C = 0:
/// Σi = Σj, or eig(Σj⁻¹Σi) = {2, ½} (c(2) = −c(½)), whatever Δμ is.
#[test]
fn lemma1_agrees_with_the_truth_only_where_c_vanishes() {
    let q_var = vec![1.0, 1.0];
    for (p_var, c_is_zero) in [
        (vec![2.0, 0.5], true),
        (vec![1.0, 1.0], true),
        (vec![2.0, 1.0], false),
    ] {
        for shift in [[0.0, 0.0], [1.0, 0.0], [0.0, 0.7], [-0.5, 2.0]] {
            let p = DiagGaussian::from_mean_var(vec![0.0, 0.0], p_var.clone()).unwrap();
            let q = DiagGaussian::from_mean_var(shift.to_vec(), q_var.clone()).unwrap();
            let printed =
                paper::lemma1_asymmetry(&Gaussian::from(&p), &Gaussian::from(&q)).unwrap();
            let truth = kl_asymmetry(&p, &q);
            assert_eq!(
                (printed - truth).abs() < 1e-14,
                c_is_zero,
                "{p_var:?} {shift:?}: {printed} vs {truth}"
            );
        }
    }
}

/// Appendix step (b): the printed "density" with |Σ|^{+1/2} integrates to |Σ|
/// (0.25, 1, 4 in 1-D; 2.91 for the 2-D covariance below, det = 2.91).
#[test]
fn appendix_density_integrates_to_det_sigma() {
    for var in [0.25, 1.0, 4.0] {
        let p = g1(0.0, var);
        let sd: f64 = var.sqrt();
        let integral = simpson(
            |x| paper::appendix_density(&p, &dvector![x]).unwrap(),
            -12.0 * sd,
            12.0 * sd,
            4000,
        );
        assert!((integral - var).abs() < 1e-9, "{var}: {integral}");
    }
    let p = Gaussian::new(dvector![0.0, 0.0], dmatrix![2.0, 0.3; 0.3, 1.5]).unwrap();
    let inner = |y: f64| {
        simpson(
            |x| paper::appendix_density(&p, &dvector![x, y]).unwrap(),
            -14.0,
            14.0,
            800,
        )
    };
    let integral = simpson(inner, -14.0, 14.0, 800);
    assert!((integral - 2.91).abs() < 1e-6, "{integral}");
}

/// Appendix step (d): the printed E_{π1}[log π2] has the wrong sign on the
/// bracket. Monte Carlo (200,000 samples, fixed seed) agrees with the
/// corrected formula within 4 SE and rejects the printed one.
#[test]
fn appendix_cross_term_fails_against_monte_carlo() {
    let a = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.4, 0.9, 0.0, -0.2, 0.3, 0.7]);
    let c1 = &a * a.transpose() + DMatrix::identity(3, 3) * 0.1;
    let p1 = Gaussian::new(dvector![0.5, -1.0, 2.0], (&c1 + c1.transpose()) * 0.5).unwrap();
    let p2 = Gaussian::new(
        dvector![-0.5, 0.3, 1.0],
        DMatrix::from_diagonal(&dvector![0.6, 1.5, 0.8]),
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let n = 200_000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let x: DVector<f64> = divergence::Distribution::sample(&p1, &mut rng);
        let v = p2.log_prob(&x).unwrap();
        s += v;
        s2 += v * v;
    }
    let mean = s / n as f64;
    let se = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
    let truth = paper::cross_entropy_term(&p1, &p2).unwrap();
    let printed = paper::appendix_cross_term(&p1, &p2).unwrap();
    assert!((truth - mean).abs() <= 4.0 * se, "{truth} vs {mean} ± {se}");
    assert!((printed - mean).abs() > 100.0 * se, "{printed} vs {mean}");
}

proptest! {
    #![proptest_config(config())]

    /// `dkl_paper == −C + M` and `dkl_true == C + M` (full covariance).
    #[test]
    fn lemma1_printed_is_minus_c_plus_m((p, q) in full_pair()) {
        let AsymmetryParts { covariance: c, mean: m } = asymmetry_parts(&p, &q);
        let printed = paper::lemma1_asymmetry(&p, &q).unwrap();
        let scale = 1.0 + c.abs() + m.abs();
        prop_assert!(close(printed, -c + m, 0.0, 1e-10 * scale), "{} vs {}", printed, -c + m);
        prop_assert!(close(kl_asymmetry(&p, &q), c + m, 0.0, 1e-12 * scale));
    }

    /// `dkl_paper(i, j)|_{Δμ=0} == dkl_true(j, i)`.
    #[test]
    fn lemma1_printed_at_equal_means_is_the_reversed_asymmetry((p, q) in full_pair()) {
        let q0 = Gaussian::new(p.mean().clone(), q.cov().clone()).unwrap();
        let printed = paper::lemma1_asymmetry(&p, &q0).unwrap();
        let reversed = kl_asymmetry(&q0, &p);
        prop_assert!(close(printed, reversed, 0.0, 1e-10 * (1.0 + reversed.abs())));
    }

    /// `KL_paper(1‖2) = KL(2‖1) + ½Δμᵀ(Σ2⁻¹ − Σ1⁻¹)Δμ` (the mean part M of ΔD(1, 2)).
    #[test]
    fn appendix_kl_is_reversed_kl_plus_m((p, q) in full_pair()) {
        let printed = paper::appendix_kl(&p, &q).unwrap();
        let expected = kl(&q, &p) + asymmetry_parts(&p, &q).mean;
        prop_assert!(close(printed, expected, 0.0, 1e-10 * (1.0 + expected.abs())));
    }
}
