//! The ETA of a grid: what each run is expected to cost, relative to the others, and how fast this machine turns
//! that cost into seconds.
//!
//! **Relative costs.** A run whose record is committed under `docs/results/` (same profile, task, algorithm and
//! configuration) costs what that record measured: its training thread's CPU time on the machine that made it
//! ([`RunCost::from_record`]). Within a run, cost does not accrue evenly over an episode budget: under `paper` a
//! policy that learns to stand lengthens its episodes from ~20 to 120 steps, so the second half of a run can cost
//! several times the first. The record's binned episode lengths give the cumulative env steps after each bin, and a
//! run's cost is taken to follow its env steps (physics and the update's passes both scale with transitions), so a
//! half-done run's remaining cost is read off that curve, not extrapolated linearly. A run with no committed record
//! (other settings, another task) falls back to the per-step priors of `progress::prior_us_per_step`
//! ([`RunCost::prior`]), which are µs on the same kind of machine and so share the unit.
//!
//! **This machine's speed.** Committed seconds are only weights: the machine that runs the grid is measured as it
//! goes. The scale is the seconds this process has spent on its runs divided by the committed cost of the work
//! those seconds did (restored work excluded), over every run so far; fallback runs of a class this process has
//! measured use that class's own seconds per unit instead, since their prior's relative weight is a guess.
//!
//! **The schedule.** The pool hands runs to `jobs` workers in grid order, so the ETA replays that: the running runs
//! hold their workers for their remaining time, and each queued run goes to the worker that frees first
//! ([`list_schedule`]). The grid ends when the last worker does.

use agents::config::BudgetUnit;

/// Where a run's expected cost comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The committed record of this very run (same seed).
    Committed,
    /// The mean of the committed records of the same cell's other seeds.
    CellMean,
    /// No committed record: the built-in per-step prior.
    Prior,
}

/// How one run's cost accrues over its budget, in seconds of the committed machine.
#[derive(Debug, Clone, PartialEq)]
pub struct RunCost {
    total_s: f64,
    /// Points (budget units done, share of the run's cost done), increasing in both, from (0, 0) to (budget, 1).
    curve: Vec<(f64, f64)>,
    source: Source,
}

impl RunCost {
    /// A run whose cost is `total_s` spread evenly over `budget` units.
    pub fn linear(total_s: f64, budget: u64, source: Source) -> RunCost {
        RunCost {
            total_s: total_s.max(0.0),
            curve: vec![(0.0, 0.0), (budget.max(1) as f64, 1.0)],
            source,
        }
    }

    /// The fallback: `prior_us_per_unit` µs per unit of a `budget`-unit run (`progress::RunPlan`'s prior).
    pub fn prior(prior_us_per_unit: f64, budget: u64) -> RunCost {
        RunCost::linear(
            prior_us_per_unit * budget as f64 * 1e-6,
            budget,
            Source::Prior,
        )
    }

    /// The cost the committed `record` measured, for a run of `budget` units of `unit`; `None` when the record has
    /// no CPU time. Episode budgets of a learner follow the record's binned episode lengths (cost ∝ env steps);
    /// env-step budgets and baselines (whose episodes are all test episodes) accrue linearly.
    pub fn from_record(
        record: &runs::RunRecord,
        unit: BudgetUnit,
        budget: u64,
        learner: bool,
        source: Source,
    ) -> Option<RunCost> {
        let total_s = record
            .info
            .cpu_time_s
            .filter(|s| s.is_finite() && *s > 0.0)?;
        let curve = match (unit, learner, &record.episodes) {
            (BudgetUnit::Episodes, true, Some(series)) => episode_curve(series, budget),
            _ => None,
        };
        Some(match curve {
            Some(curve) => RunCost {
                total_s,
                curve,
                source,
            },
            None => RunCost::linear(total_s, budget, source),
        })
    }

    /// The same curve with another whole-run cost and source (a cell's mean over its seeds).
    pub fn with_total(self, total_s: f64, source: Source) -> RunCost {
        RunCost {
            total_s: total_s.max(0.0),
            source,
            ..self
        }
    }

    /// Seconds of the committed machine for the whole run.
    pub fn total_s(&self) -> f64 {
        self.total_s
    }

    /// Where the cost comes from.
    pub fn source(&self) -> Source {
        self.source
    }

    /// The share of the run's cost done after `units` units of budget (0 to 1, piecewise linear).
    pub fn fraction_at(&self, units: f64) -> f64 {
        let Some(&(last_u, _)) = self.curve.last() else {
            return 0.0;
        };
        if units >= last_u {
            return 1.0;
        }
        if units <= 0.0 {
            return 0.0;
        }
        let i = self.curve.partition_point(|(u, _)| *u <= units);
        let (u0, f0) = self.curve[i - 1];
        let (u1, f1) = self.curve[i];
        if u1 > u0 {
            f0 + (f1 - f0) * (units - u0) / (u1 - u0)
        } else {
            f1
        }
    }

    /// The units of budget done when a share `fraction` of the cost is: the inverse of [`RunCost::fraction_at`]
    /// (used to replay a run's progress in the tests).
    #[cfg(test)]
    pub fn units_at(&self, fraction: f64) -> f64 {
        let fraction = fraction.clamp(0.0, 1.0);
        let i = self
            .curve
            .partition_point(|(_, f)| *f < fraction)
            .clamp(1, self.curve.len().saturating_sub(1).max(1));
        let (Some(&(u0, f0)), Some(&(u1, f1))) = (self.curve.get(i - 1), self.curve.get(i)) else {
            return 0.0;
        };
        if f1 > f0 {
            u0 + (u1 - u0) * (fraction - f0) / (f1 - f0)
        } else {
            u1
        }
    }

    /// The committed cost of the work between `from` and `to` units.
    pub fn cost_between(&self, from: f64, to: f64) -> f64 {
        self.total_s * (self.fraction_at(to) - self.fraction_at(from)).max(0.0)
    }
}

/// The cumulative-steps curve of an episode budget from a record's binned `length` column: after bin `i`, the
/// steps of every episode so far. `None` when the record's episodes are not the run's whole budget (another budget,
/// or no lengths).
fn episode_curve(series: &runs::record::Series, budget: u64) -> Option<Vec<(f64, f64)>> {
    let lengths = series.columns.get("length")?;
    if series.rows != budget || budget == 0 {
        return None;
    }
    let counts = series.counts(lengths);
    let mut episodes = 0.0;
    let mut steps = 0.0;
    let mut points = vec![(0.0, 0.0)];
    for (mean, n) in lengths.mean.iter().zip(&counts) {
        let n = f64::from(*n);
        episodes += n;
        steps += mean.unwrap_or(0.0) * n;
        points.push((episodes, steps));
    }
    // Also refuses a NaN sum.
    if steps.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some(points.into_iter().map(|(e, s)| (e, s / steps)).collect())
}

/// One run as the estimator sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStatus {
    /// Its expected cost.
    pub cost: RunCost,
    /// Runs of one class share a measured rate when their cost is a prior (`progress::RunPlan`'s class).
    pub class: String,
    /// Units of budget done, restored ones included.
    pub units: f64,
    /// Units restored from a checkpoint (not this process's work).
    pub restored_units: f64,
    /// This process's seconds on the run so far.
    pub seconds: f64,
    /// Being trained now (holds a worker).
    pub running: bool,
    /// Finished or failed: nothing left.
    pub done: bool,
    /// The budget.
    pub budget: f64,
}

/// Seconds until every run is done on `jobs` workers, or `None` before anything was measured.
pub fn eta_seconds(runs: &[RunStatus], jobs: usize) -> Option<f64> {
    if runs.iter().all(|r| r.done) {
        return Some(0.0);
    }
    let (mut seconds, mut committed) = (0.0, 0.0);
    for run in runs.iter().filter(|r| r.seconds > 0.0) {
        let cost = run.cost.cost_between(run.restored_units, run.units);
        if cost > 0.0 {
            seconds += run.seconds;
            committed += cost;
        }
    }
    if !(seconds > 0.0 && committed > 0.0) {
        return None;
    }
    let scale = seconds / committed;
    let class_rate = |class: &str| {
        let (s, u) = runs
            .iter()
            .filter(|r| r.class == class && r.cost.source == Source::Prior && r.seconds > 0.0)
            .fold((0.0, 0.0), |(s, u), r| {
                (s + r.seconds, u + (r.units - r.restored_units).max(0.0))
            });
        (u > 0.0).then(|| s / u)
    };
    let remaining = |run: &RunStatus| match run.cost.source {
        Source::Prior => match class_rate(&run.class) {
            Some(rate) => (run.budget - run.units).max(0.0) * rate,
            None => run.cost.cost_between(run.units, run.budget) * scale,
        },
        _ => run.cost.cost_between(run.units, run.budget) * scale,
    };
    let running: Vec<f64> = runs
        .iter()
        .filter(|r| !r.done && r.running)
        .map(remaining)
        .collect();
    let queued: Vec<f64> = runs
        .iter()
        .filter(|r| !r.done && !r.running)
        .map(remaining)
        .collect();
    Some(list_schedule(&running, &queued, jobs))
}

/// When the last of `jobs` workers is free: the `running` runs hold a worker each for their remaining seconds, and
/// each `queued` run, in order, goes to the worker that frees first (how the pool hands them out).
pub fn list_schedule(running: &[f64], queued: &[f64], jobs: usize) -> f64 {
    let mut free: Vec<f64> = running.to_vec();
    while free.len() < jobs.max(1) {
        free.push(0.0);
    }
    for &cost in queued {
        let (i, _) = free
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &0.0));
        free[i] += cost;
    }
    free.into_iter().fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(cost: RunCost, units: f64, seconds: f64, running: bool) -> RunStatus {
        let budget = cost.curve.last().map_or(0.0, |p| p.0);
        RunStatus {
            cost,
            class: "c".into(),
            units,
            restored_units: 0.0,
            seconds,
            running,
            done: false,
            budget,
        }
    }

    /// A run that spends its first half of episodes at 20 steps and its second at 100 (as a `paper` policy that
    /// learns to stand): a sixth of its cost is done at half its budget (20·50 / (20·50 + 100·50) = 1/6 at episode
    /// 50; hand values below).
    #[test]
    fn a_run_s_cost_follows_its_episode_lengths() {
        let cost = RunCost {
            total_s: 60.0,
            curve: vec![(0.0, 0.0), (50.0, 1.0 / 6.0), (100.0, 1.0)],
            source: Source::Committed,
        };
        assert!((cost.fraction_at(50.0) - 1.0 / 6.0).abs() < 1e-15);
        assert!((cost.fraction_at(75.0) - (1.0 / 6.0 + 0.5 * 5.0 / 6.0)).abs() < 1e-15);
        assert_eq!(cost.fraction_at(200.0), 1.0);
        assert!((cost.units_at(1.0 / 6.0) - 50.0).abs() < 1e-12);
        // Half done by episodes, measured 20 s: the machine runs 20 / (60/6) = 2× the committed time; the 50 s of
        // committed cost left take 100 s here, where a linear reading (20 s per half) would say 20 s.
        let eta = eta_seconds(&[status(cost, 50.0, 20.0, true)], 1).unwrap();
        assert!((eta - 100.0).abs() < 1e-9, "{eta}");
    }

    /// Two workers, costs 4 (running, 1 left), then 3, 3, 2 queued: worker A frees at 1 and takes 3 (→ 4), worker
    /// B takes 3 (→ 3), then the 2 goes to B (→ 5). By hand: 5.
    #[test]
    fn the_schedule_replays_the_pool() {
        assert_eq!(list_schedule(&[1.0], &[3.0, 3.0, 2.0], 2), 5.0);
        assert_eq!(list_schedule(&[], &[], 2), 0.0);
        // One job: everything in sequence.
        assert_eq!(list_schedule(&[1.0], &[3.0, 3.0, 2.0], 1), 9.0);
    }

    /// A class measured in this process sets the rate of its fallback runs; a class not measured yet takes its prior
    /// cost times the measured scale. Hand values as in the comments.
    #[test]
    fn fallback_runs_use_their_class_s_measured_rate() {
        // Measured: 100 of 1,000 units of a 1,000 s-prior run in 50 s → scale 50 / 100 = 0.5, class rate 0.5 s/unit.
        let measured = status(RunCost::prior(1e6, 1000), 100.0, 50.0, true);
        // Its own 900 units left × 0.5 s = 450 s; same class, 1,000 units × 0.5 s = 500 s; other class, prior
        // 2,000 s × scale 0.5 = 1,000 s.
        let same = status(RunCost::prior(1e6, 1000), 0.0, 0.0, false);
        let other = RunStatus {
            class: "d".into(),
            ..status(RunCost::prior(2e6, 1000), 0.0, 0.0, false)
        };
        let eta = eta_seconds(&[measured, same, other], 1).unwrap();
        assert!((eta - (450.0 + 500.0 + 1000.0)).abs() < 1e-9, "{eta}");
        assert_eq!(
            eta_seconds(&[status(RunCost::prior(1e6, 10), 0.0, 0.0, false)], 1),
            None
        );
    }
    /// A machine's slowdown against the committed one, by task.
    type Factor<'a> = &'a dyn Fn(&str) -> f64;

    /// One run of a replayed grid: its plan, its cost as the estimator knows it, and how long it really takes.
    struct Replayed {
        plan: crate::progress::RunPlan,
        cost: RunCost,
        seconds: f64,
    }

    /// The committed grid of `profile` (its tasks × algorithms × `seeds`, baselines after the algorithms, in
    /// `reproduce`'s order), each run taking its committed CPU time × its task's machine factor.
    fn committed_grid(profile: &str, seeds: &[u64], factor: Factor<'_>) -> Vec<Replayed> {
        let root = crate::committed::default_root();
        let tasks: Vec<String> = crate::grid::PAPER_TASKS
            .iter()
            .map(|s| (*s).to_owned())
            .collect();
        let algos: Vec<String> = crate::grid::PAPER_ALGOS
            .iter()
            .chain(crate::grid::BASELINES.iter())
            .map(|s| (*s).to_owned())
            .collect();
        crate::grid::enumerate(profile, &tasks, &algos, seeds)
            .into_iter()
            .map(|key| {
                let path = key.dir(&root).join(runs::record::RECORD_FILE);
                let record = runs::RunRecord::read(&path).expect("a committed record");
                let learner = record.config_toml.is_some();
                let budget = if learner {
                    record.info.train_episodes.expect("episodes")
                } else {
                    u64::from(record.eval.as_ref().expect("eval").episodes)
                };
                let plan = crate::progress::RunPlan {
                    label: key.to_string(),
                    task: key.task.clone(),
                    unit: BudgetUnit::Episodes,
                    budget,
                    episode_cap: u64::from(record.info.episode_cap.unwrap_or(1)),
                    learner,
                };
                let cost =
                    RunCost::from_record(&record, plan.unit, budget, learner, Source::Committed)
                        .expect("CPU time recorded");
                let seconds = cost.total_s() * factor(&key.task);
                Replayed {
                    plan,
                    cost,
                    seconds,
                }
            })
            .collect()
    }

    /// Replays `grid` through the pool on `jobs` workers and the progress tracker, one progress line every 30 s of
    /// simulated time; returns the largest |ETA − remaining| / remaining from the first sixth of the grid on, and
    /// the grid's simulated length. A running run reports whole episodes, each when its cost curve says it ends.
    fn replay(grid: &[Replayed], jobs: usize) -> (f64, f64) {
        let mut free = vec![0.0_f64; jobs];
        let mut spans = Vec::new();
        for run in grid {
            let (w, start) = free
                .iter()
                .copied()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("a worker");
            free[w] = start + run.seconds;
            spans.push((start, start + run.seconds));
        }
        let total = free.iter().copied().fold(0.0, f64::max);
        let report = |episodes: u64, elapsed_s: f64| agents::run::Progress {
            updates: episodes,
            episodes,
            env_steps: 0,
            fraction: 0.0,
            last_return: None,
            elapsed_s,
            restored_episodes: 0,
            restored_env_steps: 0,
            outputs_reach: None,
        };
        let mut worst: f64 = 0.0;
        let mut t = 30.0;
        while t < total {
            let mut tracker = crate::progress::Tracker::new(
                grid.iter().map(|r| r.plan.clone()).collect(),
                0,
                jobs,
                false,
            );
            tracker.set_costs(grid.iter().map(|r| r.cost.clone()).collect());
            for (i, (run, &(start, end))) in grid.iter().zip(&spans).enumerate() {
                if start > t {
                    continue;
                }
                tracker.start(i);
                if end <= t {
                    if run.plan.learner {
                        tracker.update(i, &report(run.plan.budget, run.seconds));
                    }
                    tracker.finish(i, true, run.seconds);
                } else if run.plan.learner {
                    let done = run.cost.units_at((t - start) / run.seconds).floor();
                    let at = run.cost.fraction_at(done) * run.seconds;
                    if done > 0.0 && at > 0.0 {
                        tracker.update(i, &report(done as u64, at));
                    }
                }
            }
            if t >= total / 6.0 {
                let eta = tracker
                    .snapshot(t)
                    .eta_s
                    .expect("measured by the first sixth");
                let remaining = total - t;
                worst = worst.max((eta - remaining).abs() / remaining);
            }
            t += 30.0;
        }
        (worst, total)
    }

    /// The requirement, replayed on the committed records: a machine 3.2× slower than the one that made
    /// them (and, harder, one whose slowdown varies by task from 2.8× to 3.5×, since physics and the learner need
    /// not slow down alike) runs `--quick` and the default `paper` grid on two jobs; every ETA printed from the first
    /// sixth of the grid on is within 30 % of the time the grid then takes. Measured worst errors are printed
    /// (`--nocapture`): 0.0 % and 14.1 % for quick, 0.1 % and 15.2 % for paper.
    #[test]
    fn eta_from_the_committed_costs_is_within_30_percent_from_the_first_sixth_on() {
        let uniform = |_: &str| 3.2;
        let by_task = |task: &str| match task {
            "swimmer" => 3.2,
            "reacher" => 3.0,
            "hopper" => 3.4,
            "walker2d" => 2.9,
            "ant" => 3.5,
            _ => 2.8,
        };
        let factors: [(&str, Factor<'_>); 2] = [("uniform 3.2x", &uniform), ("by task", &by_task)];
        for (profile, seeds) in [("quick", &[0][..]), ("paper", &[0, 1, 2, 3][..])] {
            for (name, factor) in factors {
                let grid = committed_grid(profile, seeds, factor);
                let (worst, total) = replay(&grid, 2);
                eprintln!(
                    "replay {profile} ({} runs, {name}, --jobs 2): grid {}, worst ETA error from T/6 on {:.1} %",
                    grid.len(),
                    crate::progress::format_duration(total),
                    worst * 100.0
                );
                assert!(worst <= 0.30, "{profile} {name}: worst ETA error {worst}");
            }
        }
    }
}
