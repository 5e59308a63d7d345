//! A run's final policy, wherever it is kept: the run folder's `checkpoint.bin` (with its `config.toml`), or the
//! compact policy file `policy.bin` that a records tree keeps beside `record.json` for the runs it shows. And the
//! policy played for episodes with an observer, exactly as the evaluation plays them (what videos and filmstrips
//! render).
//!
//! **The policy file** (`runs::files::POLICY`): the configuration's TOML text, the actor ([`Policy`]) and the
//! frozen observation statistics ([`ObsNormalizer`]) in `nn`'s checkpoint container (kind `agents-policy-v1`:
//! versioned, CRC-32 checked), deflated (`flate2`, pure Rust). It holds what evaluation reads of a checkpoint and
//! nothing else (no critic, no optimiser state, no RNG), so the same episodes come out of either source.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use envs::Env;

use crate::config::Config;
use crate::error::{AgentError, Result};
use crate::normalizer::ObsNormalizer;
use crate::policy::Policy;
use runs::{EvalResult, files};

use super::config_file::parse_config_file;
use super::eval::{Step as EvalStep, play_in};
use super::folder::load_state;

/// The policy file's container kind.
pub const POLICY_KIND: &str = "agents-policy-v1";

/// What the policy file holds (bincode by position: the field order is the format).
#[derive(Serialize, Deserialize)]
struct PolicyPayload {
    config_toml: String,
    policy: Policy,
    obs_norm: ObsNormalizer,
}

/// Where a [`SavedPolicy`] was read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PolicySource {
    /// A run folder's final checkpoint.
    Checkpoint(PathBuf),
    /// A compact policy file.
    PolicyFile(PathBuf),
}

impl std::fmt::Display for PolicySource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PolicySource::Checkpoint(p) | PolicySource::PolicyFile(p) => {
                write!(f, "{}", p.display())
            }
        }
    }
}

/// One moment of a played episode, as the observer sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moment {
    /// The episode (0-based).
    pub episode: u32,
    /// Steps taken in the episode so far (0 right after the reset).
    pub step: u32,
    /// The undiscounted return so far.
    pub ret: f64,
    /// Whether the episode ended at this step (terminated or truncated).
    pub done: bool,
}

/// A trained policy with its configuration and frozen observation statistics.
#[derive(Debug, Clone)]
pub struct SavedPolicy {
    config: Config,
    /// The configuration as its file reads (what the policy file keeps).
    config_toml: String,
    policy: Policy,
    obs_norm: ObsNormalizer,
    source: PolicySource,
}

impl SavedPolicy {
    /// The final policy of `dir`: its `checkpoint.bin` and `config.toml` when it has them (a run folder), else its
    /// `policy.bin` (a records tree's run). A folder with neither is [`AgentError::NoPolicy`].
    pub fn open(dir: &Path) -> Result<Self> {
        let checkpoint = dir.join(files::CHECKPOINT);
        let config_path = dir.join(files::CONFIG);
        if checkpoint.is_file() && config_path.is_file() {
            let text = std::fs::read_to_string(&config_path)
                .map_err(|e| AgentError::io(&config_path, e))?;
            let (config, _) = parse_config_file(&config_path, &text)?;
            let state = load_state(&checkpoint)?;
            let mut policy = state.policy;
            policy.after_load();
            return Ok(SavedPolicy {
                config,
                config_toml: text,
                policy,
                obs_norm: state.obs_norm,
                source: PolicySource::Checkpoint(checkpoint),
            });
        }
        let file = dir.join(files::POLICY);
        if file.is_file() {
            return Self::read_file(&file);
        }
        Err(AgentError::NoPolicy {
            dir: dir.to_owned(),
        })
    }

    /// Reads a policy file.
    pub fn read_file(path: &Path) -> Result<Self> {
        let bad = |reason: String| AgentError::Checkpoint {
            path: path.to_owned(),
            reason,
        };
        let deflated = std::fs::read(path).map_err(|e| AgentError::io(path, e))?;
        let mut bytes = Vec::new();
        flate2::read::DeflateDecoder::new(deflated.as_slice())
            .read_to_end(&mut bytes)
            .map_err(|e| bad(format!("not a deflated policy file: {e}")))?;
        let payload: PolicyPayload = nn::checkpoint::decode_from_slice(&bytes, POLICY_KIND)
            .map_err(|e| bad(e.to_string()))?;
        let (config, _) = parse_config_file(path, &payload.config_toml)?;
        let mut policy = payload.policy;
        policy.after_load();
        Ok(SavedPolicy {
            config,
            config_toml: payload.config_toml,
            policy,
            obs_norm: payload.obs_norm,
            source: PolicySource::PolicyFile(path.to_owned()),
        })
    }

    /// The policy file's bytes (see the module docs). The same policy gives the same bytes.
    pub fn file_bytes(&self) -> Result<Vec<u8>> {
        let payload = PolicyPayload {
            config_toml: self.config_toml.clone(),
            policy: self.policy.clone(),
            obs_norm: self.obs_norm.clone(),
        };
        let framed = nn::checkpoint::encode_to_vec(POLICY_KIND, &payload).map_err(|e| {
            AgentError::Checkpoint {
                path: PathBuf::from("<policy file>"),
                reason: e.to_string(),
            }
        })?;
        let mut encoder =
            flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::best());
        encoder
            .write_all(&framed)
            .and_then(|()| encoder.finish())
            .map_err(|e| AgentError::io(Path::new("<policy file>"), e))
    }

    /// Writes the policy file at `path` (atomically).
    pub fn write_file(&self, path: &Path) -> Result<()> {
        runs::write_atomic(path, &self.file_bytes()?)?;
        Ok(())
    }

    /// The run's configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Where it was read from.
    pub fn source(&self) -> &PolicySource {
        &self.source
    }

    /// Plays `episodes` episodes on `env` as the evaluation of a run of seed `seed` plays them (its evaluation
    /// streams: `seed` = the run's own seed gives its evaluation episodes, return for return), calling `observe`
    /// after the reset and after every step. Deterministic: the mean action; otherwise sampled.
    pub fn play<E: Env + ?Sized>(
        &self,
        env: &mut E,
        episodes: u32,
        deterministic: bool,
        seed: u64,
        mut observe: impl FnMut(&E, Moment),
    ) -> Result<EvalResult> {
        let mut config = self.config.clone();
        config.seed = seed;
        play_in(
            &config,
            env,
            &self.policy,
            &self.obs_norm,
            episodes,
            deterministic,
            None,
            &mut |env: &E, s: EvalStep| {
                observe(
                    env,
                    Moment {
                        episode: s.episode,
                        step: s.step,
                        ret: s.ret,
                        done: s.done,
                    },
                );
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::{PolicySource, SavedPolicy};
    use crate::config::Algo;
    use crate::run::{default_env, scratch, test_config, train};
    use runs::{EvalResult, files};

    /// A run's final policy plays its evaluation episodes again, return for return, from the run folder's checkpoint
    /// and from the policy file written from it; the file read back gives the same bytes again (cargo-mutants:
    /// `file_bytes` → `Ok(vec![0])` survived, since no `agents` test read a written policy file).
    #[test]
    fn the_policy_file_plays_the_runs_evaluation_episodes() {
        let sets = [("run.budget", "4"), ("eval.episodes", "2")];
        let config = test_config("paper", "pendulum", Algo::PPO_CLIP, 3, &sets);
        let (run_dir, record_dir) = (scratch("saved-run"), scratch("saved-record"));
        train(&config, &run_dir, |_| {}).unwrap();
        let eval: EvalResult =
            serde_json::from_str(&std::fs::read_to_string(run_dir.join(files::EVAL)).unwrap())
                .unwrap();
        assert_eq!(eval.returns.len(), 2);

        let returns_of = |saved: &SavedPolicy| {
            let mut env = default_env(saved.config()).unwrap();
            let result = saved
                .play(&mut *env, 2, eval.deterministic, 3, |_, _| {})
                .unwrap();
            result.returns
        };
        let from_checkpoint = SavedPolicy::open(&run_dir).unwrap();
        assert!(matches!(
            from_checkpoint.source(),
            PolicySource::Checkpoint(_)
        ));
        assert_eq!(returns_of(&from_checkpoint), eval.returns);

        // A folder with a policy file and a config.toml but no checkpoint plays from the policy file (cargo-mutants:
        // reading the checkpoint when either file is there, `&&` → `||`, survived).
        std::fs::create_dir_all(&record_dir).unwrap();
        let policy_file = record_dir.join(files::POLICY);
        from_checkpoint.write_file(&policy_file).unwrap();
        std::fs::copy(run_dir.join(files::CONFIG), record_dir.join(files::CONFIG)).unwrap();
        let from_file = SavedPolicy::open(&record_dir).unwrap();
        assert!(matches!(from_file.source(), PolicySource::PolicyFile(_)));
        assert_eq!(
            from_file.source().to_string(),
            policy_file.display().to_string()
        );
        assert_eq!(returns_of(&from_file), eval.returns);
        // Sampled actions reach the bounds at times: their saturated share is a share of the 2 × 120 components
        // (measured 0.079, 19 of them; cargo-mutants: the count itself, `/` → `%`, survived).
        let mut env = default_env(from_file.config()).unwrap();
        let sampled = from_file.play(&mut *env, 2, false, 3, |_, _| {}).unwrap();
        let share = sampled.saturated.unwrap();
        assert!(share > 0.0 && share < 1.0, "{share}");
        assert!(
            (share * 240.0 - (share * 240.0).round()).abs() < 1e-9,
            "{share}"
        );
        assert!(from_file.file_bytes().unwrap() == from_checkpoint.file_bytes().unwrap());
        std::fs::remove_dir_all(run_dir).unwrap();
        std::fs::remove_dir_all(record_dir).unwrap();
    }
}
