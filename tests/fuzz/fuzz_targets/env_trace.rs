//! `cargo xtask env-trace`'s two inputs: the state file (`{"qpos": [...], "qvel": [...]}`, parsed as
//! `envs::mujoco::State`) and the actions file (`[[...], ...]`), split at the input's first NUL byte; then what the
//! command does with them: `set_state` on Hopper and a step per action (at most 8, so one input stays fast).
#![no_main]

use std::cell::RefCell;

use envs::Env as _;
use envs::mujoco::{MujocoEnv, State};
use libfuzzer_sys::fuzz_target;

thread_local! {
    // Loading the model per input would dominate the run; set_state resets the data each time.
    static ENV: RefCell<MujocoEnv> =
        RefCell::new(MujocoEnv::new(envs::Task::Hopper).expect("Hopper loads"));
}

fuzz_target!(|data: &[u8]| {
    let (state, actions) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let state: Result<State, _> = serde_json::from_slice(state);
    let actions: Result<Vec<Vec<f64>>, _> = serde_json::from_slice(actions);
    let (Ok(state), Ok(actions)) = (state, actions) else {
        return;
    };
    ENV.with(|env| {
        let mut env = env.borrow_mut();
        if env.set_state(&state.qpos, &state.qvel).is_err() {
            return;
        }
        for action in actions.iter().take(8) {
            match env.step(action) {
                Ok(step) if step.info.unstable.is_none() => {}
                _ => break,
            }
        }
    });
});
