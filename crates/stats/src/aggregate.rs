//! Aggregates over several tasks (Agarwal et al. 2021, §4 and the `rliable` library).
//!
//! **Probability of improvement.** `P(X > Y) = (1/M) Σ_m (1/(N_m K_m)) Σ_i Σ_j S(x_mi, y_mj)` over the M tasks where
//! both algorithms have scores, with `S(x, y) = 1` if `x > y`, `½` if `x = y` and `0` otherwise: the chance that a
//! run of X on a task picked at random beats a run of Y on it. It compares within a task, so raw scores need no
//! normalisation. Its interval ([`probability_of_improvement_interval`]) is a percentile bootstrap stratified by task
//! and algorithm: every resample redraws, within each task, X's and Y's scores with replacement, keeping their
//! counts.
//!
//! **Performance profile.** For each threshold τ, `(1/M) Σ_m |{i : x_mi > τ}| / N_m`: the fraction of an algorithm's
//! runs whose (normalised) score exceeds τ, averaged over tasks so that each task weighs the same whatever its number
//! of runs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{Bootstrap, Interval};

/// `P(X > Y)` of one task: the share of pairs where x beats y, ties counting half.
pub fn pair_probability(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.is_empty() || y.is_empty() {
        return None;
    }
    let mut wins = 0.0;
    for a in x {
        for b in y {
            wins += if a > b {
                1.0
            } else if a == b {
                0.5
            } else {
                0.0
            };
        }
    }
    Some(wins / (x.len() * y.len()) as f64)
}

/// `P(X > Y)` averaged over tasks, each a pair `(x runs, y runs)`; tasks with an empty side are skipped.
pub fn probability_of_improvement(tasks: &[(&[f64], &[f64])]) -> Option<f64> {
    let per_task: Vec<f64> = tasks
        .iter()
        .filter_map(|(x, y)| pair_probability(x, y))
        .collect();
    crate::mean(&per_task)
}

/// [`probability_of_improvement`] with its stratified percentile-bootstrap interval (see the module docs).
pub fn probability_of_improvement_interval(
    tasks: &[(&[f64], &[f64])],
    bootstrap: &Bootstrap,
) -> Option<Interval> {
    let tasks: Vec<(&[f64], &[f64])> = tasks
        .iter()
        .copied()
        .filter(|(x, y)| !x.is_empty() && !y.is_empty())
        .collect();
    let estimate = probability_of_improvement(&tasks)?;
    let mut rng = ChaCha8Rng::seed_from_u64(bootstrap.seed());
    let mut statistics = Vec::with_capacity(bootstrap.resamples());
    let (mut xs, mut ys): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    for _ in 0..bootstrap.resamples() {
        xs.clear();
        ys.clear();
        for (x, y) in &tasks {
            xs.push(
                (0..x.len())
                    .map(|_| x[rng.random_range(0..x.len())])
                    .collect(),
            );
            ys.push(
                (0..y.len())
                    .map(|_| y[rng.random_range(0..y.len())])
                    .collect(),
            );
        }
        let pairs: Vec<(&[f64], &[f64])> = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x.as_slice(), y.as_slice()))
            .collect();
        statistics.push(probability_of_improvement(&pairs).unwrap_or_default());
    }
    statistics.sort_by(f64::total_cmp);
    let tail = (1.0 - bootstrap.confidence()) / 2.0;
    Some(Interval {
        estimate,
        lower: crate::quantile_sorted(&statistics, tail),
        upper: crate::quantile_sorted(&statistics, 1.0 - tail),
    })
}

/// The performance profile: at each τ, the mean over tasks of the share of runs with a normalised score above τ.
pub fn performance_profile(per_task: &[&[f64]], taus: &[f64]) -> Vec<f64> {
    let tasks: Vec<&[f64]> = per_task.iter().copied().filter(|t| !t.is_empty()).collect();
    taus.iter()
        .map(|tau| {
            let shares: Vec<f64> = tasks
                .iter()
                .map(|t| t.iter().filter(|x| *x > tau).count() as f64 / t.len() as f64)
                .collect();
            crate::mean(&shares).unwrap_or_default()
        })
        .collect()
}
