//! Evaluation in both modes and run records, on short Pendulum runs (well under a second each in release mode).

use std::path::{Path, PathBuf};

use agents::config::{Algo, Config};
use agents::run::{self, files};
use runs::EvalResult;
use runs::record::{RECORD_FILE, RunRecord};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("agents-records-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn config(profile: &str, algo: Algo, sets: &[(&str, &str)]) -> Config {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    run::resolve_config(profile, "pendulum", algo, 3, None, &sets).unwrap()
}

fn eval_json(dir: &Path) -> EvalResult {
    runs::read_json(&dir.join(files::EVAL)).unwrap()
}

/// The Table-3 mode of eval.json is what the code before evaluation in both modes wrote, to the last bit.
///
/// Expected returns: `cargo xtask train` built from main at a10c067 (single-mode evaluation), with exactly these
/// arguments (`--task pendulum --seed 3`, the `--set`s below), eval.json's `returns` printed by serde_json. Tolerance:
/// none (bit-identical).
#[test]
fn the_table3_mode_is_unchanged_and_the_other_mode_is_added() {
    let det = tmp("det");
    let cfg = config(
        "paper",
        Algo::PPO_KL,
        &[("run.budget", "30"), ("eval.episodes", "5")],
    );
    run::train(&cfg, &det, |_| {}).unwrap();
    let eval = eval_json(&det);
    assert!(eval.deterministic);
    assert_eq!(
        eval.returns,
        [
            -868.7538617575354,
            -880.9805060861548,
            -869.0512741918491,
            -838.4801629842563,
            -979.9140335084599
        ]
    );
    let other = eval.other_mode.as_deref().expect("the stochastic mode");
    assert!(!other.deterministic && other.other_mode.is_none());
    assert_eq!(other.returns.len(), 5);
    assert_ne!(other.returns, eval.returns);
    for mode in [&eval, other] {
        let s = mode.saturated.expect("saturation recorded");
        assert!((0.0..=1.0).contains(&s), "{s}");
    }
    assert_eq!(eval.mode(false), Some(other));
    // Re-evaluating from the final checkpoint gives the same file content.
    assert_eq!(run::evaluate_run_both(&det, None).unwrap(), eval);

    // A profile whose Table 3 samples actions keeps its stochastic returns (same streams as before).
    let sto = tmp("sto");
    let cfg = config(
        "modern",
        Algo::PPO_CLIP,
        &[
            ("run.budget", "4000"),
            ("eval.episodes", "5"),
            ("eval.deterministic", "false"),
        ],
    );
    run::train(&cfg, &sto, |_| {}).unwrap();
    let eval = eval_json(&sto);
    assert!(!eval.deterministic);
    assert_eq!(
        eval.returns,
        [
            -1481.8152637663195,
            -1193.5888051677523,
            -1671.7617131631123,
            -964.7707742217851,
            -971.3460729729837
        ]
    );
    assert!(eval.mode(true).is_some_and(|d| d.deterministic));
    std::fs::remove_dir_all(&det).unwrap();
    std::fs::remove_dir_all(&sto).unwrap();
}

#[test]
fn a_record_round_trips_and_matches_its_raw_folder() {
    let dir = tmp("record");
    let cfg = config(
        "paper",
        Algo::PPO_CIM_2,
        &[("run.budget", "450"), ("eval.episodes", "3")],
    );
    run::train(&cfg, &dir, |_| {}).unwrap();
    let path = dir.join(RECORD_FILE);
    let stored = RunRecord::read(&path).unwrap();
    let rebuilt = RunRecord::from_run_dir(&dir, None).unwrap();
    assert_eq!(
        stored, rebuilt,
        "the record written by training is the folder's record"
    );
    assert_eq!(stored.disagreement(&rebuilt), None);
    // Round trip through the file, exactly (float_roundtrip).
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(stored.to_json(), text);
    // 450 episodes → 3 per bin, 150 bins; the eval and config come along.
    let episodes = stored.episodes.as_ref().unwrap();
    assert_eq!((episodes.rows, episodes.width), (450, 3));
    assert_eq!(episodes.columns["return"].mean.len(), 150);
    assert_eq!(stored.eval, Some(eval_json(&dir)));
    assert!(stored.config_toml.as_deref().unwrap().contains("[facts]"));
    let metrics = stored.metrics.as_ref().unwrap();
    for column in [
        "kl_old_new",
        "kl_new_old",
        "delta_kl",
        "delta_kl_share",
        "theorem1_bound",
    ] {
        assert!(metrics.columns.contains_key(column), "{column}");
    }
    assert!(metrics.columns.contains_key("alpha") && !metrics.columns.contains_key("beta"));

    // A changed result is a named disagreement, down to the episode: a change in the last bit of one return leaves
    // the printed means equal, so the message names the episode and both values.
    let mut changed = stored.clone();
    let first = &mut changed.eval.as_mut().unwrap().returns[0];
    let (was, now) = (*first, f64::from_bits(first.to_bits() + 1));
    *first = now;
    let what = changed.disagreement(&stored).unwrap();
    assert!(
        what.contains("evaluation")
            && what.contains(&format!("episode 0 returned {now:?} vs {was:?}")),
        "{what}"
    );
    let mut other_config = stored.clone();
    other_config.config_toml = Some(
        other_config
            .config_toml
            .unwrap()
            .replace("episodes = 3", "episodes = 4"),
    );
    assert!(
        other_config
            .disagreement(&stored)
            .unwrap()
            .contains("eval.episodes"),
    );

    // Not a record, or a newer version: typed errors naming the file.
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{\"format\": \"x\", \"version\": 1}").unwrap();
    let err = RunRecord::read(&bad).unwrap_err().to_string();
    assert!(
        err.contains("bad.json") && err.contains("not a run record"),
        "{err}"
    );
    let this_version = format!("\"version\":{}", runs::record::RECORD_VERSION);
    assert!(text.contains(&this_version), "the record names its version");
    std::fs::write(&bad, text.replacen(&this_version, "\"version\":99", 1)).unwrap();
    let err = RunRecord::read(&bad).unwrap_err().to_string();
    assert!(err.contains("version 99"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `evaluate_run_terms` (behind `cargo xtask eval --terms`) breaks every test episode of both modes down without
/// changing the evaluation: its returns are `evaluate_run_both`'s bit for bit, each episode's reward terms add up to
/// its return (tolerance 1e-9 relative: the env sums the terms in Gymnasium's order, the row in step order), and the
/// per-episode saturated shares average to the mode's `saturated` (every Pendulum episode has the same length).
#[test]
fn episode_terms_break_down_both_modes_without_changing_them() {
    let dir = tmp("terms");
    let cfg = config(
        "paper",
        Algo::PPO_CLIP,
        &[("run.budget", "20"), ("eval.episodes", "4")],
    );
    run::train(&cfg, &dir, |_| {}).unwrap();
    let (eval, terms) = run::evaluate_run_terms(&dir, None).unwrap();
    assert_eq!(eval, run::evaluate_run_both(&dir, None).unwrap());
    assert_eq!(terms.len(), 8);
    for mode in [&eval, eval.other_mode.as_deref().unwrap()] {
        let rows: Vec<_> = terms
            .iter()
            .filter(|t| t.deterministic == mode.deterministic)
            .collect();
        let returns: Vec<f64> = rows.iter().map(|t| t.ret).collect();
        assert_eq!(returns, mode.returns);
        for t in &rows {
            let sum = t.forward + t.healthy + t.other - t.ctrl_cost - t.contact_cost;
            assert!((sum - t.ret).abs() <= 1e-9 * t.ret.abs().max(1.0), "{t:?}");
            assert!(t.ctrl_cost > 0.0 && t.other < 0.0, "{t:?}");
            assert_eq!(t.length, cfg.run.episode_cap);
            assert!(t.truncated && !t.terminated && !t.unstable);
            assert_eq!(t.final_obs.len(), 3);
            assert!(t.sigma_mean.is_some_and(|s| s > 0.0));
        }
        let mean_saturated = rows.iter().map(|t| t.saturated).sum::<f64>() / rows.len() as f64;
        assert!((mean_saturated - mode.saturated.unwrap()).abs() < 1e-12);
    }
    // The first rows are the Table-3 mode's, in episode order.
    assert!(
        terms[..4]
            .iter()
            .all(|t| t.deterministic == eval.deterministic)
    );
    assert_eq!(
        terms[..4].iter().map(|t| t.episode).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );

    let csv = dir.join("terms.csv");
    agents::episode_terms::write_csv(&csv, &terms).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(agents::episode_terms::TERMS_HEADER));
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        first.len(),
        agents::episode_terms::TERMS_HEADER.split(',').count()
    );
    assert_eq!(first[2].parse::<f64>().unwrap(), terms[0].ret);
    assert_eq!(lines.count(), 7);
    std::fs::remove_dir_all(&dir).unwrap();
}
