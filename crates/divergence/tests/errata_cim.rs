//! Errata §3 (kernel normalisation, Eq. cim2, the Taylor series, CIM-1/CIM-2)
//! and §5 (CIM(π) ≤ CIM(θ) when ‖Δπ‖ ≤ L‖Δθ‖, L ≤ 1). Pinned numbers from
//! docs/ERRATA.md §3 and §5; tolerances follow the printed decimals.

mod common;

use common::*;
use divergence::kernel::{Cauchy, Gaussian, InverseMultiquadric, Laplacian, PaperGaussian};
use divergence::{Kernel, TaylorGaussian, cim, cim_squared, cim_squared_grad, paper};
use proptest::prelude::*;

const K0: f64 = 0.398_942_280_401_432_7; // 1/√(2π)

/// ∫κ_paper = √σ (0.5, 1, 2 at σ = 0.25, 1, 4) by Simpson quadrature on
/// ±12σ (tails < 1e-30); the standard normalisation integrates to 1.
#[test]
fn paper_kernel_normalisation_integrates_to_sqrt_sigma() {
    for (sigma, expected) in [(0.25, 0.5), (1.0, 1.0), (4.0, 2.0)] {
        let paper_k = PaperGaussian::new(sigma).unwrap();
        let standard = Gaussian::new(sigma).unwrap();
        let (a, b) = (-12.0 * sigma, 12.0 * sigma);
        let ip = simpson(|x| paper_k.value(x * x), a, b, 4000);
        let is = simpson(|x| standard.value(x * x), a, b, 4000);
        assert!((ip - expected).abs() < 1e-10, "σ = {sigma}: {ip}");
        assert!((is - 1.0).abs() < 1e-10, "σ = {sigma}: {is}");
    }
    // They coincide only at σ = 1.
    assert_eq!(
        PaperGaussian::new(1.0).unwrap().value_at_zero(),
        Gaussian::new(1.0).unwrap().value_at_zero()
    );
}

/// Eq. cim2's prefactor 1/(2πσ) is κ(0)², not κ(0): 0.159 vs 0.399 at σ = 1.
#[test]
fn cim2_prefactor_is_kappa0_squared() {
    let k = PaperGaussian::new(1.0).unwrap();
    assert!((paper::cim2_prefactor(1.0) - 0.159_155).abs() < 1e-6);
    assert!((k.value_at_zero() - 0.398_942).abs() < 1e-6);
    for sigma in [0.3, 1.0, 2.5] {
        let k = PaperGaussian::new(sigma).unwrap();
        assert!((paper::cim2_prefactor(sigma) - k.value_at_zero().powi(2)).abs() < 1e-15);
    }
}

/// The (‖Δθ‖, σ) = (3, 1) pins: exact bracket 1 − e^{−4.5} = 0.98889, CIM-1
/// bracket 4.5, CIM-2 bracket −5.625, printed series e^{4.5} − 1 = 89.017.
#[test]
fn taylor_pins_at_distance_3_sigma_1() {
    let (x, y) = ([3.0], [0.0]);
    let exact = cim_squared(&Gaussian::new(1.0).unwrap(), &x, &y).unwrap() / K0;
    let cim1 = cim_squared(&TaylorGaussian::new(1.0, 1).unwrap(), &x, &y).unwrap() / K0;
    let cim2 = cim_squared(&TaylorGaussian::new(1.0, 2).unwrap(), &x, &y).unwrap() / K0;
    assert!((exact - 0.988_89).abs() < 1e-5);
    assert!((cim1 - 4.5).abs() < 1e-14);
    assert!((cim2 + 5.625).abs() < 1e-14);
    assert_eq!(paper::cim1_bracket(1.0, 9.0), 4.5);
    assert_eq!(paper::cim2_bracket(1.0, 9.0), -5.625);
    assert!((paper::printed_series(9.0, 80) - 89.017).abs() < 1e-3);
    assert!((paper::printed_series_limit(9.0) - 89.017).abs() < 1e-3);
}

/// The printed series (no alternating sign, no σ^{2n}) is not the expansion
/// of 1 − e^{−x}: 0.3935 vs 0.6487 at ‖Δθ‖ = 1, σ = 1.
#[test]
fn printed_taylor_series_fails() {
    let exact = Gaussian::new(1.0).unwrap().cim_squared_at(1.0) / K0;
    assert!((exact - 0.393_5).abs() < 1e-4);
    assert!((paper::printed_series(1.0, 40) - 0.648_7).abs() < 1e-4);
    // Whereas the true alternating series converges to it.
    let t20 = TaylorGaussian::new(1.0, 20).unwrap().cim_squared_at(1.0) / K0;
    assert!((t20 - exact).abs() < 1e-15);
}

/// α = 2, σ = 1, ‖Δθ‖ = 3 with the paper's prefactor: the CIM-2 "penalty"
/// −α·CIM-2² is a bonus of +1.790, where the exact one is −0.315.
#[test]
fn cim2_penalty_becomes_a_bonus_beyond_two_sigma() {
    let alpha = 2.0;
    let pre = paper::cim2_prefactor(1.0);
    let cim2_term = -alpha * pre * paper::cim2_bracket(1.0, 9.0);
    let exact_term = -alpha * paper::cim2(1.0, 9.0);
    assert!((cim2_term - 1.790).abs() < 1e-3);
    assert!((exact_term + 0.315).abs() < 1e-3);
}

/// §5 counterexample: with L > 1 the step fails: ‖Δπ‖ = 2, ‖Δθ‖ = 1 gives
/// CIM²(π) = 0.345 > CIM²(θ) = 0.157 (Gaussian kernel, σ = 1).
#[test]
fn cim_policy_below_parameter_cim_fails_for_lipschitz_above_one() {
    let k = Gaussian::new(1.0).unwrap();
    let pi = cim_squared(&k, &[2.0], &[0.0]).unwrap();
    let theta = cim_squared(&k, &[1.0], &[0.0]).unwrap();
    assert!((pi - 0.345).abs() < 1e-3 && (theta - 0.157).abs() < 1e-3);
    assert!(pi > theta);
}

/// Every positive-definite kernel in the crate, by index.
fn pd_kernel(which: usize, width: f64) -> Box<dyn Kernel> {
    match which % 5 {
        0 => Box::new(Gaussian::new(width).unwrap()),
        1 => Box::new(PaperGaussian::new(width).unwrap()),
        2 => Box::new(Laplacian::new(width).unwrap()),
        3 => Box::new(Cauchy::new(width).unwrap()),
        _ => Box::new(InverseMultiquadric::new(width).unwrap()),
    }
}

proptest! {
    #![proptest_config(config())]

    /// The sandwich `x − x²/2 ≤ 1 − e^{−x} ≤ x` on [0, 50], i.e.
    /// CIM-2² ≤ CIM² ≤ CIM-1², through `cim_squared` on vectors.
    #[test]
    fn taylor_sandwich(x in 0.0..50.0f64, sigma in 0.1..10.0f64, n in 1usize..5) {
        // A vector difference with ‖Δ‖² = 2σ²x, spread over n coordinates.
        let comp = (2.0 * sigma * sigma * x / n as f64).sqrt();
        let (a, b) = (vec![comp; n], vec![0.0; n]);
        let exact = cim_squared(&Gaussian::new(sigma).unwrap(), &a, &b).unwrap();
        let c1 = cim_squared(&TaylorGaussian::new(sigma, 1).unwrap(), &a, &b).unwrap();
        let c2 = cim_squared(&TaylorGaussian::new(sigma, 2).unwrap(), &a, &b).unwrap();
        let tol = 1e-14 * (1.0 + c1.abs() + c2.abs());
        prop_assert!(c2 <= exact + tol && exact <= c1 + tol, "{} ≤ {} ≤ {}", c2, exact, c1);
    }

    /// `CIM-2² < 0 ⟺ ‖Δθ‖ > 2σ`, and CIM-2² decreases (its gradient points
    /// back towards θ_old) for ‖Δθ‖ > √2σ.
    #[test]
    fn cim2_negative_iff_distance_above_two_sigma(r in 0.01..10.0f64, sigma in 0.1..5.0f64) {
        prop_assume!((r - 2.0 * sigma).abs() > 1e-9 * sigma && (r - 2f64.sqrt() * sigma).abs() > 1e-9 * sigma);
        let k = TaylorGaussian::new(sigma, 2).unwrap();
        let (x, y) = ([0.6 * r, 0.8 * r], [0.0, 0.0]);
        let mut g = [0.0; 2];
        let c2 = cim_squared_grad(&k, &x, &y, &mut g).unwrap();
        prop_assert_eq!(c2 < 0.0, r > 2.0 * sigma);
        let radial = g[0] * x[0] + g[1] * x[1];
        prop_assert_eq!(radial < 0.0, r > 2f64.sqrt() * sigma);
        prop_assert!(cim(&k, &x, &y).is_err() == (c2 < 0.0));
    }

    /// §5: `r_π ≤ r_θ ⇒ CIM(π) ≤ CIM(θ)` for every radially decreasing kernel.
    #[test]
    fn cim_is_monotone_in_distance(
        which in 0usize..5, width in 0.05..20.0f64,
        dtheta in prop::collection::vec(-5.0..5.0f64, 1..12),
        dpi in prop::collection::vec(-5.0..5.0f64, 1..12),
        lipschitz in 0.0..=1.0f64,
    ) {
        let k = pd_kernel(which, width);
        let r_theta: f64 = dtheta.iter().map(|v| v * v).sum::<f64>().sqrt();
        let r_raw: f64 = dpi.iter().map(|v| v * v).sum::<f64>().sqrt();
        prop_assume!(r_raw > 0.0);
        // Scale Δπ so that ‖Δπ‖ = L‖Δθ‖ ≤ ‖Δθ‖.
        let pi: Vec<f64> = dpi.iter().map(|v| v * lipschitz * r_theta / r_raw).collect();
        let c_pi = cim(&*k, &pi, &vec![0.0; pi.len()]).unwrap();
        let c_theta = cim(&*k, &dtheta, &vec![0.0; dtheta.len()]).unwrap();
        prop_assert!(c_pi <= c_theta * (1.0 + 1e-12) + 1e-300, "{} > {}", c_pi, c_theta);
    }

    /// The alternating-series error bound: |exact − S_k| ≤ κ₀ t^{k+1}/(k+1)!,
    /// and odd orders over-, even orders under-estimate.
    #[test]
    fn taylor_error_bound_holds(t in 0.0..20.0f64, sigma in 0.1..10.0f64, order in 1usize..=12) {
        let d = 2.0 * sigma * sigma * t;
        let approx = TaylorGaussian::new(sigma, order).unwrap();
        let exact = Gaussian::new(sigma).unwrap().cim_squared_at(d);
        let s = approx.cim_squared_at(d);
        let bound = approx.error_bound(d);
        // Rounding in the partial sum is ≲ k ε max-term ≤ k ε κ₀ e^t.
        let rounding = 1e-14 * approx.value_at_zero() * t.exp();
        prop_assert!((s - exact).abs() <= bound + rounding, "k={} t={}: |{} − {}| > {}", order, t, s, exact, bound);
        if order % 2 == 1 {
            prop_assert!(s >= exact - rounding);
        } else {
            prop_assert!(s <= exact + rounding);
        }
        // Kernel-trait consistency: κ(0) − κ(d) equals the Taylor CIM².
        prop_assert!(close(approx.value_at_zero() - approx.value(d), s, 1e-12, rounding));
    }
}
