//! `Config::validate` at the edges of every domain it checks: the first value outside is refused with an
//! `OutOfRange` error naming the key, and the value on the edge is accepted. Each expected domain is the one the key's
//! documentation states (`docs/PROTOCOLS.md` and the doc comments of `agents::config`), not the code's output. The
//! last tests are of how `--set` reads a value before validation: a quoted string, an unknown field.
//!
//! cargo-mutants found that the training tests never reached these edges (e.g. `nonzero` replaced by `Ok(())`, and
//! γ's `> 0` replaced by `>= 0`, both survived), so each edge is pinned here on its own.

use agents::AgentError;
use agents::config::{Algo, Config};
use agents::run;

/// `modern` on Hopper with PPO-CIM (its rollout trigger allows several environments, its σ head is
/// state-independent) and the given `--set` pairs.
fn modern(sets: &[(&str, &str)]) -> agents::Result<Config> {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|&(k, v)| (k.to_owned(), v.to_owned()))
        .collect();
    run::resolve_config("modern", "hopper", Algo::PPO_CIM, 0, None, &sets)
}

fn assert_refused(sets: &[(&str, &str)], key: &str) {
    match modern(sets) {
        Err(AgentError::OutOfRange { key: k, .. }) if k == key => {}
        other => panic!("{sets:?}: expected OutOfRange naming {key}, got {other:?}"),
    }
}

fn assert_accepted(sets: &[(&str, &str)]) {
    if let Err(e) = modern(sets) {
        panic!("{sets:?} is inside its domain and was refused: {e}");
    }
}

#[test]
fn counts_refuse_zero_and_accept_one() {
    // `update.batch_size = 1` needs a full-batch minibatch (0), since a minibatch may not exceed the rollout.
    for (key, extra) in [
        ("run.budget", None),
        ("run.episode_cap", None),
        ("eval.episodes", None),
        ("update.actor_epochs", None),
        ("update.batch_size", Some(("update.minibatch_size", "0"))),
    ] {
        let with = |v: &'static str| -> Vec<(&str, &str)> {
            let mut sets = vec![(key, v)];
            sets.extend(extra);
            sets
        };
        assert_refused(&with("0"), key);
        assert_accepted(&with("1"));
    }
}

#[test]
fn discount_and_gae_lambda_edges() {
    // γ ∈ (0, 1], λ ∈ [0, 1].
    assert_refused(&[("advantage.gamma", "0")], "advantage.gamma");
    assert_refused(&[("advantage.gamma", "1.000001")], "advantage.gamma");
    assert_accepted(&[("advantage.gamma", "1")]);
    assert_accepted(&[("advantage.gamma", "1e-9")]);
    assert_refused(&[("advantage.lambda", "-1e-9")], "advantage.lambda");
    assert_refused(&[("advantage.lambda", "1.000001")], "advantage.lambda");
    assert_accepted(&[("advantage.lambda", "0")]);
    assert_accepted(&[("advantage.lambda", "1")]);
}

#[test]
fn positive_values_refuse_zero_and_infinity() {
    for key in [
        "cim.alpha",
        "cim.sigma",
        "policy.head_gain",
        "critic.huber_delta",
        "optim.actor_lr",
        "optim.critic_lr",
        "optim.adam_eps",
        "optim.max_grad_norm",
        "optim.value_coef",
        "optim.target_kl",
        "normalize.obs_clip",
        "normalize.reward_clip",
    ] {
        assert_refused(&[(key, "0")], key);
        assert_refused(&[(key, "inf")], key);
        assert_refused(&[(key, "nan")], key);
        assert_accepted(&[(key, "1e-9")]);
    }
}

#[test]
fn non_negative_values_accept_zero() {
    for key in ["optim.entropy_coef", "policy.sigma_min"] {
        assert_refused(&[(key, "-1e-9")], key);
        assert_refused(&[(key, "inf")], key);
        assert_accepted(&[(key, "0")]);
    }
    assert_refused(&[("policy.log_std_init", "inf")], "policy.log_std_init");
    assert_refused(&[("policy.log_std_init", "nan")], "policy.log_std_init");
    assert_accepted(&[("policy.log_std_init", "-20")]);
}

#[test]
fn sizes_at_their_bounds() {
    use agents::config::{MAX_BATCH_SIZE, MAX_NUM_ENVS};
    assert_refused(&[("policy.hidden", "[64, 0]")], "policy.hidden");
    assert_refused(&[("critic.hidden", "[0]")], "critic.hidden");
    assert_accepted(&[("policy.hidden", "[1]"), ("critic.hidden", "[1, 1]")]);

    // A network's parameters (weights and biases) are bounded by MAX_NETWORK_PARAMS = 2²⁴ = 16,777,216. Hopper-v4
    // observes 11 numbers and acts with 3. A critic 11 → h → 1 has 11h + h + h + 1 = 13h + 1 parameters: exactly
    // the bound at h = 1,290,555.
    assert_accepted(&[("critic.hidden", "[1290555]")]);
    assert_refused(&[("critic.hidden", "[1290556]")], "critic.hidden");
    // Two layers, 11 → 4094 → 4094 → 1: 12·4094 + 4094·4094 + 2·4094 + 1 = 16,818,153, over it; 11 → 4000 → 4000
    // → 1: 16,056,001, within.
    assert_refused(&[("critic.hidden", "[4094, 4094]")], "critic.hidden");
    assert_accepted(&[("critic.hidden", "[4000, 4000]")]);
    // The policy's outputs are 3 means with a state-independent σ, 6 with a softplus-tanh σ head: 11 → 932,068 → 3 has
    // 15h + 3 = 13,981,023 parameters, within; with 6 outputs 18h + 6 = 16,777,230, over; 932,067 gives
    // 16,777,212, within.
    assert_accepted(&[("policy.hidden", "[932068]")]);
    assert_refused(
        &[
            ("policy.hidden", "[932068]"),
            ("policy.std", "softplus-tanh"),
        ],
        "policy.hidden",
    );
    assert_accepted(&[
        ("policy.hidden", "[932067]"),
        ("policy.std", "softplus-tanh"),
    ]);

    let max_envs = MAX_NUM_ENVS.to_string();
    let over_envs = (MAX_NUM_ENVS + 1).to_string();
    // MAX_NUM_ENVS environments of MAX_BATCH_SIZE / MAX_NUM_ENVS steps fill the largest batch exactly.
    let per_env = (MAX_BATCH_SIZE / MAX_NUM_ENVS as usize).to_string();
    let per_env_over = (MAX_BATCH_SIZE / MAX_NUM_ENVS as usize + 1).to_string();
    assert_refused(&[("run.num_envs", "0")], "run.num_envs");
    assert_refused(
        &[("run.num_envs", &over_envs), ("update.batch_size", "1")],
        "run.num_envs",
    );
    assert_accepted(&[
        ("run.num_envs", &max_envs),
        ("update.batch_size", &per_env),
        ("update.minibatch_size", "64"),
    ]);
    assert_refused(
        &[
            ("run.num_envs", &max_envs),
            ("update.batch_size", &per_env_over),
        ],
        "run.num_envs",
    );
    let max_batch = MAX_BATCH_SIZE.to_string();
    let over_batch = (MAX_BATCH_SIZE + 1).to_string();
    assert_accepted(&[("update.batch_size", &max_batch)]);
    assert_refused(&[("update.batch_size", &over_batch)], "update.batch_size");
}

#[test]
fn a_minibatch_may_fill_the_rollout_and_no_more() {
    // The rollout is run.num_envs × update.batch_size rows.
    assert_accepted(&[
        ("run.num_envs", "2"),
        ("update.batch_size", "100"),
        ("update.minibatch_size", "200"),
    ]);
    assert_refused(
        &[
            ("run.num_envs", "2"),
            ("update.batch_size", "100"),
            ("update.minibatch_size", "201"),
        ],
        "update.minibatch_size",
    );
}

#[test]
fn a_string_field_takes_its_value_bare_or_quoted() {
    // `--set` reads the value as TOML, or as a bare string when it is not TOML; a quoted TOML string is the same
    // value (cargo-mutants: turning the string branch of `apply_set` around survived).
    let bare = modern(&[("policy.std", "softplus-tanh")]).unwrap();
    let quoted = modern(&[("policy.std", "\"softplus-tanh\"")]).unwrap();
    assert_eq!(bare.first_difference(&quoted), None);
    assert_ne!(
        modern(&[]).unwrap().first_difference(&bare),
        None,
        "modern's σ head is not softplus-tanh, so the set value shows"
    );
}

#[test]
fn an_unknown_field_is_named_with_the_fields_its_section_has() {
    // The error lists what the section does have, so a typo shows its correction (cargo-mutants: accepting every
    // missing field and leaving the refusal to serde's "unknown field", which lists nothing, survived).
    match modern(&[("cim.sigmaa", "1")]) {
        Err(AgentError::UnknownKey { key, reason, .. }) => {
            assert_eq!(key, "cim.sigmaa");
            assert!(
                reason.contains("fields:") && reason.contains("sigma") && reason.contains("alpha"),
                "{reason}"
            );
        }
        other => panic!("expected UnknownKey naming cim.sigmaa, got {other:?}"),
    }
}

#[test]
fn a_variant_name_must_be_able_to_name_a_folder() {
    // 1–64 characters from [A-Za-z0-9._-], not starting with `.` (it names a results folder).
    let with_variant = |name: &str| {
        let mut config = modern(&[]).unwrap();
        config.variant = Some(name.to_owned());
        config.validate()
    };
    for good in ["sigma-0.3_alpha-25xA", &"a".repeat(64)] {
        with_variant(good).unwrap();
    }
    for bad in ["a/b", "", ".hidden", &"a".repeat(65)] {
        match with_variant(bad) {
            Err(AgentError::OutOfRange { key, .. }) if key == "variant" => {}
            other => panic!("variant {bad:?}: expected OutOfRange naming variant, got {other:?}"),
        }
    }
}
