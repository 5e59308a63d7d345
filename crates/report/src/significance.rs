//! `stats.md` / `stats.csv`: IQM with stratified-bootstrap intervals and Welch's t-tests over seeds.

use std::fmt::Write as _;

use crate::paper::{self, CIM_ALGOS};
use crate::table::Cells;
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

/// `stats.md` and `stats.csv`.
pub fn write(profile: &str, cells: &Cells, bootstrap: &Bootstrap) -> (String, String) {
    let mut md = String::new();
    let mut csv = String::from(
        "profile,kind,task,algo,versus,n,n_versus,estimate,ci_lower,ci_upper,mean_difference,t,df,p,note\n",
    );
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
    let _ = writeln!(md, "| Task | Algorithm | Seeds | IQM | 95 % CI |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for task in &cells.tasks {
        for algo in &cells.algos {
            let cell = cells.get(task, algo);
            if cell.n() == 0 {
                continue;
            }
            let result = cell_interval(bootstrap, cells, task, algo);
            let (estimate, ci) = fmt_interval(&result);
            let estimate = match (&result, stats::iqm(&cell.seed_means)) {
                (Err(_), Some(point)) => format!("{point:.3}"),
                _ => estimate,
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {estimate} | {ci} |",
                paper::task_label(task),
                paper::algo_label(algo),
                cell.n()
            );
            let (lo, hi, note) = match &result {
                Ok(i) => (i.lower.to_string(), i.upper.to_string(), String::new()),
                Err(e) => (String::new(), String::new(), why_not(e)),
            };
            let _ = writeln!(
                csv,
                "{profile},iqm,{task},{algo},,{},,{},{lo},{hi},,,,,{note}",
                cell.n(),
                stats::iqm(&cell.seed_means).map_or(String::new(), |v| v.to_string())
            );
        }
    }
    md.push('\n');

    // Aggregate over the paper's tasks on a scale the paper itself fixes.
    let paper_tasks: Vec<&String> = cells
        .tasks
        .iter()
        .filter(|t| paper::table3(t, "ppo-kl").is_some())
        .collect();
    if !paper_tasks.is_empty() {
        let _ = writeln!(md, "## Aggregate IQM over the paper's tasks\n");
        let _ = writeln!(
            md,
            "Each seed's mean return is normalised per task as (x − paper PPO-KL) / (paper PPO-Clip − \
             paper PPO-KL) — 0 is the paper's PPO-KL, 1 the paper's PPO-Clip — so tasks with rewards of \
             different scales can be pooled. Tasks: {}. An algorithm is aggregated only when every one of \
             these tasks has ≥ 2 seeds.\n",
            paper_tasks
                .iter()
                .map(|t| paper::task_label(t))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let _ = writeln!(
            md,
            "| Algorithm | Seeds per task | normalised IQM | 95 % CI |"
        );
        let _ = writeln!(md, "|---|---|---|---|");
        for algo in &cells.algos {
            let strata: Vec<Vec<f64>> = paper_tasks
                .iter()
                .filter_map(|t| normalised(cells, t, algo))
                .collect();
            if strata.iter().all(Vec::is_empty) {
                continue;
            }
            let counts: Vec<String> = strata.iter().map(|s| s.len().to_string()).collect();
            let result = if strata.len() == paper_tasks.len() {
                let refs: Vec<&[f64]> = strata.iter().map(Vec::as_slice).collect();
                bootstrap.iqm_interval(&refs)
            } else {
                Err(StatsError::NotEnoughSamples {
                    group: "strata",
                    n: strata.len(),
                    needed: paper_tasks.len(),
                })
            };
            let (estimate, ci) = fmt_interval(&result);
            let _ = writeln!(
                md,
                "| {} | {} | {estimate} | {ci} |",
                paper::algo_label(algo),
                counts.join(" / ")
            );
            let (est, lo, hi, note) = match &result {
                Ok(i) => (
                    i.estimate.to_string(),
                    i.lower.to_string(),
                    i.upper.to_string(),
                    String::new(),
                ),
                Err(e) => (String::new(), String::new(), String::new(), why_not(e)),
            };
            let _ = writeln!(
                csv,
                "{profile},iqm_normalised,all,{algo},,{},,{est},{lo},{hi},,,,,{note}",
                strata.iter().map(Vec::len).sum::<usize>()
            );
        }
        md.push('\n');
    }

    let _ = writeln!(md, "## Welch's t-tests on per-seed means\n");
    let _ = writeln!(
        md,
        "Two-sided, unequal variances, Welch–Satterthwaite degrees of freedom; Δ = proposed − baseline. \
         With 4 seeds per group, ν is at most 6 and only large, consistent differences reach p < {ALPHA}. \
         No correction for multiple comparisons is applied (there are up to 36 tests); read the p-values \
         accordingly.\n"
    );
    let _ = writeln!(
        md,
        "| Task | Proposed | vs | n | Δ mean | t | df | p | p < {ALPHA} |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for task in &cells.tasks {
        for variant in CIM_ALGOS {
            for baseline in ["ppo-kl", "ppo-clip"] {
                let (na, nb) = (cells.get(task, variant).n(), cells.get(task, baseline).n());
                let result = compare_means(cells, task, variant, baseline);
                let row = match &result {
                    Ok(w) => format!(
                        "{:+.3} | {:.3} | {:.2} | {:.4} | {}",
                        w.mean_difference,
                        w.t,
                        w.df,
                        w.p,
                        if w.p < ALPHA { "yes" } else { "no" }
                    ),
                    Err(e) => format!("— | — | — | — | {}", why_not(e)),
                };
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {na} / {nb} | {row} |",
                    paper::task_label(task),
                    paper::algo_label(variant),
                    paper::algo_label(baseline)
                );
                let fields = match &result {
                    Ok(w) => format!(
                        "{},{},{},{},",
                        w.mean_difference,
                        w.t,
                        w.df,
                        p_value_csv(w.p)
                    ),
                    Err(e) => format!(",,,,{}", why_not(e)),
                };
                let _ = writeln!(
                    csv,
                    "{profile},welch,{task},{variant},{baseline},{na},{nb},,,,{fields}"
                );
            }
        }
    }
    md.push('\n');
    (md, csv)
}

#[cfg(test)]
mod p_value_tests {
    use super::p_value_csv;

    #[test]
    fn p_values_print_at_four_significant_digits() {
        for (p, printed) in [
            (0.6788760633652796, "0.6789"),
            (0.004297769433477953, "0.004298"),
            (0.012606160070690297, "0.01261"),
            (0.099996, "0.1000"),
            (1.0, "1.000"),
            (0.00012344, "0.0001234"),
            (0.000012345, "1.234e-5"),
            (0.0, "0"),
        ] {
            assert_eq!(p_value_csv(p), printed, "p = {p}");
        }
    }
}
