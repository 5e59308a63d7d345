//! Statistics for comparing learning algorithms over seeds, usable alone (it depends on no workspace crate).
//!
//! What is here, with its formula:
//!
//! - Sample moments: [`mean`] `x̄ = Σx/n`, [`sample_variance`] `s² = Σ(x − x̄)²/(n − 1)`, [`population_std`]
//!   `√(Σ(x − x̄)²/n)`.
//! - [`iqm`], the interquartile mean: the mean of the sorted sample after dropping `⌊n/4⌋` values at each end
//!   (`scipy.stats.trim_mean(x, 0.25)`), the aggregate Agarwal et al. (2021) recommend over the mean and the median.
//! - [`Bootstrap`], a seeded stratified percentile bootstrap, and its [`Interval`]: each resample redraws, within
//!   every stratum (e.g. task) independently, as many values with replacement as the stratum holds; the interval is
//!   the `(1 − c)/2` and `(1 + c)/2` quantiles of the resampled statistic, interpolated linearly (NumPy's default).
//!   Agarwal et al. (2021), §4 and the `rliable` library.
//! - [`welch_t_test`], Welch's unequal-variance t-test: `t = (x̄_a − x̄_b)/√(s_a²/n_a + s_b²/n_b)` with the
//!   Welch–Satterthwaite degrees of freedom, and the Student-t tail it needs ([`student_t_two_sided_p`],
//!   [`student_t_cdf`]): `P(|T_ν| ≥ |t|) = I_{ν/(ν+t²)}(ν/2, 1/2)`, the regularised incomplete beta function
//!   (from `statrs`).
//! - [`spearman`], Spearman's rank correlation (ties get average ranks), and [`spearman_permutation_p`], its exact
//!   one-sided permutation p-value over all n! orderings.
//! - [`aggregate`]: the probability of improvement `P(X > Y)` of Agarwal et al. (2021) with its stratified-bootstrap
//!   interval, and performance profiles (their §4, "score distributions").
//!
//! Reference: R. Agarwal, M. Schwarzer, P. S. Castro, A. Courville, M. G. Bellemare, "Deep Reinforcement Learning at
//! the Edge of the Statistical Precipice", NeurIPS 2021.
//!
//! The Student-t distribution is `statrs`'s (`StudentsT`, whose tail is the regularised incomplete beta function by
//! its continued fraction), not a hand-written one: it is a well-kept crate, and a p-value is printed in the reports
//! at 4 significant digits, far coarser than where two careful evaluations differ (the last ~12th digit).
//! `rand_chacha`'s ChaCha8 is the bootstrap's generator: a seeded stream that is the same on every platform.
//!
//! The unit of replication throughout is the seed. A run's 100 evaluation episodes all come from one
//! trained policy; they share its network weights, so they measure the spread of *that policy's*
//! returns, not the spread of the algorithm over independent training runs. Treating them as 100
//! independent samples of the algorithm would shrink the standard error by about √100 and make almost
//! any difference "significant".

pub mod aggregate;

pub use aggregate::{
    pair_probability, performance_profile, probability_of_improvement,
    probability_of_improvement_interval,
};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Why a statistic could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// A group had fewer samples than the statistic needs.
    #[error("not enough seeds: {group} has n = {n}, needs at least {needed}")]
    NotEnoughSamples {
        /// Which group ("first", "second", "sample").
        group: &'static str,
        /// Its size.
        n: usize,
        /// The minimum size.
        needed: usize,
    },
    /// Both groups have zero variance, so the t statistic is 0/0 or ±∞.
    #[error("both groups have zero variance (means {mean_a} and {mean_b}): t is undefined")]
    ZeroVariance {
        /// Mean of the first group.
        mean_a: f64,
        /// Mean of the second group.
        mean_b: f64,
    },
    /// A sample value is NaN or infinite.
    #[error("sample value {value} at index {index} is not finite")]
    NonFinite {
        /// Its index in the sample.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A parameter outside its domain.
    #[error("parameter {name} = {value} is outside its domain {domain}")]
    Domain {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The domain it must lie in.
        domain: &'static str,
    },
}

fn check_finite(sample: &[f64]) -> Result<(), StatsError> {
    match sample.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(StatsError::NonFinite {
            index,
            value: sample[index],
        }),
        None => Ok(()),
    }
}

/// Arithmetic mean; `None` for an empty sample.
pub fn mean(sample: &[f64]) -> Option<f64> {
    if sample.is_empty() {
        None
    } else {
        Some(sample.iter().sum::<f64>() / sample.len() as f64)
    }
}

/// Unbiased sample variance `Σ(x − x̄)² / (n − 1)`; `None` when n < 2.
pub fn sample_variance(sample: &[f64]) -> Option<f64> {
    if sample.len() < 2 {
        return None;
    }
    let m = mean(sample)?;
    Some(sample.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (sample.len() - 1) as f64)
}

/// Population standard deviation `√(Σ(x − x̄)² / n)` (NumPy's default `ddof = 0`); `None` if empty.
pub fn population_std(sample: &[f64]) -> Option<f64> {
    let m = mean(sample)?;
    Some((sample.iter().map(|x| (x - m).powi(2)).sum::<f64>() / sample.len() as f64).sqrt())
}

/// Interquartile mean: the mean of the sorted sample after discarding `⌊n/4⌋` values at each end.
///
/// This is `scipy.stats.trim_mean(x, 0.25)`, the definition `rliable` uses; for n < 4 nothing is
/// discarded and it is the plain mean. `None` for an empty sample.
pub fn iqm(sample: &[f64]) -> Option<f64> {
    if sample.is_empty() {
        return None;
    }
    let mut sorted = sample.to_vec();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted.len() / 4;
    mean(&sorted[cut..sorted.len() - cut])
}

/// A point estimate with a two-sided percentile-bootstrap confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The statistic on the original sample.
    pub estimate: f64,
    /// Lower end of the interval.
    pub lower: f64,
    /// Upper end of the interval.
    pub upper: f64,
}

/// Settings of a stratified bootstrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    resamples: usize,
    confidence: f64,
    seed: u64,
}

impl Bootstrap {
    /// `resamples ≥ 1`, `confidence ∈ (0, 1)`; the same seed gives the same interval.
    pub fn new(resamples: usize, confidence: f64, seed: u64) -> Result<Self, StatsError> {
        if resamples == 0 {
            return Err(StatsError::Domain {
                name: "resamples",
                value: 0.0,
                domain: "≥ 1",
            });
        }
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(StatsError::Domain {
                name: "confidence",
                value: confidence,
                domain: "(0, 1)",
            });
        }
        Ok(Self {
            resamples,
            confidence,
            seed,
        })
    }

    /// Number of resamples.
    pub fn resamples(&self) -> usize {
        self.resamples
    }

    /// Confidence level of the interval.
    pub fn confidence(&self) -> f64 {
        self.confidence
    }

    /// Seed of the resampling generator (ChaCha8).
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// IQM of the pooled strata with a stratified percentile-bootstrap interval.
    ///
    /// Each resample draws, within every stratum independently, as many values with replacement as
    /// the stratum holds, pools the draws and takes their IQM: the strata (e.g. tasks) keep their sizes,
    /// so a resample never trades runs of one task for another's. Quantiles interpolate linearly
    /// between order statistics (NumPy's default). Needs at least one stratum, every stratum with
    /// n ≥ 2 (with one value a stratum never varies and the interval says nothing).
    pub fn iqm_interval(&self, strata: &[&[f64]]) -> Result<Interval, StatsError> {
        if strata.is_empty() {
            return Err(StatsError::NotEnoughSamples {
                group: "strata",
                n: 0,
                needed: 1,
            });
        }
        for stratum in strata {
            check_finite(stratum)?;
            if stratum.len() < 2 {
                return Err(StatsError::NotEnoughSamples {
                    group: "stratum",
                    n: stratum.len(),
                    needed: 2,
                });
            }
        }
        let pooled: Vec<f64> = strata.iter().flat_map(|s| s.iter().copied()).collect();
        let estimate = iqm(&pooled).unwrap_or_default();
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut draws = vec![0.0; pooled.len()];
        let mut statistics = Vec::with_capacity(self.resamples);
        for _ in 0..self.resamples {
            let mut k = 0;
            for stratum in strata {
                for _ in 0..stratum.len() {
                    draws[k] = stratum[rng.random_range(0..stratum.len())];
                    k += 1;
                }
            }
            statistics.push(iqm(&draws).unwrap_or_default());
        }
        statistics.sort_by(f64::total_cmp);
        let tail = (1.0 - self.confidence) / 2.0;
        Ok(Interval {
            estimate,
            lower: quantile_sorted(&statistics, tail),
            upper: quantile_sorted(&statistics, 1.0 - tail),
        })
    }
}

/// Quantile `q ∈ [0, 1]` of a sorted, non-empty sample with linear interpolation (NumPy "linear").
pub(crate) fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let position = q * (sorted.len() - 1) as f64;
    let below = position.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    let weight = position - below as f64;
    sorted[below] * (1.0 - weight) + sorted[above] * weight
}

/// The result of Welch's two-sided t-test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Welch {
    /// `t = (x̄_a − x̄_b) / √(s_a²/n_a + s_b²/n_b)`.
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom
    /// `ν = (s_a²/n_a + s_b²/n_b)² / ((s_a²/n_a)²/(n_a − 1) + (s_b²/n_b)²/(n_b − 1))`.
    pub df: f64,
    /// Two-sided p-value `P(|T_ν| ≥ |t|)`.
    pub p: f64,
    /// `x̄_a − x̄_b`.
    pub mean_difference: f64,
}

/// Welch's unequal-variance t-test of `H0: E[a] = E[b]` against the two-sided alternative.
///
/// Needs n ≥ 2 in each group and a non-zero variance in at least one of them.
pub fn welch_t_test(a: &[f64], b: &[f64]) -> Result<Welch, StatsError> {
    check_finite(a)?;
    check_finite(b)?;
    let (var_a, var_b) = match (sample_variance(a), sample_variance(b)) {
        (Some(va), Some(vb)) => (va, vb),
        (None, _) => {
            return Err(StatsError::NotEnoughSamples {
                group: "first",
                n: a.len(),
                needed: 2,
            });
        }
        (_, None) => {
            return Err(StatsError::NotEnoughSamples {
                group: "second",
                n: b.len(),
                needed: 2,
            });
        }
    };
    let (mean_a, mean_b) = (mean(a).unwrap_or_default(), mean(b).unwrap_or_default());
    let (se2_a, se2_b) = (var_a / a.len() as f64, var_b / b.len() as f64);
    let se2 = se2_a + se2_b;
    if se2 <= 0.0 {
        return Err(StatsError::ZeroVariance { mean_a, mean_b });
    }
    let t = (mean_a - mean_b) / se2.sqrt();
    let df =
        se2 * se2 / (se2_a * se2_a / (a.len() - 1) as f64 + se2_b * se2_b / (b.len() - 1) as f64);
    Ok(Welch {
        t,
        df,
        p: student_t_two_sided_p(t, df)?,
        mean_difference: mean_a - mean_b,
    })
}

/// Two-sided tail probability `P(|T_ν| ≥ |t|) = I_{ν/(ν+t²)}(ν/2, 1/2)` of Student's t with ν > 0
/// degrees of freedom (ν need not be an integer), from `statrs`.
pub fn student_t_two_sided_p(t: f64, df: f64) -> Result<f64, StatsError> {
    let distribution = students_t(t, df)?;
    if t.is_infinite() {
        return Ok(0.0);
    }
    // 2·F(−|t|) rather than 2·(1 − F(|t|)): the small tail keeps its digits.
    Ok(2.0 * distribution.cdf(-t.abs()))
}

/// Student-t cumulative distribution function `F_ν(t)`, ν > 0, from `statrs`.
pub fn student_t_cdf(t: f64, df: f64) -> Result<f64, StatsError> {
    Ok(students_t(t, df)?.cdf(t))
}

/// The standard Student-t distribution with `df` degrees of freedom, after checking `df ∈ (0, ∞)` and that `t` is
/// not NaN (statrs would return NaN for the one and refuse the other).
fn students_t(t: f64, df: f64) -> Result<StudentsT, StatsError> {
    let domain = || StatsError::Domain {
        name: "df",
        value: df,
        domain: "(0, ∞)",
    };
    if !(df > 0.0 && df.is_finite()) {
        return Err(domain());
    }
    if t.is_nan() {
        return Err(StatsError::Domain {
            name: "t",
            value: t,
            domain: "[−∞, ∞]",
        });
    }
    StudentsT::new(0.0, 1.0, df).map_err(|_| domain())
}

/// Spearman's rank correlation with ties given average ranks; `None` when n < 2 or a variable is
/// constant.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    pearson(&average_ranks(x), &average_ranks(y))
}

/// One-sided exact permutation p-value of Spearman's ρ: the share of the n! orderings of `y` whose ρ
/// is at least the observed one. Feasible for n ≤ 8 (40,320 permutations); `None` otherwise or when ρ
/// is undefined.
pub fn spearman_permutation_p(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() > 8 {
        return None;
    }
    let observed = spearman(x, y)?;
    let mut permutation: Vec<usize> = (0..y.len()).collect();
    let (mut at_least, mut total) = (0usize, 0usize);
    let mut permuted = vec![0.0; y.len()];
    loop {
        for (slot, &i) in permuted.iter_mut().zip(&permutation) {
            *slot = y[i];
        }
        if let Some(rho) = spearman(x, &permuted) {
            total += 1;
            if rho >= observed - 1e-12 {
                at_least += 1;
            }
        }
        if !next_permutation(&mut permutation) {
            break;
        }
    }
    (total > 0).then(|| at_least as f64 / total as f64)
}

fn next_permutation(p: &mut [usize]) -> bool {
    let Some(i) = (1..p.len()).rev().find(|&i| p[i - 1] < p[i]) else {
        return false;
    };
    let j = (i..p.len()).rev().find(|&j| p[j] > p[i - 1]).unwrap_or(i);
    p.swap(i - 1, j);
    p[i..].reverse();
    true
}

fn average_ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
    let mut ranks = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        let rank = (start + end - 1) as f64 / 2.0 + 1.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        start = end;
    }
    ranks
}

fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let (mx, my) = (mean(x)?, mean(y)?);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

#[cfg(test)]
mod tests {
    use super::{average_ranks, quantile_sorted};

    #[test]
    fn ties_share_the_average_of_their_ranks() {
        // Ranks from 1; the two 3s hold positions 3 and 4 of the sorted sample, so both get 3.5 (SciPy's
        // `rankdata(..., method="average")`). Spearman's ρ would not notice ranks shifted or scaled, so they are
        // pinned here.
        assert_eq!(average_ranks(&[3.0, 1.0, 3.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
        assert_eq!(average_ranks(&[5.0, 5.0, 5.0]), [2.0, 2.0, 2.0]);
        assert_eq!(average_ranks(&[2.0, -1.0]), [2.0, 1.0]);
    }

    #[test]
    fn quantiles_interpolate_linearly_between_order_statistics() {
        // NumPy's `np.quantile([0, 10, 20, 40], q)` ("linear"): position q·3, so q = 0.5 → 15, q = 0.25 → 7.5,
        // q = 0.9 → 20 + 0.7·20 = 34; the ends are the extremes. Exact in binary but for 0.9 (tolerance 1e-12).
        let sorted = [0.0, 10.0, 20.0, 40.0];
        assert_eq!(quantile_sorted(&sorted, 0.5), 15.0);
        assert_eq!(quantile_sorted(&sorted, 0.25), 7.5);
        assert!((quantile_sorted(&sorted, 0.9) - 34.0).abs() < 1e-12);
        assert_eq!(quantile_sorted(&sorted, 0.0), 0.0);
        assert_eq!(quantile_sorted(&sorted, 1.0), 40.0);
        assert_eq!(quantile_sorted(&[5.0], 0.3), 5.0);
    }
}
