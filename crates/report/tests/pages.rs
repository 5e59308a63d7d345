//! The page builders' public pieces: the shared table renderer, the answer page's normaliser, stats.csv's p-values,
//! Figures 2–3's grids and maxima, and the run-log CSV parsers with their error positions.

use std::path::Path;

mod common;

use report::answer::{BaselineScore, Normaliser, PairTest};
use report::kl_figures::{PANELS, PanelGrid, maxima_markdown};
use report::load::{EpisodeRow, parse_episodes, parse_metrics};
use report::significance::p_value_csv;
use report::tabular::Table;

#[test]
fn tables_render_as_markdown_and_csv() {
    let mut t = Table::new(["a", "b"]);
    assert!(t.is_empty());
    t.push(["1".into(), "x | y".into()]);
    t.push(["".into(), "q,\"r\"".into()]);
    // A `|` in a cell is escaped; an empty cell stays empty.
    assert_eq!(
        t.markdown(),
        "| a | b |\n|---|---|\n| 1 | x \\| y |\n|  | q,\"r\" |\n"
    );
    // Only the field holding a comma and quotes is quoted (quotes doubled); `\n` ends every line.
    assert_eq!(t.csv(), "a,b\n1,x | y\n,\"q,\"\"r\"\"\"\n");
    assert_eq!(t.header(), &["a".to_string(), "b".to_string()]);
    assert_eq!(t.rows().len(), 2);
}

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
    // The floor scales with the scores: 0.009 and 0.01 are 0.001 apart, ten times 1 % of 0.01, so they are a range
    // (a fixed floor of 1 would leave them out). A range exactly at the floor is kept, since the test is
    // range < floor: 99 and 100 are 1 apart, and 1 % of 100 rounds to exactly 1.0.
    let n = Normaliser::from_baselines(exact(0.009), exact(0.01));
    assert!(matches!(n, Normaliser::Range { .. }), "{n:?}");
    let n = Normaliser::from_baselines(exact(99.0), exact(100.0));
    assert_eq!(
        n,
        Normaliser::Range {
            lower: 99.0,
            upper: 100.0
        }
    );
}

#[test]
fn a_pair_has_a_direction_only_below_alpha_and_with_a_non_zero_difference() {
    let pair = |p: f64, mean_difference: f64| PairTest {
        cim: "ppo-cim".into(),
        reference: "ppo-kl".into(),
        test: Ok(stats::Welch {
            t: 3.0,
            df: 6.0,
            p,
            mean_difference,
        }),
    };
    assert_eq!(pair(0.01, 3.0).significant_direction(), Some(true));
    assert_eq!(pair(0.01, -3.0).significant_direction(), Some(false));
    // α = 0.05 itself is not significant (the test is strict, as in stats.md and verdicts.md).
    assert_eq!(
        pair(report::significance::ALPHA, 3.0).significant_direction(),
        None
    );
    assert_eq!(pair(0.01, 0.0).significant_direction(), None);
    let untested = PairTest {
        test: Err(stats::StatsError::NotEnoughSamples {
            group: "first",
            n: 1,
            needed: 2,
        }),
        ..pair(0.01, 3.0)
    };
    assert_eq!(untested.significant_direction(), None);
}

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

/// KL(N(μ1, σ1²) ‖ N(μ2, σ2²)) in closed form, written out independently of `divergence`.
fn kl_closed(mu1: f64, s1: f64, mu2: f64, s2: f64) -> f64 {
    (s2 / s1).ln() + (s1 * s1 + (mu1 - mu2).powi(2)) / (2.0 * s2 * s2) - 0.5
}

#[test]
fn grid_matches_closed_form_and_the_corner_maxima() {
    for panel in PANELS {
        let grid = PanelGrid::compute(panel, 7).unwrap();
        for (j, &s2) in grid.sigmas.iter().enumerate() {
            for (i, &s1) in grid.sigmas.iter().enumerate() {
                let forward = kl_closed(panel.mu1, s1, panel.mu2, s2);
                let backward = kl_closed(panel.mu2, s2, panel.mu1, s1);
                // Relative 1e-12: the closed form and the library agree to rounding.
                let tol = 1e-12 * forward.abs().max(1.0);
                assert!((grid.kl[j * 7 + i] - forward).abs() < tol);
                assert!((grid.delta[j * 7 + i] - (forward - backward)).abs() < tol * 2.0);
            }
        }
        let max = grid.max_kl();
        assert_eq!((max.sigma1, max.sigma2), (panel.sigma.1, panel.sigma.0));
    }
    // Panel (d) maximum by hand: ln(0.01) + (1 + 1)/(2·10⁻⁴) − ½ = 9994.89483...
    let d = PanelGrid::compute(PANELS[3], 2).unwrap();
    assert!((d.max_kl().value - (0.01f64.ln() + 1e4 - 0.5)).abs() < 1e-9);
    // Panel (a) has equal means: ΔD_KL is antisymmetric under σ1 ↔ σ2.
    let a = PanelGrid::compute(PANELS[0], 5).unwrap();
    assert!((a.delta[1] + a.delta[5]).abs() < 1e-12);
}

#[test]
fn maxima_verdicts_state_the_papers_numbers() {
    let grids: Vec<PanelGrid> = PANELS
        .iter()
        .map(|&p| PanelGrid::compute(p, 3).unwrap())
        .collect();
    let md = maxima_markdown(&grids);
    // (b): ln(0.1) + 0.02/0.0002 − ½ = 97.197; (d) 9994.9: both within half a decade of 80, 10^4.
    assert!(md.contains("97.20 → 9994.9"), "{md}");
    assert!(md.contains("**Holds** (same order"), "{md}");
    // The table goes through the shared renderer: header, separator, one row per panel.
    assert!(md.contains("| Panel | μ1 | μ2 | σ range |"), "{md}");
    assert!(
        md.contains("|---|---|---|---|---|---|---|\n| (a) |"),
        "{md}"
    );
}

#[test]
fn csv_errors_name_line_column_and_field() {
    let path = Path::new("x/episodes.csv");
    let text = "episode,env_steps,return,length,terminated\n0,10,1.5,10,false\n1,20,abc,10,true\n";
    let err = parse_episodes(path, text).unwrap_err().to_string();
    assert!(
        err.contains("x/episodes.csv:3: column 3 (`return`)"),
        "{err}"
    );
    let short = "episode,env_steps,return,length,terminated\n0,10,1.5\n";
    let err = parse_episodes(path, short).unwrap_err().to_string();
    assert!(err.contains(":2:") && err.contains("3 fields"), "{err}");
    let err = parse_episodes(path, "ep,return\n").unwrap_err().to_string();
    assert!(err.contains("no column `episode`"), "{err}");
    let nan = "episode,return\n0,NaN\n";
    assert!(parse_episodes(path, nan).is_err());
}

#[test]
fn csv_skips_blank_lines_but_counts_them_and_reads_quoted_fields() {
    let path = Path::new("e.csv");
    let text = "\nepisode, return\n\n0, 1.5\n   \n1,\"2.5\"\n2,x\n";
    let err = parse_episodes(path, text).unwrap_err().to_string();
    // Line 7 of the file, although the fourth non-blank one.
    assert!(err.contains("e.csv:7: column 2 (`return`)"), "{err}");
    let rows = parse_episodes(path, &text.replace("2,x\n", "")).unwrap();
    assert_eq!(
        rows,
        [
            EpisodeRow {
                episode: 0,
                episode_return: 1.5
            },
            EpisodeRow {
                episode: 1,
                episode_return: 2.5
            }
        ]
    );
}

#[test]
fn metrics_allow_empty_optional_fields() {
    let text = "update,surrogate,delta_kl,beta\n0,0.5,,1\n1,,0.01,\n";
    let rows = parse_metrics(Path::new("m.csv"), text).unwrap();
    assert_eq!(rows[0].delta_kl, None);
    assert_eq!(rows[1].surrogate, None);
    assert_eq!(rows[1].delta_kl, Some(0.01));
}

/// Four seeds around `centre`, spread ±0.15: two cells 10 apart differ at p far below 0.05, cells 0.1 apart do not.
fn seeds_around(task: &str, algo: &str, centre: f64) -> Vec<report::load::Run> {
    [-0.15, -0.05, 0.05, 0.15]
        .iter()
        .enumerate()
        .map(|(seed, d)| common::finished_run(task, algo, seed as u64, centre + d, 1.0))
        .collect()
}

/// `seeds_around` for each (algorithm, centre) of one task.
fn task_cells(task: &str, centres: &[(&str, f64)]) -> Vec<report::load::Run> {
    centres
        .iter()
        .flat_map(|(algo, centre)| seeds_around(task, algo, *centre))
        .collect()
}

#[test]
fn per_task_answers_cover_each_outcome() {
    use report::answer::{TaskOutcome, per_task};
    let mut runs = Vec::new();
    // Hopper: PPO-CIM-2 is 10 above PPO-KL (significant) and level with PPO-Clip → yes, one win.
    runs.extend(task_cells(
        "hopper",
        &[
            ("ppo-kl", 100.0),
            ("ppo-clip", 110.0),
            ("ppo-cim", 100.0),
            ("ppo-cim-1", 100.0),
            ("ppo-cim-2", 110.05),
        ],
    ));
    // Walker2d: every CIM variant 50 below both references → no, all six comparisons significantly worse.
    runs.extend(task_cells(
        "walker2d",
        &[
            ("ppo-kl", 100.0),
            ("ppo-clip", 100.0),
            ("ppo-cim", 50.0),
            ("ppo-cim-1", 50.0),
            ("ppo-cim-2", 50.0),
        ],
    ));
    // Ant: level everywhere but PPO-CIM, 10 below → no, two of six significantly worse.
    runs.extend(task_cells(
        "ant",
        &[
            ("ppo-kl", 100.0),
            ("ppo-clip", 100.0),
            ("ppo-cim", 90.0),
            ("ppo-cim-1", 100.05),
            ("ppo-cim-2", 99.95),
        ],
    ));
    // HalfCheetah: PPO-CIM-1 has one seed → not testable, even though the others differ.
    runs.extend(task_cells(
        "halfcheetah",
        &[
            ("ppo-kl", 100.0),
            ("ppo-clip", 100.0),
            ("ppo-cim", 200.0),
            ("ppo-cim-2", 100.0),
        ],
    ));
    runs.push(common::finished_run(
        "halfcheetah",
        "ppo-cim-1",
        0,
        100.0,
        1.0,
    ));
    // Pusher: only baselines, so no answer.
    runs.push(common::finished_run("pusher", "random", 0, -150.0, 5.0));
    runs.sort_by(|a, b| a.key.cmp(&b.key));

    let cells = report::table::Cells::from_runs(runs.iter());
    let answers = per_task(&cells);
    let got: Vec<(&str, TaskOutcome, usize, usize)> = answers
        .iter()
        .map(|a| (a.task.as_str(), a.outcome, a.wins().count(), a.losses()))
        .collect();
    assert_eq!(
        got,
        [
            ("hopper", TaskOutcome::Yes, 1, 2),
            ("walker2d", TaskOutcome::AllWorse, 0, 6),
            ("ant", TaskOutcome::No, 0, 2),
            ("halfcheetah", TaskOutcome::NotTestable, 2, 0),
        ]
    );
    let win = answers[0].wins().next().unwrap();
    assert_eq!(
        (win.cim.as_str(), win.reference.as_str()),
        ("ppo-cim-2", "ppo-kl")
    );

    // The chance rate counts only comparisons that have a test: 6 on each of Hopper, Walker2d and Ant, 4 on
    // HalfCheetah (PPO-CIM-1's two have none), so 22 of the 24 pairs, and 22 × 0.025 = 0.55 expected by chance.
    let bootstrap = stats::Bootstrap::new(100, 0.95, 0).unwrap();
    let stats = report::answer::compute(&cells, &bootstrap);
    let page = report::answer::markdown("modern", &cells, &stats, &bootstrap, Path::new("."), None);
    assert!(
        page.contains("about 0.6 of these 22 tested comparisons"),
        "{page}"
    );
}

#[test]
fn a_suite_beyond_the_papers_tasks_also_aggregates_the_six_alone() {
    use report::answer::{compute, csv};
    let mut runs = Vec::new();
    // Hopper (a paper task) and HalfCheetah (not one), each with both baselines 0 and 100 apart.
    for task in ["hopper", "halfcheetah"] {
        runs.push(common::finished_run(task, "random", 0, 0.0, 1.0));
        runs.push(common::finished_run(task, "zero", 0, 100.0, 1.0));
    }
    // PPO-KL scores 1 baseline range on Hopper and 3 on HalfCheetah; PPO-CIM half of that.
    runs.extend(seeds_around("hopper", "ppo-kl", 100.0));
    runs.extend(seeds_around("halfcheetah", "ppo-kl", 300.0));
    runs.extend(seeds_around("hopper", "ppo-cim", 50.0));
    runs.extend(seeds_around("halfcheetah", "ppo-cim", 150.0));
    runs.sort_by(|a, b| a.key.cmp(&b.key));
    let cells = report::table::Cells::from_runs(runs.iter());
    let bootstrap = stats::Bootstrap::new(200, 0.95, 0).unwrap();

    let suite = compute(&cells, &bootstrap);
    let kl = |scores: &[report::answer::NormalisedScores]| {
        let s = scores.iter().find(|s| s.algo == "ppo-kl").unwrap();
        (s.per_task.len(), s.mean)
    };
    // Both tasks pooled: mean of 1.0 ± 0.0015 and 3.0 ± 0.0015 is 2 (tolerance: float rounding only).
    let (tasks, mean) = kl(&suite.scores);
    assert_eq!(tasks, 2);
    assert!((mean - 2.0).abs() < 1e-12, "{mean}");
    let six = suite
        .paper_tasks
        .as_ref()
        .expect("HalfCheetah is beyond the paper's six");
    let (tasks, mean) = kl(&six.scores);
    assert_eq!(tasks, 1);
    assert!((mean - 1.0).abs() < 1e-12, "{mean}");
    let improvement = six
        .improvements
        .iter()
        .find(|i| i.x == "ppo-cim" && i.y == "ppo-kl");
    assert_eq!(improvement.map(|i| i.tasks), Some(1));
    let text = csv(&suite);
    assert!(text.contains("\niqm_normalised,ppo-kl,,2,"), "{text}");
    assert!(
        text.contains("\niqm_normalised_paper_tasks,ppo-kl,,1,"),
        "{text}"
    );
    assert!(
        text.contains("\nprobability_of_improvement_paper_tasks,ppo-cim,ppo-kl,1,"),
        "{text}"
    );

    // Scaled to the best: PPO-KL leads both tasks, so its runs sit at 1 ± 0.0015 (HalfCheetah's at 1 ± 0.0005)
    // and PPO-CIM's at 0.5; the mean over seeds is exactly the anchor (tolerance: float rounding).
    let best = |algo: &str| {
        suite
            .best_scaled
            .iter()
            .find(|s| s.algo == algo)
            .unwrap()
            .mean
    };
    assert!((best("ppo-kl") - 1.0).abs() < 1e-12);
    assert!((best("ppo-cim") - 0.5).abs() < 1e-12);
    assert!(
        text.contains("\niqm_normalised_best_scaled,ppo-cim,,2,"),
        "{text}"
    );

    // The paper's tasks alone: no second aggregate.
    let hopper_only = cells.only_tasks(|t| t == "hopper");
    assert_eq!(hopper_only.tasks, ["hopper"]);
    assert!(compute(&hopper_only, &bootstrap).paper_tasks.is_none());
}

#[test]
fn best_scaling_leaves_out_a_task_no_algorithm_lifts_above_its_worse_baseline() {
    use report::answer::{Normaliser, best_normalisers, compute};
    let mut runs = vec![
        common::finished_run("pusher", "random", 0, -150.0, 5.0),
        common::finished_run("pusher", "zero", 0, -100.0, 5.0),
    ];
    // Every trained mean is below the worse baseline (−150): nothing to scale to.
    runs.extend(seeds_around("pusher", "ppo-clip", -160.0));
    let cells = report::table::Cells::from_runs(runs.iter());
    let bootstrap = stats::Bootstrap::new(100, 0.95, 0).unwrap();
    let a = compute(&cells, &bootstrap);
    let scaled = best_normalisers(&cells, &a.normalisers);
    match &scaled[0].normaliser {
        Normaliser::Degenerate(why) => {
            assert!(why.starts_with("no algorithm's mean is above"), "{why}")
        }
        other => panic!("expected the task left out, got {other:?}"),
    }
    assert!(a.best_scaled.is_empty());
    // With PPO-KL above it, the scale runs from −150 to PPO-KL's mean over seeds, −50 (tolerance: the rounding of
    // a four-term mean).
    runs.extend(seeds_around("pusher", "ppo-kl", -50.0));
    runs.sort_by(|a, b| a.key.cmp(&b.key));
    let cells = report::table::Cells::from_runs(runs.iter());
    let scaled = best_normalisers(&cells, &compute(&cells, &bootstrap).normalisers);
    match scaled[0].normaliser {
        Normaliser::Range { lower, upper } => {
            assert_eq!(lower, -150.0);
            assert!((upper + 50.0).abs() < 1e-12, "{upper}");
        }
        ref other => panic!("expected a range, got {other:?}"),
    }
    // A best mean exactly at the floor above the worse baseline is kept, since the test is best − lower < floor:
    // 100 − 99 = 1, and 1 % of 100 rounds to exactly 1.0.
    let at_floor = report::answer::TaskNormaliser {
        task: "pusher".into(),
        random: Some(99.0),
        zero: Some(99.5),
        normaliser: Normaliser::Degenerate("not read".into()),
    };
    let best = [common::finished_run("pusher", "ppo-kl", 0, 100.0, 1.0)];
    let cells = report::table::Cells::from_runs(best.iter());
    assert_eq!(
        best_normalisers(&cells, &[at_floor])[0].normaliser,
        Normaliser::Range {
            lower: 99.0,
            upper: 100.0
        }
    );
}

/// P(X > Y) pools only the tasks where both X and Y have finished runs: a task with runs of the CIM variant alone
/// (here Pusher) is not one of them.
#[test]
fn improvements_count_only_tasks_where_both_sides_have_runs() {
    let mut runs = Vec::new();
    runs.extend(seeds_around("hopper", "ppo-kl", 100.0));
    runs.extend(seeds_around("hopper", "ppo-cim", 50.0));
    runs.extend(seeds_around("pusher", "ppo-cim", -50.0));
    runs.sort_by(|a, b| a.key.cmp(&b.key));
    let cells = report::table::Cells::from_runs(runs.iter());
    let bootstrap = stats::Bootstrap::new(100, 0.95, 0).unwrap();
    let a = report::answer::compute(&cells, &bootstrap);
    let cim_over_kl = a
        .improvements
        .iter()
        .find(|i| i.x == "ppo-cim" && i.y == "ppo-kl")
        .unwrap();
    assert_eq!(cim_over_kl.tasks, 1);
    // Every Hopper seed of PPO-CIM is below every seed of PPO-KL.
    assert_eq!(cim_over_kl.interval.as_ref().unwrap().estimate, 0.0);
    let cim1_over_kl = a
        .improvements
        .iter()
        .find(|i| i.x == "ppo-cim-1" && i.y == "ppo-kl")
        .unwrap();
    assert_eq!(
        (cim1_over_kl.tasks, cim1_over_kl.interval.is_none()),
        (0, true)
    );
}

#[test]
fn a_task_missing_seeds_of_some_algorithm_stays_out_of_the_aggregates() {
    use report::answer::{compute, incomplete_tasks};
    let mut runs = Vec::new();
    for task in ["hopper", "humanoidstandup"] {
        runs.push(common::finished_run(task, "random", 0, 0.0, 1.0));
        runs.push(common::finished_run(task, "zero", 0, 100.0, 1.0));
    }
    runs.extend(seeds_around("hopper", "ppo-kl", 100.0));
    runs.extend(seeds_around("hopper", "ppo-cim", 50.0));
    // HumanoidStandup under way: PPO-KL's first seed only, PPO-CIM not started.
    runs.push(common::finished_run(
        "humanoidstandup",
        "ppo-kl",
        0,
        5000.0,
        1.0,
    ));
    runs.sort_by(|a, b| a.key.cmp(&b.key));
    let cells = report::table::Cells::from_runs(runs.iter());
    assert_eq!(
        incomplete_tasks(&cells),
        [(
            "humanoidstandup".to_string(),
            "PPO-KL 1 of 4, PPO-CIM 0 of 4".to_string()
        )]
    );
    let a = compute(&cells, &stats::Bootstrap::new(100, 0.95, 0).unwrap());
    // Only Hopper is aggregated: PPO-KL's normalised mean is 1 (tolerance: float rounding), not pulled up by 50.
    let kl = a.scores.iter().find(|s| s.algo == "ppo-kl").unwrap();
    assert_eq!(kl.per_task.len(), 1);
    assert!((kl.mean - 1.0).abs() < 1e-12, "{}", kl.mean);
    assert!(a.best_scaled.iter().all(|s| s.per_task.len() == 1));
    assert!(a.improvements.iter().all(|i| i.tasks <= 1));
    // The normalisers and the per-task answers still show it.
    assert_eq!(a.normalisers.len(), 2);
    assert_eq!(a.per_task.len(), 2);
}

/// One seed per cell (the `quick` grid's shape): no pair has a test, and the page says so instead of a chance rate
/// over zero comparisons.
#[test]
fn a_grid_of_single_seeds_states_that_nothing_was_tested() {
    let mut runs: Vec<report::load::Run> =
        ["ppo-kl", "ppo-clip", "ppo-cim", "ppo-cim-1", "ppo-cim-2"]
            .iter()
            .map(|algo| common::finished_run("hopper", algo, 0, 100.0, 1.0))
            .collect();
    runs.sort_by(|a, b| a.key.cmp(&b.key));
    let cells = report::table::Cells::from_runs(runs.iter());
    let bootstrap = stats::Bootstrap::new(100, 0.95, 0).unwrap();
    let stats = report::answer::compute(&cells, &bootstrap);
    let page = report::answer::markdown("quick", &cells, &stats, &bootstrap, Path::new("."), None);
    assert!(
        page.contains("No comparison could be tested") && !page.contains("tested comparisons"),
        "{page}"
    );
}
