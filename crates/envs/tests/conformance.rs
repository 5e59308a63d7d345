//! Conformance with Gymnasium 0.29.1: replays the golden traces in
//! `tests/golden/<task>-seed<S>.json` (format: docs in the assets' generator,
//! produced with gymnasium 0.29.1 + mujoco 2.3.1.post1, bit-identical to
//! MuJoCo 2.2.2) and compares step by step.
//!
//! Replay: `set_state(qpos, qvel)` from the recorded post-reset state, then
//! each recorded action. Deviations are scaled, |ours − gym| / max(1, |gym|),
//! and bounded per task ([`tolerance`]) for the reset observation, every
//! step's observation, reward and numeric info entries; `terminated` must
//! match exactly. Set `ENVS_GOLDEN_DIR` to replay traces from another
//! directory. Run with `--nocapture` to see the largest deviation per file.
//!
//! The bounds sit a few times above what the two traces per task achieve
//! (measured on this project's machine, MuJoCo 2.2.2), not at a round 1e-6:
//! an observation that went through f32 somewhere would deviate by up to
//! 2⁻²⁴ ≈ 6e-8 and must fail. Rewards are looser on Reacher and Ant because
//! Gymnasium sums the squared float32 action in float32 for the control cost
//! while this crate sums in float64 (~1e-7 at worst).
#![cfg(feature = "mujoco")]

use std::path::{Path, PathBuf};

use envs::mujoco::MujocoEnv;
use envs::{Env, Task};
use serde::Deserialize;

/// Scaled-deviation bounds (observation, reward and info) per task. Largest
/// deviations measured over seeds 0 and 7: observations swimmer 3.2e-14,
/// reacher 7.1e-15, hopper 2.3e-14, walker2d 2.7e-13, ant 4.6e-9 (its
/// contact-force block), humanoid 4.6e-11; rewards and info swimmer 1.9e-11,
/// reacher 7.4e-8, hopper 3.5e-10, walker2d 8.5e-10, ant 1.5e-7, humanoid
/// 6.7e-14.
fn tolerance(task: Task) -> (f64, f64) {
    match task {
        Task::Swimmer => (1e-12, 2e-10),
        Task::Reacher => (1e-12, 1e-6),
        Task::Hopper => (1e-12, 5e-9),
        Task::Walker2d => (5e-12, 1e-8),
        // 4× the measured 4.6e-9: below the f32 round trip's 6e-8.
        Task::Ant => (2e-8, 1e-6),
        Task::Humanoid => (2e-10, 1e-12),
        // The five tasks beyond the paper (measured on MuJoCo 2.2.2, seeds 0 and 7): every observation is bit-identical
        // (deviation 0); the rewards and info of HalfCheetah (≤ 6.6e-8 and 8.5e-8) and Pusher (≤ 1.1e-7 and 1.6e-7)
        // differ by Gymnasium's float32 sum of squares of the float32 action, which this crate sums in float64;
        // InvertedPendulum and InvertedDoublePendulum rewards are bit-identical, HumanoidStandup's too (its info to
        // 3.3e-16: NumPy's pairwise sum over the 84 cfrc_ext entries against a sequential one).
        Task::HalfCheetah => (1e-12, 4e-7),
        Task::InvertedPendulum => (1e-12, 1e-12),
        Task::InvertedDoublePendulum => (1e-12, 1e-12),
        Task::Pusher => (1e-12, 1e-6),
        Task::HumanoidStandup => (1e-12, 1e-12),
        Task::Pendulum => unreachable!("Pendulum has no golden trace"),
    }
}
const MIN_STEPS: usize = 50;

#[derive(Debug, Deserialize)]
struct Golden {
    task: String,
    frame_skip: usize,
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    reset_obs: Vec<f64>,
    actions: Vec<Vec<f64>>,
    steps: Vec<GoldenStep>,
}

#[derive(Debug, Deserialize)]
struct GoldenStep {
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    #[serde(default)]
    info: std::collections::BTreeMap<String, f64>,
    ncon: usize,
}

fn golden_dir() -> PathBuf {
    std::env::var_os("ENVS_GOLDEN_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden"))
}

fn golden_files(task: Task) -> Vec<PathBuf> {
    let dir = golden_dir();
    let prefix = format!("{task}-seed");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("reading golden directory {}: {e}", dir.display()))
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|e| e == "json")
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(&prefix))
        })
        .collect();
    files.sort();
    files
}

fn deviation(ours: f64, gym: f64) -> f64 {
    (ours - gym).abs() / gym.abs().max(1.0)
}

fn close(ours: f64, gym: f64, tol: f64) -> bool {
    deviation(ours, gym) <= tol
}

fn first_mismatch(ours: &[f64], gym: &[f64], tol: f64) -> Option<String> {
    if ours.len() != gym.len() {
        return Some(format!(
            "length {} vs gymnasium's {}",
            ours.len(),
            gym.len()
        ));
    }
    ours.iter()
        .zip(gym)
        .enumerate()
        .find(|(_, (a, b))| !close(**a, **b, tol))
        .map(|(i, (a, b))| format!("index {i}: ours {a:e}, gymnasium {b:e}"))
}

/// Replays one file; returns (steps compared, steps with contacts).
fn replay(path: &Path, task: Task) -> (usize, usize) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let golden: Golden =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let name = path.display();
    assert_eq!(golden.task, task.name(), "{name}: task field");
    assert_eq!(
        golden.frame_skip,
        task.spec().frame_skip,
        "{name}: frame_skip"
    );
    assert_eq!(
        golden.actions.len(),
        golden.steps.len(),
        "{name}: one step per action"
    );

    let (obs_tol, reward_tol) = tolerance(task);
    let mut env = MujocoEnv::new(task).unwrap_or_else(|e| panic!("creating {task}: {e}"));
    let reset_obs = env
        .set_state(&golden.qpos, &golden.qvel)
        .expect("set_state");
    if let Some(m) = first_mismatch(reset_obs, &golden.reset_obs, obs_tol) {
        panic!("{name}: reset observation differs at {m}");
    }
    let mut with_contacts = 0;
    let mut worst: f64 = 0.0;
    let mut worst_reward: f64 = 0.0;
    let mut worst_info: f64 = 0.0;
    for (t, (action, expected)) in golden.actions.iter().zip(&golden.steps).enumerate() {
        let step = env
            .step(action)
            .unwrap_or_else(|e| panic!("{name}: step {t}: {e}"));
        assert!(
            step.info.unstable.is_none(),
            "{name}: step {t} flagged unstable"
        );
        if let Some(m) = first_mismatch(step.obs, &expected.obs, obs_tol) {
            panic!("{name}: step {t}: observation differs at {m}");
        }
        assert!(
            close(step.reward, expected.reward, reward_tol),
            "{name}: step {t}: reward ours {:e}, gymnasium {:e}",
            step.reward,
            expected.reward
        );
        assert_eq!(
            step.terminated, expected.terminated,
            "{name}: step {t}: terminated"
        );
        for (key, &value) in &expected.info {
            let ours = step
                .info
                .extras
                .get(key)
                .unwrap_or_else(|| panic!("{name}: step {t}: info entry {key:?} missing"));
            assert!(
                close(ours, value, reward_tol),
                "{name}: step {t}: info {key}: ours {ours:e}, gymnasium {value:e}"
            );
        }
        assert_eq!(
            step.info.extras.len(),
            expected.info.len(),
            "{name}: step {t}: number of info entries"
        );
        for (a, b) in step.obs.iter().zip(&expected.obs) {
            worst = worst.max(deviation(*a, *b));
        }
        worst_reward = worst_reward.max(deviation(step.reward, expected.reward));
        for (key, &value) in &expected.info {
            worst_info = worst_info.max(deviation(step.info.extras.get(key).unwrap(), value));
        }
        if expected.ncon > 0 {
            with_contacts += 1;
            assert!(
                env.data().ncon() > 0,
                "{name}: step {t}: gymnasium had contacts, we have none"
            );
        }
    }
    eprintln!(
        "{name}: {} steps, {with_contacts} with contacts, largest scaled deviation obs {worst:.1e} reward {worst_reward:.1e} info {worst_info:.1e}",
        golden.steps.len()
    );
    (golden.steps.len(), with_contacts)
}

fn conform(task: Task, expect_contacts: bool) {
    let files = golden_files(task);
    assert!(
        !files.is_empty(),
        "no golden trace for {task} in {} (expected {task}-seed<S>.json)",
        golden_dir().display()
    );
    for path in files {
        let (steps, with_contacts) = replay(&path, task);
        assert!(steps >= MIN_STEPS, "{}: only {steps} steps", path.display());
        if expect_contacts {
            assert!(
                with_contacts > 0,
                "{}: no step with contacts",
                path.display()
            );
        }
    }
}

#[test]
fn swimmer_matches_gymnasium() {
    conform(Task::Swimmer, false);
}

#[test]
fn reacher_matches_gymnasium() {
    conform(Task::Reacher, false);
}

#[test]
fn hopper_matches_gymnasium() {
    conform(Task::Hopper, true);
}

#[test]
fn walker2d_matches_gymnasium() {
    conform(Task::Walker2d, true);
}

#[test]
fn ant_matches_gymnasium() {
    conform(Task::Ant, true);
}

#[test]
fn humanoid_matches_gymnasium() {
    conform(Task::Humanoid, true);
}

#[test]
fn halfcheetah_matches_gymnasium() {
    conform(Task::HalfCheetah, true);
}

#[test]
fn invertedpendulum_matches_gymnasium() {
    conform(Task::InvertedPendulum, false);
}

#[test]
fn inverteddoublependulum_matches_gymnasium() {
    conform(Task::InvertedDoublePendulum, false);
}

#[test]
fn pusher_matches_gymnasium() {
    conform(Task::Pusher, true);
}

#[test]
fn humanoidstandup_matches_gymnasium() {
    conform(Task::HumanoidStandup, true);
}
