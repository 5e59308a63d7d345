//! The optimiser and clipping against hand-computed values.

use nn::{Adam, AdamConfig, NnError, Optimizer, clip_grad_norm, clip_grad_norm_many, global_norm};

/// Two Adam steps (lr 0.1, β₁ 0.9, β₂ 0.999, ε 1e-8) on θ = (1, −2) with g₁ = (0.5, −1), g₂ = (0.1, 0.3).
///
/// By hand (exact decimals):
/// step 1: m = (0.05, −0.1), v = (0.00025, 0.001); m̂ = m/0.1 = g, v̂ = v/0.001 = g², so θ moves by
///         lr·g/(|g| + ε) = ±0.1·(1 − 2e-8) and (1 − ε/|g|): θ₁ = (0.900000002, −1.900000001).
/// step 2: m = 0.9·m + 0.1·g₂ = (0.055, −0.06), v = 0.999·v + 0.001·g₂² = (0.00025975, 0.001089);
///         1 − β₁² = 0.19, 1 − β₂² = 0.001999; m̂ = (0.289473684…, −0.315789473…), √v̂ = (0.360471…, 0.738087…),
///         θ₂ = θ₁ − 0.1·m̂/(√v̂ + ε) = (0.819695906…, −1.857215142…).
/// (The decimals were checked with a 12-line f64 script following the formulas above.)
/// Tolerance 1e-6: f32 arithmetic on values of order 1 over two steps (≈10 rounded operations, 6e-8 each).
#[test]
fn adam_matches_hand_computed_two_steps() {
    let mut adam = Adam::new(2, AdamConfig::default());
    let mut theta = [1.0f32, -2.0];
    adam.step(&mut theta, &[0.5, -1.0], 0.1).unwrap();
    assert!((theta[0] as f64 - 0.900000002).abs() < 1e-6, "{theta:?}");
    assert!((theta[1] as f64 + 1.900000001).abs() < 1e-6, "{theta:?}");
    adam.step(&mut theta, &[0.1, 0.3], 0.1).unwrap();
    assert!(
        (theta[0] as f64 - 0.819_695_906_384_651_7).abs() < 1e-6,
        "{theta:?}"
    );
    assert!(
        (theta[1] as f64 + 1.857_215_142_429_226_5).abs() < 1e-6,
        "{theta:?}"
    );
    assert_eq!(adam.steps(), 2);
    let m = adam.first_moment();
    assert!(
        (m[0] - 0.055).abs() < 1e-7 && (m[1] + 0.06).abs() < 1e-7,
        "{m:?}"
    );
    let v = adam.second_moment();
    assert!(
        (v[0] - 0.00025975).abs() < 1e-9 && (v[1] - 0.001089).abs() < 1e-9,
        "{v:?}"
    );
}

/// ε is added after the square root: with g = 1e-8 on the first step, m̂/(√v̂ + ε) = 1e-8/(1e-8 + 1e-8) = ½, whereas
/// ε inside the root would give 1e-8/√(1e-16 + 1e-8) ≈ 1e-4.
#[test]
fn adam_adds_eps_after_the_square_root() {
    let mut adam = Adam::new(1, AdamConfig::default());
    let mut theta = [0.0f32];
    adam.step(&mut theta, &[1e-8], 1.0).unwrap();
    assert!((theta[0] + 0.5).abs() < 1e-6, "{}", theta[0]);
}

#[test]
fn optimisers_reject_bad_input_without_changing_state() {
    let mut adam = Adam::new(2, AdamConfig::default());
    let mut theta = [1.0f32, 2.0];
    let err = adam.step(&mut theta, &[0.1, f32::NAN], 0.1).unwrap_err();
    assert!(
        matches!(err, NnError::NonFiniteGradient { index: 1, .. }),
        "{err}"
    );
    assert!(matches!(
        adam.step(&mut theta, &[0.1], 0.1),
        Err(NnError::LengthMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        adam.step(&mut theta, &[0.1, 0.1], -1.0),
        Err(NnError::InvalidHyperparameter { name: "lr", .. })
    ));
    assert_eq!(theta, [1.0, 2.0]);
    assert_eq!(adam.steps(), 0);
    assert!(AdamConfig::new(0.9, 1.5, 1e-8).is_err());
    assert!(AdamConfig::new(0.9, 0.999, 0.0).is_err());
}

/// A free vector (a state-independent log-std) is optimised by the same Adam as a network.
#[test]
fn adam_optimises_a_free_slice() {
    let mut log_std = vec![0.0f32; 3];
    let mut adam = Adam::new(log_std.len(), AdamConfig::default());
    for _ in 0..200 {
        // Minimise Σ (s − 1)²: gradient 2(s − 1).
        let grads: Vec<f32> = log_std.iter().map(|s| 2.0 * (s - 1.0)).collect();
        adam.step(&mut log_std, &grads, 0.05).unwrap();
    }
    // Adam's step is ≈ lr near the optimum, so it settles within a few lr of 1.
    assert!(
        log_std.iter().all(|s| (s - 1.0).abs() < 0.15),
        "{log_std:?}"
    );
}

/// Global norm of (3, 4 | 12) is 13; clipping to 6.5 scales by 6.5/(13 + 1e-6) as PyTorch does.
#[test]
fn global_norm_clipping_over_several_slices() {
    let mut a = [3.0f32, 4.0];
    let mut b = [12.0f32];
    let before = clip_grad_norm_many(&mut [&mut a, &mut b], 6.5).unwrap();
    assert_eq!(before, 13.0);
    let coef = (6.5 / (13.0 + 1e-6)) as f32;
    assert_eq!(a, [3.0 * coef, 4.0 * coef]);
    assert_eq!(b, [12.0 * coef]);
    assert!((global_norm(&[&a, &b]) - 6.5).abs() < 1e-5);
    // Below the threshold nothing changes.
    let mut c = [0.3f32, 0.4];
    assert!((clip_grad_norm(&mut c, 1.0).unwrap() - 0.5).abs() < 1e-7);
    assert_eq!(c, [0.3, 0.4]);
    // Non-finite gradients and a non-positive threshold are errors, and nothing is scaled.
    let mut d = [1.0f32, f32::INFINITY];
    assert!(matches!(
        clip_grad_norm(&mut d, 1.0),
        Err(NnError::NonFiniteGradient { index: 1, .. })
    ));
    assert_eq!(d[0], 1.0);
    assert!(clip_grad_norm(&mut c, 0.0).is_err());
}

/// `config()` hands back the hyperparameters Adam was built with, not the defaults. Killed mutant (cargo-mutants,
/// docs/TESTING.md): `Adam::config` returning `AdamConfig::default()`, which the checkpoint round trip (default config
/// on both sides) could not see.
#[test]
fn adam_config_returns_the_configured_hyperparameters() {
    let config = AdamConfig::new(0.8, 0.99, 1e-5).unwrap();
    let adam = Adam::new(3, config);
    assert_eq!(*adam.config(), config);
    assert_eq!(adam.config().beta1(), 0.8);
    assert_eq!(adam.config().beta2(), 0.99);
    assert_eq!(adam.config().eps(), 1e-5);
    assert_ne!(*adam.config(), AdamConfig::default());
}
