//! Overrides on the TOML form of a configuration: `--set key=value` with dotted keys, a TOML document of any subset
//! of the keys, and the first difference between two configurations (what a refused reuse of a run folder names).

use std::path::Path;

use crate::error::{AgentError, Result};

use super::Config;

use runs::toml_first_difference;

/// Keys that a configuration may lack: they are written to `config.toml` only when set, so that adding them changed
/// no existing run's recorded configuration. `--set` accepts them although the serialised table has no such entry.
pub const OPTIONAL_FLOAT_KEYS: &[&str] = &["kl.beta_min", "kl.beta_max"];

/// Integer keys written to `config.toml` only when they differ from their default (`run.num_envs`, default 1), for
/// the same reason as [`OPTIONAL_FLOAT_KEYS`].
pub const OPTIONAL_INTEGER_KEYS: &[&str] = &["run.num_envs"];

/// Switches skipped in the configuration's TOML form when on (`run.tensorboard`, default true).
pub const OPTIONAL_BOOL_KEYS: &[&str] = &["run.tensorboard"];

/// Keys that change no result and so are no part of a run's identity: `config.toml` never records them
/// ([`Config::identity`] sets them to their defaults) and [`Config::first_difference`] ignores them, so a run is resumed or reused
/// whatever their values (the number of threads is of this kind too, but no configuration key).
pub const RUN_TIME_KEYS: &[&str] = &["run.tensorboard"];

fn parse_set_value(raw: &str) -> toml::Value {
    // A bare word such as `gaussian` is not valid TOML; treat anything unparsable as a string.
    let doc = format!("v = {raw}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(raw.to_owned())),
        Err(_) => toml::Value::String(raw.to_owned()),
    }
}

impl Config {
    /// The table as a configuration. An integer for a float field reads as that float (the `toml` crate's
    /// deserializer widens it), so `env.reset_noise_scale = 0` means 0.0.
    fn from_table(table: toml::Table, key: &str, source_name: &str) -> Result<Self> {
        let text = toml::to_string(&table).map_err(|e| AgentError::BadValue {
            key: key.to_owned(),
            source_name: source_name.to_owned(),
            reason: e.to_string(),
        })?;
        toml::from_str::<Config>(&text).map_err(|e| {
            let reason = e.message().to_owned();
            if reason.contains("unknown field") {
                AgentError::UnknownKey {
                    key: key.to_owned(),
                    source_name: source_name.to_owned(),
                    reason,
                }
            } else {
                AgentError::BadValue {
                    key: key.to_owned(),
                    source_name: source_name.to_owned(),
                    reason,
                }
            }
        })
    }

    /// Sets one dotted key (`cim.sigma`, `optim.actor_lr`, `run.budget`) from its textual value.
    ///
    /// The value is read as a TOML value (`0.5`, `true`, `[64, 64]`), or as a string when it is not one
    /// (`gaussian`). An integer given for a float field is accepted.
    pub fn apply_set(&mut self, key: &str, raw_value: &str) -> Result<()> {
        let mut table = self.to_table();
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(AgentError::UnknownKey {
                key: key.to_owned(),
                source_name: "--set".to_owned(),
                reason: "empty key segment".to_owned(),
            });
        }
        // The `env` section is written only with the keys that are set, so the table may lack it or some of its
        // fields: its fields are its declared keys. With the section in place, `env` alone and `env.<key>.<more>`
        // are refused for what they are (a section, a field that is not a section).
        let env_keys = (parts[0] == "env").then_some(&super::EnvConfig::KEYS[..]);
        if env_keys.is_some() {
            table
                .entry("env")
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        }
        let mut node = &mut table;
        for part in &parts[..parts.len() - 1] {
            match node.get_mut(*part) {
                Some(toml::Value::Table(t)) => node = t,
                _ => {
                    return Err(AgentError::UnknownKey {
                        key: key.to_owned(),
                        source_name: "--set".to_owned(),
                        reason: format!("`{part}` is not a configuration section"),
                    });
                }
            }
        }
        let leaf = parts[parts.len() - 1];
        let mut value = parse_set_value(raw_value);
        match node.get(leaf) {
            None if OPTIONAL_FLOAT_KEYS.contains(&key)
                || OPTIONAL_INTEGER_KEYS.contains(&key)
                || OPTIONAL_BOOL_KEYS.contains(&key) => {}
            None if env_keys.is_some_and(|keys| keys.contains(&leaf)) => {}
            None => {
                return Err(AgentError::UnknownKey {
                    key: key.to_owned(),
                    source_name: "--set".to_owned(),
                    reason: format!("no field `{leaf}` here; fields: {}", {
                        let mut k: Vec<&str> = match env_keys {
                            Some(keys) => keys.to_vec(),
                            None => node.keys().map(String::as_str).collect(),
                        };
                        k.sort_unstable();
                        k.join(", ")
                    }),
                });
            }
            Some(toml::Value::Table(_)) => {
                return Err(AgentError::BadValue {
                    key: key.to_owned(),
                    source_name: "--set".to_owned(),
                    reason: "this is a section; set one of its fields".to_owned(),
                });
            }
            // A numeric-looking value for a string field (`task = 1`) stays a string.
            Some(toml::Value::String(_)) => {
                if !matches!(value, toml::Value::String(_)) {
                    value = toml::Value::String(raw_value.to_owned());
                }
            }
            Some(_) => {}
        }
        node.insert(leaf.to_owned(), value);
        *self = Self::from_table(table, key, "--set")?;
        Ok(())
    }

    /// Overrides fields from a TOML document: any subset of the config's keys, nested as in `config.toml`.
    pub fn apply_toml_str(&mut self, text: &str, source_name: &str) -> Result<()> {
        let overrides: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| AgentError::BadValue {
                    key: "<file>".to_owned(),
                    source_name: source_name.to_owned(),
                    reason: e.message().to_owned(),
                })?;
        fn merge(
            base: &mut toml::Table,
            over: toml::Table,
            prefix: &str,
            first_key: &mut Option<String>,
        ) {
            for (k, v) in over {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                first_key.get_or_insert_with(|| key.clone());
                match (base.get_mut(&k), v) {
                    (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                        merge(b, o, &key, first_key)
                    }
                    (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => {
                        base.insert(k, toml::Value::Float(i as f64));
                    }
                    (_, v) => {
                        base.insert(k, v);
                    }
                }
            }
        }
        let mut table = self.to_table();
        let mut first = None;
        merge(&mut table, overrides, "", &mut first);
        *self = Self::from_table(table, first.as_deref().unwrap_or("<file>"), source_name)?;
        Ok(())
    }

    /// [`Config::apply_toml_str`] on a file.
    pub fn apply_toml_file(&mut self, path: &Path) -> Result<()> {
        let text = std::fs::read_to_string(path).map_err(|e| AgentError::io(path, e))?;
        self.apply_toml_str(&text, &path.display().to_string())
    }

    /// The first key whose value differs between two configs: `(key, self's value, other's value)`, by the one
    /// TOML comparison a record's configuration check uses too ([`runs::toml_first_difference`]). The
    /// [`RUN_TIME_KEYS`] are no part of a run's identity and are not compared.
    pub fn first_difference(&self, other: &Config) -> Option<(String, String, String)> {
        toml_first_difference(
            &toml::Value::Table(self.identity().to_table()),
            &toml::Value::Table(other.identity().to_table()),
            "",
        )
    }
}
