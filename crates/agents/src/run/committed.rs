//! Records committed in a records tree (the repository's `docs/results/`, or any tree of the same layout), as a
//! grid of runs uses them: the measured cost of each run (the ETA's weights, [`crate::progress::eta`]) and the
//! reference a finished run is checked against ("N of M runs identical to the committed records").
//!
//! A record counts for a run only when it is the same run: same profile label, task, algorithm and seed (its
//! place in the tree), and for a trained run the same configuration (`config.toml` without its `[facts]`, compared
//! key by key); for a baseline the same episode cap and number of test episodes. A missing or unreadable tree only
//! means no comparison and the built-in priors.

use std::path::Path;

use runs::{RunKey, RunRecord};

/// What a record must have been made with to stand for a run.
#[derive(Debug, Clone)]
pub enum Expected {
    /// A trained run: its resolved configuration.
    Trained(Box<crate::config::Config>),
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
                let Ok(Some(stored)) = recorded_config(record) else {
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

/// The configuration a record was trained with (its `config_toml` without the `[facts]`), or `None` for a baseline's
/// record, which has none; an error when the text is not a configuration.
pub fn recorded_config(
    record: &RunRecord,
) -> Result<Option<crate::config::Config>, toml::de::Error> {
    let Some(text) = &record.config_toml else {
        return Ok(None);
    };
    let mut table: toml::Table = text.parse()?;
    table.remove("facts");
    toml::Value::Table(table).try_into().map(Some)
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
    runs::tree::cell_seeds(algo_dir)
        .into_iter()
        .filter(|(seed, _)| *seed != run.seed)
        .filter_map(|(_, dir)| RunRecord::read(&dir.join(runs::record::RECORD_FILE)).ok())
        .filter(|r| expected.matches(r, true))
        .collect()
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
) -> runs::committed::Comparison {
    let mut comparison = runs::committed::Comparison {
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
    comparison: &mut runs::committed::Comparison,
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

/// The comparison of one finished run folder `dir` trained with `config` against its committed record under `root`
/// (nothing compared when `root` is missing or `dir` is the committed folder itself): what `cargo xtask train`
/// reports after a run.
pub fn compare_run(
    dir: &Path,
    root: &Path,
    config: &crate::config::Config,
) -> runs::committed::Comparison {
    let run = RunKey::new(
        runs::key::profile_label(&config.profile, config.variant.as_deref()),
        config.task.name(),
        config.algo.as_str(),
        config.seed,
    );
    let mut comparison = runs::committed::Comparison {
        tree: root.display().to_string(),
        ..Default::default()
    };
    if root.is_dir() && !same_folder(&run.dir(root), dir) {
        let expected = Expected::Trained(Box::new(config.clone()));
        add_run(
            &mut comparison,
            dir,
            root,
            &run,
            &expected,
            config.variant.as_deref(),
        );
    }
    comparison
}

fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use runs::{RunKey, RunRecord};

    use super::{Expected, compare, compare_run, find, find_cell, recorded_config};
    use crate::config::{Algo, Config};

    /// The repository's committed records, `docs/results/`.
    fn tree() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results")
    }

    /// `paper` on Hopper with PPO-Clip, the settings its committed seeds 0–3 were trained with, and `--set` pairs.
    fn paper_clip(seed: u64, sets: &[(&str, &str)]) -> Config {
        crate::run::test_config("paper", "hopper", Algo::PPO_CLIP, seed, sets)
    }

    fn trained(config: Config) -> Expected {
        Expected::Trained(Box::new(config))
    }

    /// A record stands for its own run under its own settings: another seed's or another budget's configuration
    /// finds nothing, and the record's configuration reads back (cargo-mutants: `recorded_config` → `Ok(None)`
    /// survived the crate's tests, which reach these records only through xtask's).
    #[test]
    fn a_record_stands_for_its_run_under_its_settings() {
        let run = RunKey::new("paper", "hopper", "ppo-clip", 1);
        let record = find(&tree(), &run, &trained(paper_clip(1, &[])))
            .expect("docs/results/paper/hopper/ppo-clip/seed-1 is committed");
        assert_eq!(record.key(), run);
        let stored = recorded_config(&record)
            .unwrap()
            .expect("a trained run records its configuration");
        assert_eq!(stored.first_difference(&paper_clip(1, &[])), None);
        assert!(find(&tree(), &run, &trained(paper_clip(2, &[]))).is_none());
        assert!(
            find(
                &tree(),
                &run,
                &trained(paper_clip(1, &[("run.budget", "7")]))
            )
            .is_none()
        );
    }

    /// A cell's other seeds are its committed seeds but the run's own, in seed order, matched for their own seed
    /// (cargo-mutants: keeping only the run's own seed survived).
    #[test]
    fn a_cell_holds_the_other_seeds() {
        let run = RunKey::new("paper", "hopper", "ppo-clip", 1);
        let seeds: Vec<u64> = find_cell(&tree(), &run, &trained(paper_clip(1, &[])))
            .iter()
            .map(|r| r.key().seed)
            .collect();
        assert_eq!(seeds, [0, 2, 3]);
        let other_budget = trained(paper_clip(1, &[("run.budget", "7")]));
        assert!(find_cell(&tree(), &run, &other_budget).is_empty());
    }

    /// A baseline's record has no configuration, and stands for a baseline of its episode cap and test episodes
    /// only (`quick`'s random policy: a cap of 120 steps and 20 test episodes, from its record).
    #[test]
    fn a_baseline_record_is_matched_by_its_cap_and_episodes() {
        let run = RunKey::new("quick", "hopper", "random", 0);
        let record = RunRecord::read(&run.dir(&tree()).join(runs::record::RECORD_FILE)).unwrap();
        assert!(recorded_config(&record).unwrap().is_none());
        let baseline = |episode_cap, episodes| Expected::Baseline {
            episode_cap,
            episodes,
        };
        assert!(baseline(120, 20).matches(&record, false));
        assert!(!baseline(121, 20).matches(&record, false));
        assert!(!baseline(120, 21).matches(&record, false));
        assert!(!trained(paper_clip(0, &[])).matches(&record, false));
    }

    /// The committed folder itself is not compared with itself, and a copy of it elsewhere is compared and agrees
    /// (cargo-mutants: `same_folder` → `true`, leaving the comparison's `tree` empty, and not counting a run without a
    /// record, survived).
    #[test]
    fn a_copy_is_compared_and_the_committed_folder_is_not() {
        let run = RunKey::new("paper", "hopper", "ppo-clip", 1);
        let committed = run.dir(&tree());
        let config = paper_clip(1, &[]);
        let itself = compare_run(&committed, &tree(), &config);
        assert_eq!((itself.compared, itself.without_record), (0, 0));
        // The comparison names the tree it was made against, as the report line prints it.
        assert_eq!(itself.tree, tree().display().to_string());

        let copy = crate::run::scratch("committed-copy");
        std::fs::create_dir_all(&copy).unwrap();
        std::fs::copy(
            committed.join(runs::record::RECORD_FILE),
            copy.join(runs::record::RECORD_FILE),
        )
        .unwrap();
        let against = compare_run(&copy, &tree(), &config);
        // A run of settings no record holds counts as without one.
        let other = compare_run(&copy, &tree(), &paper_clip(1, &[("run.budget", "7")]));
        std::fs::remove_dir_all(&copy).unwrap();
        assert_eq!((other.compared, other.without_record), (0, 1));
        assert_eq!(
            (
                against.compared,
                against.identical(),
                against.without_record
            ),
            (1, 1, 0),
            "{:?}",
            against.differing
        );

        // A grid whose results root is the tree compares nothing, and neither does one whose run has not finished
        // (here: has no folder at all; cargo-mutants: comparing it, `||` → `&&`, survived).
        let expected = [(run, trained(config))];
        let grid = compare(&tree(), &tree(), &expected, None);
        assert_eq!((grid.compared, grid.without_record), (0, 0));
        assert_eq!(grid.tree, tree().display().to_string());
        let empty = crate::run::scratch("committed-unfinished");
        let unfinished = compare(&empty, &tree(), &expected, None);
        assert_eq!(
            (unfinished.compared, unfinished.without_record),
            (0, 0),
            "{:?}",
            unfinished.differing
        );
        assert!(unfinished.differing.is_empty());
    }
}
