//! `cargo xtask ablation`: the measured ablation behind the `paper-filled` profile.
//!
//! The paper leaves three points silent under which its inferred protocol (`paper`) is unstable, and the authors'
//! released code settles each of them (`../shared/docs/protocols.md` §1b): the σ head, what "update batch size 256"
//! means with ≤ 120-step episodes, and advantage normalisation. Reward scaling is a fourth candidate that the
//! authors' code does *not* use. This task trains `paper` with each point singly and with all of them
//! (= `paper-filled`), plus reward scaling alone and on top, on Hopper and Walker2d with PPO-Clip and PPO-CIM-2
//! (4 seeds, the paper's 10,000 episodes), each variant being a `reproduce` grid of its own under
//! `<results>/<variant>/`, resumable like any grid. The summary it prints and writes (`ablation.md`) is what
//! docs/REPRODUCTION.md quotes; the choice of the profile's contents rests on these numbers, never on which
//! algorithm a reading favours.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Parser;

/// One reading of the paper: `paper` plus some `--set` overrides.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// Folder name under the ablation root, and the name the summary uses.
    pub name: &'static str,
    /// What it changes, for the summary.
    pub what: &'static str,
    /// The profile it starts from.
    pub profile: &'static str,
    /// `key=value` overrides on top of the profile.
    pub sets: &'static [&'static str],
}

const SIGMA: &str = "policy.std=softplus-tanh";
const BATCH: &str = "update.trigger=episode-end-at-least";
const ADVNORM: &str = "advantage.normalize=true";
const REWARD_SCALE: &str = "normalize.reward_scale=true";

/// The variants, in the order they are run: the answer that matters most (does the filled reading learn, and does
/// the printed one not?) first.
pub const VARIANTS: &[Variant] = &[
    Variant {
        name: "paper-filled",
        what: "all three points (the `paper-filled` profile)",
        profile: "paper-filled",
        sets: &[],
    },
    Variant {
        name: "paper",
        what: "the paper as printed",
        profile: "paper",
        sets: &[],
    },
    Variant {
        name: "sigma",
        what: "σ = softplus(tanh(·)) only",
        profile: "paper",
        sets: &[SIGMA],
    },
    Variant {
        name: "batch",
        what: "update at an episode end once ≥ 256 transitions are stored, only",
        profile: "paper",
        sets: &[BATCH],
    },
    Variant {
        name: "advnorm",
        what: "per-batch advantage normalisation only",
        profile: "paper",
        sets: &[ADVNORM],
    },
    Variant {
        name: "paper-filled+rs",
        what: "all three points plus reward scaling",
        profile: "paper",
        sets: &[SIGMA, BATCH, ADVNORM, REWARD_SCALE],
    },
    Variant {
        name: "rs",
        what: "reward scaling only",
        profile: "paper",
        sets: &[REWARD_SCALE],
    },
];

/// Arguments of `cargo xtask ablation`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Root folder: each variant is a results root `<results>/<variant>/`.
    #[arg(long, default_value = "results/ablation")]
    pub results: PathBuf,
    /// Comma-separated variants to run (default: all, in the order of the summary).
    #[arg(long)]
    pub variants: Option<String>,
    /// Tasks.
    #[arg(long, default_value = "hopper,walker2d")]
    pub tasks: String,
    /// Algorithms.
    #[arg(long, default_value = "ppo-clip,ppo-cim-2")]
    pub algos: String,
    /// Seeds (a list or a range).
    #[arg(long, default_value = "0..4")]
    pub seeds: String,
    /// Training episodes per run (default: the profile's 10,000).
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Test episodes per run (default: the profile's 100).
    #[arg(long)]
    pub eval_episodes: Option<usize>,
    /// Runs trained at the same time (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// The selected variants, in [`VARIANTS`] order; an unknown name is an error listing the valid ones.
pub fn select(list: Option<&str>) -> anyhow::Result<Vec<Variant>> {
    let Some(list) = list else {
        return Ok(VARIANTS.to_vec());
    };
    let names: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if names.is_empty() {
        bail!("--variants `{list}` names no variant");
    }
    for name in &names {
        if !VARIANTS.iter().any(|v| v.name == *name) {
            let valid: Vec<&str> = VARIANTS.iter().map(|v| v.name).collect();
            bail!("--variants: `{name}` is not one of: {}", valid.join(", "));
        }
    }
    Ok(VARIANTS
        .iter()
        .filter(|v| names.contains(&v.name))
        .copied()
        .collect())
}

/// The `reproduce` arguments of one variant (parsed by clap, so that they are checked exactly as on the command
/// line).
pub fn reproduce_args(args: &Args, variant: &Variant) -> anyhow::Result<crate::reproduce::Args> {
    #[derive(Debug, Parser)]
    struct Wrapper {
        #[command(flatten)]
        args: crate::reproduce::Args,
    }
    let root = args.results.join(variant.name);
    let mut argv: Vec<String> = vec![
        "reproduce".into(),
        "--profile".into(),
        variant.profile.into(),
        "--tasks".into(),
        args.tasks.clone(),
        "--algos".into(),
        args.algos.clone(),
        "--seeds".into(),
        args.seeds.clone(),
        "--results".into(),
        root.display().to_string(),
        "--no-report".into(),
    ];
    // The baselines depend only on the task, the episode cap and the test episodes, which no variant changes:
    // evaluate them once, with the printed protocol.
    if variant.name != "paper" {
        argv.push("--no-baselines".into());
    }
    for set in variant.sets {
        argv.push("--set".into());
        argv.push((*set).into());
    }
    if let Some(episodes) = args.episodes {
        argv.push("--episodes".into());
        argv.push(episodes.to_string());
    }
    if let Some(episodes) = args.eval_episodes {
        argv.push("--eval-episodes".into());
        argv.push(episodes.to_string());
    }
    if let Some(jobs) = args.jobs {
        argv.push("--jobs".into());
        argv.push(jobs.to_string());
    }
    let wrapper = Wrapper::try_parse_from(&argv).with_context(|| {
        format!(
            "building the reproduce arguments of variant `{}`",
            variant.name
        )
    })?;
    Ok(wrapper.args)
}

/// Runs the selected variants (each resumable and skipping finished runs, as `reproduce` does).
pub fn run(args: &Args) -> anyhow::Result<()> {
    let variants = select(args.variants.as_deref())?;
    // Build every variant's arguments before training anything, so that a bad flag fails at once.
    let planned: Vec<(Variant, crate::reproduce::Args)> = variants
        .iter()
        .map(|v| reproduce_args(args, v).map(|a| (*v, a)))
        .collect::<anyhow::Result<_>>()?;
    for (variant, reproduce_args) in &planned {
        println!("ablation: variant `{}`: {}", variant.name, variant.what);
        crate::reproduce::run(reproduce_args)
            .with_context(|| format!("ablation variant `{}`", variant.name))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args() -> Args {
        Args {
            results: PathBuf::from("/tmp/ablation-root"),
            variants: None,
            tasks: "hopper,walker2d".into(),
            algos: "ppo-clip,ppo-cim-2".into(),
            seeds: "0..4".into(),
            episodes: None,
            eval_episodes: None,
            jobs: Some(2),
        }
    }

    #[test]
    fn every_variant_builds_valid_reproduce_arguments() {
        for variant in VARIANTS {
            let built = reproduce_args(&args(), variant).unwrap();
            assert_eq!(built.profile, variant.profile);
            assert_eq!(
                built.results,
                PathBuf::from("/tmp/ablation-root").join(variant.name)
            );
            assert_eq!(
                built.overrides,
                variant
                    .sets
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
            );
            assert_eq!(built.no_baselines, variant.name != "paper");
            assert!(built.no_report);
        }
    }

    #[test]
    fn paper_filled_variant_equals_the_sum_of_the_single_points() {
        // The profile and the variant "all three points" must be the same configuration; otherwise the ablation
        // would not be measuring the profile it justifies.
        let facts = agents::profile::TaskFacts {
            max_episode_steps: 1000,
            n_actions: 3,
        };
        let filled = agents::profile::resolve(
            "paper-filled",
            "hopper",
            agents::config::Algo::PpoClip,
            0,
            facts,
        )
        .unwrap();
        let mut summed = agents::profile::paper("hopper", agents::config::Algo::PpoClip, 0);
        for set in [SIGMA, BATCH, ADVNORM] {
            let (key, value) = set.split_once('=').unwrap();
            summed.apply_set(key, value).unwrap();
        }
        // Only the name and the unused σ floor of the softplus head may differ.
        summed.profile = filled.profile.clone();
        summed.policy.sigma_min = filled.policy.sigma_min;
        assert_eq!(filled, summed);
    }

    #[test]
    fn unknown_variant_is_an_error_naming_the_valid_ones() {
        let error = select(Some("paper,sigmaa")).unwrap_err().to_string();
        assert!(
            error.contains("`sigmaa`") && error.contains("paper-filled"),
            "{error}"
        );
        assert_eq!(
            select(Some("rs,paper"))
                .unwrap()
                .iter()
                .map(|v| v.name)
                .collect::<Vec<_>>(),
            ["paper", "rs"]
        );
    }
}
