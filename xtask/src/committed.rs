//! The records committed in the repository (`docs/results/`), as `reproduce` and `train` use them: the measured
//! cost of each run (the ETA's weights, `eta.rs`) and the reference a finished run is checked against ("N of M runs
//! identical to the committed records").
//!
//! The tree is read at run time from the checkout this binary was built from ([`default_root`]: the workspace's
//! `docs/results`, located through the path cargo compiled it at), not embedded: the records are 67 MB of JSON, of
//! which a grid reads only its profile's, and a checkout's records are what its commits say they are.
//! `--committed DIR` reads another tree of the same layout (e.g. the results root of an earlier run of the same
//! grid). A missing or unreadable tree only means no comparison and the ETA's built-in priors, said on the first
//! line.
//!
//! A record counts for a run only when it is the same run: same profile label, task, algorithm and seed (its
//! place in the tree), and for a trained run the same configuration (`config.toml` without its `[facts]`, compared
//! key by key); for a baseline the same episode cap and number of test episodes.

use std::path::{Path, PathBuf};

use runs::{RunKey, RunRecord};

/// The committed records tree of the checkout this binary was built from: `<workspace>/docs/results`.
pub fn default_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join("docs")
        .join("results")
}

/// What a record must have been made with to stand for a run.
#[derive(Debug, Clone)]
pub enum Expected {
    /// A trained run: its resolved configuration.
    Trained(Box<agents::config::Config>),
    /// A baseline: its episode cap and number of test episodes.
    Baseline {
        /// Steps per episode at most.
        episode_cap: u32,
        /// Test episodes.
        episodes: u32,
    },
}

impl Expected {
    /// Whether `record` was made under these settings, for the record's own seed (`any_seed`: the configuration's
    /// seed is set to the record's before comparing, so another seed of the same cell matches).
    pub fn matches(&self, record: &RunRecord, any_seed: bool) -> bool {
        match self {
            Expected::Trained(config) => {
                let Some(text) = &record.config_toml else {
                    return false;
                };
                let Ok(mut table) = text.parse::<toml::Table>() else {
                    return false;
                };
                table.remove("facts");
                let Ok(stored) = toml::Value::Table(table).try_into::<agents::config::Config>()
                else {
                    return false;
                };
                let mut wanted = (**config).clone();
                if any_seed {
                    wanted.seed = stored.seed;
                }
                stored.first_difference(&wanted).is_none()
            }
            Expected::Baseline {
                episode_cap,
                episodes,
            } => {
                record.config_toml.is_none()
                    && record.info.episode_cap == Some(*episode_cap)
                    && record.eval.as_ref().map(|e| e.episodes) == Some(*episodes)
            }
        }
    }
}

/// The committed record of `run` made under `expected`, if the tree holds one.
pub fn find(root: &Path, run: &RunKey, expected: &Expected) -> Option<RunRecord> {
    let path = run.dir(root).join(runs::record::RECORD_FILE);
    let record = RunRecord::read(&path).ok()?;
    (record.key() == *run && expected.matches(&record, false)).then_some(record)
}

/// The committed records of `run`'s cell (same profile, task and algorithm) under `expected` but for other seeds.
pub fn find_cell(root: &Path, run: &RunKey, expected: &Expected) -> Vec<RunRecord> {
    let cell = run.dir(root);
    let Some(algo_dir) = cell.parent() else {
        return Vec::new();
    };
    let Ok(entries) = std::fs::read_dir(algo_dir) else {
        return Vec::new();
    };
    let mut found: Vec<RunRecord> = entries
        .flatten()
        .filter(|e| runs::key::is_seed_folder(&e.path()) && e.path() != cell)
        .filter_map(|e| RunRecord::read(&e.path().join(runs::record::RECORD_FILE)).ok())
        .filter(|r| expected.matches(r, true))
        .collect();
    found.sort_by_key(|r| r.info.seed);
    found
}

/// The record of a finished run folder: the one its trainer wrote, or one made from its files.
fn record_of(dir: &Path, variant: Option<String>) -> Option<RunRecord> {
    RunRecord::read(&dir.join(runs::record::RECORD_FILE))
        .ok()
        .or_else(|| RunRecord::from_run_dir(dir, variant).ok())
}

/// Checks every finished run of `runs` under the results root against its committed record under `root`
/// (`RunRecord::disagreement`, as `cargo xtask record --into` does). A run without a committed record of its
/// settings is counted apart; a run whose folder *is* the committed one (the results root is the tree) is skipped.
pub fn compare(
    results: &Path,
    root: &Path,
    runs: &[(RunKey, Expected)],
    variant: Option<&str>,
) -> report::committed::Comparison {
    let mut comparison = report::committed::Comparison {
        tree: root.display().to_string(),
        ..Default::default()
    };
    for (run, expected) in runs {
        let dir = run.dir(results);
        if !run.is_finished(results) || same_folder(&dir, &run.dir(root)) {
            continue;
        }
        add_run(&mut comparison, &dir, root, run, expected, variant);
    }
    comparison
}

/// Checks the finished run folder `dir` of `run` against its committed record under `root` into `comparison`.
pub fn add_run(
    comparison: &mut report::committed::Comparison,
    dir: &Path,
    root: &Path,
    run: &RunKey,
    expected: &Expected,
    variant: Option<&str>,
) {
    let Some(committed) = find(root, run, expected) else {
        comparison.without_record += 1;
        return;
    };
    comparison.compared += 1;
    let what = match record_of(dir, variant.map(str::to_owned)) {
        Some(ours) => committed.disagreement(&ours),
        None => Some(format!(
            "the run folder {} has no readable record",
            dir.display()
        )),
    };
    if let Some(what) = what {
        comparison.differing.push((run.to_string(), what));
    }
}

fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The expected cost of `run` (planned as `plan`): its committed record's, the mean of its cell's other seeds', or
/// the built-in prior.
pub fn cost_of(
    root: &Path,
    run: &RunKey,
    expected: &Expected,
    plan: &crate::progress::RunPlan,
) -> crate::eta::RunCost {
    use crate::eta::{RunCost, Source};
    let of = |record: &RunRecord, source| {
        RunCost::from_record(record, plan.unit, plan.budget, plan.learner, source)
    };
    if let Some(cost) = find(root, run, expected).and_then(|r| of(&r, Source::Committed)) {
        return cost;
    }
    let cell: Vec<RunCost> = find_cell(root, run, expected)
        .iter()
        .filter_map(|r| of(r, Source::CellMean))
        .collect();
    if let Some(first) = cell.first() {
        let mean = cell.iter().map(RunCost::total_s).sum::<f64>() / cell.len() as f64;
        return first.clone().with_total(mean, Source::CellMean);
    }
    RunCost::prior(plan.prior_per_unit(), plan.budget)
}

/// What the first line of `reproduce` says of the committed records of its grid: how many of `all` runs they hold,
/// the training CPU time those took and on which CPU, and how long that is on `jobs` workers at that machine's
/// speed; and how many of the `pending` runs' ETA rests on the built-in priors instead.
pub fn first_line(
    root: &Path,
    all: &[(RunKey, Expected)],
    pending: &[crate::eta::RunCost],
    jobs: usize,
) -> String {
    let records: Vec<RunRecord> = all
        .iter()
        .filter_map(|(run, expected)| find(root, run, expected))
        .collect();
    let fallback = pending
        .iter()
        .filter(|c| c.source() == crate::eta::Source::Prior)
        .count();
    let priors = if fallback > 0 {
        format!(
            "; {fallback} of the {} runs to train have no committed record of their settings: their ETA uses the \
             built-in per-step priors",
            pending.len()
        )
    } else {
        String::new()
    };
    if records.is_empty() {
        // Other seeds of the same cells may still be committed (a grid extended by seeds): their mean cost weighs
        // those runs, so only the rest rests on the priors.
        let from_cells = pending
            .iter()
            .filter(|c| c.source() == crate::eta::Source::CellMean)
            .count();
        if from_cells == 0 {
            return format!(
                "no committed record of these runs under {}, so the ETA uses the built-in per-step priors, scaled \
                 by this machine's measured speed",
                root.display()
            );
        }
        return format!(
            "no committed record of these runs under {}; the ETA weighs {from_cells} of the {} runs to train by the \
             mean committed cost of other seeds of their cells{}, scaled by this machine's measured speed",
            root.display(),
            pending.len(),
            if fallback > 0 {
                format!(" and {fallback} by the built-in per-step priors")
            } else {
                String::new()
            }
        );
    }
    let cpu: Vec<f64> = records.iter().filter_map(|r| r.info.cpu_time_s).collect();
    let mut machines: Vec<&str> = records
        .iter()
        .filter_map(|r| r.info.machine.as_deref())
        .collect();
    machines.sort_unstable();
    machines.dedup();
    let machines = if machines.is_empty() {
        "an unrecorded machine".to_owned()
    } else {
        machines
            .iter()
            .map(|m| format!("`{m}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let there = crate::eta::list_schedule(&[], &cpu, jobs);
    format!(
        "the committed records ({}) hold {} of these {} runs: {} of training CPU on {machines}, about {} on {jobs} \
         job(s) there; the ETA weighs runs by those costs and measures this machine's speed as it goes{priors}",
        root.display(),
        records.len(),
        all.len(),
        crate::progress::format_duration(cpu.iter().sum()),
        crate::progress::format_duration(there),
    )
}
