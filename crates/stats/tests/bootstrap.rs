//! The interquartile mean and the stratified bootstrap: known samples, determinism, coverage and stratification.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stats::{Bootstrap, iqm};

#[test]
fn iqm_of_known_samples() {
    // n = 5: ⌊5/4⌋ = 1 dropped at each end, mean of {2, 3, 4} = 3 (the outlier 100 is trimmed).
    assert_eq!(iqm(&[100.0, 1.0, 3.0, 2.0, 4.0]), Some(3.0));
    // scipy.stats.trim_mean(np.arange(20), 0.25) = 9.5: drops 5 each end, mean of 5..=14.
    let sample: Vec<f64> = (0..20).map(f64::from).collect();
    assert_eq!(iqm(&sample), Some(9.5));
    // n = 4 (the paper's seed count): mean of the middle two.
    assert_eq!(iqm(&[10.0, -50.0, 20.0, 1000.0]), Some(15.0));
    assert_eq!(iqm(&[7.0]), Some(7.0));
    assert_eq!(iqm(&[]), None);
}

#[test]
fn bootstrap_interval_contains_estimate_and_is_deterministic() {
    let task_a = [1.0, 2.5, 3.0, 2.2, 1.7];
    let task_b = [10.0, 11.0, 9.5, 12.0];
    let bootstrap = Bootstrap::new(10_000, 0.95, 7).unwrap();
    let first = bootstrap.iqm_interval(&[&task_a, &task_b]).unwrap();
    let second = bootstrap.iqm_interval(&[&task_a, &task_b]).unwrap();
    assert_eq!(first, second);
    assert!(
        first.lower <= first.estimate && first.estimate <= first.upper,
        "{first:?}"
    );
    assert!(first.lower < first.upper);
    let pooled: Vec<f64> = task_a.iter().chain(&task_b).copied().collect();
    assert_eq!(first.estimate, iqm(&pooled).unwrap());
    // A different seed gives a (slightly) different interval.
    let other = Bootstrap::new(10_000, 0.95, 8).unwrap();
    assert_ne!(other.iqm_interval(&[&task_a, &task_b]).unwrap(), first);
    // A stratum of one seed cannot vary.
    assert!(bootstrap.iqm_interval(&[&[1.0]]).is_err());
    assert!(Bootstrap::new(0, 0.95, 0).is_err());
    assert!(Bootstrap::new(10, 1.0, 0).is_err());
}

#[test]
fn bootstrap_covers_the_true_iqm_at_its_level() {
    // Samples of n = 40 from N(5, 2²), whose IQM (25 %-trimmed mean) is 5 by symmetry; 400 samples,
    // each with a 1,000-resample interval. The percentile bootstrap of a trimmed mean is close to its
    // nominal level at this n. The binomial SE of a coverage estimate over 400 samples is 1.1 points,
    // so ±3 SE around 95 % is [91.7 %, 98.3 %]. Measured with these seeds: the 95 % interval covers
    // 94.25 %; a 90 % one 88.25 % and a 99 % one 98.75 %, both outside the window, and an 80 % one
    // 78 %. (Halving the tail wrongly, `tail = 1 − c`, turns 95 % into 90 % and fails here.)
    // Deterministic: every generator is seeded.
    let coverage = |confidence: f64| {
        let mut rng = ChaCha8Rng::seed_from_u64(2024);
        let normal = |rng: &mut ChaCha8Rng| {
            // Box–Muller from two uniforms.
            let (u, v): (f64, f64) = (rng.random_range(f64::EPSILON..1.0), rng.random());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        let mut covered = 0;
        for i in 0..400u64 {
            let sample: Vec<f64> = (0..40).map(|_| 5.0 + 2.0 * normal(&mut rng)).collect();
            let interval = Bootstrap::new(1000, confidence, i)
                .unwrap()
                .iqm_interval(&[&sample])
                .unwrap();
            covered += usize::from(interval.lower <= 5.0 && 5.0 <= interval.upper);
        }
        covered as f64 / 400.0
    };
    let at_95 = coverage(0.95);
    assert!(
        (0.917..=0.983).contains(&at_95),
        "95 % interval covers {at_95}"
    );
    assert!(coverage(0.80) < 0.88, "an 80 % interval must cover less");
}

#[test]
fn bootstrap_resamples_within_each_stratum() {
    // Strata A = {0, 1, 2, 3} and B = {100, ..., 103}. A stratified resample always holds four draws
    // of each, so its pooled IQM (the middle four of eight) is the top two A-draws and the bottom two
    // B-draws: always within [(0 + 0 + 100 + 100)/4, (3 + 3 + 103 + 103)/4] = [50, 53]. Resampling
    // the pooled eight instead would often draw five or more from one stratum, moving the IQM to ~2
    // or ~101, far outside.
    let a = [0.0, 1.0, 2.0, 3.0];
    let b = [100.0, 101.0, 102.0, 103.0];
    let interval = Bootstrap::new(5000, 0.99, 1)
        .unwrap()
        .iqm_interval(&[&a, &b])
        .unwrap();
    assert!(
        50.0 <= interval.lower && interval.upper <= 53.0,
        "{interval:?}"
    );
    let pooled: Vec<f64> = a.iter().chain(&b).copied().collect();
    assert_eq!(interval.estimate, iqm(&pooled).unwrap());
    assert_eq!(interval.estimate, 51.5);
}

#[test]
fn bootstrap_settings_read_back_as_given() {
    let b = Bootstrap::new(123, 0.9, 42).unwrap();
    assert_eq!((b.resamples(), b.confidence(), b.seed()), (123, 0.9, 42));
}

#[test]
fn strata_of_two_values_are_enough() {
    // Two values is the smallest stratum that can vary; one is refused.
    let b = Bootstrap::new(200, 0.95, 1).unwrap();
    let i = b.iqm_interval(&[&[1.0, 3.0], &[10.0, 12.0]]).unwrap();
    // Pooled {1, 3, 10, 12}: the IQM is the mean of the middle two, 6.5.
    assert_eq!(i.estimate, 6.5);
    assert!(i.lower <= 6.5 && 6.5 <= i.upper, "{i:?}");
    assert!(b.iqm_interval(&[&[1.0, 3.0], &[10.0]]).is_err());
}
