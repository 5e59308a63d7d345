//! The probability of improvement and performance profiles on samples small enough to count by hand.

use stats::{
    Bootstrap, pair_probability, performance_profile, probability_of_improvement,
    probability_of_improvement_interval,
};

#[test]
fn probability_of_improvement_by_hand() {
    // Task 1: x = {3, 1}, y = {2, 2}: pairs (3>2, 3>2, 1<2, 1<2) → 2/4 = 0.5.
    // Task 2: x = {5}, y = {5, 4}: (tie ½, win 1) → 1.5/2 = 0.75. Mean over tasks: 0.625.
    let t1 = ([3.0, 1.0], [2.0, 2.0]);
    let t2 = ([5.0], [5.0, 4.0]);
    assert_eq!(pair_probability(&t1.0, &t1.1), Some(0.5));
    assert_eq!(pair_probability(&t2.0, &t2.1), Some(0.75));
    let tasks: Vec<(&[f64], &[f64])> = vec![(&t1.0, &t1.1), (&t2.0, &t2.1), (&[], &[1.0])];
    assert_eq!(probability_of_improvement(&tasks), Some(0.625));
    // The interval contains the estimate and stays in [0, 1]; X always better ⇒ [1, 1].
    let b = Bootstrap::new(2000, 0.95, 7).unwrap();
    let i = probability_of_improvement_interval(&tasks, &b).unwrap();
    assert_eq!(i.estimate, 0.625);
    assert!(
        0.0 <= i.lower && i.lower <= 0.625 && 0.625 <= i.upper && i.upper <= 1.0,
        "{i:?}"
    );
    let sure: Vec<(&[f64], &[f64])> = vec![(&[9.0, 8.0], &[1.0, 2.0])];
    let i = probability_of_improvement_interval(&sure, &b).unwrap();
    assert_eq!((i.estimate, i.lower, i.upper), (1.0, 1.0, 1.0));
    assert_eq!(probability_of_improvement_interval(&[(&[], &[])], &b), None);
}

#[test]
fn performance_profile_by_hand() {
    // Task A: {0.2, 0.6, 1.0, 1.4}; task B: {0.5, 1.5}.
    // τ = 0.5: A 3/4 (0.6, 1.0, 1.4), B 1/2 (1.5; 0.5 is not above) → 0.625.
    // τ = 1.0: A 1/4, B 1/2 → 0.375. τ = −1: everything → 1. τ = 2: nothing → 0.
    let a = [0.2, 0.6, 1.0, 1.4];
    let b = [0.5, 1.5];
    let p = performance_profile(&[&a, &b, &[]], &[0.5, 1.0, -1.0, 2.0]);
    assert_eq!(p, [0.625, 0.375, 1.0, 0.0]);
}

#[test]
fn a_task_with_an_empty_side_changes_nothing() {
    // Such a task has no pair to compare, so it must not enter the estimate nor draw from the resampling stream.
    // Forty interleaved values a side make the resampled P(X > Y) nearly continuous, so a resampling stream shifted
    // by even one draw moves the interval's ends (with a few values they would often land on the same order
    // statistics anyway).
    let x: Vec<f64> = (0..40).map(|i| f64::from(2 * i)).collect();
    let y: Vec<f64> = (0..40).map(|i| f64::from(2 * i + 1) - 6.0).collect();
    let a = (x.as_slice(), y.as_slice());
    let b = (y.as_slice(), x.as_slice());
    let b_boot = Bootstrap::new(500, 0.95, 3).unwrap();
    let plain: Vec<(&[f64], &[f64])> = vec![(a.0, a.1), (b.0, b.1)];
    let interval = probability_of_improvement_interval(&plain, &b_boot);
    for empty in [(&[][..], &[1.0][..]), (&[1.0, 2.0][..], &[][..])] {
        let with_empty: Vec<(&[f64], &[f64])> = vec![(a.0, a.1), empty, (b.0, b.1)];
        assert_eq!(
            probability_of_improvement_interval(&with_empty, &b_boot),
            interval
        );
    }
}

#[test]
fn interval_ends_are_the_bootstrap_quantiles_of_the_confidence() {
    // One task: 100 distinct x against one y at their median, so each resample's P(X > Y) is Binomial(100, ½)/100.
    // Its quartiles are 0.47 and 0.53 (the binomial CDF: F(46) = 0.242, F(47) = 0.309, and symmetrically), so a 50 %
    // interval is [0.47, 0.53]; tolerance 0.011 is one step of the binomial plus the empirical quantile's noise with
    // 10,000 resamples. A 90 % interval is wider: its ends are the 5 % and 95 % points, 0.42 and 0.58.
    let x: Vec<f64> = (0..100).map(f64::from).collect();
    let y = [49.5];
    let tasks: Vec<(&[f64], &[f64])> = vec![(&x, &y)];
    let half =
        probability_of_improvement_interval(&tasks, &Bootstrap::new(10_000, 0.5, 11).unwrap())
            .unwrap();
    assert_eq!(half.estimate, 0.5);
    assert!(
        (half.lower - 0.47).abs() <= 0.011 && (half.upper - 0.53).abs() <= 0.011,
        "{half:?}"
    );
    let wide =
        probability_of_improvement_interval(&tasks, &Bootstrap::new(10_000, 0.9, 11).unwrap())
            .unwrap();
    assert!(
        (wide.lower - 0.42).abs() <= 0.011 && (wide.upper - 0.58).abs() <= 0.011,
        "{wide:?}"
    );
}
