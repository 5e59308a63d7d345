//! `cargo xtask train`: one training run into a run folder (see `agents::run::train`).
//!
//! ```text
//! cargo xtask train --task hopper --algo ppo-cim --profile paper --seed 0 --out DIR \
//!     [--episodes N] [--set key=value ...] [--config file.toml]
//! ```
//! Resumes when DIR holds an unfinished run of the same configuration; refuses a DIR whose configuration differs.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;

use agents::config::Algo;

/// Arguments of `cargo xtask train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Task (the help lists `envs`' registry).
    #[arg(long, help = format!("Task: {}", crate::grid::valid_tasks().join(", ")))]
    pub task: String,
    /// Algorithm (the help lists `agents`' registry).
    #[arg(long, help = format!("Algorithm: {}", agents::config::Algo::names()))]
    pub algo: String,
    /// Protocol profile (the help lists `agents`' registry).
    #[arg(long, default_value = "paper", help = format!("Protocol profile: {}", agents::profile::PROFILES.join(", ")))]
    pub profile: String,
    /// Seed of every random stream of the run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run folder (default: results/<profile>/<task>/<algo>/seed-<seed>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Train for N episodes (sets run.budget_unit = episodes, run.budget = N).
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Override a configuration value, dotted key (repeatable): --set cim.sigma=0.5
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// TOML file of overrides, applied before --episodes and --set.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// No progress bar or progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Seconds between progress lines when stderr is not a terminal (a log file, Slurm's output).
    #[arg(long, value_name = "SECONDS", env = "XTASK_PROGRESS_EVERY", default_value = crate::progress::DEFAULT_EVERY_S,
          value_parser = crate::progress::parse_interval)]
    pub progress_every: Duration,
}

/// Parses `key=value` pairs.
pub fn parse_sets(sets: &[String]) -> anyhow::Result<Vec<(String, String)>> {
    sets.iter()
        .map(|s| {
            let (k, v) = s.split_once('=').with_context(|| {
                format!("--set `{s}`: expected KEY=VALUE, e.g. --set cim.sigma=0.5")
            })?;
            Ok((k.trim().to_owned(), v.trim().to_owned()))
        })
        .collect()
}

/// Runs the task.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let algo: Algo = args.algo.parse()?;
    let mut sets = Vec::new();
    if let Some(n) = args.episodes {
        sets.push(("run.budget_unit".to_owned(), "episodes".to_owned()));
        sets.push(("run.budget".to_owned(), n.to_string()));
    }
    sets.extend(parse_sets(&args.sets)?);
    let config = agents::run::resolve_config(
        &args.profile,
        &args.task,
        algo,
        args.seed,
        args.config.as_deref(),
        &sets,
    )?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "results/{}/{}/{}/seed-{}",
            config.profile, config.task, config.algo, config.seed
        ))
    });
    crate::progress::exit_on_interrupt_with_resume_hint()?;
    let monitor = crate::progress::Monitor::new(
        crate::progress::Style::detect(args.quiet, args.progress_every),
        vec![crate::progress::RunPlan {
            label: format!("{}/{}/{}", config.task, config.algo, config.seed),
            task: config.task.clone(),
            unit: config.run.budget_unit,
            budget: config.run.budget,
            episode_cap: u64::from(config.run.episode_cap),
            learner: true,
        }],
        0,
        1,
        true,
    );
    let run_progress = monitor.start(0);
    let outcome = agents::run::train(&config, &out, |p| run_progress.update(p));
    run_progress.finish(outcome.is_ok());
    monitor.finish();
    let summary = outcome.with_context(|| format!("training into {}", out.display()))?;
    if summary.already_finished {
        println!(
            "{} is already finished (eval.json exists); nothing to do.",
            out.display()
        );
    } else if summary.resumed {
        println!("resumed and finished {}", out.display());
    }
    println!(
        "{} {} {} seed {}: {} episodes, {} env steps, {} updates in {} s; eval ({} episodes, {}): {:.2} ± {:.2}",
        config.profile,
        config.task,
        config.algo,
        config.seed,
        recorded(summary.info.train_episodes),
        recorded(summary.info.env_steps),
        recorded(summary.info.updates),
        recorded(summary.info.wall_time_s.map(|s| format!("{s:.1}"))),
        summary.eval.episodes,
        if summary.eval.deterministic {
            "deterministic"
        } else {
            "stochastic"
        },
        summary.eval.mean,
        summary.eval.std
    );
    Ok(())
}

/// A run.json count as printed: `?` when an older writer did not record it (an already finished run is reported from
/// its files).
fn recorded(value: Option<impl std::fmt::Display>) -> String {
    value.map_or_else(|| "?".to_owned(), |v| v.to_string())
}
