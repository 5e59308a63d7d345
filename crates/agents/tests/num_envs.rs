//! `run.num_envs`: which profiles accept several environments, and how the key is recorded.

use agents::AgentError;
use agents::config::Algo;
use agents::run::{config_file_text, resolve_config};

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
        .collect()
}

/// Every episode-based profile refuses N > 1 with an error naming the profile, its trigger and why; `modern` (and an
/// episode profile switched to fixed-length rollouts) accepts it. Fails if a profile silently accepted N > 1.
#[test]
fn episode_profiles_refuse_several_envs_by_name_and_reason() {
    for (profile, trigger, why) in [
        ("paper", "episode-end-or-full", "piece of one trajectory"),
        ("quick", "episode-end-or-full", "piece of one trajectory"),
        (
            "paper-filled",
            "episode-end-at-least",
            "whole episodes of one environment",
        ),
        (
            "released",
            "episode-end-at-least",
            "whole episodes of one environment",
        ),
    ] {
        let err = resolve_config(
            profile,
            "hopper",
            Algo::PPO_CIM,
            0,
            None,
            &sets(&[("run.num_envs", "4")]),
        )
        .unwrap_err();
        let message = err.to_string();
        assert!(
            matches!(&err, AgentError::NumEnvsUnsupported { profile: p, num_envs: 4, .. } if p == profile),
            "{profile}: {err:?}"
        );
        for part in [
            format!("profile `{profile}`"),
            format!("update.trigger = {trigger}"),
            why.to_owned(),
        ] {
            assert!(
                message.contains(&part),
                "{profile}: `{part}` missing from: {message}"
            );
        }
        // One env is the profile as it always was.
        resolve_config(
            profile,
            "hopper",
            Algo::PPO_CIM,
            0,
            None,
            &sets(&[("run.num_envs", "1")]),
        )
        .unwrap();
        // The same profile with fixed-length rollouts has a meaning for N envs.
        resolve_config(
            profile,
            "hopper",
            Algo::PPO_CIM,
            0,
            None,
            &sets(&[("run.num_envs", "4"), ("update.trigger", "rollout")]),
        )
        .unwrap();
    }
    let modern = resolve_config(
        "modern",
        "hopper",
        Algo::PPO_CLIP,
        0,
        None,
        &sets(&[("run.num_envs", "8")]),
    )
    .unwrap();
    assert_eq!(modern.run.num_envs, 8);
    for (value, key) in [("0", "run.num_envs"), ("4096", "run.num_envs")] {
        let err = resolve_config(
            "modern",
            "hopper",
            Algo::PPO_CLIP,
            0,
            None,
            &sets(&[("run.num_envs", value)]),
        )
        .unwrap_err();
        assert!(err.to_string().contains(key), "{value}: {err}");
    }
    // A minibatch may be as large as the whole N × batch_size batch, not larger.
    resolve_config(
        "modern",
        "hopper",
        Algo::PPO_CLIP,
        0,
        None,
        &sets(&[("run.num_envs", "2"), ("update.minibatch_size", "4096")]),
    )
    .unwrap();
    let err = resolve_config(
        "modern",
        "hopper",
        Algo::PPO_CLIP,
        0,
        None,
        &sets(&[("run.num_envs", "2"), ("update.minibatch_size", "4097")]),
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .contains("run.num_envs × update.batch_size = 4096"),
        "{err}"
    );
}

/// `num_envs` is written to config.toml only when it is not 1 (so every existing config.toml stays as it was), read
/// back from it either way, and a configuration differing only in it is another run.
#[test]
fn num_envs_is_recorded_only_when_not_one() {
    let facts = agents::run::Facts {
        obs_dim: 11,
        act_dim: 3,
        mujoco_version: "test".into(),
    };
    let one = resolve_config("modern", "hopper", Algo::PPO_CLIP, 0, None, &[]).unwrap();
    assert!(!config_file_text(&one, &facts).contains("num_envs"));
    let four = resolve_config(
        "modern",
        "hopper",
        Algo::PPO_CLIP,
        0,
        None,
        &sets(&[("run.num_envs", "4")]),
    )
    .unwrap();
    let text = config_file_text(&four, &facts);
    assert!(text.contains("num_envs = 4"), "{text}");
    assert_eq!(
        one.first_difference(&four),
        Some((
            "run.num_envs".to_owned(),
            "<absent>".to_owned(),
            "4".to_owned()
        ))
    );
    let mut from_file = one.clone();
    from_file
        .apply_toml_str("[run]\nnum_envs = 4\n", "test.toml")
        .unwrap();
    assert_eq!(from_file, four);
}
