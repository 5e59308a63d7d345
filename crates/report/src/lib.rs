//! The PPO-CIM reproduction report as a library: the paper's Table 3 and Figures 2–5 from any set of run folders,
//! with the published values beside ours, statistics over seeds and a verdict per claim. `cargo xtask report` is a
//! thin command line over [`generate`] and [`write_figures_only`].
//!
//! ```text
//! cargo xtask report --results results [--results more-results ...] [--out DIR] [--profile NAME] [--formats png]
//! cargo xtask report --figures-only --out DIR      # Figures 2 and 3 only: no runs needed
//! ```
//!
//! Inputs are the run folders of the run-folder contract (`<profile>/<task>/<algo>/seed-<n>/` with
//! `run.json`, `config.toml`, `metrics.csv`, `episodes.csv`, `eval.json`) and run records
//! (`record.json`, alone or in a run folder), found anywhere under the result roots and merged;
//! the same run in two places is an error naming both unless the files are identical or the records
//! agree. Every table and figure comes from what a record holds (raw logs are binned as a record
//! bins them), so a report from records equals the report from the raw folders. Outputs, per
//! profile, into [`Options::out`] (default beside the one results root: [`default_out`]): `table3.md/.csv`, `stats.md/.csv`,
//! `verdicts.md`, `answer.md/.csv`, `eval_modes.md`, `health.md`, `report.md`, and the figures
//! `fig2_kl_<a-d>`, `fig3_dkl_<a-d>`, `fig4_<task>`, `fig5_<task>`, `fig_performance_profiles` as PNG
//! and SVG, or PNG alone with [`figures::Formats::Png`] (see [`figures`] for how text is rendered without system
//! fonts).
//!
//! Modules: [`load`] reads folders, [`paper`] the paper's numbers and names, [`table`] Table 3, [`significance`]
//! stats.md, [`verdicts`] the claims, [`answer`] the answer page, [`health`] run health and both evaluation modes,
//! [`kl_figures`] Figures 2–3, [`curves`] Figures 4–5, [`figures`] the drawing. The statistics themselves (t
//! distribution, Welch, IQM, bootstrap, probability of improvement) are the `stats` crate's.
//!
//! The report links no simulator: it reads what runs wrote, and draws Figures 2–3 from `divergence`.
//!
//! CSV, read (`metrics.csv`, `episodes.csv`) and written (`table3.csv`, `stats.csv`, `answer.csv`), goes through
//! the `csv` crate rather than `split(',')`: it handles quoting and reports the line of a bad row, and the
//! workspace already depends on it for the run logs. Every page's table is one [`tabular::Table`].

pub mod ablation;
pub mod answer;
pub mod committed;
pub mod curves;
pub mod error;
pub mod figures;
pub mod filmstrips;
pub mod health;
pub mod kl_figures;
pub mod load;
pub mod paper;
pub mod significance;
pub mod sweep;
pub mod table;
pub mod tabular;
pub mod verdicts;

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub use error::ReportError;
use figures::write_text;
use load::Run;
use tabular::Table;

/// The baseline policies, as `cargo xtask reproduce` names their folders (`catalog::Baseline::ALL`). They are
/// evaluated beside the trained runs and normalise the answer page's scores.
pub const BASELINES: [&str; catalog::Baseline::ALL.len()] = catalog::Baseline::NAMES;

/// What to read and how to report it (`cargo xtask report`'s options).
#[derive(Debug, Clone)]
pub struct Options {
    /// The folders to search for run folders and records (none: `results`).
    pub results: Vec<PathBuf>,
    /// Output folder (default: beside the one results root, see [`default_out`]; with several profiles, one
    /// sub-folder each).
    pub out: Option<PathBuf>,
    /// Report only this profile (default: every profile found, each separately).
    pub profile: Option<String>,
    /// Points per σ axis of Figures 2 and 3.
    pub grid: usize,
    /// Moving-mean window of Figure 5, in episodes.
    pub smooth_episodes: usize,
    /// Moving-mean window of Figure 4, in updates.
    pub smooth_updates: usize,
    /// Bootstrap resamples of the IQM confidence intervals.
    pub resamples: usize,
    /// Seed of the bootstrap's generator.
    pub bootstrap_seed: u64,
    /// Figure files: PNG and SVG, or PNG alone (what `docs/results/` commits; the reports then link no SVG).
    pub formats: figures::Formats,
    /// How the runs compare with the committed records (`cargo xtask reproduce` fills it): a section of
    /// `report.md` when set.
    pub committed: Option<committed::Comparison>,
    /// Pages folders of sweeps (`cargo xtask sweep --out`, each holding `sweep.json`): the answer page of each
    /// sweep's profile gets a section with its best points' fresh-seed tests ([`sweep::answer_section`]), in the
    /// folders' name order.
    pub sweeps: Vec<PathBuf>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            results: Vec::new(),
            out: None,
            profile: None,
            grid: 200,
            smooth_episodes: 100,
            smooth_updates: 50,
            resamples: 10_000,
            bootstrap_seed: 0,
            formats: figures::Formats::PngSvg,
            committed: None,
            sweeps: Vec::new(),
        }
    }
}

/// What one profile's report wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The profile.
    pub profile: String,
    /// The output folder.
    pub out: PathBuf,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// What [`write_figures_only`] wrote.
#[derive(Debug, Clone)]
pub struct FiguresOnly {
    /// Figures 2 and 3 with their maxima.
    pub figures: kl_figures::KlFigures,
    /// `kl_maxima.md`, the maxima as Markdown.
    pub summary: PathBuf,
}

/// Figures 2 and 3 alone (no runs needed) into `out`, with their maxima in `kl_maxima.md`.
pub fn write_figures_only(
    out: &Path,
    grid: usize,
    formats: figures::Formats,
) -> Result<FiguresOnly, ReportError> {
    let figures = kl_figures::write_kl_figures(out, grid, formats)?;
    let summary = out.join("kl_maxima.md");
    write_text(
        &summary,
        &format!("# Figures 2 and 3: maxima\n\n{}", figures.markdown),
    )?;
    Ok(FiguresOnly { figures, summary })
}

/// Reads the runs and writes one report per profile.
pub fn generate(args: &Options) -> Result<Vec<Written>, ReportError> {
    let roots = if args.results.is_empty() {
        vec![PathBuf::from("results")]
    } else {
        args.results.clone()
    };
    let runs = load::load_runs(&roots)?;
    let mut profiles: BTreeSet<String> = runs.keys().map(|k| k.profile.clone()).collect();
    if let Some(wanted) = &args.profile {
        if !profiles.contains(wanted) {
            return Err(ReportError::NoSuchProfile {
                profile: wanted.clone(),
                roots: display_paths(&roots),
                found: join_or_none(profiles.iter()),
            });
        }
        profiles = BTreeSet::from([wanted.clone()]);
    }
    if profiles.is_empty() {
        return Err(ReportError::NoRuns {
            roots: display_paths(&roots),
        });
    }
    let several = profiles.len() > 1;
    let mut written = Vec::new();
    for profile in profiles {
        let out = match &args.out {
            Some(out) if several => out.join(&profile),
            Some(out) => out.clone(),
            None => default_out(&roots, &profile, several)?,
        };
        let selected: Vec<&Run> = runs.values().filter(|r| r.key.profile == profile).collect();
        written.push(write_profile(&profile, &selected, &out, args)?);
    }
    Ok(written)
}

/// Where a profile's report goes without [`Options::out`]: beside what it reads, never under the current directory
/// by accident. One root `DIR` laid out as a results root (`DIR/<profile>/` exists, as `reproduce` writes it):
/// `DIR/<profile>/report/`; one root that is itself a profile's folder or any other tree: `DIR/report/`
/// (`DIR/report/<profile>/` when it holds several profiles). Several roots name no one place: an error asking for
/// `--out`.
pub fn default_out(
    roots: &[PathBuf],
    profile: &str,
    several: bool,
) -> Result<PathBuf, ReportError> {
    let [root] = roots else {
        return Err(ReportError::OutNeeded {
            roots: display_paths(roots),
        });
    };
    let profile_dir = root.join(profile);
    Ok(if profile_dir.is_dir() {
        profile_dir.join("report")
    } else if several {
        root.join("report").join(profile)
    } else {
        root.join("report")
    })
}

fn display_paths(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn join_or_none<'a>(items: impl Iterator<Item = &'a String>) -> String {
    let v: Vec<&str> = items.map(String::as_str).collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

fn write_profile(
    profile: &str,
    runs: &[&Run],
    out: &Path,
    args: &Options,
) -> Result<Written, ReportError> {
    std::fs::create_dir_all(out).map_err(|source| ReportError::Io {
        action: "creating",
        path: out.to_path_buf(),
        source,
    })?;
    let mut files = Vec::new();
    let mut put = |name: &str, text: &str| -> Result<(), ReportError> {
        let path = out.join(name);
        write_text(&path, text)?;
        files.push(path);
        Ok(())
    };

    let cells = table::Cells::from_runs(runs.iter().copied());
    put("table3.md", &table::markdown(profile, &cells))?;
    put("table3.csv", &table::csv(profile, &cells))?;

    let bootstrap = stats::Bootstrap::new(args.resamples, 0.95, args.bootstrap_seed)?;
    let (stats_md, stats_csv) = significance::write(profile, &cells, &bootstrap);
    put("stats.md", &stats_md)?;
    put("stats.csv", &stats_csv)?;

    let fig4 = curves::write_fig4(out, &cells.tasks, runs, args.smooth_updates, args.formats)?;
    let shares: Vec<curves::ShareSummary> = fig4.iter().map(|(s, _)| s.clone()).collect();
    let claims = verdicts::claims(&cells, &shares);
    let verdicts_md = verdicts::markdown(profile, &claims);
    put("verdicts.md", &verdicts_md)?;

    let answer = answer::write(profile, out, &cells, &bootstrap, args.formats)?;
    let shown = filmstrips::shown(runs, &cells.tasks, &cells.algos);
    let strips = filmstrips::section(&shown, out)?;
    let mut answer_md = answer.markdown.clone();
    // By folder name, so that the page does not depend on the order of `--sweep`.
    let mut sweeps: Vec<&PathBuf> = args.sweeps.iter().collect();
    sweeps.sort_by_key(|d| d.file_name().map(std::ffi::OsStr::to_os_string));
    for dir in sweeps {
        let spec = sweep::read_pages_spec(dir)?;
        if spec.profile == profile {
            let name = dir.file_name().map_or_else(
                || dir.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            );
            answer_md.push_str(&sweep::answer_section(&spec, &name)?);
        }
    }
    if let Some((section, _)) = &strips {
        answer_md.push_str(section);
    }
    put("answer.md", &answer_md)?;
    put("answer.csv", &answer.csv)?;
    let health_md = health::markdown(profile, runs);
    let flags: Vec<Vec<health::Flag>> = runs
        .iter()
        .filter(|r| r.binned.metrics.is_some())
        .map(|r| health::flags(r))
        .collect();
    let flagged = health::flag_summary(flags.iter().map(Vec::as_slice));
    put("health.md", &health_md)?;
    put("eval_modes.md", &health::eval_modes(profile, &cells, runs))?;

    let fig5 = curves::write_fig5(out, &cells.tasks, runs, args.smooth_episodes, args.formats)?;
    let kl = kl_figures::write_kl_figures(out, args.grid, args.formats)?;

    let page = ReportPage {
        profile,
        runs,
        out,
        cells: &cells,
        fig4: &fig4,
        fig5: &fig5,
        kl: &kl,
        verdicts_md: &verdicts_md,
        flagged: &flagged,
        smooth_updates: args.smooth_updates,
        smooth_episodes: args.smooth_episodes,
    };
    let report = report_markdown(&page);
    let report = committed::insert_section(report, args.committed.as_ref());
    put("report.md", &report)?;
    let figures = answer
        .figure
        .iter()
        .chain(fig4.iter().map(|(_, f)| f))
        .chain(fig5.iter().map(|f| &f.files))
        .chain(kl.files.iter().flatten());
    files.extend(figures.flat_map(|f| f.paths()).cloned());
    files.extend(strips.into_iter().flat_map(|(_, placed)| placed));
    Ok(Written {
        profile: profile.to_string(),
        out: out.to_path_buf(),
        files,
    })
}

/// Distinct values with the number of runs holding each, compactly.
fn distinct<'a>(values: impl Iterator<Item = &'a str>) -> String {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for v in values {
        *counts.entry(v).or_default() += 1;
    }
    let shown: Vec<String> = counts
        .iter()
        .take(8)
        .map(|(v, n)| format!("`{v}` ({n})"))
        .collect();
    if counts.len() > 8 {
        format!("{} … {} distinct values", shown.join(", "), counts.len())
    } else {
        shown.join(", ")
    }
}

/// What `report.md` is made of: the runs, what the other pages computed and the figures already drawn.
struct ReportPage<'a> {
    profile: &'a str,
    runs: &'a [&'a Run],
    /// The report's folder, which the figure links are relative to.
    out: &'a Path,
    cells: &'a table::Cells,
    fig4: &'a [(curves::ShareSummary, figures::Saved)],
    fig5: &'a [curves::Fig5],
    kl: &'a kl_figures::KlFigures,
    verdicts_md: &'a str,
    /// The run-health summary ("n of m runs flagged ...").
    flagged: &'a str,
    smooth_updates: usize,
    smooth_episodes: usize,
}

/// Per-run wall times: total and spread.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WallTimes {
    total_s: f64,
    runs: usize,
    min_s: f64,
    median_s: f64,
    max_s: f64,
}

/// Where, with what and at what cost the runs were made, from their run.json and records.
#[derive(Debug, Clone, PartialEq)]
struct Provenance {
    /// Distinct MuJoCo versions with run counts (empty: none recorded).
    mujoco: String,
    /// Distinct machines with run counts (empty: none recorded).
    machines: String,
    /// Distinct training commits with run counts.
    code: String,
    wall: Option<WallTimes>,
    /// Total CPU time and how many runs recorded one, when any did.
    cpu: Option<(f64, usize)>,
    /// Runs with a run.json.
    with_info: usize,
    env_steps: u64,
}

fn provenance(runs: &[&Run]) -> Provenance {
    let infos: Vec<&load::RunInfo> = runs.iter().filter_map(|r| r.info.as_ref()).collect();
    let mut walls: Vec<f64> = infos.iter().filter_map(|i| i.wall_time_s).collect();
    walls.sort_by(f64::total_cmp);
    let cpus: Vec<f64> = infos.iter().filter_map(|i| i.cpu_time_s).collect();
    Provenance {
        mujoco: distinct(infos.iter().filter_map(|i| i.mujoco_version.as_deref())),
        machines: distinct(infos.iter().filter_map(|i| i.machine.as_deref())),
        // The commit that trained each run, so that a reader can tell which code a report's numbers come from; runs
        // read from raw folders without a record do not name it.
        code: distinct(
            runs.iter()
                .map(|r| r.code_version.as_deref().unwrap_or("not recorded")),
        ),
        wall: (!walls.is_empty()).then(|| WallTimes {
            total_s: walls.iter().sum(),
            runs: walls.len(),
            min_s: walls[0],
            median_s: walls[walls.len() / 2],
            max_s: walls[walls.len() - 1],
        }),
        cpu: (!cpus.is_empty()).then(|| (cpus.iter().sum(), cpus.len())),
        with_info: infos.len(),
        env_steps: infos.iter().filter_map(|i| i.env_steps).sum(),
    }
}

/// The hyperparameter table: every config.toml key with its distinct values and run counts.
fn hyperparameter_table(runs: &[&Run]) -> Table<2> {
    let mut keys: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for run in runs {
        for (k, v) in &run.config {
            keys.entry(k.as_str()).or_default().push(v.as_str());
        }
    }
    let mut table = Table::new(["Key", "Values"]);
    for (k, values) in &keys {
        table.push([format!("`{k}`"), distinct(values.iter().copied())]);
    }
    table
}

fn provenance_markdown(p: &Provenance) -> String {
    let or_not = |s: &str| {
        if s.is_empty() {
            "not recorded".to_string()
        } else {
            s.to_string()
        }
    };
    let mut md = String::new();
    let _ = writeln!(md, "- MuJoCo version: {}", or_not(&p.mujoco));
    let _ = writeln!(md, "- Machine: {}", or_not(&p.machines));
    let _ = writeln!(
        md,
        "- Code (the commit that trained each run, from its record): {}",
        p.code
    );
    match p.wall {
        None => {
            let _ = writeln!(md, "- Wall time: not recorded");
        }
        Some(w) => {
            let _ = writeln!(
                md,
                "- Wall time: {:.1} h in total over {} runs (per run: min {:.0} s, median {:.0} s, max {:.0} s)",
                w.total_s / 3600.0,
                w.runs,
                w.min_s,
                w.median_s,
                w.max_s
            );
        }
    }
    match p.cpu {
        None => {
            let _ = writeln!(md, "- CPU time: not recorded");
        }
        Some((total_s, runs)) => {
            // Runs from before the CPU time was kept (or resumed from such a checkpoint) have none: say how many
            // count.
            let _ = writeln!(
                md,
                "- CPU time (each run's training thread, resumes included): {:.1} h in total over {runs} of {} runs",
                total_s / 3600.0,
                p.with_info
            );
        }
    }
    let _ = writeln!(md, "- Environment steps: {} in total\n", p.env_steps);
    md
}

/// One Figure-5 panel's note per algorithm: seeds, episodes drawn, and what was cut or included. Against env steps
/// (`by_steps`) the seeds' episode counts are a range: every seed is drawn to the steps all of them reached.
fn fig5_notes(curves: &[curves::CurveSummary], by_steps: bool) -> String {
    let notes: Vec<String> = curves
        .iter()
        .map(|s| {
            let mut note = format!("{} {} seed(s), {} episodes", s.algo, s.seeds, s.episodes);
            if by_steps && s.longest > s.episodes {
                let _ = write!(note, " to {}", s.longest);
            } else if s.longest > s.episodes {
                let _ = write!(note, " (cut from {})", s.longest);
            }
            if s.unfinished > 0 {
                let _ = write!(note, ", {} unfinished run(s) included", s.unfinished);
            }
            note
        })
        .collect();
    notes.join("; ")
}

fn report_markdown(page: &ReportPage<'_>) -> String {
    [
        summary_section(page),
        provenance_section(page.runs),
        verdicts_section(page.verdicts_md),
        kl_figures_section(page.kl, page.out),
        figure4_section(page.fig4, page.out, page.smooth_updates),
        figure5_section(page.fig5, page.out, page.smooth_episodes),
    ]
    .concat()
}

/// The title, what was read, and the links to the other pages.
fn summary_section(page: &ReportPage<'_>) -> String {
    let ReportPage {
        profile,
        runs,
        cells,
        flagged,
        ..
    } = *page;
    let mut md = String::new();
    let finished = runs.iter().filter(|r| r.is_finished()).count();
    let _ = writeln!(md, "# PPO-CIM reproduction report — profile `{profile}`\n");
    let _ = writeln!(
        md,
        "{} runs read ({finished} finished, {} unfinished) over {} task(s) and {} algorithm(s). \
         Details: [Table 3](table3.md) ([csv](table3.csv)), [statistics](stats.md) ([csv](stats.csv)), \
         [verdicts](verdicts.md).\n",
        runs.len(),
        runs.len() - finished,
        cells.tasks.len(),
        runs.iter()
            .map(|r| r.key.algo.as_str())
            .collect::<BTreeSet<_>>()
            .len()
    );
    let _ = writeln!(
        md,
        "Beyond the paper: [the answer page's statistics](answer.md) (normalised aggregate, probability of \
         improvement, performance profiles), [both evaluation modes](eval_modes.md), [run health](health.md) \
         ({flagged}; health.md names every run and its flags).\n"
    );
    md
}

/// Where and how the runs were made: machines and versions, the hyperparameters, the unfinished runs.
fn provenance_section(runs: &[&Run]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "## Where and how the runs were made\n");
    md.push_str(&provenance_markdown(&provenance(runs)));

    let _ = writeln!(
        md,
        "### Hyperparameters (config.toml, distinct values with run counts)\n"
    );
    let hyperparameters = hyperparameter_table(runs);
    if hyperparameters.is_empty() {
        let _ = writeln!(md, "No config.toml found.\n");
    } else {
        md.push_str(&hyperparameters.markdown());
        let without = runs.iter().filter(|r| r.config.is_empty()).count();
        if without > 0 {
            let _ = writeln!(
                md,
                "\n{without} run(s) have no config.toml (baselines have none by contract)."
            );
        }
        md.push('\n');
    }

    let unfinished: Vec<String> = runs
        .iter()
        .filter(|r| !r.is_finished())
        .map(|r| format!("`{}` ({})", r.key, r.dir.display()))
        .collect();
    if !unfinished.is_empty() {
        let _ = writeln!(
            md,
            "### Unfinished runs\n\nNo eval.json: not used in Table 3, statistics or verdicts; their \
             training curves are drawn in Figure 5 and their metrics in Figure 4.\n\n- {}\n",
            unfinished.join("\n- ")
        );
    }
    md
}

/// The verdict lines of verdicts.md, without its own heading.
fn verdicts_section(verdicts_md: &str) -> String {
    format!(
        "## Verdicts\n\n{}\n",
        verdicts_md.lines().skip(2).collect::<Vec<_>>().join("\n")
    )
}

/// Figures 2 and 3: their explanation and each panel's files with its colour scale.
fn kl_figures_section(kl: &kl_figures::KlFigures, out: &Path) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Figures 2 and 3: KL and ΔD_KL between 1-D Gaussians\n"
    );
    let _ = writeln!(md, "{}", kl.markdown);
    for (grid, [kl_saved, delta_saved]) in kl.grids.iter().zip(&kl.files) {
        let l = grid.panel.letter;
        let _ = writeln!(
            md,
            "- ({l}): {} — {}; {} — {}",
            kl_saved.links(out, &format!("fig2_kl_{l}.png")),
            grid.kl_figure().scale.describe(),
            delta_saved.links(out, &format!("fig3_dkl_{l}.png")),
            grid.delta_figure().scale.describe()
        );
    }
    md.push('\n');
    md
}

/// Figure 4: the share of ΔD_KL in PPO-KL's updates, its table and each task's files.
fn figure4_section(
    fig4: &[(curves::ShareSummary, figures::Saved)],
    out: &Path,
    smooth_updates: usize,
) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "## Figure 4: share of ΔD_KL during PPO-KL training\n");
    if fig4.is_empty() {
        let _ = writeln!(md, "No PPO-KL metrics.csv found.\n");
        return md;
    }
    let _ = writeln!(
        md,
        "|ΔD_KL| / (|surrogate| + |ΔD_KL|) per update, from metrics.csv (batch means), smoothed by a \
         moving mean of {smooth_updates} updates per seed, then averaged over seeds. The table's shares are \
         unsmoothed means over all updates.\n"
    );
    let summaries: Vec<curves::ShareSummary> = fig4.iter().map(|(s, _)| s.clone()).collect();
    let _ = writeln!(md, "{}", curves::share_table(&summaries));
    for (s, files) in fig4 {
        let _ = writeln!(
            md,
            "- {}: {}",
            paper::task_label(&s.task),
            files.links(out, "png")
        );
    }
    md.push('\n');
    md
}

/// Figure 5: the learning curves, each task's files and notes.
fn figure5_section(fig5: &[curves::Fig5], out: &Path, smooth_episodes: usize) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "## Figure 5: learning curves\n");
    if fig5.is_empty() {
        let _ = writeln!(md, "No episodes.csv found.\n");
        return md;
    }
    let by_steps = fig5.iter().all(|f| f.by_steps);
    let _ = writeln!(
        md,
        "{}\n",
        curves::fig5_description(smooth_episodes, by_steps)
    );
    for f in fig5 {
        let _ = writeln!(
            md,
            "- {}: {} — {}",
            paper::task_label(&f.task),
            f.files.links(out, "png"),
            fig5_notes(&f.curves, f.by_steps)
        );
    }
    md.push('\n');
    md
}
