//! The TensorBoard event file of a run against its `metrics.csv`, `episodes.csv` and `config.toml`: one event per
//! update at its env steps, every value the column the module docs name (compared bit for bit: the values are
//! `f64`s in the file and the CSVs hold them exactly), across a resume, and the switch that turns the files off.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use agents::config::{Algo, Config};
use agents::run::tensorboard::{TAGS, event_files};
use agents::run::{self, files};
use runs::{read_episodes, read_metrics};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("agents-tb-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn config(profile: &str, algo: Algo, sets: &[(&str, &str)]) -> Config {
    config_on("pendulum", profile, algo, sets)
}

fn config_on(task: &str, profile: &str, algo: Algo, sets: &[(&str, &str)]) -> Config {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    run::resolve_config(profile, task, algo, 0, None, &sets).unwrap()
}

/// The clock as Unix seconds, as event wall times hold it.
fn unix_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

/// A short `modern` run (six 256-step updates, a checkpoint every two) and a short `paper` one (six episodes).
fn short(profile: &str) -> Vec<(&'static str, &'static str)> {
    let mut sets = vec![("run.checkpoint_every", "2"), ("eval.episodes", "1")];
    match profile {
        "modern" => sets.extend([
            ("run.budget", "1536"),
            ("update.batch_size", "256"),
            ("update.minibatch_size", "64"),
        ]),
        "paper" => sets.push(("run.budget", "6")),
        other => panic!("no short run for {other}"),
    }
    sets
}

/// One summary event: its step, wall time and (tag, value) pairs.
type Point = (i64, f64, Vec<(String, f64)>);

/// The run folder's one event file, one [`Point`] per summary event, after checking the file-version event comes
/// first.
fn events(dir: &Path) -> Vec<Point> {
    let found = event_files(dir).unwrap();
    assert_eq!(found.len(), 1, "{}: event files {found:?}", dir.display());
    let events = tfevents::read_events(&found[0]).unwrap();
    assert_eq!(
        events[0],
        tfevents::Event::file_version(events[0].wall_time)
    );
    events[1..]
        .iter()
        .map(|e| {
            let values = e
                .values()
                .iter()
                .map(|v| (v.tag.clone(), v.as_f64().expect("a scalar")))
                .collect();
            (e.step, e.wall_time, values)
        })
        .collect()
}

/// Checks every event against the CSVs, with the mapping written out here independently of the module's.
fn assert_events_match_logs(dir: &Path, config: &Config, act_dim: usize) {
    let rows = read_metrics(&dir.join(files::METRICS)).unwrap();
    let episodes = read_episodes(&dir.join(files::EPISODES)).unwrap();
    let events = events(dir);
    assert_eq!(events.len(), rows.len(), "one event per metrics row");
    let mut previous_episodes = 0;
    let mut previous_done = 0.0;
    let mut first_wall = None;
    for ((step, wall, values), row) in events.iter().zip(&rows) {
        let label = format!("{}: update {}", dir.display(), row.update);
        assert_eq!(*step, row.env_steps as i64, "{label}: step");
        // The event's wall time is the run's epoch plus the row's wall time: constant difference.
        let epoch = wall - row.wall_time_s;
        let first = *first_wall.get_or_insert(epoch);
        assert!((epoch - first).abs() < 1e-3, "{label}: wall time {wall}");
        let ended = &episodes[previous_episodes as usize..row.episodes as usize];
        let lr = if config.optim.anneal_lr {
            config.optim.actor_lr * (1.0 - previous_done / config.run.budget as f64)
        } else {
            config.optim.actor_lr
        };
        let mut expected: Vec<(&str, Option<f64>)> = vec![
            ("charts/episodic_return", row.mean_train_return),
            (
                "charts/episodic_length",
                (!ended.is_empty()).then(|| {
                    ended.iter().map(|e| f64::from(e.length)).sum::<f64>() / ended.len() as f64
                }),
            ),
            ("charts/SPS", Some(row.env_steps as f64 / row.wall_time_s)),
            ("charts/learning_rate", Some(f64::from(lr as f32))),
            ("losses/value_loss", Some(row.value_loss)),
            ("losses/policy_loss", Some(-row.surrogate)),
            ("losses/entropy", Some(row.entropy)),
            ("losses/approx_kl", Some(row.kl_old_new)),
            ("losses/clipfrac", Some(row.clip_fraction)),
            ("losses/explained_variance", Some(row.explained_variance)),
            ("ppo_cim/kl_old_new", Some(row.kl_old_new)),
            ("ppo_cim/kl_new_old", Some(row.kl_new_old)),
            ("ppo_cim/delta_kl", Some(row.delta_kl)),
            ("ppo_cim/theorem1_bound", Some(row.theorem1_bound)),
            ("ppo_cim/cim2_params", Some(row.cim2_params)),
            ("ppo_cim/cim2_outputs", Some(row.cim2_outputs)),
            ("ppo_cim/alpha", row.alpha),
            ("ppo_cim/beta", row.beta),
        ];
        expected.retain(|(_, v)| v.is_some());
        let got: Vec<(&str, f64)> = values
            .iter()
            .map(|(t, v)| (t.as_str(), *v))
            .filter(|(t, _)| *t != "ppo_cim/sigma")
            .collect();
        assert_eq!(got.len(), expected.len(), "{label}: tags {got:?}");
        for ((tag, v), (want_tag, want)) in got.iter().zip(&expected) {
            assert_eq!(tag, want_tag, "{label}");
            assert_eq!(
                v.to_bits(),
                want.unwrap().to_bits(),
                "{label}: {tag} = {v}, expected {want:?}"
            );
        }
        // σ, from the entropy of a diagonal Gaussian (Σ ln σ + n·½ ln 2πe): the geometric-mean σ, to rounding
        // (1e-12 relative: one exp and a few additions of values of order 1).
        let sigma = values.iter().find(|(t, _)| t == "ppo_cim/sigma").unwrap().1;
        let half_ln_2pi_e = 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln();
        let want = (row.entropy / act_dim as f64 - half_ln_2pi_e).exp();
        assert!(
            (sigma - want).abs() <= 1e-12 * want,
            "{label}: σ {sigma} vs {want}"
        );
        previous_episodes = row.episodes;
        previous_done = match config.run.budget_unit {
            agents::config::BudgetUnit::Episodes => row.episodes as f64,
            agents::config::BudgetUnit::EnvSteps => row.env_steps as f64,
        };
    }
    // Every tag of the module's list is one the test knows.
    assert_eq!(TAGS.len(), 19);
}

/// PPO-KL (β) and PPO-CIM (α) under `modern` (annealed learning rate, an env-step budget) and `paper` (an episode
/// budget): every event equals its metrics row.
#[test]
fn the_event_series_equal_metrics_csv() {
    for profile in ["modern", "paper"] {
        for algo in [Algo::PPO_KL, Algo::PPO_CIM] {
            let cfg = config(profile, algo, &short(profile));
            let dir = tmp(&format!("series-{profile}-{algo}"));
            run::train(&cfg, &dir, |_| {}).unwrap();
            assert_events_match_logs(&dir, &cfg, 1);
            let tags: Vec<String> = events(&dir)
                .iter()
                .flat_map(|(_, _, v)| v.iter().map(|(t, _)| t.clone()))
                .collect();
            let (kl, cim) = (algo == Algo::PPO_KL, algo == Algo::PPO_CIM);
            assert_eq!(
                tags.contains(&"ppo_cim/beta".to_owned()),
                kl,
                "{profile} {algo}"
            );
            assert_eq!(
                tags.contains(&"ppo_cim/alpha".to_owned()),
                cim,
                "{profile} {algo}"
            );
            std::fs::remove_dir_all(dir).unwrap();
        }
    }
}

/// σ is recovered from the entropy per action dimension, so a task of several actions tells it apart from the
/// entropy's total (cargo-mutants: `entropy / act_dim` as `entropy * act_dim` survived on Pendulum's one action),
/// and the events carry Unix wall times.
#[test]
fn sigma_per_action_dimension_and_unix_wall_times_on_hopper() {
    let cfg = config_on("hopper", "paper", Algo::PPO_CLIP, &short("paper"));
    let dir = tmp("sigma-hopper");
    let before = unix_now();
    run::train(&cfg, &dir, |_| {}).unwrap();
    assert_events_match_logs(&dir, &cfg, 3);
    // An event's wall time is a Unix time: the run's start plus its own wall time (cargo-mutants: a clock of 0
    // survived, since the other tests compare wall times only with each other). 1 s covers the clock's rounding.
    for (_, wall, _) in events(&dir) {
        assert!(
            wall >= before - 1.0 && wall <= before + 3600.0,
            "wall time {wall}, run started at {before}"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// Everything but the wall-clock values (the event's wall time and `charts/SPS`), per event.
fn events_without_wall_time(dir: &Path) -> Vec<(i64, Vec<(String, u64)>)> {
    events(dir)
        .into_iter()
        .map(|(step, _, values)| {
            let values = values
                .into_iter()
                .filter(|(t, _)| t != "charts/SPS")
                .map(|(t, v)| (t, v.to_bits()))
                .collect();
            (step, values)
        })
        .collect()
}

/// A crash one update past a checkpoint leaves an event beyond it; the resume rewrites the file from the cut-back
/// CSVs, so the finished folder holds one file with every update once, equal to the uninterrupted run's.
#[test]
fn a_resumed_run_holds_every_update_once() {
    let cfg = config("modern", Algo::PPO_CLIP, &short("modern"));
    let straight = tmp("straight");
    run::train(&cfg, &straight, |_| {}).unwrap();
    let resumed = tmp("resumed");
    let crashed = catch_unwind(AssertUnwindSafe(|| {
        run::train(&cfg, &resumed, |p| {
            if p.updates == 3 {
                panic!("simulated crash");
            }
        })
    }));
    assert!(crashed.is_err());
    // Three events were written, one past the checkpoint after update 2.
    assert_eq!(events(&resumed).len(), 3);
    run::train(&cfg, &resumed, |_| {}).unwrap();
    assert_events_match_logs(&resumed, &cfg, 1);
    // The rewritten events keep the clock: each at the run's start plus its row's wall time, so rising and none
    // after now (cargo-mutants: dating the start after the resume, `now + offset`, survived).
    let now = unix_now();
    let times: Vec<f64> = events(&resumed).iter().map(|e| e.1).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
    assert!(times.iter().all(|&t| t <= now), "{times:?} after {now}");
    let (a, b) = (
        events_without_wall_time(&straight),
        events_without_wall_time(&resumed),
    );
    assert_eq!(a.len(), 6);
    assert_eq!(a.len(), b.len());
    assert_eq!(a, b);
    for dir in [straight, resumed] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// `--set run.tensorboard=false` writes no event file and leaves `config.toml` as it is with them on; the switch is
/// no part of the run's identity, so a run stopped with them on resumes with them off (its file cut back to the
/// checkpoint, then left) and one stopped with them off resumes with them on (the file then holds every update).
#[test]
fn the_switch_turns_event_files_off_and_is_no_part_of_the_identity() {
    let mut sets = short("modern");
    let on = config("modern", Algo::PPO_CLIP, &sets);
    sets.push(("run.tensorboard", "false"));
    let off = config("modern", Algo::PPO_CLIP, &sets);
    assert!(on.run.tensorboard && !off.run.tensorboard);
    assert_eq!(on.first_difference(&off), None);
    assert_eq!(on.to_toml_string(), off.to_toml_string());
    assert!(!on.to_toml_string().contains("tensorboard"));
    // The switch survives further overrides (the configuration's TOML form keeps it when off).
    let mut later = off.clone();
    later.apply_set("eval.episodes", "2").unwrap();
    assert!(!later.run.tensorboard);

    let dir = tmp("off");
    run::train(&off, &dir, |_| {}).unwrap();
    assert!(event_files(&dir).unwrap().is_empty());
    let reference = tmp("on");
    run::train(&on, &reference, |_| {}).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join(files::CONFIG)).unwrap(),
        std::fs::read_to_string(reference.join(files::CONFIG)).unwrap()
    );
    // A finished run of the one is the finished run of the other.
    assert!(run::train(&on, &dir, |_| {}).unwrap().already_finished);

    for (first, second, events_after) in [(&on, &off, 2), (&off, &on, 6)] {
        let dir = tmp(&format!("switch-{}", first.run.tensorboard));
        let crashed = catch_unwind(AssertUnwindSafe(|| {
            run::train(first, &dir, |p| {
                if p.updates == 3 {
                    panic!("simulated crash");
                }
            })
        }));
        assert!(crashed.is_err());
        run::train(second, &dir, |_| {}).unwrap();
        let found = event_files(&dir).unwrap();
        assert_eq!(found.len(), 1, "{found:?}");
        let steps: Vec<i64> = events(&dir).iter().map(|e| e.0).collect();
        assert_eq!(steps.len(), events_after);
        assert_eq!(
            steps,
            (1..=events_after as i64)
                .map(|u| 256 * u)
                .collect::<Vec<_>>()
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
    // A run that crashed before its first checkpoint starts afresh; with event files off, the crashed run's file
    // is removed (cargo-mutants: `EventLog::open` keeping it, `||` → `&&`, survived).
    let early = tmp("switch-early");
    let crashed = catch_unwind(AssertUnwindSafe(|| {
        run::train(&on, &early, |p| assert!(p.updates != 1, "simulated crash"))
    }));
    assert!(crashed.is_err());
    assert_eq!(event_files(&early).unwrap().len(), 1);
    assert!(!early.join(files::CHECKPOINT).exists());
    run::train(&off, &early, |_| {}).unwrap();
    assert_eq!(event_files(&early).unwrap(), Vec::<PathBuf>::new());
    std::fs::remove_dir_all(early).unwrap();
    for dir in [dir, reference] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// A folder that does not exist holds no event files (a run about to start); a path that is not a folder is an error
/// naming it (cargo-mutants: treating the missing folder as an error survived).
#[test]
fn a_missing_folder_holds_no_event_files() {
    let missing = tmp("missing");
    assert_eq!(event_files(&missing).unwrap(), Vec::<PathBuf>::new());
    std::fs::write(&missing, b"not a folder").unwrap();
    let e = event_files(&missing).unwrap_err();
    assert!(e.to_string().contains(&*missing.to_string_lossy()), "{e}");
    std::fs::remove_file(missing).unwrap();
}
