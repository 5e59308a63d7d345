//! Small pieces several commands share: `--set` parsing, shell quoting, and the name of the variable through which a
//! job script extends the interrupt message. A leaf module (it imports no other module of xtask), so that `train`,
//! `reproduce`, `slurm` and `progress` can all use them without importing one another.

use anyhow::Context;

/// The environment variable through which a job script adds its own way of resuming (e.g. the `sbatch` command
/// that resubmits this array task) to the interrupt message.
pub const RESUME_HINT_VAR: &str = "XTASK_RESUME_HINT";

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

/// Quotes `value` for a POSIX shell (unchanged when it needs no quotes), through the `shlex` crate rather than by
/// hand. Its output is as correct in every place the Slurm script and the resume hint put a word: a command line, `cd`, a
/// word glued after a closing `"` (`export ...="sbatch ... "WORD`) and `--wrap`'s nested command. It quotes a little
/// more than a POSIX shell needs (`=` and `,` too), which costs a pair of quotes, never a meaning.
pub fn shell_quote(value: &str) -> String {
    // A NUL byte is the one thing a shell word cannot hold (shlex's only error), and no argument, path or name
    // reaching here can contain one: the OS passes arguments and paths as C strings. `allow_nul` keeps such a byte
    // inside the quotes rather than failing, so the quoter has no error left and `unwrap_or` never takes its arm.
    shlex::Quoter::new()
        .allow_nul(true)
        .quote(value)
        .unwrap_or(std::borrow::Cow::Borrowed(value))
        .into_owned()
}
