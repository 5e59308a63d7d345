//! Fixtures shared by the integration tests.

use report::load::{EvalResult, Run, RunKey};

/// A finished `paper` run with only a Table-3 evaluation (mean action, 100 episodes), as the unit tests'
/// `load::finished_run` builds it.
pub fn finished_run(task: &str, algo: &str, seed: u64, mean: f64, std: f64) -> Run {
    Run::evaluated(
        RunKey {
            profile: "paper".into(),
            task: task.into(),
            algo: algo.into(),
            seed,
        },
        EvalResult {
            episodes: 100,
            deterministic: true,
            mean,
            std,
            returns: Vec::new(),
            saturated: None,
            other_mode: None,
        },
    )
}
