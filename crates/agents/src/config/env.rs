//! The `env` section: the environment's random stream and Gymnasium's keyword arguments of the task
//! (`envs::TaskOptions`), reached as `--set env.<key>=<value>` (`env.rng=numpy`, `env.terminate_when_unhealthy=false`,
//! `env.healthy_z_range=[0.5, inf]`).
//!
//! Every field is optional and written to `config.toml` only when set (the whole section only when one is), so adding
//! the section changed no recorded configuration; an unset keyword keeps the project's task value
//! (`envs::TaskOptions::project`: Gymnasium's default, except Ant's `use_contact_forces = true`).

use serde::{Deserialize, Serialize};

use envs::{Keyword, OptionError, OptionValue, RngKind, Task, TaskOptions};

/// The `env` section (see the module docs).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvConfig {
    /// The environments' random stream: `chacha8` (the default, every recorded run's) or `numpy` (Gymnasium's
    /// `PCG64(SeedSequence(seed))`, so a reset with seed s starts where Gymnasium's task reset with seed s starts).
    #[serde(default, skip_serializing_if = "is_chacha8")]
    pub rng: RngKind,
    /// Gymnasium's `forward_reward_weight`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forward_reward_weight: Option<f64>,
    /// Gymnasium's `ctrl_cost_weight`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ctrl_cost_weight: Option<f64>,
    /// Gymnasium's `healthy_reward`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub healthy_reward: Option<f64>,
    /// Gymnasium's `terminate_when_unhealthy`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terminate_when_unhealthy: Option<bool>,
    /// Gymnasium's `healthy_state_range` (Hopper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub healthy_state_range: Option<[f64; 2]>,
    /// Gymnasium's `healthy_z_range`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub healthy_z_range: Option<[f64; 2]>,
    /// Gymnasium's `healthy_angle_range` (Hopper, Walker2d).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub healthy_angle_range: Option<[f64; 2]>,
    /// Gymnasium's `reset_noise_scale`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reset_noise_scale: Option<f64>,
    /// Gymnasium's `exclude_current_positions_from_observation`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exclude_current_positions_from_observation: Option<bool>,
    /// Gymnasium's `use_contact_forces` (Ant; the project's Ant has it on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub use_contact_forces: Option<bool>,
    /// Gymnasium's `contact_cost_weight` (Ant).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_cost_weight: Option<f64>,
    /// Gymnasium's `contact_force_range` (Ant).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_force_range: Option<[f64; 2]>,
    /// Gymnasium's `xml_file` (Ant): a model with the embedded model's joints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xml_file: Option<String>,
}

fn is_chacha8(kind: &RngKind) -> bool {
    *kind == RngKind::ChaCha8
}

impl EnvConfig {
    /// The section's keys, as `--set env.<key>` takes them.
    pub const KEYS: [&'static str; 14] = [
        "rng",
        "forward_reward_weight",
        "ctrl_cost_weight",
        "healthy_reward",
        "terminate_when_unhealthy",
        "healthy_state_range",
        "healthy_z_range",
        "healthy_angle_range",
        "reset_noise_scale",
        "exclude_current_positions_from_observation",
        "use_contact_forces",
        "contact_cost_weight",
        "contact_force_range",
        "xml_file",
    ];

    /// Whether nothing is set (the section is then not written).
    pub fn is_default(&self) -> bool {
        *self == EnvConfig::default()
    }

    /// The keyword arguments that are set, in [`Keyword::ALL`]'s order.
    fn keywords(&self) -> Vec<(Keyword, OptionValue)> {
        let number = |v: Option<f64>| v.map(OptionValue::Number);
        let flag = |v: Option<bool>| v.map(OptionValue::Flag);
        let range = |v: Option<[f64; 2]>| v.map(|[lo, hi]| OptionValue::Range(lo, hi));
        Keyword::ALL
            .into_iter()
            .filter_map(|k| {
                let value = match k {
                    Keyword::ForwardRewardWeight => number(self.forward_reward_weight),
                    Keyword::CtrlCostWeight => number(self.ctrl_cost_weight),
                    Keyword::HealthyReward => number(self.healthy_reward),
                    Keyword::TerminateWhenUnhealthy => flag(self.terminate_when_unhealthy),
                    Keyword::HealthyStateRange => range(self.healthy_state_range),
                    Keyword::HealthyZRange => range(self.healthy_z_range),
                    Keyword::HealthyAngleRange => range(self.healthy_angle_range),
                    Keyword::ResetNoiseScale => number(self.reset_noise_scale),
                    Keyword::ExcludeCurrentPositionsFromObservation => {
                        flag(self.exclude_current_positions_from_observation)
                    }
                    Keyword::UseContactForces => flag(self.use_contact_forces),
                    Keyword::ContactCostWeight => number(self.contact_cost_weight),
                    Keyword::ContactForceRange => range(self.contact_force_range),
                    Keyword::XmlFile => self.xml_file.clone().map(OptionValue::Text),
                };
                value.map(|v| (k, v))
            })
            .collect()
    }

    /// The options of `task`: the project's task with every keyword that is set. A keyword the task does not have,
    /// or a value it cannot take, is an [`OptionError`] naming the key and the task.
    pub fn task_options(&self, task: Task) -> Result<TaskOptions, OptionError> {
        let mut options = TaskOptions::project(task);
        for (keyword, value) in self.keywords() {
            options.set(keyword.name(), value)?;
        }
        Ok(options)
    }
}
