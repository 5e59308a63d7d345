//! What each evaluation episode was made of: its reward terms, length, how it ended, its saturated share, the
//! policy's σ and its final observation.
//!
//! A return alone cannot say why a policy scores what it does (Reacher's −‖fingertip − target‖ − Σa² mixes a distance
//! and a control cost; a Hopper episode can end on its height, its angle or its state bound). These rows are
//! diagnostics written by `cargo xtask eval --terms FILE`; they are never part of a run folder, and collecting them
//! only reads what an evaluation computes anyway, so the evaluation's returns do not change.

use std::path::Path;

use envs::Step;

use crate::error::Result;
use runs::{mode_name, write_atomic};

/// One evaluation episode, broken down. The reward terms are summed over the episode's steps, so
/// `forward + healthy + other − ctrl_cost − contact_cost` equals `ret` up to rounding (the tasks add them in
/// Gymnasium's order).
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeTerms {
    /// Mean action (true) or sampled actions.
    pub deterministic: bool,
    /// Index of the test episode (the same index faces the same initial state in both modes).
    pub episode: u32,
    /// The episode's return.
    pub ret: f64,
    /// Steps taken.
    pub length: u32,
    /// Ended in a terminal state (a fall, or an instability).
    pub terminated: bool,
    /// Cut by the episode cap.
    pub truncated: bool,
    /// Ended because the simulation went unstable (`envs::Instability`).
    pub unstable: bool,
    /// Σ forward-progress reward.
    pub forward: f64,
    /// Σ healthy reward.
    pub healthy: f64,
    /// Σ control cost (positive; subtracted), computed by the env from the action it received.
    pub ctrl_cost: f64,
    /// Σ contact cost (positive; subtracted).
    pub contact_cost: f64,
    /// Σ other signed term (Reacher: −distance).
    pub other: f64,
    /// Share of the action components at a bound (as `EvalResult::saturated`).
    pub saturated: f64,
    /// Mean over steps and components of the policy's σ (`None` for a baseline, which has none).
    pub sigma_mean: Option<f64>,
    /// The last observation (after the last step): for Hopper, entries 0 and 1 are the height z and the angle, the
    /// quantities of its first two termination conditions.
    pub final_obs: Vec<f64>,
}

/// Header of the CSV [`write_csv`] writes.
pub const TERMS_HEADER: &str = "mode,episode,return,length,terminated,truncated,unstable,forward,healthy,ctrl_cost,\
contact_cost,other,saturated,sigma_mean,final_obs";

/// Sums one episode's steps into an [`EpisodeTerms`].
#[derive(Debug)]
pub struct EpisodeAccumulator {
    row: EpisodeTerms,
    sigma_sum: f64,
    sigma_count: u64,
    saturated: u64,
    components: u64,
}

impl EpisodeAccumulator {
    /// Starts episode `episode` in the given mode.
    pub fn new(deterministic: bool, episode: u32) -> Self {
        Self {
            row: EpisodeTerms {
                deterministic,
                episode,
                ret: 0.0,
                length: 0,
                terminated: false,
                truncated: false,
                unstable: false,
                forward: 0.0,
                healthy: 0.0,
                ctrl_cost: 0.0,
                contact_cost: 0.0,
                other: 0.0,
                saturated: 0.0,
                sigma_mean: None,
                final_obs: Vec::new(),
            },
            sigma_sum: 0.0,
            sigma_count: 0,
            saturated: 0,
            components: 0,
        }
    }

    /// Records the policy's log σ of this step.
    pub fn add_log_std(&mut self, log_std: &[f64]) {
        self.sigma_sum += log_std.iter().map(|l| l.exp()).sum::<f64>();
        self.sigma_count += log_std.len() as u64;
    }

    /// Records how many of `components` action components of this step were at a bound.
    pub fn add_saturation(&mut self, saturated: u64, components: u64) {
        self.saturated += saturated;
        self.components += components;
    }

    /// Records one env step.
    pub fn add_step(&mut self, step: &Step<'_>) {
        let r = &mut self.row;
        r.ret += step.reward;
        r.length += 1;
        r.terminated = step.terminated;
        r.truncated = step.truncated;
        r.unstable = step.info.unstable.is_some();
        let t = step.info.terms;
        r.forward += t.forward;
        r.healthy += t.healthy;
        r.ctrl_cost += t.ctrl_cost;
        r.contact_cost += t.contact_cost;
        r.other += t.other;
        r.final_obs.clear();
        r.final_obs.extend_from_slice(step.obs);
    }

    /// The finished row.
    pub fn finish(mut self) -> EpisodeTerms {
        self.row.saturated = self.saturated as f64 / self.components.max(1) as f64;
        self.row.sigma_mean =
            (self.sigma_count > 0).then(|| self.sigma_sum / self.sigma_count as f64);
        self.row
    }
}

/// Writes `rows` as CSV (header [`TERMS_HEADER`]; `mode` is `deterministic` or `stochastic`; `final_obs` is the
/// observation's entries separated by spaces), atomically.
pub fn write_csv(path: &Path, rows: &[EpisodeTerms]) -> Result<()> {
    let mut out = String::with_capacity(128 * (rows.len() + 1));
    out.push_str(TERMS_HEADER);
    out.push('\n');
    for r in rows {
        let obs: Vec<String> = r.final_obs.iter().map(|v| v.to_string()).collect();
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            mode_name(r.deterministic),
            r.episode,
            r.ret,
            r.length,
            r.terminated,
            r.truncated,
            r.unstable,
            r.forward,
            r.healthy,
            r.ctrl_cost,
            r.contact_cost,
            r.other,
            r.saturated,
            r.sigma_mean.map(|s| s.to_string()).unwrap_or_default(),
            obs.join(" "),
        ));
    }
    Ok(write_atomic(path, out.as_bytes())?)
}
