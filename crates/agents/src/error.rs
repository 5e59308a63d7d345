//! The crate's one error type.
//!
//! Every variant names the offending value and where it came from (a config key, a file, an update index), so a
//! message printed by `cargo xtask train` is enough to fix the input without reading code.

use std::path::PathBuf;

/// Everything that can go wrong in `agents`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AgentError {
    /// A profile name that is not registered. The caller fills in the registered names, so that this module
    /// depends on no registry.
    #[error("unknown profile `{name}`; valid profiles: {valid}")]
    UnknownProfile {
        /// The name given.
        name: String,
        /// The registered profiles, comma-separated.
        valid: String,
    },
    /// An algorithm name that is not registered (filled in as for [`AgentError::UnknownProfile`]).
    #[error("unknown algorithm `{name}`; valid algorithms: {valid}")]
    UnknownAlgo {
        /// The name given.
        name: String,
        /// The registered algorithms, comma-separated.
        valid: String,
    },
    /// A task name `envs` does not know.
    #[error("unknown task `{name}`: {reason}")]
    UnknownTask {
        /// The name given.
        name: String,
        /// `envs`' message (it lists the valid names).
        reason: String,
    },
    /// A `--set` or TOML key that is not a configuration field.
    #[error("unknown configuration key `{key}` (from {source_name}): {reason}")]
    UnknownKey {
        /// The dotted key.
        key: String,
        /// Where it came from: `--set`, or a file path.
        source_name: String,
        /// The deserialiser's message (it lists the expected fields).
        reason: String,
    },
    /// A value of the wrong type or an unparsable override.
    #[error("bad value for `{key}` (from {source_name}): {reason}")]
    BadValue {
        /// The dotted key (or `<file>` when the whole file failed to parse).
        key: String,
        /// Where it came from.
        source_name: String,
        /// What is wrong.
        reason: String,
    },
    /// A key of the `env` section the task does not have, or a value it cannot take (names the key and the task).
    #[error("configuration section `env`: {0}")]
    EnvOption(#[from] envs::OptionError),
    /// A configuration value outside its domain.
    #[error("configuration value `{key}` = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// The dotted key.
        key: String,
        /// The value given, formatted.
        value: String,
        /// The domain, e.g. `(0, 1)`.
        expected: String,
    },
    /// A command-line or function argument outside its domain (not a configuration key: it changes no result).
    #[error("{flag} {value} is out of range: expected {expected}")]
    ArgumentOutOfRange {
        /// The flag or argument, e.g. `--jobs`.
        flag: String,
        /// The value given.
        value: String,
        /// The domain.
        expected: String,
    },
    /// `run.num_envs` > 1 under an update trigger that fires at the end of one episode (the episode-based profiles
    /// `paper`, `paper-filled`, `released` and `quick`; docs/PROTOCOLS.md says why each refuses).
    #[error(
        "run.num_envs = {num_envs} under profile `{profile}` with update.trigger = {trigger}: {reason}; use \
         run.num_envs = 1 (several runs on the cores: `cargo xtask reproduce --jobs`), or a fixed-length rollout \
         (update.trigger = rollout, as the `modern` profile)"
    )]
    NumEnvsUnsupported {
        /// The profile the configuration came from.
        profile: String,
        /// The update trigger, as `config.toml` writes it.
        trigger: String,
        /// The number of environments asked for.
        num_envs: u32,
        /// Why this trigger has no meaning for several environments.
        reason: String,
    },
    /// A reward or observation from the environment that is NaN or infinite.
    #[error(
        "non-finite {what} from the environment at env step {env_step} (episode {episode}): {value}"
    )]
    NonFiniteEnv {
        /// `reward` or `observation[i]`.
        what: String,
        /// The value.
        value: f64,
        /// Global env-step counter.
        env_step: u64,
        /// Episode index (0-based).
        episode: u64,
    },
    /// A loss that became NaN or infinite; training stopped, the last good checkpoint is kept.
    #[error(
        "non-finite {what} at update {update}; training stopped, the last good checkpoint is kept. \
         Last metrics row: {last_row}"
    )]
    NonFiniteLoss {
        /// Which quantity (`actor loss`, `value loss`, `actor parameters`).
        what: String,
        /// The update index (0-based) at which it happened.
        update: u64,
        /// The last CSV row written, or `none`.
        last_row: String,
    },
    /// The run folder holds a run whose configuration differs from the requested one.
    #[error(
        "{dir} holds a run with a different configuration (first difference: `{key}`: stored {stored}, \
         requested {requested}); train it into another folder (train: --out DIR; reproduce: --variant NAME) or \
         delete this one"
    )]
    ConfigMismatch {
        /// The run folder.
        dir: PathBuf,
        /// The first differing dotted key.
        key: String,
        /// The stored value.
        stored: String,
        /// The requested value.
        requested: String,
    },
    /// A folder with no trained policy to load: neither a checkpoint with its configuration nor a policy file.
    #[error(
        "{dir} holds no policy: neither checkpoint.bin with config.toml (a run folder) nor policy.bin (a records tree \
         keeps one only for the runs its answer page shows)"
    )]
    NoPolicy {
        /// The folder.
        dir: PathBuf,
    },
    /// A checkpoint that does not belong to this configuration or is unreadable.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Another process holds the run folder (it is training or evaluating it).
    #[error(
        "{dir} is in use by {holder}; wait for it to finish or stop it (a killed process's lock is released by \
         the operating system)"
    )]
    RunLocked {
        /// The run folder.
        dir: PathBuf,
        /// Who holds it: pid, host and start time, as its lock file says.
        holder: String,
    },
    /// A `--set` or TOML override that contradicts a command-line flag (`task`, `algo`, `seed`, `profile`).
    #[error(
        "`{key}` = {overridden} (from {source_name}) contradicts {flag} {given}; change the flag instead, or drop \
         the override"
    )]
    Contradiction {
        /// The configuration key.
        key: String,
        /// The value the override sets.
        overridden: String,
        /// Where the override came from: `--set` or a file path.
        source_name: String,
        /// The flag it contradicts, e.g. `--task`.
        flag: String,
        /// The flag's value.
        given: String,
    },
    /// A run folder that cannot be evaluated or resumed (missing files, bad JSON, ...).
    #[error("run folder {path}: {reason}")]
    RunFolder {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The progress callback of [`crate::run::train_interruptible`] asked the run to stop. A checkpoint of the last
    /// update was written first, so training the same folder again resumes from there.
    #[error("run interrupted after update {updates}; the checkpoint in {dir} resumes it", dir = dir.display())]
    Interrupted {
        /// The run folder.
        dir: PathBuf,
        /// Updates done (and checkpointed).
        updates: u64,
    },
    /// An I/O error on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The TensorBoard event file could not be written or read back.
    #[error("TensorBoard event file: {0}")]
    Events(#[from] tfevents::Error),
    /// An error from the environment (`envs`).
    #[error("environment: {0}")]
    Env(String),
    /// An error from the network library (`nn`).
    #[error("network: {0}")]
    Nn(String),
    /// An error from `divergence`.
    #[error("divergence: {0}")]
    Divergence(String),
    /// A rollout whose bootstrap rows are not the rows that need V(s_{t+1}) ([`crate::trainer::Rollout::check_bootstraps`]):
    /// a caller bug in a hand-built rollout, reported instead of read as V = 0.
    #[error("rollout row {row} {reason}")]
    RolloutBootstrap {
        /// The first row whose bootstrap entry is wrong.
        row: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// Inconsistent sizes handed to a library function (a caller bug, reported instead of panicking).
    #[error("shape mismatch in {what}: expected {expected}, got {got}")]
    Shape {
        /// Which buffer.
        what: String,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
}

impl AgentError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn out_of_range(key: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        Self::OutOfRange {
            key: key.to_owned(),
            value: value.to_string(),
            expected: expected.to_owned(),
        }
    }
}

/// Shorthand used throughout the crate.
pub type Result<T, E = AgentError> = std::result::Result<T, E>;

/// `runs`' typed errors keep their meaning: a held lock is [`AgentError::RunLocked`], a file that breaks the
/// contract is [`AgentError::RunFolder`], an OS error is [`AgentError::Io`] with the action in its message.
impl From<runs::Error> for AgentError {
    fn from(e: runs::Error) -> Self {
        match e {
            runs::Error::Locked { dir, holder } => AgentError::RunLocked { dir, holder },
            runs::Error::Malformed { path, reason } => AgentError::RunFolder { path, reason },
            runs::Error::Io {
                path,
                action,
                source,
            } => AgentError::io(
                path,
                std::io::Error::new(source.kind(), format!("{action}: {source}")),
            ),
            other => AgentError::RunFolder {
                path: std::path::PathBuf::new(),
                reason: other.to_string(),
            },
        }
    }
}

/// `divergence`'s typed errors become [`AgentError::Divergence`] with their message, so `?` converts them.
impl From<divergence::Error> for AgentError {
    fn from(e: divergence::Error) -> Self {
        AgentError::Divergence(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `runs` error keeps its file and its kind through `?`: malformed content is a run-folder error, an OS error
    /// stays an I/O error whose message says what was being done.
    #[test]
    fn runs_errors_keep_their_file_and_kind() {
        let e: AgentError = runs::Error::Malformed {
            path: "r/run.json".into(),
            reason: "bad JSON".into(),
        }
        .into();
        assert!(
            matches!(&e, AgentError::RunFolder { path, .. } if path.ends_with("run.json")),
            "{e}"
        );
        let e: AgentError = runs::Error::Io {
            path: "r/eval.json".into(),
            action: "read",
            source: std::io::Error::from(std::io::ErrorKind::NotFound),
        }
        .into();
        assert!(
            matches!(&e, AgentError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound),
            "{e}"
        );
        assert!(e.to_string().contains("r/eval.json: read:"), "{e}");
    }
}
