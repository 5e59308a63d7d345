//! Sweeps: a grid over configuration keys, as `cargo xtask sweep --grid KEY=V1,V2,...` writes it.
//!
//! A sweep is the product of its [`Axis`]es, each one dotted configuration key with the values it takes. One element
//! of the product is a [`Point`]: one value per axis. A point names itself ([`Point::name`]) from its keys and values
//! alone, so the same grid gives the same names on every machine, and the name is the `reproduce --variant` its runs
//! are trained under (`<results>/<profile>@<name>/`). [`Point::apply`] sets its keys on a resolved configuration
//! and records them in [`Config::sweep`], so `config.toml` and the run's record say which keys the point set.
//!
//! **Values per action.** A value written `V*n_actions` is V times the task's number of actions, resolved per task
//! (the `modern` profile's α = 5·n_actions is `cim.alpha=5*n_actions`); in a name it is written `VxA`.
//!
//! **Names.** `key-value` pairs joined by `_`, in the grid's order; a key is its last dotted segment unless two axes
//! share it, then the whole key. `--grid cim.sigma=0.3 --grid cim.alpha=25*n_actions` gives `sigma-0.3_alpha-25xA`.
//! A value is written as given, so it must itself be a folder-safe word (numbers, `true`, `gaussian`); a name is at
//! most 64 characters ([`super::is_folder_safe_name`]).

use std::fmt;

use crate::error::{AgentError, Result};

use super::{Config, is_folder_safe_name};

/// Where a sweep's keys and values come from, in its errors.
const SOURCE: &str = "--grid";

/// The suffix of a value per action, `5*n_actions`.
const PER_ACTION: &str = "*n_actions";

/// The spelling of a value per action in a point's name, `5xA`.
const PER_ACTION_NAME: &str = "xA";

/// One value of an axis.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisValue {
    /// A value as `--set` reads it (`0.3`, `true`, `gaussian`).
    Literal(String),
    /// `factor * n_actions` of the task, `5*n_actions` (the factor as written, and its value).
    PerAction {
        /// The factor as written, for names and records.
        text: String,
        /// The factor.
        factor: f64,
    },
}

impl AxisValue {
    /// Parses one value of `key`'s axis: `V*n_actions` with a finite number V, or any folder-safe word.
    pub fn parse(key: &str, text: &str) -> Result<Self> {
        let text = text.trim();
        let bad = |reason: String| AgentError::BadValue {
            key: key.to_owned(),
            source_name: SOURCE.to_owned(),
            reason,
        };
        if let Some(factor_text) = text.strip_suffix(PER_ACTION) {
            let factor: f64 = factor_text.trim().parse().map_err(|_| {
                bad(format!(
                    "`{text}`: expected a number before `{PER_ACTION}`, e.g. 5{PER_ACTION}"
                ))
            })?;
            if !factor.is_finite() {
                return Err(bad(format!("`{text}`: the factor must be finite")));
            }
            let factor_text = factor_text.trim().to_owned();
            if !is_folder_safe_name(&factor_text) {
                return Err(bad(format!(
                    "`{text}`: the factor `{factor_text}` must be written with 0-9, `.`, `-` (it names a folder)"
                )));
            }
            return Ok(AxisValue::PerAction {
                text: factor_text,
                factor,
            });
        }
        if !is_folder_safe_name(text) {
            return Err(bad(format!(
                "`{text}`: a sweep value names the point's results folder, so it is written with A-Z, a-z, 0-9, \
                 `-`, `_`, `.` only (numbers, `true`, `gaussian`, or `V{PER_ACTION}`)"
            )));
        }
        Ok(AxisValue::Literal(text.to_owned()))
    }

    /// The value `--set` would be given for a task with `n_actions` actions.
    pub fn resolve(&self, n_actions: usize) -> String {
        match self {
            AxisValue::Literal(text) => text.clone(),
            AxisValue::PerAction { factor, .. } => format!("{:?}", factor * n_actions as f64),
        }
    }

    /// How the value is spelt in a point's name.
    fn name_part(&self) -> String {
        match self {
            AxisValue::Literal(text) => text.clone(),
            AxisValue::PerAction { text, .. } => format!("{text}{PER_ACTION_NAME}"),
        }
    }
}

impl fmt::Display for AxisValue {
    /// As written on the command line (`0.3`, `25*n_actions`): what [`Config::sweep`] records.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AxisValue::Literal(text) => f.write_str(text),
            AxisValue::PerAction { text, .. } => write!(f, "{text}{PER_ACTION}"),
        }
    }
}

/// One key of a sweep and the values it takes, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    key: String,
    values: Vec<AxisValue>,
}

impl Axis {
    /// Parses `KEY=V1,V2,...` (at least one value, no value twice).
    pub fn parse(text: &str) -> Result<Self> {
        let (key, values) = text.split_once('=').ok_or_else(|| AgentError::BadValue {
            key: text.to_owned(),
            source_name: SOURCE.to_owned(),
            reason: "expected KEY=V1,V2,..., e.g. --grid cim.sigma=0.3,1,3".to_owned(),
        })?;
        let key = key.trim();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(AgentError::UnknownKey {
                key: key.to_owned(),
                source_name: SOURCE.to_owned(),
                reason: "expected a dotted configuration key, e.g. cim.sigma".to_owned(),
            });
        }
        let values = values
            .split(',')
            .map(|v| AxisValue::parse(key, v))
            .collect::<Result<Vec<_>>>()?;
        for (i, value) in values.iter().enumerate() {
            if values[..i].contains(value) {
                return Err(AgentError::BadValue {
                    key: key.to_owned(),
                    source_name: SOURCE.to_owned(),
                    reason: format!("`{value}` is given twice"),
                });
            }
        }
        Ok(Self {
            key: key.to_owned(),
            values,
        })
    }

    /// The dotted key.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The values, in order.
    pub fn values(&self) -> &[AxisValue] {
        &self.values
    }
}

/// One point of a sweep: a value for each axis, in the axes' order.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// `(key, value, key as the name spells it)`.
    assignments: Vec<(String, AxisValue, String)>,
}

impl Point {
    /// The keys and values, in the axes' order.
    pub fn assignments(&self) -> impl Iterator<Item = (&str, &AxisValue)> {
        self.assignments.iter().map(|(k, v, _)| (k.as_str(), v))
    }

    /// The value of `key`, if the point sets it.
    pub fn value(&self, key: &str) -> Option<&AxisValue> {
        self.assignments
            .iter()
            .find(|(k, _, _)| k == key)
            .map(|(_, v, _)| v)
    }

    /// The point's name (module docs): `sigma-0.3_alpha-25xA`.
    pub fn name(&self) -> String {
        self.assignments
            .iter()
            .map(|(_, value, short)| format!("{short}-{}", value.name_part()))
            .collect::<Vec<_>>()
            .join("_")
    }

    /// What [`Config::sweep`] records: `key=value` as written, in the axes' order.
    pub fn recorded(&self) -> Vec<String> {
        self.assignments
            .iter()
            .map(|(key, value, _)| format!("{key}={value}"))
            .collect()
    }

    /// Sets the point's keys on `config` (a task with `n_actions` actions) as `--set` would, and records them in
    /// [`Config::sweep`]. The result is not validated here: the caller validates the whole configuration.
    pub fn apply(&self, config: &mut Config, n_actions: usize) -> Result<()> {
        for (key, value, _) in &self.assignments {
            config
                .apply_set(key, &value.resolve(n_actions))
                .map_err(|e| relabel(e, key))?;
        }
        config.sweep = self.recorded();
        Ok(())
    }
}

/// A `--set` error from a sweep's key, said to come from `--grid`.
fn relabel(error: AgentError, key: &str) -> AgentError {
    match error {
        AgentError::UnknownKey { reason, .. } => AgentError::UnknownKey {
            key: key.to_owned(),
            source_name: SOURCE.to_owned(),
            reason,
        },
        AgentError::BadValue { reason, .. } => AgentError::BadValue {
            key: key.to_owned(),
            source_name: SOURCE.to_owned(),
            reason,
        },
        other => other,
    }
}

/// Every point of the product of `axes`, the first axis varying slowest; each point's name is checked to be a
/// folder-safe name. No axis may appear twice.
pub fn expand(axes: &[Axis]) -> Result<Vec<Point>> {
    if axes.is_empty() {
        return Err(AgentError::BadValue {
            key: "<none>".to_owned(),
            source_name: SOURCE.to_owned(),
            reason: "a sweep needs at least one --grid KEY=V1,V2,...".to_owned(),
        });
    }
    for (i, axis) in axes.iter().enumerate() {
        if axes[..i].iter().any(|a| a.key == axis.key) {
            return Err(AgentError::BadValue {
                key: axis.key.clone(),
                source_name: SOURCE.to_owned(),
                reason: "the key has two --grid axes; give all its values in one".to_owned(),
            });
        }
    }
    let short: Vec<String> = axes
        .iter()
        .map(|axis| {
            let last = axis.key.rsplit('.').next().unwrap_or(&axis.key);
            let shared = axes
                .iter()
                .filter(|a| a.key.rsplit('.').next() == Some(last))
                .count()
                > 1;
            if shared {
                axis.key.clone()
            } else {
                last.to_owned()
            }
        })
        .collect();
    let mut points = vec![Point {
        assignments: Vec::new(),
    }];
    for (axis, short) in axes.iter().zip(&short) {
        points = points
            .into_iter()
            .flat_map(|point| {
                axis.values.iter().map(move |value| {
                    let mut next = point.clone();
                    next.assignments
                        .push((axis.key.clone(), value.clone(), short.clone()));
                    next
                })
            })
            .collect();
    }
    for point in &points {
        let name = point.name();
        if !is_folder_safe_name(&name) {
            return Err(AgentError::BadValue {
                key: point.recorded().join(" "),
                source_name: SOURCE.to_owned(),
                reason: format!(
                    "the point's name `{name}` is longer than 64 characters (it names a results folder); sweep \
                     fewer keys at once"
                ),
            });
        }
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes(specs: &[&str]) -> Vec<Axis> {
        specs.iter().map(|s| Axis::parse(s).unwrap()).collect()
    }

    #[test]
    fn the_product_varies_the_first_axis_slowest_and_names_each_point() {
        let points = expand(&axes(&[
            "cim.sigma=0.3,1",
            "cim.alpha=1*n_actions,25*n_actions,7",
        ]))
        .unwrap();
        let names: Vec<String> = points.iter().map(Point::name).collect();
        assert_eq!(
            names,
            [
                "sigma-0.3_alpha-1xA",
                "sigma-0.3_alpha-25xA",
                "sigma-0.3_alpha-7",
                "sigma-1_alpha-1xA",
                "sigma-1_alpha-25xA",
                "sigma-1_alpha-7",
            ]
        );
        assert_eq!(
            points[1].recorded(),
            ["cim.sigma=0.3", "cim.alpha=25*n_actions"]
        );
        // The summary's value columns come from `assignments`, one per axis in the axes' order (cargo-mutants: an
        // empty iterator survived, since only xtask's summary read it).
        let assigned: Vec<(&str, String)> = points[5]
            .assignments()
            .map(|(key, value)| (key, value.to_string()))
            .collect();
        assert_eq!(
            assigned,
            [("cim.sigma", "1".to_owned()), ("cim.alpha", "7".to_owned())]
        );
        assert_eq!(
            points[5].value("cim.alpha").map(ToString::to_string),
            Some("7".to_owned())
        );
        assert_eq!(points[5].value("cim.kernel"), None);
        let axis = Axis::parse("cim.alpha=1*n_actions,7").unwrap();
        assert_eq!(axis.key(), "cim.alpha");
        assert_eq!(axis.values().len(), 2);
    }

    #[test]
    fn keys_that_share_their_last_segment_are_named_in_full() {
        let points = expand(&axes(&[
            "optim.actor_lr=1e-4",
            "kl.d_targ=0.01",
            "cim.alpha=2",
        ]))
        .unwrap();
        assert_eq!(points[0].name(), "actor_lr-1e-4_d_targ-0.01_alpha-2");
        let shared = expand(&axes(&["policy.hidden_x=1", "critic.hidden_x=2"]));
        assert_eq!(
            shared.unwrap()[0].name(),
            "policy.hidden_x-1_critic.hidden_x-2"
        );
    }

    #[test]
    fn per_action_values_resolve_per_task() {
        let value = AxisValue::parse("cim.alpha", "0.2*n_actions").unwrap();
        assert_eq!(value.resolve(3), format!("{:?}", 0.2 * 3.0));
        assert_eq!(value.to_string(), "0.2*n_actions");
        assert_eq!(AxisValue::parse("cim.sigma", "3").unwrap().resolve(17), "3");
    }

    #[test]
    fn bad_grids_are_refused_by_key() {
        for (spec, needle) in [
            ("cim.sigma", "expected KEY=V1"),
            ("=1,2", "dotted configuration key"),
            ("cim..sigma=1", "dotted configuration key"),
            ("cim.sigma=1,1", "given twice"),
            ("cim.sigma=", "names the point"),
            ("policy.hidden=[64,64]", "names the point"),
            ("cim.alpha=x*n_actions", "expected a number"),
            ("cim.alpha=inf*n_actions", "finite"),
        ] {
            let error = Axis::parse(spec).unwrap_err().to_string();
            assert!(error.contains(needle), "{spec}: {error}");
            assert!(error.contains("--grid"), "{spec}: {error}");
        }
        let twice = expand(&axes(&["cim.sigma=1", "cim.sigma=2"])).unwrap_err();
        assert!(twice.to_string().contains("two --grid axes"), "{twice}");
        assert!(
            expand(&[])
                .unwrap_err()
                .to_string()
                .contains("at least one")
        );
        let (sigma, alpha) = (
            format!("cim.sigma={}", "1".repeat(35)),
            format!("cim.alpha={}", "2".repeat(35)),
        );
        assert!(
            expand(&axes(&[&sigma, &alpha]))
                .unwrap_err()
                .to_string()
                .contains("longer than 64")
        );
    }

    #[test]
    fn a_point_sets_and_records_its_keys() {
        let mut config =
            crate::profile::modern(envs::Task::Hopper, crate::config::Algo::PPO_CIM, 0);
        let point = expand(&axes(&["cim.sigma=0.3", "cim.alpha=25*n_actions"])).unwrap()[0].clone();
        point.apply(&mut config, 3).unwrap();
        assert_eq!(config.cim.sigma, 0.3);
        assert_eq!(config.cim.alpha, 75.0);
        assert_eq!(config.sweep, ["cim.sigma=0.3", "cim.alpha=25*n_actions"]);
        let text = config.to_toml_string();
        assert!(
            text.contains("sweep = [\"cim.sigma=0.3\", \"cim.alpha=25*n_actions\"]"),
            "{text}"
        );
        let unknown = expand(&axes(&["cim.sigmaa=1"])).unwrap()[0]
            .apply(&mut config, 3)
            .unwrap_err()
            .to_string();
        assert!(
            unknown.contains("`cim.sigmaa`") && unknown.contains("--grid"),
            "{unknown}"
        );
    }
}
