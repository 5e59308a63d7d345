//! The `env` section: the environments' random stream and the task's Gymnasium keyword arguments, set with
//! `--set env.<key>=<value>`, recorded in config.toml only when set, checked against the task, and reaching the
//! environment a run trains on.

use agents::AgentError;
use agents::config::{Algo, EnvConfig};
use agents::run::{Facts, config_file_text, resolve_config};
use envs::{Env, EnvRng, RngKind, Task};

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
        .collect()
}

/// `modern` on Hopper with PPO-Clip and the given `--set` pairs.
fn modern_hopper(pairs: &[(&str, &str)]) -> agents::Result<agents::config::Config> {
    resolve_config("modern", "hopper", Algo::PPO_CLIP, 0, None, &sets(pairs))
}

fn facts() -> Facts {
    Facts {
        obs_dim: 11,
        act_dim: 3,
        mujoco_version: "test".into(),
    }
}

#[test]
fn the_section_is_recorded_only_when_set() {
    for profile in ["paper", "paper-filled", "released", "modern", "quick"] {
        let plain = resolve_config(profile, "hopper", Algo::PPO_CLIP, 0, None, &[]).unwrap();
        assert!(plain.env.is_default());
        assert!(
            !config_file_text(&plain, &facts()).contains("[env]"),
            "{profile}"
        );
    }
    let set = modern_hopper(&[
        ("env.rng", "numpy"),
        ("env.terminate_when_unhealthy", "false"),
        ("env.healthy_z_range", "[0.5, inf]"),
        ("env.reset_noise_scale", "0"),
    ])
    .unwrap();
    assert_eq!(set.env.rng, RngKind::Numpy);
    assert_eq!(set.env.terminate_when_unhealthy, Some(false));
    assert_eq!(set.env.healthy_z_range, Some([0.5, f64::INFINITY]));
    assert_eq!(set.env.reset_noise_scale, Some(0.0));
    let text = config_file_text(&set, &facts());
    assert!(
        text.contains("[env]") && text.contains("rng = \"numpy\""),
        "{text}"
    );
    // The recorded file reads back to the same configuration.
    let mut back = modern_hopper(&[]).unwrap();
    let section = text
        .split("[env]")
        .nth(1)
        .and_then(|rest| rest.split("\n[").next())
        .unwrap();
    back.apply_toml_str(&format!("[env]{section}"), "config.toml")
        .unwrap();
    assert_eq!(back.env, set.env);
    assert_eq!(
        back.first_difference(&set),
        None,
        "a file's section equals --set's"
    );
}

/// `env` is a section even when the profile leaves it empty, and its fields are not sections.
#[test]
fn the_env_section_and_its_fields_are_refused_for_what_they_are() {
    let set = |key: &str| modern_hopper(&[(key, "1")]);
    let e = set("env").unwrap_err();
    assert!(
        matches!(&e, AgentError::BadValue { key, .. } if key == "env"),
        "{e}"
    );
    let e = set("env.reset_noise_scale.x").unwrap_err();
    assert!(
        matches!(&e, AgentError::UnknownKey { key, reason, .. }
            if key == "env.reset_noise_scale.x" && reason.contains("`reset_noise_scale` is not a configuration section")),
        "{e}"
    );
}

/// The section's numbers are reals: integers, alone or in a range, from `--set` or from a file, read as floats.
#[test]
fn integers_in_the_env_section_read_as_reals() {
    let set = modern_hopper(&[
        ("env.healthy_z_range", "[1, 2]"),
        ("env.reset_noise_scale", "0"),
    ])
    .unwrap();
    assert_eq!(set.env.healthy_z_range, Some([1.0, 2.0]));
    assert_eq!(set.env.reset_noise_scale, Some(0.0));
    let mut from_file = modern_hopper(&[]).unwrap();
    from_file
        .apply_toml_str(
            "[env]\nhealthy_z_range = [1, 2]\nreset_noise_scale = 0\n",
            "over.toml",
        )
        .unwrap();
    assert_eq!(from_file.env, set.env);
}

/// The default stream (ChaCha8) is never written, also when another key of the section is: the section then holds
/// exactly the keys that were set, as the committed config.toml files have it (cargo-mutants: writing `rng` always
/// survived, since every other test either set `rng` or left the section empty).
#[test]
fn the_default_stream_is_not_written_beside_a_set_key() {
    let set = modern_hopper(&[("env.reset_noise_scale", "0.01")]).unwrap();
    assert_eq!(set.env.rng, RngKind::ChaCha8);
    let text = config_file_text(&set, &facts());
    let section = text
        .split("[env]")
        .nth(1)
        .and_then(|rest| rest.split("\n[").next())
        .unwrap();
    assert_eq!(section.trim(), "reset_noise_scale = 0.01", "{text}");
}

#[test]
fn keys_and_values_the_task_refuses_are_typed_errors_naming_both() {
    // resolve_config validates, so the task's refusal comes from there.
    let err = resolve_config(
        "modern",
        "walker2d",
        Algo::PPO_CLIP,
        0,
        None,
        &sets(&[("env.healthy_state_range", "[-1, 1]")]),
    )
    .unwrap_err();
    assert!(matches!(err, AgentError::EnvOption(_)), "{err:?}");
    let text = err.to_string();
    assert!(
        text.contains("Walker2d-v4") && text.contains("healthy_state_range"),
        "{text}"
    );
    let err = modern_hopper(&[("env.healthy_z_range", "[2, 1]")])
        .unwrap_err()
        .to_string();
    assert!(err.contains("Hopper-v4: healthy_z_range"), "{err}");
    for (key, value) in [
        ("env.rng", "pcg"),
        ("env.terminate_when_unhealthy", "maybe"),
    ] {
        let err = modern_hopper(&[(key, value)]).unwrap_err();
        assert!(matches!(err, AgentError::BadValue { .. }), "{key}: {err:?}");
    }
    let err = modern_hopper(&[("env.wings", "2")]).unwrap_err();
    assert!(matches!(err, AgentError::UnknownKey { .. }), "{err:?}");
}

/// An unknown env key is refused by `--set` itself, with the section's fields, although the profile leaves the
/// section empty; and an env key's name is no key of another section (cargo-mutants: `parts[0] == "env" &&` as `||`
/// survived, since the deserializer's "unknown field" error then refused both, from another source).
#[test]
fn an_unknown_env_key_is_named_with_the_sections_fields() {
    for (key, fields) in [
        ("env.wings", ["reset_noise_scale", "xml_file"]),
        ("policy.reset_noise_scale", ["hidden", "std"]),
    ] {
        match modern_hopper(&[(key, "2")]) {
            Err(AgentError::UnknownKey {
                key: k,
                source_name,
                reason,
            }) => {
                assert_eq!((k.as_str(), source_name.as_str()), (key, "--set"));
                assert!(
                    reason.contains("fields:") && fields.iter().all(|f| reason.contains(f)),
                    "{key}: {reason}"
                );
            }
            other => panic!("{key}: expected UnknownKey from --set, got {other:?}"),
        }
    }
}

#[test]
fn task_options_reach_the_environment() {
    let config = EnvConfig {
        exclude_current_positions_from_observation: Some(false),
        use_contact_forces: Some(false),
        ..EnvConfig::default()
    };
    let options = config.task_options(Task::Ant).unwrap();
    let mut env = envs::make_with_options(options, 1000).unwrap();
    assert_eq!(env.observation_space().dim(), 29);
    // The project's Ant keeps contact forces on unless the section says otherwise.
    let project = EnvConfig::default().task_options(Task::Ant).unwrap();
    assert_eq!(project.obs_dim(), 111);
    env.set_rng(EnvRng::new(RngKind::Numpy, 0));
    let first = env.reset(Some(0)).to_vec();
    assert_eq!(first.len(), 29);
    assert_eq!(env.rng().kind(), RngKind::Numpy);
    assert_eq!(env.reset(Some(0)), first.as_slice());
}
