//! `stats.md` / `stats.csv`: IQM with stratified-bootstrap intervals and Welch's t-tests over seeds.

use std::fmt::Write as _;

use crate::paper::{self, CIM_ALGOS};
use crate::table::Cells;
use crate::tabular::Table;
use stats::{self, Bootstrap, Interval, StatsError, Welch};

/// Significance level of every test in the report.
pub const ALPHA: f64 = 0.05;

/// A test outcome or why there is none.
pub type TestResult = Result<Welch, StatsError>;

/// Welch's test of two cells' per-seed means.
pub fn compare_means(cells: &Cells, task: &str, a: &str, b: &str) -> TestResult {
    stats::welch_t_test(
        &cells.get(task, a).seed_means,
        &cells.get(task, b).seed_means,
    )
}

/// The direction of a significant difference, the one reading of a Welch test that every claim and answer uses:
/// `Some(true)` when p < α (strictly) and the mean difference is above zero, `Some(false)` when it is below, `None`
/// when p ≥ α, when the difference is zero (no direction), or when there is no test.
pub fn significant_direction(test: &TestResult) -> Option<bool> {
    let w = test.as_ref().ok()?;
    (w.p < ALPHA && w.mean_difference != 0.0).then_some(w.mean_difference > 0.0)
}

/// Human text for a failed test: "not enough seeds" rather than NaN.
pub fn why_not(error: &StatsError) -> String {
    match error {
        StatsError::NotEnoughSamples { .. } => "not enough seeds".into(),
        StatsError::ZeroVariance { .. } => "zero variance in both groups".into(),
        other => other.to_string(),
    }
}

/// Per-task IQM interval of one algorithm.
fn cell_interval(
    bootstrap: &Bootstrap,
    cells: &Cells,
    task: &str,
    algo: &str,
) -> Result<Interval, StatsError> {
    let cell = cells.get(task, algo);
    bootstrap.iqm_interval(&[&cell.seed_means])
}

/// Scores normalised per task so that 0 is the paper's PPO-KL and 1 the paper's PPO-Clip mean.
fn normalised(cells: &Cells, task: &str, algo: &str) -> Option<Vec<f64>> {
    let kl = paper::table3(task, "ppo-kl")?.mean;
    let clip = paper::table3(task, "ppo-clip")?.mean;
    Some(
        cells
            .get(task, algo)
            .seed_means
            .iter()
            .map(|x| (x - kl) / (clip - kl))
            .collect(),
    )
}

fn fmt_interval(result: &Result<Interval, StatsError>) -> (String, String) {
    match result {
        Ok(i) => (
            format!("{:.3}", i.estimate),
            format!("[{:.3}, {:.3}]", i.lower, i.upper),
        ),
        Err(e) => ("—".into(), why_not(e)),
    }
}

/// A p-value for stats.csv, at 4 significant digits: `0.6789`, `0.004298`, `1.000`, below 10⁻⁴ in scientific
/// notation (`1.234e-5`), and `0` for 0. Four digits are far more than a test at α = 0.05 reads, and far fewer than
/// where two careful evaluations of the t distribution differ (the ~12th), so the committed tables do not depend on
/// which library computed the tail. (stats.md and verdicts.md print p at 4 decimals.)
pub fn p_value_csv(p: f64) -> String {
    if p == 0.0 || !p.is_finite() {
        return p.to_string();
    }
    // The exponent after rounding to 4 significant digits (0.099996 rounds to 1.000e-1, not 9.9996e-2).
    let scientific = format!("{p:.3e}");
    let exponent: i32 = scientific
        .split_once('e')
        .and_then(|(_, e)| e.parse().ok())
        .unwrap_or(0);
    if exponent < -4 {
        scientific
    } else {
        let decimals = usize::try_from(3 - exponent).unwrap_or(0);
        format!("{p:.decimals$}")
    }
}

/// One (task, algorithm) cell's IQM over seeds with its bootstrap interval.
#[derive(Debug, Clone, PartialEq)]
pub struct CellIqm {
    /// The task.
    pub task: String,
    /// The algorithm.
    pub algo: String,
    /// Finished seeds.
    pub seeds: usize,
    /// The IQM of the per-seed means (present even when the interval is not).
    pub iqm: Option<f64>,
    /// The stratified-bootstrap interval, or why there is none.
    pub interval: Result<Interval, StatsError>,
}

/// One algorithm's IQM over the paper's tasks, normalised by the paper's PPO-KL and PPO-Clip means.
#[derive(Debug, Clone, PartialEq)]
pub struct AggregateIqm {
    /// The algorithm.
    pub algo: String,
    /// Seeds per task that has any, in the order of [`Aggregate::tasks`].
    pub seeds_per_task: Vec<usize>,
    /// The interval, or why there is none (a task without seeds is "not enough strata").
    pub interval: Result<Interval, StatsError>,
}

/// The aggregate over the paper's tasks.
#[derive(Debug, Clone, PartialEq)]
pub struct Aggregate {
    /// The tasks the paper prints a PPO-KL value for.
    pub tasks: Vec<String>,
    /// One entry per algorithm with a run on any of them.
    pub algos: Vec<AggregateIqm>,
}

/// One Welch test of a CIM variant against a baseline on one task.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The task.
    pub task: String,
    /// The CIM variant.
    pub variant: String,
    /// PPO-KL or PPO-Clip.
    pub baseline: String,
    /// Finished seeds of the variant.
    pub n_variant: usize,
    /// Finished seeds of the baseline.
    pub n_baseline: usize,
    /// The test, or why there is none.
    pub test: TestResult,
}

/// Everything `stats.md` and `stats.csv` show.
#[derive(Debug, Clone, PartialEq)]
pub struct Significance {
    /// Per-cell IQMs, every task × algorithm with a finished run.
    pub cells: Vec<CellIqm>,
    /// The aggregate over the paper's tasks, when any are present.
    pub aggregate: Option<Aggregate>,
    /// Every task × CIM variant × {PPO-KL, PPO-Clip}.
    pub comparisons: Vec<Comparison>,
}

/// The statistics of one profile's cells.
pub fn compute(cells: &Cells, bootstrap: &Bootstrap) -> Significance {
    let mut per_cell = Vec::new();
    for task in &cells.tasks {
        for algo in &cells.algos {
            let cell = cells.get(task, algo);
            if cell.n() == 0 {
                continue;
            }
            per_cell.push(CellIqm {
                task: task.clone(),
                algo: algo.clone(),
                seeds: cell.n(),
                iqm: stats::iqm(&cell.seed_means),
                interval: cell_interval(bootstrap, cells, task, algo),
            });
        }
    }

    // Aggregate over the paper's tasks on a scale the paper itself fixes.
    let paper_tasks: Vec<String> = cells
        .tasks
        .iter()
        .filter(|t| paper::table3(t, "ppo-kl").is_some())
        .cloned()
        .collect();
    let aggregate = (!paper_tasks.is_empty()).then(|| {
        let mut algos = Vec::new();
        for algo in &cells.algos {
            let strata: Vec<Vec<f64>> = paper_tasks
                .iter()
                .filter_map(|t| normalised(cells, t, algo))
                .collect();
            if strata.iter().all(Vec::is_empty) {
                continue;
            }
            let interval = if strata.len() == paper_tasks.len() {
                let refs: Vec<&[f64]> = strata.iter().map(Vec::as_slice).collect();
                bootstrap.iqm_interval(&refs)
            } else {
                Err(StatsError::NotEnoughSamples {
                    group: "strata",
                    n: strata.len(),
                    needed: paper_tasks.len(),
                })
            };
            algos.push(AggregateIqm {
                algo: algo.clone(),
                seeds_per_task: strata.iter().map(Vec::len).collect(),
                interval,
            });
        }
        Aggregate {
            tasks: paper_tasks,
            algos,
        }
    });

    let mut comparisons = Vec::new();
    for task in &cells.tasks {
        for variant in CIM_ALGOS {
            for baseline in ["ppo-kl", "ppo-clip"] {
                comparisons.push(Comparison {
                    task: task.clone(),
                    variant: variant.to_string(),
                    baseline: baseline.to_string(),
                    n_variant: cells.get(task, variant).n(),
                    n_baseline: cells.get(task, baseline).n(),
                    test: compare_means(cells, task, variant, baseline),
                });
            }
        }
    }
    Significance {
        cells: per_cell,
        aggregate,
        comparisons,
    }
}

/// The per-cell IQM table of `stats.md`.
fn cell_table(cells: &[CellIqm]) -> Table<5> {
    let mut table = Table::new(["Task", "Algorithm", "Seeds", "IQM", "95 % CI"]);
    for c in cells {
        let (estimate, ci) = fmt_interval(&c.interval);
        let estimate = match (&c.interval, c.iqm) {
            (Err(_), Some(point)) => format!("{point:.3}"),
            _ => estimate,
        };
        table.push([
            paper::task_label(&c.task).to_string(),
            paper::algo_label(&c.algo).to_string(),
            c.seeds.to_string(),
            estimate,
            ci,
        ]);
    }
    table
}

/// The aggregate table of `stats.md`.
fn aggregate_table(aggregate: &Aggregate) -> Table<4> {
    let mut table = Table::new(["Algorithm", "Seeds per task", "normalised IQM", "95 % CI"]);
    for a in &aggregate.algos {
        let (estimate, ci) = fmt_interval(&a.interval);
        let counts: Vec<String> = a.seeds_per_task.iter().map(usize::to_string).collect();
        table.push([
            paper::algo_label(&a.algo).to_string(),
            counts.join(" / "),
            estimate,
            ci,
        ]);
    }
    table
}

/// The Welch table of `stats.md`.
fn welch_table(comparisons: &[Comparison]) -> Table<9> {
    let mut table = Table::new([
        "Task".to_string(),
        "Proposed".into(),
        "vs".into(),
        "n".into(),
        "Δ mean".into(),
        "t".into(),
        "df".into(),
        "p".into(),
        format!("p < {ALPHA}"),
    ]);
    for c in comparisons {
        let [difference, t, df, p, significant] = match &c.test {
            Ok(w) => [
                format!("{:+.3}", w.mean_difference),
                format!("{:.3}", w.t),
                format!("{:.2}", w.df),
                format!("{:.4}", w.p),
                (if w.p < ALPHA { "yes" } else { "no" }).to_string(),
            ],
            Err(e) => ["—".into(), "—".into(), "—".into(), "—".into(), why_not(e)],
        };
        table.push([
            paper::task_label(&c.task).to_string(),
            paper::algo_label(&c.variant).to_string(),
            paper::algo_label(&c.baseline).to_string(),
            format!("{} / {}", c.n_variant, c.n_baseline),
            difference,
            t,
            df,
            p,
            significant,
        ]);
    }
    table
}

/// One line of `stats.csv` by field name; what a kind of line does not use stays empty.
#[derive(Default)]
struct CsvLine {
    kind: &'static str,
    task: String,
    algo: String,
    versus: String,
    n: String,
    n_versus: String,
    estimate: String,
    ci_lower: String,
    ci_upper: String,
    mean_difference: String,
    t: String,
    df: String,
    p: String,
    note: String,
}

impl CsvLine {
    /// The interval's bounds, or the reason for none in `note`.
    fn with_interval(mut self, interval: &Result<Interval, StatsError>) -> Self {
        match interval {
            Ok(i) => (self.ci_lower, self.ci_upper) = (i.lower.to_string(), i.upper.to_string()),
            Err(e) => self.note = why_not(e),
        }
        self
    }

    fn into_row(self, profile: &str) -> [String; 15] {
        [
            profile.to_string(),
            self.kind.to_string(),
            self.task,
            self.algo,
            self.versus,
            self.n,
            self.n_versus,
            self.estimate,
            self.ci_lower,
            self.ci_upper,
            self.mean_difference,
            self.t,
            self.df,
            self.p,
            self.note,
        ]
    }
}

/// `stats.csv`'s table: the per-cell IQMs, the aggregate, then the Welch tests; full precision except p.
fn csv_table(profile: &str, s: &Significance) -> Table<15> {
    let mut table = Table::new([
        "profile",
        "kind",
        "task",
        "algo",
        "versus",
        "n",
        "n_versus",
        "estimate",
        "ci_lower",
        "ci_upper",
        "mean_difference",
        "t",
        "df",
        "p",
        "note",
    ]);
    for c in &s.cells {
        let line = CsvLine {
            kind: "iqm",
            task: c.task.clone(),
            algo: c.algo.clone(),
            n: c.seeds.to_string(),
            estimate: c.iqm.map_or(String::new(), |v| v.to_string()),
            ..CsvLine::default()
        };
        table.push(line.with_interval(&c.interval).into_row(profile));
    }
    for a in s.aggregate.iter().flat_map(|a| &a.algos) {
        let line = CsvLine {
            kind: "iqm_normalised",
            task: "all".into(),
            algo: a.algo.clone(),
            n: a.seeds_per_task.iter().sum::<usize>().to_string(),
            estimate: a
                .interval
                .as_ref()
                .map_or(String::new(), |i| i.estimate.to_string()),
            ..CsvLine::default()
        };
        table.push(line.with_interval(&a.interval).into_row(profile));
    }
    for c in &s.comparisons {
        let mut line = CsvLine {
            kind: "welch",
            task: c.task.clone(),
            algo: c.variant.clone(),
            versus: c.baseline.clone(),
            n: c.n_variant.to_string(),
            n_versus: c.n_baseline.to_string(),
            ..CsvLine::default()
        };
        match &c.test {
            Ok(w) => {
                line.mean_difference = w.mean_difference.to_string();
                line.t = w.t.to_string();
                line.df = w.df.to_string();
                line.p = p_value_csv(w.p);
            }
            Err(e) => line.note = why_not(e),
        }
        table.push(line.into_row(profile));
    }
    table
}

/// `stats.md`.
pub fn markdown(profile: &str, s: &Significance, bootstrap: &Bootstrap) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Statistics over seeds (profile `{profile}`)\n");
    let _ = writeln!(
        md,
        "**Unit of replication: the seed.** A run's evaluation episodes (100 under the paper's protocol) \
         all come from one trained network, so they share its weights and measure the spread of *that \
         policy's* returns; they are not independent draws of *the algorithm*, whose variability comes \
         from training (initialisation, exploration noise, environment resets). Every statistic below \
         therefore uses one number per seed: the seed's mean evaluation return.\n"
    );
    let _ = writeln!(
        md,
        "**IQM**: the interquartile mean over seeds (drop ⌊n/4⌋ values at each end, `rliable`'s \
         definition; with 4 seeds, the mean of the middle two). **{:.0} % CI**: percentile bootstrap \
         with {} resamples, ChaCha8 seeded with {}. The bootstrap is *stratified by task*: every resample \
         redraws seeds with replacement within each task separately, keeping each task's seed count, so \
         an aggregate never trades one task's runs for another's. In a per-task row there is one stratum, \
         the task itself. n < 2 seeds: \"not enough seeds\" (one seed cannot vary).\n",
        100.0 * bootstrap.confidence(),
        bootstrap.resamples(),
        bootstrap.seed()
    );
    let _ = writeln!(md, "## IQM of the per-seed mean return\n");
    md.push_str(&cell_table(&s.cells).markdown());
    md.push('\n');

    if let Some(aggregate) = &s.aggregate {
        let _ = writeln!(md, "## Aggregate IQM over the paper's tasks\n");
        let _ = writeln!(
            md,
            "Each seed's mean return is normalised per task as (x − paper PPO-KL) / (paper PPO-Clip − \
             paper PPO-KL) — 0 is the paper's PPO-KL, 1 the paper's PPO-Clip — so tasks with rewards of \
             different scales can be pooled. Tasks: {}. An algorithm is aggregated only when every one of \
             these tasks has ≥ 2 seeds.\n",
            aggregate
                .tasks
                .iter()
                .map(|t| paper::task_label(t))
                .collect::<Vec<_>>()
                .join(", ")
        );
        md.push_str(&aggregate_table(aggregate).markdown());
        md.push('\n');
    }

    let _ = writeln!(md, "## Welch's t-tests on per-seed means\n");
    let tested = s.comparisons.iter().filter(|c| c.test.is_ok()).count();
    let _ = writeln!(
        md,
        "Two-sided, unequal variances, Welch–Satterthwaite degrees of freedom; Δ = proposed − baseline. \
         With 4 seeds per group, ν is at most 6 and only large, consistent differences reach p < {ALPHA}. \
         No correction for multiple comparisons is applied (this page has {tested} tests); read the p-values \
         accordingly.\n"
    );
    md.push_str(&welch_table(&s.comparisons).markdown());
    md.push('\n');
    md
}

/// `stats.csv`.
pub fn csv(profile: &str, s: &Significance) -> String {
    csv_table(profile, s).csv()
}

/// `stats.md` and `stats.csv`.
pub fn write(profile: &str, cells: &Cells, bootstrap: &Bootstrap) -> (String, String) {
    let s = compute(cells, bootstrap);
    (markdown(profile, &s, bootstrap), csv(profile, &s))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn comparison(p: f64) -> Comparison {
        Comparison {
            task: "hopper".into(),
            variant: "ppo-cim".into(),
            baseline: "ppo-kl".into(),
            n_variant: 4,
            n_baseline: 4,
            test: Ok(Welch {
                t: -2.5,
                df: 5.5,
                p,
                mean_difference: -120.0,
            }),
        }
    }

    // The test is strict, as `answer.rs` and `verdicts.rs` read it: p exactly at α is not significant.
    #[test]
    fn the_welch_table_calls_significant_only_p_strictly_below_alpha() {
        let below = ALPHA - 1e-9;
        let table = welch_table(&[comparison(below), comparison(ALPHA), comparison(0.5)]);
        let last: Vec<&str> = table.rows().iter().map(|r| r[8].as_str()).collect();
        assert_eq!(last, ["yes", "no", "no"]);
        assert_eq!(table.rows()[0][7], "0.0500", "p printed at 4 decimals");
    }
}
