//! `cargo xtask train --reach-trace FILE`: per update of this process, where an output-space CIM penalty stands
//! under its own kernel ([`divergence::batch::outputs_reach`]): the share of output differences it repels and
//! rewards, and the largest |δμ| and |δσ|. No run file keeps it; this CSV is the trace.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::config::Config;
use crate::error::{AgentError, Result};

use super::Progress;

/// The `--reach-trace` CSV: one row per update of this process.
#[derive(Debug)]
pub struct ReachTrace {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl ReachTrace {
    const HEADER: &'static str = "update,env_steps,elements,repelling_share,rewarding_share,max_abs_delta_mean,max_abs_delta_sigma";

    /// Refuses a configuration without an output-space CIM penalty (there would be nothing to trace).
    pub fn create(path: &Path, config: &Config) -> Result<Self> {
        let objective = config.build_objective()?;
        if objective.outputs_kernel().is_none() {
            return Err(AgentError::BadValue {
                key: "cim.space".to_owned(),
                source_name: format!("--reach-trace {}", path.display()),
                reason: format!(
                    "{} with cim.space = \"{}\" has no output-space CIM penalty to trace (only ppo-cim, ppo-cim-1 \
                     and ppo-cim-2 with cim.space = \"outputs\")",
                    config.algo, config.cim.space
                ),
            });
        }
        let file = std::fs::File::create(path).map_err(|e| AgentError::io(path, e))?;
        let mut out = std::io::BufWriter::new(file);
        writeln!(out, "{}", Self::HEADER).map_err(|e| AgentError::io(path, e))?;
        Ok(Self {
            path: path.to_owned(),
            out,
        })
    }

    /// Appends the row of one update (nothing for an update without a traced penalty).
    pub fn write(&mut self, p: &Progress) -> Result<()> {
        let Some(r) = p.outputs_reach else {
            return Ok(());
        };
        writeln!(
            self.out,
            "{},{},{},{},{},{},{}",
            // metrics.csv's 0-based `update` of the row this update wrote.
            p.updates - 1,
            p.env_steps,
            r.elements,
            r.repelling_share(),
            r.rewarding_share(),
            r.max_abs_delta_mean,
            r.max_abs_delta_sigma
        )
        .map_err(|e| AgentError::io(&self.path, e))
    }

    /// An already finished run trains no update, so its trace would be empty: removes it and says so.
    pub fn discard(self) -> Result<()> {
        let Self { path, out } = self;
        drop(out);
        std::fs::remove_file(&path).map_err(|e| AgentError::io(&path, e))?;
        Err(AgentError::RunFolder {
            path,
            reason:
                "the run is already finished, so no update ran to trace; train into a new folder"
                    .to_owned(),
        })
    }

    /// Flushes the trace; returns its path.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.out
            .flush()
            .map_err(|e| AgentError::io(&self.path, e))?;
        Ok(self.path)
    }
}

#[cfg(test)]
mod tests {
    use super::ReachTrace;
    use crate::config::Algo;
    use crate::error::AgentError;

    /// A traced run writes one row per update after the header: the update's 0-based index and env steps, then the
    /// penalty's reach over the batch's 128 output differences (Pendulum: one μ and one σ in each of 64 rows), with
    /// shares in [0, 1] (cargo-mutants: `write` → `Ok(())` survived).
    #[test]
    fn a_traced_run_writes_one_row_per_update() {
        let config = crate::run::test_config(
            "modern",
            "pendulum",
            Algo::PPO_CIM,
            0,
            &[
                ("cim.space", "outputs"),
                ("run.budget", "128"),
                ("update.batch_size", "64"),
                ("update.minibatch_size", "64"),
                ("eval.episodes", "1"),
            ],
        );
        let (dir, path) = (
            crate::run::scratch("reach-trace-run"),
            crate::run::scratch("reach-trace-rows.csv"),
        );
        let mut trace = ReachTrace::create(&path, &config).unwrap();
        crate::run::train(&config, &dir, |p| trace.write(p).unwrap()).unwrap();
        let text = std::fs::read_to_string(trace.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        assert_eq!(lines[0], ReachTrace::HEADER);
        for (update, line) in lines[1..].iter().enumerate() {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), 7, "{line}");
            let steps = 64 * (update + 1);
            assert_eq!(
                fields[..3],
                [&update.to_string(), &steps.to_string(), "128"],
                "{line}"
            );
            for share in &fields[3..5] {
                let share: f64 = share.parse().unwrap();
                assert!((0.0..=1.0).contains(&share), "{line}");
            }
        }
        std::fs::remove_dir_all(dir).unwrap();
        std::fs::remove_file(path).unwrap();
    }

    /// Discarding the trace of an already finished run removes its file and says why it is refused (cargo-mutants:
    /// `discard` → `Ok(())` survived); a configuration without an output-space penalty has nothing to trace.
    #[test]
    fn a_discarded_trace_is_removed_and_refused() {
        let config = crate::run::test_config(
            "modern",
            "hopper",
            Algo::PPO_CIM,
            0,
            &[("cim.space", "outputs")],
        );
        let path = crate::run::scratch("reach-trace.csv");
        let trace = ReachTrace::create(&path, &config).unwrap();
        assert!(path.is_file());
        match trace.discard() {
            Err(AgentError::RunFolder { path: p, reason }) => {
                assert_eq!(p, path);
                assert!(reason.contains("already finished"), "{reason}");
            }
            other => panic!("expected RunFolder, got {other:?}"),
        }
        assert!(!path.exists(), "the discarded trace is removed");

        let clip = crate::run::test_config("modern", "hopper", Algo::PPO_CLIP, 0, &[]);
        let err = ReachTrace::create(&path, &clip).unwrap_err();
        assert!(
            matches!(err, AgentError::BadValue { ref key, .. } if key == "cim.space"),
            "{err:?}"
        );
        assert!(
            !path.exists(),
            "nothing is written for a refused configuration"
        );
    }
}
