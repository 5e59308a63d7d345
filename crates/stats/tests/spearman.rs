//! Spearman's rank correlation and its exact permutation p-value on a sample with a tie.

use stats::{spearman, spearman_permutation_p};

#[test]
fn spearman_and_its_permutation_test() {
    // Perfect monotone relation with a tie in x (the tasks' action counts 2, 2, 3, 6, 8, 17).
    let actions = [2.0, 2.0, 3.0, 6.0, 8.0, 17.0];
    let increasing = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
    let rho = spearman(&actions, &increasing).unwrap();
    // Ranks of x: 1.5, 1.5, 3, 4, 5, 6; Pearson with 1..6 is 17.25/√(17.0·17.5) = 0.985611.
    assert!((rho - 0.985_611).abs() < 1e-6, "rho = {rho}");
    let p = spearman_permutation_p(&actions, &increasing).unwrap();
    // Two of the 720 orderings (swapping the tied pair's partners) reach the maximum: 2/720.
    assert!((p - 2.0 / 720.0).abs() < 1e-12, "p = {p}");
    let decreasing: Vec<f64> = increasing.iter().rev().copied().collect();
    assert!(spearman_permutation_p(&actions, &decreasing).unwrap() > 0.99);
    assert_eq!(spearman(&[1.0, 1.0], &[1.0, 2.0]), None);
}

#[test]
fn spearman_holds_from_two_values_and_the_exact_test_up_to_eight() {
    // Two values are the smallest sample with a rank correlation: ±1.
    assert_eq!(spearman(&[1.0, 2.0], &[3.0, 5.0]), Some(1.0));
    assert_eq!(spearman(&[1.0, 2.0], &[5.0, 3.0]), Some(-1.0));
    assert_eq!(spearman(&[1.0], &[1.0]), None);
    // Samples of different lengths, and a constant second variable (the first's case is above), have no ρ.
    assert_eq!(spearman(&[1.0, 2.0, 3.0], &[1.0, 2.0]), None);
    assert_eq!(spearman(&[1.0, 2.0, 3.0], &[4.0, 4.0, 4.0]), None);
    // n = 8 is the largest exact test (8! = 40,320 orderings); one of them reaches ρ = 1: p = 1/40,320.
    let x: Vec<f64> = (0..8).map(f64::from).collect();
    let p = spearman_permutation_p(&x, &x).unwrap();
    assert!((p - 1.0 / 40_320.0).abs() < 1e-15, "p = {p}");
    let nine: Vec<f64> = (0..9).map(f64::from).collect();
    assert_eq!(spearman_permutation_p(&nine, &nine), None);
}
