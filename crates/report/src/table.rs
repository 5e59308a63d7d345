//! Table 3: mean ± std of the test return per task and algorithm, beside the published values.
//!
//! Aggregation, as the paper describes it ("average reward in 100 episodes", "each algorithm was
//! repeated with different random seeds four times"): each finished run's `eval.json` gives a per-seed
//! mean and std over its evaluation episodes; the table shows the mean over seeds of the per-seed
//! means, ± the mean over seeds of the per-seed stds. The second number is therefore the typical
//! spread of one trained policy's returns, *not* the spread between seeds (stats.md has that).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use crate::load::Run;
use crate::paper::{self, Published};
use crate::tabular::Table;

/// The finished and unfinished runs of one (task, algorithm) cell.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cell {
    /// Seeds of the finished runs, ascending (same order as the two vectors below).
    pub seeds: Vec<u64>,
    /// Per-seed mean evaluation return of the finished runs.
    pub seed_means: Vec<f64>,
    /// Per-seed std of the evaluation return of the finished runs.
    pub seed_stds: Vec<f64>,
    /// Per-seed number of test episodes of the finished runs.
    pub seed_episodes: Vec<u32>,
    /// Seeds found without `eval.json`.
    pub unfinished_seeds: Vec<u64>,
}

impl Cell {
    /// Number of finished seeds.
    pub fn n(&self) -> usize {
        self.seed_means.len()
    }

    /// Mean over seeds of the per-seed mean.
    pub fn mean(&self) -> Option<f64> {
        stats::mean(&self.seed_means)
    }

    /// Mean over seeds of the per-seed std.
    pub fn mean_std(&self) -> Option<f64> {
        stats::mean(&self.seed_stds)
    }
}

/// All cells of one profile, keyed by (task, algo), in the paper's order.
#[derive(Debug, Clone, Default)]
pub struct Cells {
    /// Tasks present, in the paper's order then alphabetical.
    pub tasks: Vec<String>,
    /// Algorithms shown: the paper's five always, baselines and others when present.
    pub algos: Vec<String>,
    map: BTreeMap<(String, String), Cell>,
}

impl Cells {
    /// Groups runs (all of one profile) into cells.
    pub fn from_runs<'a>(runs: impl IntoIterator<Item = &'a Run>) -> Self {
        let mut map: BTreeMap<(String, String), Cell> = BTreeMap::new();
        let mut tasks = BTreeSet::new();
        let mut algos: BTreeSet<String> =
            paper::PAPER_ALGOS.iter().map(|a| a.to_string()).collect();
        for run in runs {
            tasks.insert(run.key.task.clone());
            algos.insert(run.key.algo.clone());
            let cell = map
                .entry((run.key.task.clone(), run.key.algo.clone()))
                .or_default();
            match &run.eval {
                Some(eval) => {
                    // Runs arrive sorted by key, so seeds stay ascending.
                    cell.seeds.push(run.key.seed);
                    cell.seed_means.push(eval.mean);
                    cell.seed_stds.push(eval.std);
                    cell.seed_episodes.push(eval.episodes);
                }
                None => cell.unfinished_seeds.push(run.key.seed),
            }
        }
        let mut tasks: Vec<String> = tasks.into_iter().collect();
        tasks.sort_by_key(|t| paper::task_order(t));
        let mut algos: Vec<String> = algos.into_iter().collect();
        algos.sort_by_key(|a| paper::algo_order(a));
        Self { tasks, algos, map }
    }

    /// The cell of (task, algo); an empty cell when nothing was found.
    pub fn get(&self, task: &str, algo: &str) -> Cell {
        self.map
            .get(&(task.to_string(), algo.to_string()))
            .cloned()
            .unwrap_or_default()
    }

    /// The same cells restricted to the tasks `keep` accepts (the algorithms shown stay as they are).
    pub fn only_tasks(&self, keep: impl Fn(&str) -> bool) -> Self {
        Self {
            tasks: self.tasks.iter().filter(|t| keep(t)).cloned().collect(),
            algos: self.algos.clone(),
            map: self
                .map
                .iter()
                .filter(|((t, _), _)| keep(t))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
        }
    }

    /// The largest number of finished seeds of any cell: what a complete cell is taken to have.
    pub fn max_seeds(&self) -> usize {
        self.map.values().map(Cell::n).max().unwrap_or(0)
    }
}

/// One line of Table 3.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Task.
    pub task: String,
    /// Algorithm.
    pub algo: String,
    /// Our cell.
    pub cell: Cell,
    /// The paper's value, where it prints one.
    pub paper: Option<Published>,
}

/// Table 3's rows: every task × every shown algorithm.
pub fn rows(cells: &Cells) -> Vec<Row> {
    let mut rows = Vec::new();
    for task in &cells.tasks {
        for algo in &cells.algos {
            rows.push(Row {
                task: task.clone(),
                algo: algo.clone(),
                cell: cells.get(task, algo),
                paper: paper::table3(task, algo),
            });
        }
    }
    rows
}

/// Formats a number with three decimals, like the paper.
pub fn fmt3(x: f64) -> String {
    format!("{x:.3}")
}

fn signed3(x: f64) -> String {
    format!("{x:+.3}")
}

/// One task's Markdown table: a line per algorithm, with the seed count (⚠ when fewer than `expected`, the fullest
/// cell's), ours and the paper's mean ± std, and the differences.
fn task_table(rows: &[&Row], expected: usize) -> Table<6> {
    let mut table = Table::new([
        "Algorithm",
        "Seeds",
        "Ours: mean ± std",
        "Paper: mean ± std",
        "Δ mean",
        "Δ std",
    ]);
    for Row {
        algo, cell, paper, ..
    } in rows
    {
        let mut seeds = format!("{}", cell.n());
        if !cell.unfinished_seeds.is_empty() {
            let _ = write!(seeds, " (+{} unfinished)", cell.unfinished_seeds.len());
        }
        // Baselines are evaluated once, with the grid's first seed: they have no training to vary.
        let is_baseline = matches!(algo.as_str(), "random" | "zero");
        if cell.n() < expected && cell.n() > 0 && !is_baseline {
            let _ = write!(seeds, " ⚠ {} of {expected}", cell.n());
        }
        let ours = match (cell.mean(), cell.mean_std()) {
            (Some(m), Some(s)) => format!("{} ± {}", fmt3(m), fmt3(s)),
            _ => "—".to_string(),
        };
        let paper_text = paper.map_or("—".to_string(), |p| {
            format!("{} ± {}", fmt3(p.mean), fmt3(p.std))
        });
        let (d_mean, d_std) = match (cell.mean(), cell.mean_std(), paper) {
            (Some(m), Some(s), Some(p)) => (signed3(m - p.mean), signed3(s - p.std)),
            _ => ("—".to_string(), "—".to_string()),
        };
        table.push([
            paper::algo_label(algo).to_string(),
            seeds,
            ours,
            paper_text,
            d_mean,
            d_std,
        ]);
    }
    table
}

/// `table3.md`.
pub fn markdown(profile: &str, cells: &Cells) -> String {
    let expected = cells.max_seeds();
    let rows = rows(cells);
    let mut md = String::new();
    let _ = writeln!(md, "# Table 3 — test return (profile `{profile}`)\n");
    let _ = writeln!(
        md,
        "Each finished run is evaluated over its `eval.json` episodes (100 under the paper's protocol). \
         **Ours** is the mean over seeds of the per-seed mean return, ± the mean over seeds of the \
         per-seed standard deviation, which is how the paper aggregates its four seeds. The ± is the \
         spread of one trained policy's episode returns, not the spread between seeds: `stats.md` \
         compares algorithms with the seed as the unit. **Δ** is ours − paper. A cell with no finished \
         run shows \"—\"; the seed count is given in every cell, and a cell with fewer finished seeds \
         than the fullest cell ({expected}) is marked ⚠ rather than silently averaged over fewer seeds \
         (the random and zero-action baselines are evaluated once, with the first seed, by design). \
         Unfinished runs (no `eval.json`) are counted but never used here.\n"
    );
    for task in &cells.tasks {
        let of_task: Vec<&Row> = rows.iter().filter(|r| &r.task == task).collect();
        let _ = writeln!(md, "## {}\n", paper::task_label(task));
        md.push_str(&task_table(&of_task, expected).markdown());
        md.push('\n');
    }
    md
}

/// `table3.csv`'s table: one row per (task, algo); empty fields where there is nothing to show.
pub fn csv_table(profile: &str, rows: &[Row]) -> Table<11> {
    let mut table = Table::new([
        "profile",
        "task",
        "algo",
        "seeds_finished",
        "seeds_unfinished",
        "mean",
        "std",
        "paper_mean",
        "paper_std",
        "diff_mean",
        "diff_std",
    ]);
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
    for row in rows {
        let (mean, std) = (row.cell.mean(), row.cell.mean_std());
        table.push([
            profile.to_string(),
            row.task.clone(),
            row.algo.clone(),
            row.cell.n().to_string(),
            row.cell.unfinished_seeds.len().to_string(),
            opt(mean),
            opt(std),
            opt(row.paper.map(|p| p.mean)),
            opt(row.paper.map(|p| p.std)),
            opt(mean.zip(row.paper).map(|(m, p)| m - p.mean)),
            opt(std.zip(row.paper).map(|(s, p)| s - p.std)),
        ]);
    }
    table
}

/// `table3.csv`.
pub fn csv(profile: &str, cells: &Cells) -> String {
    csv_table(profile, &rows(cells)).csv()
}
