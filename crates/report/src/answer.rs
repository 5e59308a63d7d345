//! The answer page's statistics: scores normalised by each task's own baselines, their aggregate over tasks,
//! rliable's probability of improvement with stratified-bootstrap intervals, and performance profiles.
//!
//! **Normalisation.** A run's score is its Table-3 evaluation mean; per task it is mapped to
//! `(score − lower) / (upper − lower)`, where `lower` and `upper` are the smaller and the larger of the task's two
//! baselines under the same profile (uniformly random actions, zero action), so 0 is the worse and 1 the better of two
//! policies that learn nothing. These are the only references measured under exactly the run's protocol (episode cap,
//! test episodes, MuJoCo build); the paper prints none, and a published expert score would not be comparable under a
//! 120-step cap. **Degenerate denominator:** the task is left out of every normalised statistic, and the report names
//! it and why, when a baseline is missing or the two baselines are indistinguishable: `upper − lower` below
//! `max(10⁻⁹, 0.01·max(|lower|, |upper|), 1.96·SE)`, where SE = √(s_r²/n_r + s_z²/n_z) is the standard error of the
//! difference of the two baseline means (s: the std of a baseline's test-episode returns, n: its test episodes), so
//! that a two-sided z-test at 0.05 would not tell them apart. The last term matters where both baselines score near
//! zero: on Swimmer (random 0.08 ± 4.9, zero 0.16 ± 4.6 over 100 episodes) the 1 % rule alone would divide by 0.08,
//! noise, and put every trained run at ≈ 300 "baseline ranges".
//!
//! **Probability of improvement** (Agarwal et al. 2021, rliable): `P(X > Y) = (1/M) Σ_m (1/(N K)) Σ_i Σ_j S(x_mi, y_mj)`
//! over the M tasks where both algorithms have finished runs, with `S = 1` if `x > y`, `½` if equal, `0` otherwise,
//! on raw scores (a within-task comparison needs no normalisation, so no task is dropped for a degenerate
//! denominator). Its 95 % interval is a percentile bootstrap stratified by task and algorithm: every resample redraws,
//! within each task, X's and Y's runs with replacement.
//!
//! **Performance profile**: for each threshold τ, the fraction of an algorithm's runs whose normalised score exceeds τ,
//! averaged over tasks (each task weighs the same whatever its number of seeds).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::ReportError;
use crate::figures::{self, BandPlot, BandSeries};
use crate::paper;
use crate::table::Cells;
use stats::{self, Bootstrap, Interval, performance_profile, probability_of_improvement_interval};

/// The baselines, as `reproduce` names their folders.
pub use crate::BASELINES;
/// The CIM variants compared against each reference: the registered variants of the CIM family.
pub const CIM_ALGOS: [&str; crate::variants::count(CIM_FAMILY)] =
    crate::variants::names(CIM_FAMILY);
const CIM_FAMILY: &[crate::variants::Family] = &[crate::variants::Family::Cim];
/// The references of the probability of improvement: the registered KL variants, then the clip variants.
pub const REFERENCES: [&str; crate::variants::count(REFERENCE_FAMILIES)] =
    crate::variants::names(REFERENCE_FAMILIES);
const REFERENCE_FAMILIES: &[crate::variants::Family] =
    &[crate::variants::Family::Kl, crate::variants::Family::Clip];

/// A task's normaliser, or why it has none.
#[derive(Debug, Clone, PartialEq)]
pub enum Normaliser {
    /// `(x − lower) / (upper − lower)`.
    Range {
        /// The worse baseline's mean score.
        lower: f64,
        /// The better baseline's mean score.
        upper: f64,
    },
    /// Left out, with the reason.
    Degenerate(String),
}

/// One baseline's evaluation: the mean of its test-episode returns, their standard deviation and how many there were.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineScore {
    /// Mean test return.
    pub mean: f64,
    /// Standard deviation of the test returns.
    pub std: f64,
    /// Number of test episodes.
    pub episodes: u32,
}

impl BaselineScore {
    /// The first finished seed of a baseline cell (baselines are evaluated once, with the first seed).
    pub fn of(cell: &crate::table::Cell) -> Option<Self> {
        Some(Self {
            mean: *cell.seed_means.first()?,
            std: *cell.seed_stds.first()?,
            episodes: *cell.seed_episodes.first()?,
        })
    }

    fn variance_of_mean(&self) -> f64 {
        self.std * self.std / f64::from(self.episodes.max(1))
    }
}

impl Normaliser {
    /// From the two baselines' evaluations (see the module docs for the degenerate case).
    pub fn from_baselines(random: Option<BaselineScore>, zero: Option<BaselineScore>) -> Self {
        let (Some(rs), Some(zs)) = (random, zero) else {
            return Self::Degenerate(
                "a baseline (random or zero action) has no finished run".into(),
            );
        };
        let (r, z) = (rs.mean, zs.mean);
        let (lower, upper) = (r.min(z), r.max(z));
        let noise = 1.96 * (rs.variance_of_mean() + zs.variance_of_mean()).sqrt();
        let floor = (0.01 * lower.abs().max(upper.abs())).max(1e-9).max(noise);
        if upper - lower < floor {
            return Self::Degenerate(format!(
                "the baselines are indistinguishable (random {r:.3}, zero {z:.3}: range {:.3} < {floor:.3}, the \
                 larger of 1 % of their size and 1.96 standard errors of their difference)",
                upper - lower
            ));
        }
        Self::Range { lower, upper }
    }

    /// The normalised score, if the task has a normaliser.
    pub fn apply(&self, x: f64) -> Option<f64> {
        match self {
            Self::Range { lower, upper } => Some((x - lower) / (upper - lower)),
            Self::Degenerate(_) => None,
        }
    }
}

/// What the answer section wrote.
#[derive(Debug, Clone)]
pub struct Answer {
    /// `answer.md`'s text.
    pub markdown: String,
    /// `answer.csv`'s text.
    pub csv: String,
    /// The performance-profile figure, when any task could be normalised.
    pub figure: Option<figures::Saved>,
}

fn fmt_interval(i: &Interval) -> String {
    format!("{:.3} [{:.3}, {:.3}]", i.estimate, i.lower, i.upper)
}

/// Normalisers, aggregate, probabilities of improvement and the profile figure of one profile's cells.
pub fn write(
    profile: &str,
    out: &Path,
    cells: &Cells,
    bootstrap: &Bootstrap,
    formats: figures::Formats,
) -> Result<Answer, ReportError> {
    let mut md = format!(
        "# The answer page's statistics — profile `{profile}`\n\n\
         Scores are the Table-3 evaluation means of the finished runs (one per seed). Normalised: 0 = the worse, \
         1 = the better of the task's random-action and zero-action baselines (see `xtask/src/report/answer.rs` \
         for why and for the degenerate case). Intervals: {}% stratified percentile bootstrap, {} resamples, \
         seed {}.\n\n",
        (bootstrap.confidence() * 100.0).round(),
        bootstrap.resamples(),
        bootstrap.seed()
    );
    let mut csv = String::from("statistic,algo,reference,tasks,estimate,lower,upper\n");
    let _ = writeln!(
        md,
        "## Normalisers\n\n| Task | random | zero | normaliser |\n|---|---|---|---|"
    );
    let mut normalisers = BTreeMap::new();
    for task in &cells.tasks {
        let (random, zero) = (cells.get(task, "random"), cells.get(task, "zero"));
        let (r, z) = (random.mean(), zero.mean());
        let n = Normaliser::from_baselines(BaselineScore::of(&random), BaselineScore::of(&zero));
        let show = |v: Option<f64>| v.map_or("—".into(), |v| format!("{v:.2}"));
        let text = match &n {
            Normaliser::Range { lower, upper } => format!("[{lower:.2}, {upper:.2}]"),
            Normaliser::Degenerate(why) => format!("left out: {why}"),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {text} |",
            paper::task_label(task),
            show(r),
            show(z)
        );
        normalisers.insert(task.clone(), n);
    }
    let trained: Vec<&String> = cells
        .algos
        .iter()
        .filter(|a| !BASELINES.contains(&a.as_str()))
        .collect();
    let normalised = |algo: &str| -> Vec<Vec<f64>> {
        cells
            .tasks
            .iter()
            .filter_map(|t| {
                let n = &normalisers[t];
                let v: Vec<f64> = cells
                    .get(t, algo)
                    .seed_means
                    .iter()
                    .filter_map(|x| n.apply(*x))
                    .collect();
                (!v.is_empty()).then_some(v)
            })
            .collect()
    };

    let _ = writeln!(
        md,
        "\n## Aggregate over tasks (normalised scores, runs pooled, tasks as strata)\n\n\
         | Algorithm | tasks | runs | mean | IQM [95 % CI] |\n|---|---|---|---|---|"
    );
    let mut profiles = Vec::new();
    for algo in &trained {
        let per_task = normalised(algo);
        if per_task.is_empty() {
            continue;
        }
        let pooled: Vec<f64> = per_task.iter().flatten().copied().collect();
        let strata: Vec<&[f64]> = per_task.iter().map(Vec::as_slice).collect();
        let iqm = match bootstrap.iqm_interval(&strata) {
            Ok(i) => {
                let _ = writeln!(
                    csv,
                    "iqm_normalised,{algo},,{},{},{},{}",
                    strata.len(),
                    i.estimate,
                    i.lower,
                    i.upper
                );
                fmt_interval(&i)
            }
            Err(e) => format!(
                "{:.3} (no interval: {})",
                stats::iqm(&pooled).unwrap_or_default(),
                super::significance::why_not(&e)
            ),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3} | {iqm} |",
            paper::algo_label(algo),
            strata.len(),
            pooled.len(),
            stats::mean(&pooled).unwrap_or_default()
        );
        profiles.push((algo.to_string(), per_task));
    }

    if profiles.is_empty() {
        let _ = writeln!(md, "\nNo algorithm has a run on a task with a normaliser.");
    }
    let _ = writeln!(
        md,
        "\n## Probability of improvement P(X > Y) (raw scores, per task, averaged over tasks)\n\n\
         | X | Y | tasks | P(X > Y) [95 % CI] |\n|---|---|---|---|"
    );
    for x in CIM_ALGOS {
        for y in REFERENCES {
            let pairs: Vec<(Vec<f64>, Vec<f64>)> = cells
                .tasks
                .iter()
                .map(|t| (cells.get(t, x).seed_means, cells.get(t, y).seed_means))
                .filter(|(a, b)| !a.is_empty() && !b.is_empty())
                .collect();
            let refs: Vec<(&[f64], &[f64])> = pairs
                .iter()
                .map(|(a, b)| (a.as_slice(), b.as_slice()))
                .collect();
            let cell = match probability_of_improvement_interval(&refs, bootstrap) {
                Some(i) => {
                    let _ = writeln!(
                        csv,
                        "probability_of_improvement,{x},{y},{},{},{},{}",
                        refs.len(),
                        i.estimate,
                        i.lower,
                        i.upper
                    );
                    fmt_interval(&i)
                }
                None => "no task with finished runs of both".into(),
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {cell} |",
                paper::algo_label(x),
                paper::algo_label(y),
                refs.len()
            );
        }
    }

    let figure = if profiles.is_empty() {
        let _ = writeln!(md, "\nNo task could be normalised: no performance profile.");
        None
    } else {
        let all: Vec<f64> = profiles
            .iter()
            .flat_map(|(_, p)| p.iter().flatten().copied())
            .collect();
        let lo = all.iter().copied().fold(0.0f64, f64::min);
        let hi = all.iter().copied().fold(1.0f64, f64::max);
        let taus: Vec<f64> = (0..=200)
            .map(|i| lo + (hi - lo) * i as f64 / 200.0)
            .collect();
        let series = profiles
            .iter()
            .map(|(algo, per_task)| {
                let strata: Vec<&[f64]> = per_task.iter().map(Vec::as_slice).collect();
                let fractions = performance_profile(&strata, &taus);
                BandSeries {
                    name: paper::algo_label(algo).to_string(),
                    colour: figures::algo_colour(algo),
                    points: taus
                        .iter()
                        .zip(fractions)
                        .map(|(t, f)| (*t, f, 0.0))
                        .collect(),
                }
            })
            .collect();
        let plot = BandPlot {
            title: format!(
                "Performance profiles — {profile}: fraction of runs with normalised score > τ"
            ),
            x_label: "τ (normalised score: 0 = worse baseline, 1 = better baseline)".into(),
            y_label: "fraction of runs > τ".into(),
            series,
        };
        let files = figures::save(&plot, &out.join("fig_performance_profiles"), formats)?;
        let _ = writeln!(
            md,
            "\n## Performance profiles\n\n{}: for each τ, the fraction of each algorithm's runs whose normalised \
             score exceeds τ, averaged over the normalised tasks.",
            files.links(out, "png")
        );
        Some(files)
    };
    Ok(Answer {
        markdown: md,
        csv,
        figure,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A baseline of `mean` with no spread over 100 episodes.
    fn exact(mean: f64) -> Option<BaselineScore> {
        Some(BaselineScore {
            mean,
            std: 0.0,
            episodes: 100,
        })
    }

    #[test]
    fn normalisers_and_the_degenerate_denominator() {
        // Hopper-like: random 17.1, zero 116.4 → 116.4 is 1, 17.1 is 0, 66.75 is 0.5.
        let n = Normaliser::from_baselines(exact(17.1), exact(116.4));
        assert_eq!(n.apply(116.4), Some(1.0));
        assert_eq!(n.apply(17.1), Some(0.0));
        assert!((n.apply(66.75).unwrap() - 0.5).abs() < 1e-12);
        // Reacher-like (zero better than random, both negative): lower −102, upper −29.
        let n = Normaliser::from_baselines(exact(-102.0), exact(-29.0));
        assert_eq!(n.apply(-29.0), Some(1.0));
        // Swimmer under `released` (docs/results/released): random 0.079 ± 4.912, zero 0.156 ± 4.580, 100 episodes
        // each. SE of the difference = √(4.912²/100 + 4.580²/100) = 0.6716, × 1.96 = 1.316 > range 0.077: noise.
        let swimmer = |mean, std| {
            Some(BaselineScore {
                mean,
                std,
                episodes: 100,
            })
        };
        let n = Normaliser::from_baselines(swimmer(0.079, 4.912), swimmer(0.156, 4.580));
        assert!(
            matches!(&n, Normaliser::Degenerate(why) if why.contains("1.316")),
            "{n:?}"
        );
        // The same spread around Hopper's far-apart means is no reason to leave it out (SE ≈ 1.04 ≪ 99).
        let n = Normaliser::from_baselines(swimmer(17.063, 9.175), swimmer(116.404, 4.807));
        assert!(matches!(n, Normaliser::Range { .. }), "{n:?}");
        // Indistinguishable baselines (range 0.5 < 1 % of 100) and a missing one are left out, by name.
        for n in [
            Normaliser::from_baselines(exact(100.0), exact(100.5)),
            Normaliser::from_baselines(exact(0.0), exact(0.0)),
            Normaliser::from_baselines(None, exact(3.0)),
        ] {
            assert!(matches!(n, Normaliser::Degenerate(_)), "{n:?}");
            assert_eq!(n.apply(1.0), None);
        }
    }
}
