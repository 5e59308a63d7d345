//! Figures 4 and 5 from the training logs, binned as in a run record (`runs::record`): a point is one bin of
//! consecutive episodes or updates (at most 200 per run), so the figures from records and from raw folders are the
//! same. The smoothing windows below are in episodes or updates and are applied as a trailing moving mean over
//! `max(1, round(window / bin width))` bins; x is the last episode or update of a bin.
//!
//! - Figure 5: episode return against episode from `episodes.csv`, each seed smoothed by a trailing
//!   moving mean of `window` episodes, then mean ± population std (NumPy's `ddof = 0`, as a plotting
//!   script would compute it) over the seeds at each episode. Seeds are aligned by row (the k-th
//!   finished episode) and the curve stops at the shortest seed, so every point averages the same
//!   seeds. Unfinished runs are drawn too (their curves are real training data), which the report
//!   says when it happens.
//! - Figure 4: per PPO-KL update, the share `|ΔD_KL| / (|surrogate| + |ΔD_KL|)` from `metrics.csv`
//!   (updates where either column is empty or both are zero are skipped), each seed smoothed over
//!   `window` updates, then the mean over seeds; red is ΔD_KL's share, blue the surrogate's, as in the
//!   paper's figure.

use std::path::Path;

use crate::error::ReportError;
use crate::figures::{self, BandPlot, BandSeries, SharePlot};
use crate::load::{Run, Series, Summary};
use crate::paper;
use crate::tabular::Table;

/// At most this many points per drawn line (the rest is thinned evenly).
pub const MAX_POINTS: usize = 2000;

/// One seed's binned column: `(x, bin mean)` per bin with a value, x the 1-based index of the bin's last row.
fn bin_points(series: &Series, column: &str) -> Vec<(f64, f64)> {
    let Some(col) = series.columns.get(column) else {
        return Vec::new();
    };
    col.mean
        .iter()
        .enumerate()
        .filter_map(|(i, m)| {
            let end = ((i as u64 + 1) * series.width).min(series.rows);
            m.map(|m| (end as f64, m))
        })
        .collect()
}

/// The window in bins of a window of `rows` rows.
fn window_bins(rows: usize, width: u64) -> usize {
    ((rows as f64 / width.max(1) as f64).round() as usize).max(1)
}

/// Per-seed curves aligned by index and truncated to the shortest; mean and population std per index.
fn mean_band(curves: &[Vec<f64>]) -> Vec<(f64, f64)> {
    let len = curves.iter().map(Vec::len).min().unwrap_or(0);
    (0..len)
        .map(|i| {
            let column: Vec<f64> = curves.iter().map(|c| c[i]).collect();
            (
                stats::mean(&column).unwrap_or_default(),
                stats::population_std(&column).unwrap_or_default(),
            )
        })
        .collect()
}

/// What one learning-curve figure shows for one algorithm.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSummary {
    /// Algorithm.
    pub algo: String,
    /// Seeds drawn.
    pub seeds: usize,
    /// Of which unfinished.
    pub unfinished: usize,
    /// Episodes drawn (the shortest seed).
    pub episodes: usize,
    /// Longest seed, to show what truncation cut.
    pub longest: usize,
}

/// One written Figure 5 panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig5 {
    /// Task.
    pub task: String,
    /// The figure's files.
    pub files: figures::Saved,
    /// One entry per algorithm drawn.
    pub curves: Vec<CurveSummary>,
}

/// The learning curve of a set of seeds: each seed's binned episode returns smoothed by a moving mean of `window`
/// episodes, then the mean and population std over seeds per point, truncated to the shortest seed and thinned to
/// at most [`MAX_POINTS`] points `(episode, mean, std)`. Figure 5 and the ablation's figures draw this.
pub fn learning_band(seeds: &[&&Run], window: usize) -> Vec<(f64, f64, f64)> {
    let per_seed: Vec<Vec<(f64, f64)>> = seeds
        .iter()
        .filter_map(|r| r.binned.episodes.as_ref())
        .map(|s| bin_points(s, "return"))
        .collect();
    let widths: Vec<u64> = seeds
        .iter()
        .filter_map(|r| r.binned.episodes.as_ref().map(|s| s.width))
        .collect();
    let curves: Vec<Vec<f64>> = per_seed
        .iter()
        .zip(&widths)
        .map(|(p, w)| {
            let means: Vec<f64> = p.iter().map(|(_, m)| *m).collect();
            figures::moving_mean(&means, window_bins(window, *w))
        })
        .collect();
    let band = mean_band(&curves);
    let xs = per_seed
        .iter()
        .min_by_key(|p| p.len())
        .cloned()
        .unwrap_or_default();
    figures::thin_indices(band.len(), MAX_POINTS)
        .into_iter()
        .map(|i| (xs[i].0, band[i].0, band[i].1))
        .collect()
}

/// Writes `fig5_<task>` (see [`figures::Formats`]) for every task with episode logs; returns the files and a summary.
pub fn write_fig5(
    out: &Path,
    tasks: &[String],
    runs: &[&Run],
    window: usize,
    formats: figures::Formats,
) -> Result<Vec<Fig5>, ReportError> {
    let mut written = Vec::new();
    for task in tasks {
        let mut algos: Vec<&str> = runs
            .iter()
            .filter(|r| &r.key.task == task && has_episodes(r))
            .map(|r| r.key.algo.as_str())
            .collect();
        algos.sort_by_key(|a| paper::algo_order(a));
        algos.dedup();
        if algos.is_empty() {
            continue;
        }
        let mut series = Vec::new();
        let mut summaries = Vec::new();
        for algo in algos {
            let seeds: Vec<&&Run> = runs
                .iter()
                .filter(|r| &r.key.task == task && r.key.algo == algo)
                .filter(|r| has_episodes(r))
                .collect();
            let points = learning_band(&seeds, window);
            let rows = |r: &&&Run| r.binned.episodes.as_ref().map_or(0, |s| s.rows as usize);
            summaries.push(CurveSummary {
                algo: algo.to_string(),
                seeds: seeds.len(),
                unfinished: seeds.iter().filter(|r| !r.is_finished()).count(),
                episodes: seeds.iter().map(rows).min().unwrap_or(0),
                longest: seeds.iter().map(rows).max().unwrap_or(0),
            });
            series.push(BandSeries {
                name: format!("{} (n = {})", paper::algo_label(algo), seeds.len()),
                colour: figures::algo_colour(algo),
                points,
            });
        }
        let plot = BandPlot {
            title: format!(
                "Fig. 5: {} — episode return, moving mean of {window} episodes, mean ± std over seeds",
                paper::task_label(task)
            ),
            x_label: "episode".into(),
            y_label: "episode return".into(),
            series,
        };
        let files = figures::save(&plot, &out.join(format!("fig5_{task}")), formats)?;
        written.push(Fig5 {
            task: task.clone(),
            files,
            curves: summaries,
        });
    }
    Ok(written)
}

/// Figure 4's numbers for one task.
#[derive(Debug, Clone, PartialEq)]
pub struct ShareSummary {
    /// Task.
    pub task: String,
    /// PPO-KL seeds with usable metrics.
    pub seeds: usize,
    /// Updates used, over all seeds.
    pub updates: usize,
    /// Mean over seeds of each seed's mean share (unsmoothed).
    pub mean_share: f64,
    /// Smallest per-seed mean share.
    pub min_seed_share: f64,
    /// Share of all updates (all seeds) where ΔD_KL's share exceeds 90 %.
    pub above_90: f64,
}

/// Whether the run has any binned episode returns (a learning curve to draw).
pub fn has_episodes(run: &Run) -> bool {
    run.binned.episodes.as_ref().is_some_and(|s| s.rows > 0)
}

/// ΔD_KL's share in one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunShares {
    /// Over every update with both numbers.
    pub summary: Summary,
    /// Updates whose share exceeds 90 %.
    pub above_90: u64,
    /// The binned curve, `(last update of the bin, bin mean)`.
    pub points: Vec<(f64, f64)>,
    /// Updates per bin.
    pub width: u64,
}

/// ΔD_KL's share of one run; `None` without an update that has both numbers.
pub fn shares(run: &Run) -> Option<RunShares> {
    let series = run.binned.metrics.as_ref()?;
    let column = series.columns.get("delta_kl_share")?;
    let above_90 = run.binned.update_counts.as_ref()?.share_above_claim;
    (column.summary.n > 0).then(|| RunShares {
        summary: column.summary.clone(),
        above_90,
        points: bin_points(series, "delta_kl_share"),
        width: series.width,
    })
}

/// Writes `fig4_<task>` (see [`figures::Formats`]) for every task with PPO-KL metrics; returns files and summaries.
pub fn write_fig4(
    out: &Path,
    tasks: &[String],
    runs: &[&Run],
    window: usize,
    formats: figures::Formats,
) -> Result<Vec<(ShareSummary, figures::Saved)>, ReportError> {
    let mut written = Vec::new();
    for task in tasks {
        let per_seed: Vec<_> = runs
            .iter()
            .filter(|r| &r.key.task == task && r.key.algo == "ppo-kl")
            .filter_map(|r| shares(r))
            .collect();
        if per_seed.is_empty() {
            continue;
        }
        let seed_means: Vec<f64> = per_seed.iter().map(|s| s.summary.mean).collect();
        let updates: u64 = per_seed.iter().map(|s| s.summary.n).sum();
        let above: u64 = per_seed.iter().map(|s| s.above_90).sum();
        let summary = ShareSummary {
            task: task.clone(),
            seeds: per_seed.len(),
            updates: updates as usize,
            mean_share: stats::mean(&seed_means).unwrap_or_default(),
            min_seed_share: seed_means.iter().copied().fold(f64::INFINITY, f64::min),
            above_90: above as f64 / updates as f64,
        };
        let smoothed: Vec<Vec<f64>> = per_seed
            .iter()
            .map(|s| {
                let means: Vec<f64> = s.points.iter().map(|(_, m)| *m).collect();
                figures::moving_mean(&means, window_bins(window, s.width))
            })
            .collect();
        let band = mean_band(&smoothed);
        let xs = per_seed
            .iter()
            .map(|s| &s.points)
            .min_by_key(|p| p.len())
            .cloned()
            .unwrap_or_default();
        let points = figures::thin_indices(band.len(), MAX_POINTS)
            .into_iter()
            .map(|i| (xs[i].0, band[i].0))
            .collect();
        let plot = SharePlot {
            title: format!(
                "Fig. 4: {} — PPO-KL, |ΔD_KL| vs |surrogate| (moving mean of {window} updates, {} seeds)",
                paper::task_label(task),
                per_seed.len()
            ),
            x_label: "update".into(),
            share_name: "|ΔD_KL|".into(),
            rest_name: "|surrogate|".into(),
            points,
        };
        let files = figures::save(&plot, &out.join(format!("fig4_{task}")), formats)?;
        written.push((summary, files));
    }
    Ok(written)
}

/// The Figure 4 table for report.md.
pub fn share_table(summaries: &[ShareSummary]) -> String {
    let mut table = Table::new([
        "Task",
        "true action count",
        "PPO-KL seeds",
        "updates",
        "mean share of ΔD_KL",
        "lowest seed",
        "updates above 90 %",
    ]);
    let percent = |x: f64| format!("{:.1} %", 100.0 * x);
    for s in summaries {
        table.push([
            paper::task_label(&s.task).to_string(),
            paper::true_action_count(&s.task).map_or("?".into(), |n| n.to_string()),
            s.seeds.to_string(),
            s.updates.to_string(),
            percent(s.mean_share),
            percent(s.min_seed_share),
            percent(s.above_90),
        ]);
    }
    table.markdown()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_truncates_to_the_shortest_seed() {
        let band = mean_band(&[vec![1.0, 2.0, 3.0], vec![3.0, 4.0]]);
        assert_eq!(band, [(2.0, 1.0), (3.0, 1.0)]);
    }
}
