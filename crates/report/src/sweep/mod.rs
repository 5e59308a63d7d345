//! The pages of a sweep (`cargo xtask sweep`): one summary row per point × task × algorithm, the best point of each
//! task and algorithm, the fresh-seed tests of those points, and the maps.
//!
//! A sweep is described by a [`SweepSpec`]: its keys, its points (each with the folder label its runs live under and
//! its value of each key), the tasks, algorithms and seeds of the map, the test seeds, the reference algorithms and
//! the roots to read. Runs are looked up by their key under each root in turn (`<root>/<label>/<task>/<algo>/seed-n`,
//! a raw folder or a record), so a root may be a whole records tree without its other runs being read.
//!
//! **Selection.** [`best_points`] ranks the points of a task and algorithm by the IQM of their evaluation means over
//! the map's seeds alone, and only among points whose every map seed is finished; the test seeds are never read.
//! Ties go to the earlier point of the product. **Fresh seeds.** [`write_pages`] compares the best point's runs on
//! the test seeds with each reference's runs of the profile (every finished seed found) by Welch's test, and with
//! the same algorithm's runs at the profile's own configuration (did tuning help at all).
//!
//! Files, in `out`: `sweep.md` (the summary, the best points, the fresh-seed tests), `sweep.csv` (the summary rows),
//! `sweep_test.csv`, and per task and algorithm `sweep_<task>_<algo>_return.png` and `_kl.png` (a heat map over the
//! first two keys, or a line over the one key, with the references' levels marked).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use runs::RunKey;

mod figures;

pub use figures::{DeltaSpread, delta_spreads};

use crate::ReportError;
use crate::figures::write_text;
use crate::load::{self, Run};
use crate::tabular::Table;

/// One point of a sweep, as the report needs it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointSpec {
    /// The point's name (`sigma-0.3_alpha-25xA`).
    pub name: String,
    /// The profile label its runs are under: `<profile>@<name>`, or the profile itself for the point that is the
    /// profile's own configuration.
    pub label: String,
    /// Its value of each key, as written (`0.3`, `25*n_actions`), in the keys' order.
    pub values: Vec<String>,
}

/// A sweep, as the report needs it. [`write_pages`] writes it beside the pages (`sweep.json`, without the roots,
/// which are the reader's), so that committed pages can be regenerated from committed records with the same spec.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepSpec {
    /// The profile every point starts from.
    pub profile: String,
    /// The swept keys, in the grid's order.
    pub keys: Vec<String>,
    /// The points, in the product's order (the first key varying slowest).
    pub points: Vec<PointSpec>,
    /// Tasks.
    pub tasks: Vec<String>,
    /// Algorithms.
    pub algos: Vec<String>,
    /// The map's seeds (they choose the best points).
    pub seeds: Vec<u64>,
    /// The fresh seeds of the best points (none: no test).
    pub test_seeds: Vec<u64>,
    /// Reference algorithms of the profile (e.g. PPO-Clip and PPO-KL).
    pub references: Vec<String>,
    /// Where runs are looked up, in order (not part of `sweep.json`).
    #[serde(skip)]
    pub roots: Vec<PathBuf>,
}

/// The file beside the pages that holds their [`SweepSpec`].
pub const SPEC_FILE: &str = "sweep.json";

impl SweepSpec {
    /// The spec of committed pages (`dir/sweep.json`), reading runs from `roots`.
    pub fn read(dir: &Path, roots: Vec<PathBuf>) -> Result<Self, ReportError> {
        let path = dir.join(SPEC_FILE);
        let text = std::fs::read_to_string(&path).map_err(|source| ReportError::Io {
            action: "reading",
            path: path.clone(),
            source,
        })?;
        let mut spec: SweepSpec = serde_json::from_str(&text).map_err(|e| {
            ReportError::Load(load::LoadError::Json {
                path: path.clone(),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            })
        })?;
        spec.roots = roots;
        Ok(spec)
    }
}

/// The bootstrap of every interval on the sweep's pages: the report's own settings (10,000 resamples, 95 %,
/// seed 0), so that an interval here and one in stats.md are the same computation.
const RESAMPLES: usize = 10_000;
const CONFIDENCE: f64 = 0.95;
const BOOTSTRAP_SEED: u64 = 0;

/// The significance level of the fresh-seed tests (the report's α).
pub const ALPHA: f64 = 0.05;

/// What the runs of one cell (a point or a reference, one task and algorithm, some seeds) say.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSummary {
    /// The seeds found finished, in order.
    pub seeds: Vec<u64>,
    /// Their evaluation means (Table-3 mode), in the seeds' order.
    pub returns: Vec<f64>,
    /// The mean of `returns`.
    pub mean: Option<f64>,
    /// The IQM of `returns` with its bootstrap interval (at least two seeds).
    pub iqm: Option<stats::Interval>,
    /// The mean over seeds of each run's mean per-update KL(old‖new).
    pub kl: Option<f64>,
    /// The mean over seeds of each run's final geometric-mean σ ([`crate::health::final_sigma`]).
    pub sigma: Option<f64>,
}

impl CellSummary {
    fn of(runs: &[Run]) -> Result<Self, ReportError> {
        let mut seeds = Vec::new();
        let mut returns = Vec::new();
        let mut kls = Vec::new();
        let mut sigmas = Vec::new();
        for run in runs {
            let Some(eval) = &run.eval else { continue };
            seeds.push(run.key.seed);
            returns.push(eval.mean);
            if let Some(kl) = mean_kl(run) {
                kls.push(kl);
            }
            if let Some(sigma) = crate::health::final_sigma(run) {
                sigmas.push(sigma);
            }
        }
        let iqm = if returns.len() >= 2 {
            let bootstrap = stats::Bootstrap::new(RESAMPLES, CONFIDENCE, BOOTSTRAP_SEED)?;
            Some(bootstrap.iqm_interval(&[&returns])?)
        } else {
            None
        };
        Ok(Self {
            mean: stats::mean(&returns),
            iqm,
            kl: (kls.len() == returns.len())
                .then(|| stats::mean(&kls))
                .flatten(),
            sigma: (sigmas.len() == returns.len())
                .then(|| stats::mean(&sigmas))
                .flatten(),
            seeds,
            returns,
        })
    }

    /// The IQM's estimate, or the mean of a single seed.
    pub fn score(&self) -> Option<f64> {
        self.iqm.as_ref().map(|i| i.estimate).or(self.mean)
    }
}

/// The mean over every update of a run's KL(old‖new): its metrics' whole-run summary.
pub fn mean_kl(run: &Run) -> Option<f64> {
    let metrics = run.binned.metrics.as_ref()?;
    Some(metrics.columns.get("kl_old_new")?.summary.mean)
}

/// One summary row: a point, a task and an algorithm over the map's seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Index into [`SweepSpec::points`].
    pub point: usize,
    /// Task.
    pub task: String,
    /// Algorithm.
    pub algo: String,
    /// What its runs say.
    pub cell: CellSummary,
}

/// The best point of a task and algorithm over the map's seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Best {
    /// Task.
    pub task: String,
    /// Algorithm.
    pub algo: String,
    /// The point's name.
    pub point: String,
    /// Its IQM over the map's seeds.
    pub iqm: f64,
}

/// The run of `key` under the first root that holds one (raw folder or record), if any.
fn find(roots: &[PathBuf], key: &RunKey) -> Result<Option<Run>, ReportError> {
    for root in roots {
        let dir = key.dir(root);
        if dir.join(runs::record::RECORD_FILE).is_file() || dir.join(runs::files::RUN).is_file() {
            let mut run = load::load_run(&dir)?;
            // A record read alone is keyed by what it says; the lookup key is the label the sweep expects.
            run.key = key.clone();
            return Ok(Some(run));
        }
    }
    Ok(None)
}

/// The finished runs of `label`/`task`/`algo` on `seeds`.
fn runs_on(
    spec: &SweepSpec,
    label: &str,
    task: &str,
    algo: &str,
    seeds: &[u64],
) -> Result<Vec<Run>, ReportError> {
    let mut found = Vec::new();
    for &seed in seeds {
        if let Some(run) = find(&spec.roots, &RunKey::new(label, task, algo, seed))?
            && run.is_finished()
        {
            found.push(run);
        }
    }
    Ok(found)
}

/// Every finished seed of `label`/`task`/`algo` under the roots (the first root holding a seed wins).
fn all_seeds(
    spec: &SweepSpec,
    label: &str,
    task: &str,
    algo: &str,
) -> Result<Vec<Run>, ReportError> {
    let mut seeds = std::collections::BTreeSet::new();
    for root in &spec.roots {
        let cell = root.join(label).join(task).join(algo);
        seeds.extend(
            runs::tree::cell_seeds(&cell)
                .into_iter()
                .map(|(seed, _)| seed),
        );
    }
    runs_on(
        spec,
        label,
        task,
        algo,
        &seeds.into_iter().collect::<Vec<_>>(),
    )
}

/// The summary rows over the map's seeds, in the order task, algorithm, point.
pub fn summary(spec: &SweepSpec) -> Result<Vec<Row>, ReportError> {
    let mut rows = Vec::new();
    for task in &spec.tasks {
        for algo in &spec.algos {
            for (index, point) in spec.points.iter().enumerate() {
                let runs = runs_on(spec, &point.label, task, algo, &spec.seeds)?;
                rows.push(Row {
                    point: index,
                    task: task.clone(),
                    algo: algo.clone(),
                    cell: CellSummary::of(&runs)?,
                });
            }
        }
    }
    Ok(rows)
}

/// The best point of each task and algorithm whose map is finished (see the module docs).
pub fn best_points(spec: &SweepSpec) -> Result<Vec<Best>, ReportError> {
    Ok(best_of(spec, &summary(spec)?))
}

fn best_of(spec: &SweepSpec, rows: &[Row]) -> Vec<Best> {
    let mut best = Vec::new();
    for task in &spec.tasks {
        for algo in &spec.algos {
            let cells: Vec<&Row> = rows
                .iter()
                .filter(|r| &r.task == task && &r.algo == algo)
                .collect();
            // Only a finished map chooses: a point still training could be the best.
            if cells.len() != spec.points.len() || cells.iter().any(|r| r.cell.seeds != spec.seeds)
            {
                continue;
            }
            let mut chosen: Option<(&Row, f64)> = None;
            for row in cells {
                let Some(score) = row.cell.score() else {
                    continue;
                };
                if chosen.is_none_or(|(_, s)| score > s) {
                    chosen = Some((row, score));
                }
            }
            if let Some((row, iqm)) = chosen {
                best.push(Best {
                    task: task.clone(),
                    algo: algo.clone(),
                    point: spec.points[row.point].name.clone(),
                    iqm,
                });
            }
        }
    }
    best
}

/// The references' cells over every finished seed, by (task, algorithm).
fn references(spec: &SweepSpec) -> Result<BTreeMap<(String, String), CellSummary>, ReportError> {
    let mut out = BTreeMap::new();
    for task in &spec.tasks {
        for algo in &spec.references {
            let runs = all_seeds(spec, &spec.profile, task, algo)?;
            out.insert((task.clone(), algo.clone()), CellSummary::of(&runs)?);
        }
    }
    Ok(out)
}

/// The references' cells on the map's seeds alone (what the maps mark: the same seeds as every point).
fn references_on_map_seeds(
    spec: &SweepSpec,
) -> Result<BTreeMap<(String, String), CellSummary>, ReportError> {
    let mut out = BTreeMap::new();
    for task in &spec.tasks {
        for algo in &spec.references {
            let runs = runs_on(spec, &spec.profile, task, algo, &spec.seeds)?;
            out.insert((task.clone(), algo.clone()), CellSummary::of(&runs)?);
        }
    }
    Ok(out)
}

/// One fresh-seed comparison: a best point on the test seeds against a reference.
#[derive(Debug, Clone, PartialEq)]
pub struct FreshTest {
    /// The best point.
    pub best: Best,
    /// Its runs on the test seeds.
    pub fresh: CellSummary,
    /// The reference algorithm, or [`own_setting`] for the same algorithm at the profile's own configuration.
    pub reference: String,
    /// The reference's runs (every finished seed).
    pub against: CellSummary,
    /// Welch's test of the fresh runs' means against the reference's (at least two seeds on each side).
    pub welch: Option<stats::Welch>,
}

/// The fresh-seed tests of every best point whose test seeds are all finished.
pub fn fresh_tests(spec: &SweepSpec, best: &[Best]) -> Result<Vec<FreshTest>, ReportError> {
    if spec.test_seeds.is_empty() {
        return Ok(Vec::new());
    }
    let references = references(spec)?;
    let mut tests = Vec::new();
    for choice in best {
        let Some(point) = spec.points.iter().find(|p| p.name == choice.point) else {
            continue;
        };
        let runs = runs_on(
            spec,
            &point.label,
            &choice.task,
            &choice.algo,
            &spec.test_seeds,
        )?;
        let fresh = CellSummary::of(&runs)?;
        if fresh.seeds != spec.test_seeds {
            continue;
        }
        let mut against_all: Vec<(String, CellSummary)> = spec
            .references
            .iter()
            .filter_map(|reference| {
                references
                    .get(&(choice.task.clone(), reference.clone()))
                    .map(|c| (reference.clone(), c.clone()))
            })
            .collect();
        // Did tuning help at all: the same algorithm at the profile's own configuration, unless that is the best.
        if point.label != spec.profile {
            let own =
                CellSummary::of(&all_seeds(spec, &spec.profile, &choice.task, &choice.algo)?)?;
            against_all.push((own_setting(&choice.algo), own));
        }
        for (reference, against) in against_all {
            if against.seeds.is_empty() {
                continue;
            }
            let welch = (fresh.returns.len() >= 2 && against.returns.len() >= 2)
                .then(|| stats::welch_t_test(&fresh.returns, &against.returns).ok())
                .flatten();
            tests.push(FreshTest {
                best: choice.clone(),
                fresh: fresh.clone(),
                reference,
                against,
                welch,
            });
        }
    }
    Ok(tests)
}

/// The name of the comparison of a best point with its algorithm's runs at the profile's own configuration.
pub fn own_setting(algo: &str) -> String {
    format!("{algo} at the profile's setting")
}

/// What [`write_pages`] wrote, for the command's output.
#[derive(Debug, Clone, PartialEq)]
pub struct Pages {
    /// Every file written.
    pub files: Vec<PathBuf>,
    /// Summary rows with at least one finished seed, and all of them.
    pub rows_finished: (usize, usize),
    /// The best points chosen.
    pub best: Vec<Best>,
    /// The fresh-seed tests done.
    pub tests: usize,
}

impl Pages {
    /// A few lines for the command's output.
    pub fn lines(&self) -> Vec<String> {
        let mut lines = vec![format!(
            "{} of {} point × task × algorithm cells have finished runs; {} best points chosen, {} fresh-seed tests",
            self.rows_finished.0,
            self.rows_finished.1,
            self.best.len(),
            self.tests
        )];
        if let Some(first) = self.files.first().and_then(|f| f.parent()) {
            lines.push(format!("pages written to {}", first.display()));
        }
        lines
    }
}

fn fmt_opt(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "—".to_owned(), |v| format!("{v:.digits$}"))
}

fn fmt_sci(value: Option<f64>) -> String {
    value.map_or_else(|| "—".to_owned(), |v| format!("{v:.3e}"))
}

fn fmt_seeds(seeds: &[u64]) -> String {
    seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(" ")
}

/// The summary table (one row per point × task × algorithm).
fn summary_table(spec: &SweepSpec, rows: &[Row]) -> Table<11> {
    let mut table = Table::new([
        "task",
        "algo",
        "point",
        "values",
        "seeds",
        "mean",
        "IQM",
        "IQM low",
        "IQM high",
        "KL per update",
        "final σ",
    ]);
    for row in rows {
        let point = &spec.points[row.point];
        let values = spec
            .keys
            .iter()
            .zip(&point.values)
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ");
        let interval = row.cell.iqm.as_ref();
        table.push([
            row.task.clone(),
            row.algo.clone(),
            point.name.clone(),
            values,
            fmt_seeds(&row.cell.seeds),
            fmt_opt(row.cell.mean, 1),
            fmt_opt(interval.map(|i| i.estimate).or(row.cell.mean), 1),
            fmt_opt(interval.map(|i| i.lower), 1),
            fmt_opt(interval.map(|i| i.upper), 1),
            fmt_sci(row.cell.kl),
            fmt_opt(row.cell.sigma, 3),
        ]);
    }
    table
}

/// The references' table (every finished seed, and the map's seeds).
fn references_table(
    all: &BTreeMap<(String, String), CellSummary>,
    map: &BTreeMap<(String, String), CellSummary>,
) -> Table<7> {
    let mut table = Table::new([
        "task",
        "algo",
        "seeds",
        "IQM [95 % CI]",
        "map seeds' IQM",
        "KL per update",
        "final σ",
    ]);
    for ((task, algo), cell) in all {
        let on_map = map.get(&(task.clone(), algo.clone()));
        table.push([
            task.clone(),
            algo.clone(),
            fmt_seeds(&cell.seeds),
            cell.iqm.as_ref().map_or_else(
                || fmt_opt(cell.mean, 1),
                |i| format!("{:.1} [{:.1}, {:.1}]", i.estimate, i.lower, i.upper),
            ),
            fmt_opt(on_map.and_then(CellSummary::score), 1),
            fmt_sci(cell.kl),
            fmt_opt(cell.sigma, 3),
        ]);
    }
    table
}

fn tests_table(tests: &[FreshTest]) -> Table<9> {
    let mut table = Table::new([
        "task",
        "algo",
        "best point",
        "map IQM",
        "fresh seeds: mean ± sd",
        "reference",
        "reference: mean ± sd",
        "Welch p",
        "outcome",
    ]);
    for test in tests {
        let sd = |c: &CellSummary| stats::sample_variance(&c.returns).map(f64::sqrt);
        let outcome = match &test.welch {
            Some(w) if w.p < ALPHA && test.fresh.mean > test.against.mean => "significantly better",
            Some(w) if w.p < ALPHA && test.fresh.mean < test.against.mean => "significantly worse",
            Some(_) => "not significantly different",
            None => "not testable",
        };
        table.push([
            test.best.task.clone(),
            test.best.algo.clone(),
            test.best.point.clone(),
            format!("{:.1}", test.best.iqm),
            format!(
                "{} ± {} ({} seeds)",
                fmt_opt(test.fresh.mean, 1),
                fmt_opt(sd(&test.fresh), 1),
                test.fresh.seeds.len()
            ),
            test.reference.clone(),
            format!(
                "{} ± {} ({} seeds)",
                fmt_opt(test.against.mean, 1),
                fmt_opt(sd(&test.against), 1),
                test.against.seeds.len()
            ),
            test.welch
                .as_ref()
                .map_or_else(|| "—".to_owned(), |w| format!("{:.4}", w.p)),
            outcome.to_owned(),
        ]);
    }
    table
}

/// Writes the sweep's pages into `out` (see the module docs).
pub fn write_pages(spec: &SweepSpec, out: &Path) -> Result<Pages, ReportError> {
    std::fs::create_dir_all(out).map_err(|source| ReportError::Io {
        action: "creating",
        path: out.to_path_buf(),
        source,
    })?;
    let rows = summary(spec)?;
    let best = best_of(spec, &rows);
    let tests = fresh_tests(spec, &best)?;
    let all_references = references(spec)?;
    let map_references = references_on_map_seeds(spec)?;
    let summary = summary_table(spec, &rows);
    let mut files = Vec::new();

    let spec_path = out.join(SPEC_FILE);
    let mut spec_text = serde_json::to_string_pretty(spec).unwrap_or_default();
    spec_text.push('\n');
    write_text(&spec_path, &spec_text)?;
    files.push(spec_path);
    let csv_path = out.join("sweep.csv");
    write_text(&csv_path, &summary.csv())?;
    files.push(csv_path);
    let test_table = tests_table(&tests);
    let test_path = out.join("sweep_test.csv");
    write_text(&test_path, &test_table.csv())?;
    files.push(test_path);

    let figures = draw_figures(spec, &rows, &map_references, out)?;
    let mut md = intro_markdown(spec);
    md.push_str(&references_table(&all_references, &map_references).markdown());
    md.push_str(&results_markdown(spec, &best, &test_table, &figures));
    md.push_str("\n## Every point\n\n");
    md.push_str(&summary.markdown());
    let md_path = out.join("sweep.md");
    write_text(&md_path, &md)?;
    files.push(md_path);
    files.extend(figures.into_iter().map(|(_, p)| p));
    Ok(Pages {
        files,
        rows_finished: (
            rows.iter().filter(|r| !r.cell.seeds.is_empty()).count(),
            rows.len(),
        ),
        best,
        tests: tests.len(),
    })
}

/// A sweep's pages folder as the answer page reads it: the [`SweepSpec`] in `dir`, its runs read under the folder's
/// parent and grandparent, the layouts `cargo xtask sweep` writes (`<results>/sweep/` over `<results>`, or
/// `docs/results/sweep/<name>/` over `docs/results/sweep` and `docs/results`).
pub fn read_pages_spec(dir: &Path) -> Result<SweepSpec, ReportError> {
    let roots = dir
        .ancestors()
        .skip(1)
        .take(2)
        .filter(|root| !root.as_os_str().is_empty() && root.is_dir())
        .map(Path::to_path_buf)
        .collect();
    SweepSpec::read(dir, roots)
}

/// The answer page's section on one sweep of its profile (`name` is the sweep's pages folder): how the best points
/// were chosen, their fresh-seed tests against each reference, the best points still waiting for their fresh seeds,
/// and how many maps are unfinished. The numbers are those of the sweep's own pages ([`write_pages`]).
pub fn answer_section(spec: &SweepSpec, name: &str) -> Result<String, ReportError> {
    let rows = summary(spec)?;
    let best = best_of(spec, &rows);
    let tests = fresh_tests(spec, &best)?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\n## Tuned: the sweep `{name}`\n\n\
         The sweep `{name}` (its pages: `sweep.md` in that folder) over {} ({} points) chose, for each task and \
         algorithm, the point with the highest IQM over the map's seeds {} among points whose every map seed is \
         finished; the best points are then trained on the seeds {}, which played no part in choosing them, and \
         compared by Welch's t-test (α = {ALPHA}) with the profile's runs of {} and with their own algorithm's \
         runs at the profile's setting.\n",
        code_list(&spec.keys, " × "),
        spec.points.len(),
        fmt_seeds(&spec.seeds),
        fmt_seeds(&spec.test_seeds),
        spec.references.join(", ")
    );
    if spec.test_seeds.is_empty() {
        md.push_str("The sweep has no test seeds: its best points are not tested.\n");
    } else if tests.is_empty() {
        md.push_str("No best point has all its fresh seeds yet.\n");
    } else {
        md.push_str(&tests_table(&tests).markdown());
    }
    let waiting: Vec<String> = best
        .iter()
        .filter(|b| !tests.iter().any(|t| t.best == **b))
        .map(|b| format!("{}/{} (`{}`, IQM {:.1})", b.task, b.algo, b.point, b.iqm))
        .collect();
    if !waiting.is_empty() && !spec.test_seeds.is_empty() {
        let _ = writeln!(
            md,
            "\nBest points whose fresh seeds are not all trained yet: {}.",
            waiting.join(", ")
        );
    }
    let maps = spec.tasks.len() * spec.algos.len();
    if best.len() < maps {
        let _ = writeln!(
            md,
            "\n{} of the {maps} task × algorithm maps are not finished, so they have no best point yet.",
            maps - best.len()
        );
    }
    Ok(md)
}

/// The keys as Markdown code spans, joined by `separator`.
fn code_list(keys: &[String], separator: &str) -> String {
    keys.iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(separator)
}

/// The penalty-shapes figure (first, when any run measured its δ), then every map.
fn draw_figures(
    spec: &SweepSpec,
    rows: &[Row],
    map_references: &BTreeMap<(String, String), CellSummary>,
    out: &Path,
) -> Result<Vec<(String, PathBuf)>, ReportError> {
    let mut figures = figures::draw_all(spec, rows, map_references, out)?;
    let mut map_runs = Vec::new();
    for task in &spec.tasks {
        for algo in &spec.algos {
            for point in &spec.points {
                map_runs.extend(runs_on(spec, &point.label, task, algo, &spec.seeds)?);
            }
        }
    }
    let refs: Vec<&Run> = map_runs.iter().collect();
    let spreads = delta_spreads(spec, &refs);
    if let Some(penalty) = figures::draw_penalty(spreads, out)? {
        figures.insert(0, penalty);
    }
    Ok(figures)
}

/// The page's title, what its numbers are, and the references' heading (their table follows).
fn intro_markdown(spec: &SweepSpec) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Sweep under `{}`\n", spec.profile);
    let _ = writeln!(
        md,
        "Keys: {}. {} points × {} tasks × {} algorithms; map seeds {}{}. Scores are the evaluation means of each \
         run (Table-3 mode); IQM over the map's seeds with a 95 % stratified-bootstrap interval \
         ({RESAMPLES} resamples, seed {BOOTSTRAP_SEED}). KL per update is the mean over the run's updates of \
         KL(old‖new); final σ is the geometric-mean policy σ implied by the last bin's entropy. Both are means \
         over seeds.\n",
        code_list(&spec.keys, ", "),
        spec.points.len(),
        spec.tasks.len(),
        spec.algos.len(),
        fmt_seeds(&spec.seeds),
        if spec.test_seeds.is_empty() {
            String::new()
        } else {
            format!("; test seeds {}", fmt_seeds(&spec.test_seeds))
        }
    );
    let _ = writeln!(
        md,
        "## References\n\nThe profile's own runs of {} (every finished seed; the maps mark their IQM over the map's \
         seeds, so that both sides of a comparison have the same seeds).\n",
        spec.references.join(", ")
    );
    md
}

/// The best points, the fresh-seed tests (when the sweep has test seeds) and the figures.
fn results_markdown(
    spec: &SweepSpec,
    best: &[Best],
    test_table: &Table<9>,
    figures: &[(String, PathBuf)],
) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\n## Best points\n\nBy IQM over the map's seeds, among points whose every map seed is finished (the test \
         seeds play no part).\n"
    );
    let mut best_table = Table::new(["task", "algo", "best point", "IQM over the map's seeds"]);
    for b in best {
        best_table.push([
            b.task.clone(),
            b.algo.clone(),
            b.point.clone(),
            format!("{:.1}", b.iqm),
        ]);
    }
    md.push_str(&best_table.markdown());
    if !spec.test_seeds.is_empty() {
        let _ = writeln!(
            md,
            "\n## Fresh seeds\n\nThe best points trained on seeds {}, against each reference's runs and against \
             their own algorithm's runs at the profile's setting (Welch's t-test, α = {ALPHA}).\n",
            fmt_seeds(&spec.test_seeds)
        );
        md.push_str(&test_table.markdown());
    }
    if !figures.is_empty() {
        md.push_str("\n## Maps\n\n");
        for (caption, path) in figures {
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let _ = writeln!(md, "![{caption}]({name})\n");
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(seeds: &[u64], returns: &[f64]) -> CellSummary {
        CellSummary {
            seeds: seeds.to_vec(),
            returns: returns.to_vec(),
            mean: stats::mean(returns),
            iqm: None,
            kl: None,
            sigma: None,
        }
    }

    /// The selection takes the highest score, breaks ties toward the earlier point, and skips a task and algorithm
    /// whose map is unfinished.
    #[test]
    fn the_best_point_is_the_highest_of_a_finished_map() {
        let point = |name: &str| PointSpec {
            name: name.into(),
            label: format!("modern@{name}"),
            values: vec![name.into()],
        };
        let spec = SweepSpec {
            profile: "modern".into(),
            keys: vec!["cim.sigma".into()],
            points: vec![point("a"), point("b"), point("c")],
            tasks: vec!["hopper".into(), "walker2d".into()],
            algos: vec!["ppo-cim".into()],
            seeds: vec![0, 1],
            test_seeds: vec![10],
            references: vec![],
            roots: vec![],
        };
        let row = |point, task: &str, c| Row {
            point,
            task: task.into(),
            algo: "ppo-cim".into(),
            cell: c,
        };
        let rows = vec![
            row(0, "hopper", cell(&[0, 1], &[1.0, 3.0])),
            row(1, "hopper", cell(&[0, 1], &[2.0, 4.0])),
            row(2, "hopper", cell(&[0, 1], &[4.0, 2.0])),
            row(0, "walker2d", cell(&[0, 1], &[1.0, 3.0])),
            row(1, "walker2d", cell(&[0], &[9.0])),
            row(2, "walker2d", cell(&[0, 1], &[1.0, 1.0])),
        ];
        let best = best_of(&spec, &rows);
        assert_eq!(best.len(), 1, "{best:?}");
        assert_eq!((best[0].point.as_str(), best[0].iqm), ("b", 3.0));
    }
}
