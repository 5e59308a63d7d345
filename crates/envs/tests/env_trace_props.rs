//! Property tests of `cargo xtask env-trace`'s inputs over arbitrary and mutated JSON: the state file parsed as
//! [`State`], the actions file as `Vec<Vec<f64>>`, then `set_state` on Hopper and a few steps, as the command does.
//! Every input gives a trace or a typed error, never a panic. The stable-toolchain guard of what `tests/fuzz`
//! fuzzes at length (target `env_trace`, whose seed this test mutates); a few hundred cases keep it fast.
#![cfg(feature = "mujoco")]

use envs::Env as _;
use envs::Task;
use envs::mujoco::{MujocoEnv, State};
use proptest::prelude::*;

/// The fuzz seed: state JSON, a NUL byte, actions JSON.
const SEED: &[u8] = include_bytes!("../../../tests/fuzz/seeds/env_trace/hopper");

fn replay(env: &mut MujocoEnv, state: &[u8], actions: &[u8]) {
    let state: Result<State, _> = serde_json::from_slice(state);
    let actions: Result<Vec<Vec<f64>>, _> = serde_json::from_slice(actions);
    let (Ok(state), Ok(actions)) = (state, actions) else {
        return;
    };
    if env.set_state(&state.qpos, &state.qvel).is_err() {
        return;
    }
    for action in actions.iter().take(4) {
        match env.step(action) {
            Ok(step) if step.info.unstable.is_none() => {}
            _ => break,
        }
    }
}

fn split(input: &[u8]) -> (&[u8], &[u8]) {
    match input.iter().position(|&b| b == 0) {
        Some(i) => (&input[..i], &input[i + 1..]),
        None => (input, &[][..]),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_states_and_actions_never_panic(
        qpos in proptest::collection::vec(any::<f64>(), 0..8),
        qvel in proptest::collection::vec(any::<f64>(), 0..8),
        actions in proptest::collection::vec(proptest::collection::vec(any::<f64>(), 0..5), 0..4),
    ) {
        let mut env = MujocoEnv::new(Task::Hopper).unwrap();
        // serde_json writes non-finite floats as null, which the parse then refuses: a typed error path too.
        let state = serde_json::to_vec(&State { qpos, qvel }).unwrap();
        let actions = serde_json::to_vec(&actions).unwrap();
        replay(&mut env, &state, &actions);
    }

    #[test]
    fn mutated_seed_never_panics(
        edits in proptest::collection::vec(
            (
                any::<usize>(),
                prop_oneof![
                    3 => proptest::sample::select(b"{}[]\",:.-+0123456789eE \0".to_vec()),
                    1 => any::<u8>(),
                ],
            ),
            1..5,
        ),
    ) {
        let mut input = SEED.to_vec();
        for &(at, b) in &edits {
            let i = at % input.len();
            input[i] = b;
        }
        let mut env = MujocoEnv::new(Task::Hopper).unwrap();
        let (state, actions) = split(&input);
        replay(&mut env, state, actions);
    }
}

#[test]
fn the_seed_replays() {
    // The mutations above start from this input: it must be one the command accepts and steps through.
    let (state, actions) = split(SEED);
    let state: State = serde_json::from_slice(state).unwrap();
    let actions: Vec<Vec<f64>> = serde_json::from_slice(actions).unwrap();
    let mut env = MujocoEnv::new(Task::Hopper).unwrap();
    env.set_state(&state.qpos, &state.qvel).unwrap();
    for action in &actions {
        assert!(env.step(action).unwrap().info.unstable.is_none());
    }
}
