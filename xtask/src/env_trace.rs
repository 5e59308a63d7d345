//! `cargo xtask env-trace`: replays actions from a given physics state on one
//! of our MuJoCo tasks and prints one JSON object per step, so a user can
//! compare our tasks with Gymnasium's (`env.unwrapped.set_state(qpos, qvel)`,
//! then `env.step(a)` for each action).
//!
//! Input files: `--state` holds `{"qpos": [...], "qvel": [...]}`, `--actions`
//! holds `[[...], ...]`. Output, one line per step:
//! `{"step": t, "obs": [...], "reward": r, "terminated": b}` with floats in
//! shortest round-trip form. Like Gymnasium's unwrapped env, stepping goes on
//! after `terminated`; an unstable simulation stops the replay with an error.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use envs::mujoco::{MujocoEnv, State};
use envs::{Env, Task};

/// Arguments of `cargo xtask env-trace`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Task name (lowercase), one of the MuJoCo tasks of `envs`' registry.
    #[arg(long)]
    pub task: String,
    /// JSON file with the initial state: {"qpos": [...], "qvel": [...]}.
    #[arg(long)]
    pub state: PathBuf,
    /// JSON file with the actions: [[...], ...].
    #[arg(long)]
    pub actions: PathBuf,
}

fn read_text(path: &Path, what: &str) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading {what} file {}", path.display()))
}

fn parse_error(path: &Path, what: &str) -> String {
    format!(
        "parsing {what} file {} (expected {})",
        path.display(),
        match what {
            "state" => r#"{"qpos": [...], "qvel": [...]}"#,
            _ => "[[...], ...]",
        }
    )
}

/// Runs the replay, writing JSON lines to stdout.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let task: Task = args
        .task
        .parse()
        .with_context(|| format!("--task {}", args.task))?;
    if !task.spec().needs_mujoco {
        bail!(
            "--task {task}: env-trace replays MuJoCo tasks (it sets qpos/qvel); {task} has no MuJoCo state"
        );
    }
    let state: State = serde_json::from_str(&read_text(&args.state, "state")?)
        .with_context(|| parse_error(&args.state, "state"))?;
    let actions: Vec<Vec<f64>> = serde_json::from_str(&read_text(&args.actions, "actions")?)
        .with_context(|| parse_error(&args.actions, "actions"))?;
    let mut env = MujocoEnv::new(task).with_context(|| format!("creating task {task}"))?;
    env.set_state(&state.qpos, &state.qvel)
        .with_context(|| format!("state file {}", args.state.display()))?;

    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for (t, action) in actions.iter().enumerate() {
        let step = env.step(action).with_context(|| {
            format!(
                "actions file {}: action {t} {action:?}",
                args.actions.display()
            )
        })?;
        if let Some(kind) = step.info.unstable {
            bail!("step {t}: the simulation went unstable ({kind}); the replay stops here");
        }
        let line = serde_json::json!({
            "step": t,
            "obs": step.obs,
            "reward": step.reward,
            "terminated": step.terminated,
        });
        writeln!(out, "{line}").context("writing to stdout")?;
    }
    out.flush().context("writing to stdout")?;
    Ok(())
}
