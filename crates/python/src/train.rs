//! `ppo_cim.train`, `ppo_cim.load_record`, `ppo_cim.load_results`: `agents::run` as `cargo xtask train` drives it.
//!
//! Records cross into Python as JSON text (serde_json of the crate's own types); the Python half parses it with
//! `json.loads`, so every value arrives as a dict, list, str, int, float, bool or None.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};

use agents::AgentError;
use agents::config::Algo;
use runs::RunRecord;
use runs::record::RECORD_FILE;

/// A configuration mistake is the caller's (ValueError); anything else is a failure of the run (RuntimeError).
fn agent_error(e: AgentError) -> PyErr {
    match e {
        AgentError::UnknownProfile { .. }
        | AgentError::UnknownAlgo { .. }
        | AgentError::UnknownTask { .. }
        | AgentError::UnknownKey { .. }
        | AgentError::BadValue { .. }
        | AgentError::OutOfRange { .. }
        | AgentError::Contradiction { .. }
        | AgentError::ConfigMismatch { .. } => PyValueError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// A run folder or record that cannot be read (missing, malformed, locked) is a failure of the files (RuntimeError),
/// with the crate's message naming the file.
fn runs_error(e: runs::Error) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// One `--set` value as the command line would spell it: strings as they are, booleans in TOML's lowercase,
/// numbers by Python's `str` (which round-trips floats).
fn set_value(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(if b.is_true() { "true" } else { "false" }.to_owned());
    }
    if let Ok(s) = value.extract::<String>() {
        return Ok(s);
    }
    if value.extract::<i64>().is_ok() || value.extract::<f64>().is_ok() {
        return Ok(value.str()?.to_string());
    }
    Err(PyValueError::new_err(format!(
        "overrides[{key:?}]: expected a str, bool, int or float, got {}",
        value.get_type().name()?
    )))
}

fn json_text<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// train(task, algo, profile="paper", seed=0, out=None, overrides=None, episodes=None, steps=None)
/// --
///
/// Trains one run exactly as `cargo xtask train --task TASK --algo ALGO --profile PROFILE --seed SEED [--out OUT]
/// [--episodes N] [--set KEY=VALUE ...]` does, and returns the JSON text of its record.json.
#[pyfunction]
#[pyo3(signature = (task, algo, profile="paper", seed=0, out=None, overrides=None, episodes=None, steps=None))]
#[allow(clippy::too_many_arguments)]
fn train(
    py: Python<'_>,
    task: &str,
    algo: &str,
    profile: &str,
    seed: u64,
    out: Option<PathBuf>,
    overrides: Option<Bound<'_, PyDict>>,
    episodes: Option<u64>,
    steps: Option<u64>,
) -> PyResult<(String, String)> {
    let algo: Algo = algo.parse().map_err(agent_error)?;
    let mut sets = Vec::new();
    match (episodes, steps) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give episodes or steps, not both (each sets run.budget_unit and run.budget)",
            ));
        }
        (Some(n), None) => {
            sets.push(("run.budget_unit".to_owned(), "episodes".to_owned()));
            sets.push(("run.budget".to_owned(), n.to_string()));
        }
        (None, Some(n)) => {
            sets.push(("run.budget_unit".to_owned(), "env-steps".to_owned()));
            sets.push(("run.budget".to_owned(), n.to_string()));
        }
        (None, None) => {}
    }
    if let Some(overrides) = overrides {
        for (key, value) in overrides.iter() {
            let key: String = key.extract().map_err(|_| {
                PyValueError::new_err("overrides: every key must be a str such as \"cim.sigma\"")
            })?;
            let value = set_value(&key, &value)?;
            sets.push((key, value));
        }
    }
    let config =
        agents::run::resolve_config(profile, task, algo, seed, None, &sets).map_err(agent_error)?;
    let out = out.unwrap_or_else(|| agents::run::default_out_dir(&config));
    let mut interrupt: Option<PyErr> = None;
    let outcome = py.detach(|| {
        agents::run::train_interruptible(&config, &out, 1, |_| {
            // Python's signal handlers run only on the main thread holding the GIL: take it once per update to let
            // them run, and stop at a KeyboardInterrupt (or any exception a handler raises).
            match Python::attach(|py| py.check_signals()) {
                Ok(()) => std::ops::ControlFlow::Continue(()),
                Err(e) => {
                    interrupt = Some(e);
                    std::ops::ControlFlow::Break(())
                }
            }
        })
    });
    match outcome {
        Ok(summary) => {
            let record = RunRecord::read(&summary.out_dir.join(RECORD_FILE)).map_err(runs_error)?;
            Ok((summary.out_dir.display().to_string(), json_text(&record)?))
        }
        Err(AgentError::Interrupted { .. }) if interrupt.is_some() => {
            Err(interrupt.unwrap_or_else(|| PyRuntimeError::new_err("interrupted")))
        }
        Err(e) => Err(agent_error(e)),
    }
}

/// load_record(path)
/// --
///
/// The JSON text of a record.json (a file, or a run folder holding one), checked by `RunRecord::read`.
#[pyfunction]
fn load_record(path: PathBuf) -> PyResult<String> {
    let file = if path.is_dir() {
        path.join(RECORD_FILE)
    } else {
        path
    };
    json_text(&RunRecord::read(&file).map_err(runs_error)?)
}

/// Every run under `dir`: folders holding a record.json, and raw run folders (run.json, no record) read into their
/// record in memory, in sorted path order.
fn find_runs(dir: &Path, out: &mut Vec<RunRecord>) -> PyResult<()> {
    let record = dir.join(RECORD_FILE);
    if record.is_file() {
        out.push(RunRecord::read(&record).map_err(runs_error)?);
        return Ok(());
    }
    if dir.join(agents::run::files::RUN).is_file() {
        out.push(RunRecord::from_run_dir(dir, None).map_err(runs_error)?);
        return Ok(());
    }
    let entries = std::fs::read_dir(dir)
        .map_err(|e| PyValueError::new_err(format!("{}: {e}", dir.display())))?;
    let mut subdirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    subdirs.sort();
    for sub in subdirs {
        find_runs(&sub, out)?;
    }
    Ok(())
}

/// One flat row of a record: `run.json`'s scalar fields under their names, the record's variant and code version,
/// and the evaluation's scalars under `eval_` (the other mode's under `eval_other_`).
fn row(record: &RunRecord) -> PyResult<serde_json::Map<String, serde_json::Value>> {
    use serde_json::Value;
    let mut row = serde_json::Map::new();
    let scalars = |value: Value, prefix: &str, row: &mut serde_json::Map<String, Value>| {
        if let Value::Object(map) = value {
            for (k, v) in map {
                if !(v.is_object() || v.is_array()) {
                    row.insert(format!("{prefix}{k}"), v);
                }
            }
        }
    };
    let to_value = |v: &dyn erased::Ser| v.value();
    scalars(to_value(&record.info)?, "", &mut row);
    row.insert(
        "variant".into(),
        record.variant.clone().map_or(Value::Null, Value::String),
    );
    row.insert(
        "code_version".into(),
        Value::String(record.code_version.clone()),
    );
    if let Some(eval) = &record.eval {
        scalars(to_value(eval)?, "eval_", &mut row);
        if let Some(other) = &eval.other_mode {
            scalars(to_value(other.as_ref())?, "eval_other_", &mut row);
        }
    }
    Ok(row)
}

/// serde values of different types behind one reference (for `row`).
mod erased {
    use pyo3::PyResult;
    use pyo3::exceptions::PyRuntimeError;

    pub(super) trait Ser {
        fn value(&self) -> PyResult<serde_json::Value>;
    }
    impl<T: serde::Serialize> Ser for T {
        fn value(&self) -> PyResult<serde_json::Value> {
            serde_json::to_value(self).map_err(|e| PyRuntimeError::new_err(e.to_string()))
        }
    }
}

/// load_results(dir)
/// --
///
/// The JSON text of a list of rows, one per run under `dir` (see `ppo_cim.load_results`).
#[pyfunction]
fn load_results(dir: PathBuf) -> PyResult<String> {
    if !dir.is_dir() {
        return Err(PyValueError::new_err(format!(
            "{}: not a folder",
            dir.display()
        )));
    }
    let mut records = Vec::new();
    find_runs(&dir, &mut records)?;
    let rows = records.iter().map(row).collect::<PyResult<Vec<_>>>()?;
    json_text(&rows)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add_function(wrap_pyfunction!(load_record, m)?)?;
    m.add_function(wrap_pyfunction!(load_results, m)?)?;
    Ok(())
}
