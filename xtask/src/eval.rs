//! `cargo xtask eval --run DIR [--episodes N]`: evaluates the final policy saved in a run folder in both modes.
//!
//! Uses the run's evaluation seed streams (independent of training) and its frozen observation statistics: the
//! profile's Table-3 mode (`eval.deterministic`) first, bit-identical to the evaluation written after training, then
//! the other mode. Prints the result as JSON; writes DIR/eval.json only when the run has none yet (a finished result
//! is never rewritten; `cargo xtask record` puts the missing mode of an older run into its record instead).

use std::path::PathBuf;

use anyhow::Context;

/// Arguments of `cargo xtask eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run folder (holding config.toml and checkpoint.bin).
    #[arg(long)]
    pub run: PathBuf,
    /// Number of test episodes (default: the run's `eval.episodes`).
    #[arg(long)]
    pub episodes: Option<u32>,
}

/// Runs the task.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let result = agents::run::evaluate_run_both(&args.run, args.episodes)
        .with_context(|| format!("evaluating {}", args.run.display()))?;
    let eval_path = args.run.join(agents::run::files::EVAL);
    if !eval_path.exists() && agents::run::checkpoint_finished(&args.run)? {
        agents::record::write_json(&eval_path, &result)?;
        eprintln!("wrote {}", eval_path.display());
    }
    println!("{}", serde_json::to_string_pretty(&result)?);
    Ok(())
}
